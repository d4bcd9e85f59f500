"""Side-by-side comparison with Mitsuba 3 on the canonical surface scenes (``pytest -m slow``).

Each ``scenes/<name>.xml`` is loaded unchanged by turbida at 64x64 and rendered with
COMPARE_SPP samples and seed COMPARE_SEED, then compared with the Mitsuba 3 reference in
``tests/refs`` (``bench/gen_mitsuba_refs.py``; mean in RGB, per-sample variance in XYZ):

(i)   Mitsuba's per-pixel Z-test (alpha 0.01, Sidak over pixels, 99.75 % of entries pass);
(ii)  |mean(ours) / mean(ref) - 1| < MEAN_RATIO_TOL per RGB channel;
(iii) RMSE over the XYZ entries < RMSE_FACTOR x sqrt(mean(sigma^2)/spp + mean(sigma^2)/ref_spp),
      the RMSE an unbiased renderer has on average (sigma^2: the reference's per-sample variance).

The settings live in ``_refcheck.py``; ``gen_mitsuba_refs.py`` applies the same checks to an
independent Mitsuba render and stores the outcome in ``tests/refs/refs.json`` ("selfcheck").
Numbers are printed (``pytest -s``) and appended to ``error_output/compare_summary.tsv``.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import _refcheck as rc
from conftest import ERROR_DIR, REFS_DIR, SCENES_DIR, read_exr, write_error_images

import turbida

pytestmark = pytest.mark.slow

SPP = rc.COMPARE_SPP
SEED = rc.COMPARE_SEED
RES = rc.COMPARE_RES


def _ref_spp(name: str) -> int:
    meta = json.loads((REFS_DIR / "refs.json").read_text())
    return int(meta[name]["spp"])


@pytest.mark.parametrize("name", rc.COMPARE_SCENES)
def test_matches_mitsuba(name):
    ref_rgb = read_exr(REFS_DIR / f"{name}_mean.exr")
    var_xyz = read_exr(REFS_DIR / f"{name}_var.exr")
    assert ref_rgb.shape == (RES, RES, 3) and var_xyz.shape == (RES, RES, 3)
    ref_spp = _ref_spp(name)

    scene = turbida.load_file(SCENES_DIR / f"{name}.xml", res=RES, spp=SPP)
    ours = np.asarray(turbida.render(scene, spp=SPP, seed=SEED), dtype=np.float64)
    assert ours.shape == ref_rgb.shape, f"{name}: shape {ours.shape}, reference {ref_rgb.shape}"

    ours_xyz, ref_xyz = rc.rgb_to_xyz(ours), rc.rgb_to_xyz(ref_rgb)
    zt = rc.z_test(ours_xyz, ref_xyz, var_xyz, SPP)
    ratio = rc.mean_ratio(ours, ref_rgb)
    rmse = rc.rmse_xyz(ours_xyz, ref_xyz)
    rmse_bound = rc.RMSE_FACTOR * rc.expected_rmse_xyz(var_xyz, SPP, ref_spp)
    nonfinite = int(np.count_nonzero(~np.isfinite(ours)))

    line = (
        f"{name}: mean ours {np.round(ours.reshape(-1, 3).mean(0), 5).tolist()} "
        f"ref {np.round(ref_rgb.reshape(-1, 3).mean(0), 5).tolist()} ratio {np.round(ratio, 4).tolist()}; "
        f"RMSE(XYZ) {rmse:.5f} (bound {rmse_bound:.5f}); {zt.summary()}; non-finite {nonfinite}"
    )
    print(line)
    ERROR_DIR.mkdir(parents=True, exist_ok=True)
    with open(ERROR_DIR / "compare_summary.tsv", "a") as f:
        f.write("\t".join(map(str, [name, SPP, SEED, *np.round(ratio, 5), rmse, rmse_bound, zt.n_fail, zt.n_allowed])) + "\n")

    # The criterion: per-pixel Z-test, OR mean within 1% per channel plus the RMSE
    # bound. The Z-test is the stricter one (all four scenes pass it; it caught the envmap's
    # texel interpolation, which must blend scales and unit spectra separately as Mitsuba does).
    failures = []
    if nonfinite:
        failures.append(f"{nonfinite} non-finite pixel values")
    bad = np.abs(ratio - 1) >= rc.MEAN_RATIO_TOL
    mean_ok = not bad.any()
    rmse_ok = rmse < rmse_bound
    if not (zt.passed or (mean_ok and rmse_ok)):
        failures.append(zt.summary())
        if not mean_ok:
            failures.append(f"mean ratio {np.round(ratio, 4).tolist()} off by >= {rc.MEAN_RATIO_TOL:.0%}")
        if not rmse_ok:
            failures.append(f"RMSE {rmse:.5f} >= bound {rmse_bound:.5f}")
    if failures:
        out = write_error_images(f"compare_{name}", ours, ref_rgb, var_xyz, zt)
        pytest.fail(f"{name}: " + "; ".join(failures) + f" (images in {out})")
