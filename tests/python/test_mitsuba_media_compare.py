"""Side-by-side comparison with Mitsuba 3 on turbida's own participating-media scenes
(``pytest -m slow``).

Each ``scenes/media/<name>.xml`` (volpath; homogeneous, HG, heterogeneous-grid and chromatic
media) is loaded unchanged by turbida at 64x64, rendered with SPP samples and seed SEED, and
compared with the Mitsuba 3 reference in ``tests/refs/media`` (``bench/gen_mitsuba_refs.py
--set media``: ``llvm_ad_spectral``, 16384 spp, ``moment`` wrapper; mean in RGB, per-sample
variance in XYZ). The criterion is the one of ``test_mitsuba_compare.py``, with the settings of
``_refcheck.py``:

(i)   Mitsuba's per-pixel Z-test (alpha 0.01, Sidak over pixels, 99.75 % of entries pass); OR
(ii)  |mean(ours) / mean(ref) - 1| < MEAN_RATIO_TOL per RGB channel AND
(iii) RMSE over the XYZ entries < RMSE_FACTOR x sqrt(mean(sigma^2)/spp + mean(sigma^2)/ref_spp).

Printed per scene (``pytest -s``), and appended to ``error_output/media_compare_summary.tsv``:
the means and their ratio, the RMSE and its bound, the Z-test summary, and a bias-vs-noise
breakdown: the signed mean of (ours - ref) / sigma over the entries with variance ("mean
signed z", about N(0, 1/sqrt(n)) for an unbiased render; a value of many times 1/sqrt(n) is a
bias, not noise), the ratio of means over the "scene" pixels (reference variance above the
Z-test's floor: medium and surfaces) and over the "direct" pixels (variance below it: the
environment or an emitter seen directly), and where the failing entries are (by XYZ channel,
scene/direct, and by band of BAND rows from the top). On failure the images go to ``error_output/media_<name>_*.exr``.
"""

from __future__ import annotations

import json
import math
import sys

import numpy as np
import pytest

import _refcheck as rc
from conftest import ERROR_DIR, REFS_DIR, REPO, SCENES_DIR, read_exr, write_error_images

import turbida

pytestmark = pytest.mark.slow

# Keep SCENES and SPP equal to MEDIA_SCENES and MEDIA_TEST_SPP in bench/gen_mitsuba_refs.py
# (whose self-check renders Mitsuba at this spp and applies these checks).
SCENES = ("homogeneous_box", "hg_sphere_sun", "hetero_cloud", "chromatic_medium")
SPP = 1024  # turbida samples per pixel (about 5-20 s per scene on 2 cores)
SEED = rc.COMPARE_SEED
RES = rc.COMPARE_RES
MEDIA_SCENES_DIR = SCENES_DIR / "media"
MEDIA_REFS_DIR = REFS_DIR / "media"
# A pixel whose reference per-sample variance (Y) is below the Z-test's floor counts as
# "direct": it sees an emitter or the environment directly (in these scenes only the background
# does; spectral sampling alone gives it a variance of about 1e-5). The medium and surface pixels
# lie far above (1e-3 .. 1e3).
DIRECT_VAR = rc.VAR_FLOOR
BAND = 8  # rows per band in the failure histogram


def _meta(name: str) -> dict:
    meta = json.loads((MEDIA_REFS_DIR / "refs.json").read_text())
    return meta[name]


def _inputs_sha1(name: str) -> str:
    sys.path.insert(0, str(REPO / "bench"))
    try:
        from gen_mitsuba_refs import inputs_sha1
    finally:
        sys.path.pop(0)
    return inputs_sha1(MEDIA_SCENES_DIR / f"{name}.xml")


def _breakdown(ours_rgb, ref_rgb, var_xyz, zt: rc.ZTestResult) -> dict:
    """Where and how the render differs: bias vs noise, scene vs direct pixels, failing
    entries by channel, scene/direct and row band."""
    ours_xyz, ref_xyz = rc.rgb_to_xyz(ours_rgb), rc.rgb_to_xyz(ref_rgb)
    sigma = np.sqrt(np.maximum(var_xyz, 0) / SPP)
    noisy = var_xyz > DIRECT_VAR  # per entry
    signed_z = np.where(noisy, (ours_xyz - ref_xyz) / np.where(noisy, sigma, 1), 0)
    n_noisy = np.count_nonzero(noisy, axis=(0, 1))
    mean_signed_z = signed_z.sum(axis=(0, 1)) / np.maximum(n_noisy, 1)  # per XYZ channel
    px_noisy = var_xyz[..., 1] > DIRECT_VAR
    out = {
        "mean_signed_z_xyz": mean_signed_z,
        "signed_z_se": 1 / np.sqrt(np.maximum(n_noisy, 1)),
        "n_noisy_px": int(px_noisy.sum()),
    }
    for key, mask in (("ratio_scene_rgb", px_noisy), ("ratio_direct_rgb", ~px_noisy)):
        out[key] = (
            ours_rgb[mask].mean(0) / np.maximum(ref_rgb[mask].mean(0), 1e-12) if mask.any() else np.full(3, np.nan)
        )
    fail = zt.p <= zt.alpha_px
    out["fail_by_xyz"] = fail.sum(axis=(0, 1)).tolist()
    out["fail_bands"] = [int(fail[r : r + BAND].sum()) for r in range(0, fail.shape[0], BAND)]
    out["fail_direct"] = int(fail[~px_noisy].sum())
    return out


@pytest.mark.parametrize("name", SCENES)
def test_media_matches_mitsuba(name):
    ref_rgb = read_exr(MEDIA_REFS_DIR / f"{name}_mean.exr")
    var_xyz = read_exr(MEDIA_REFS_DIR / f"{name}_var.exr")
    assert ref_rgb.shape == (RES, RES, 3) and var_xyz.shape == (RES, RES, 3)
    meta = _meta(name)
    ref_spp = int(meta["spp"])
    if meta.get("selfcheck", {}).get("spp", SPP) != SPP:
        print(f"{name}: note: the reference's self-check used {meta['selfcheck']['spp']} spp, this test {SPP}")
    if "inputs_sha1" in meta and meta["inputs_sha1"] != _inputs_sha1(name):
        pytest.fail(
            f"{name}: scenes/media/{name}.xml (or a file it names) changed since its reference was rendered: "
            f"run `.venv/bin/python bench/gen_mitsuba_refs.py --set media --scenes {name}`"
        )

    scene = turbida.load_file(MEDIA_SCENES_DIR / f"{name}.xml", res=RES, spp=SPP)
    ours = np.asarray(turbida.render(scene, spp=SPP, seed=SEED), dtype=np.float64)
    assert ours.shape == ref_rgb.shape, f"{name}: shape {ours.shape}, reference {ref_rgb.shape}"

    ours_xyz, ref_xyz = rc.rgb_to_xyz(ours), rc.rgb_to_xyz(ref_rgb)
    zt = rc.z_test(ours_xyz, ref_xyz, var_xyz, SPP)
    ratio = rc.mean_ratio(ours, ref_rgb)
    ratio_se = rc.mean_stderr_rel(var_xyz, ref_xyz, SPP)
    rmse = rc.rmse_xyz(ours_xyz, ref_xyz)
    exp_rmse = rc.expected_rmse_xyz(var_xyz, SPP, ref_spp)
    rmse_bound = rc.RMSE_FACTOR * exp_rmse
    nonfinite = int(np.count_nonzero(~np.isfinite(ours)))
    bd = _breakdown(ours, ref_rgb, var_xyz, zt)

    r4 = lambda a: np.round(np.asarray(a, np.float64), 4).tolist()  # noqa: E731
    line = (
        f"{name}: mean ours {np.round(ours.reshape(-1, 3).mean(0), 5).tolist()} "
        f"ref {np.round(ref_rgb.reshape(-1, 3).mean(0), 5).tolist()} ratio {r4(ratio)} "
        f"(1 sigma of the ratio, XYZ: {r4(ratio_se)}); "
        f"RMSE(XYZ) {rmse:.5f} (expected {exp_rmse:.5f}, bound {rmse_bound:.5f}, ratio {rmse / exp_rmse:.3f}); "
        f"{zt.summary()}; non-finite {nonfinite}\n"
        f"    bias vs noise: mean signed z (XYZ) {r4(bd['mean_signed_z_xyz'])} (1 sigma {r4(bd['signed_z_se'])} if unbiased and Gaussian; heavy tails widen it); "
        f"ratio over {bd['n_noisy_px']} scene px {r4(bd['ratio_scene_rgb'])}, "
        f"over {RES * RES - bd['n_noisy_px']} direct px {r4(bd['ratio_direct_rgb'])}; "
        f"failing entries by XYZ {bd['fail_by_xyz']}, {bd['fail_direct']} on direct px, "
        f"per {BAND}-row band from the top {bd['fail_bands']}"
    )
    print(line)
    ERROR_DIR.mkdir(parents=True, exist_ok=True)
    with open(ERROR_DIR / "media_compare_summary.tsv", "a") as f:
        f.write(
            "\t".join(
                map(
                    str,
                    [name, SPP, SEED, *np.round(ratio, 5), rmse, rmse_bound, zt.n_fail, zt.n_allowed,
                     *np.round(bd["mean_signed_z_xyz"], 4)],
                )
            )
            + "\n"
        )

    # Same criterion as test_mitsuba_compare.py: per-pixel Z-test, OR mean within 1 % per
    # channel plus the RMSE bound.
    failures = []
    if nonfinite:
        failures.append(f"{nonfinite} non-finite pixel values")
    mean_ok = not (np.abs(ratio - 1) >= rc.MEAN_RATIO_TOL).any()
    rmse_ok = rmse < rmse_bound and math.isfinite(rmse)
    if not (zt.passed or (mean_ok and rmse_ok)):
        failures.append(zt.summary())
        if not mean_ok:
            failures.append(f"mean ratio {r4(ratio)} off by >= {rc.MEAN_RATIO_TOL:.0%}")
        if not rmse_ok:
            failures.append(f"RMSE {rmse:.5f} >= bound {rmse_bound:.5f}")
    if failures:
        out = write_error_images(f"media_{name}", ours, ref_rgb, var_xyz, zt)
        pytest.fail(f"{name}: " + "; ".join(failures) + f" (images in {out})")
