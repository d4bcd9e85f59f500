"""Slab reflectance and transmittance against adding-doubling (issue #3 item 7; ``pytest -m slow``).

Set-up (one scene per case and side, built as a dict and loaded with ``turbida.load_dict``):

* a laterally huge slab: a ``cube`` scaled to 2e4 x THICKNESS x 2e4 (normal along y), null BSDF
  (index-matched, n = 1 on both sides), a ``homogeneous`` medium inside with
  sigma_t = tau / THICKNESS, the case's albedo and a Henyey-Greenstein (or, for g = 0,
  isotropic) phase function; ``volpath`` with max_depth = -1, rr_depth = 5;
* an ``orthographic`` camera at y = +5 looking straight down the normal at the slab centre
  (every ray has mu = 1 exactly), RES x RES pixels, box filter, ``independent`` sampler;
* illumination: an ``envmap`` that is radiance 1 (RGB (1,1,1), i.e. D65 of unit luminance) over
  the upper hemisphere (+y) and 0 below, for R; the mirror image for T.

Why a pixel is R or T: under uniform diffuse radiance L = 1 from one hemisphere, the radiance
leaving along the normal is  int f(w_i -> n) |cos| dw_i, which by reciprocity equals the
directional-hemispherical reflectance (resp. transmittance) for collimated light at normal
incidence, R(mu=1) / T(mu=1). The camera's unscattered ray reaches the lower hemisphere, so it
adds exp(-tau) to T and nothing to R, as in adding-doubling's UT1 / UR1
(``bench/gen_slab_refs.py``, ``tests/refs/slab_adding_doubling.json``). A constant-spectrum
medium under a D65 emitter gives a pixel whose luminance Y (CIE 1931, Y of RGB (1,1,1) = 1) is
the grey R or T; the test reads Y.

Errors of the set-up, all far below the tolerance:

* Horizon band of the map. Mitsuba's lat-long lookup puts row j at v = j/(H-1) and blends rows
  bilinearly, so a 0/1 step becomes a ramp. The map is ENV_W x ENV_H = 4 x 2049 with the rows
  above the horizon 1, the horizon row (j = 1024, v = 1/2 exactly) 1/2 and the rows below 0:
  the ramp is then odd about the horizon, of half-width dtheta = pi/(H-1) = 1.5e-3 rad and
  amplitude <= 1/2. It changes the measured value by at most
  2 x 2pi int_0^dtheta (1/2)(1 - x/dtheta) x dx x L_max = (pi/3) dtheta^2 L_max = 2.5e-6 L_max,
  where L_max (the slab's exitant radiance near the horizon per unit normal incident flux) is
  < 1 here: < 2.5e-6 absolute, < 0.05 % of the smallest reference (R = 0.00496). Measured: a
  17-row map (band 128x wider, error ~16000x larger) moves R and T of the a = 0.999, tau = 8
  slab by -0.0040 / +0.0037 (correlated seeds), i.e. an effective L_max of 0.1; scaled to 2049
  rows that is 2.4e-7.
* Finite width: 1e4 slab thicknesses on each side. Light that could reach the measured point
  through the side faces comes within atan(0.5/1e4) = 5e-5 rad of the horizon (cos-weighted
  share ~1e-9) and is absorbed over 1e4 optical thicknesses anyway; lateral leakage of the
  measured transport (spread of order a few thicknesses) is nil.
* Adding-doubling error (64 quadrature points, delta-M): <= 3e-7 absolute (``R_err``/``T_err``
  in the JSON).

The same set-up behind index-matched glass (``GLASS_CASES``: a ``dielectric`` of n = 1 on both
sides instead of ``null``) checks the estimator volpath uses in media that no light is seen
from: no shadow ray crosses the glass, so light arrives only along BSDF-sampled paths, and
flights are tracked against sigma_s with absorption as a weight.

Noise: each side is rendered K_SEEDS times (seeds 0..K-1) at the case's samples per pixel; the
K x RES^2 pixel values are independent estimates (independent sampler, box filter: each sample
lands in its own pixel only), so sigma = std(pixels) / sqrt(K RES^2). The per-seed means give
a second (coarser, K-1 dof) estimate, printed for comparison. A case passes when
|ours - AD| <= max(REL_TOL x AD, N_SIGMA x sigma) for R and for T. Samples per pixel are per
case and side (cost and variance differ by orders of magnitude): chosen so that sigma is
0.1-0.45 % of the value, so the 1 % bound is the binding one in nearly every entry; about 80 s
of CPU in all (about 55 s wall on 2 idle cores, 2 min on the shared box).

Run ``pytest -m slow tests/python/test_slab.py -s`` to see the table.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import _refcheck as rc
from conftest import REFS_DIR

import turbida

REF_FILE = REFS_DIR / "slab_adding_doubling.json"

RES = 4  # pixels per side; every pixel measures the same quantity
K_SEEDS = 4  # independent renders per case and side
REL_TOL = 0.01  # 1 % relative ...
N_SIGMA = 3.0  # ... or 3 sigma of the render's own noise, whichever is larger
THICKNESS = 1.0  # scene units
HALF_WIDTH = 1e4  # lateral half-size of the slab (scene units)
ENV_W, ENV_H = 4, 2049  # lat-long half-space maps (H odd: the middle row sits on the horizon)

# (albedo, tau, g, N_SPP for R, N_SPP for T); (a, tau, g) must be in the JSON.
CASES = [
    (0.5, 0.1, 0.0, 32768, 256),
    (0.9, 1.0, 0.0, 4096, 1024),
    (0.99, 4.0, 0.0, 2048, 8192),
    (0.999, 8.0, 0.0, 1024, 8192),
    (0.5, 4.0, 0.0, 8192, 65536),
    (0.9, 0.1, 0.5, 32768, 256),
    (0.9, 1.0, 0.5, 8192, 512),
    (0.7, 2.0, 0.5, 16384, 2048),
    (0.99, 16.0, 0.5, 2048, 8192),
    (0.5, 1.0, 0.9, 65536, 2048),
    (0.9, 4.0, 0.9, 16384, 2048),
    (0.999, 16.0, 0.9, 4096, 2048),
    (0.99, 0.5, 0.9, 65536, 256),
    (0.95, 8.0, 0.75, 8192, 8192),
]


def _refs() -> dict:
    data = json.loads(REF_FILE.read_text())
    return {(c["albedo"], c["tau"], c["g"]): c for c in data["cases"]}


def _case_id(c) -> str:
    return f"a{c[0]}-tau{c[1]}-g{c[2]}"


# --- scene ----------------------------------------------------------------------------------


def _write_exr(path, img: np.ndarray) -> None:
    """Mitsuba's EXR writer (test dependency) so that a turbida writer bug cannot hide a
    reader bug; turbida's own writer if Mitsuba is absent."""
    try:
        import mitsuba as mi
    except ImportError:
        turbida.write_image(path, img)
        return
    if mi.variant() is None:
        mi.set_variant("scalar_rgb")
    mi.Bitmap(np.ascontiguousarray(img, dtype=np.float32)).write(str(path))


def halfspace_map(lit_upper: bool) -> np.ndarray:
    """ENV_H x ENV_W x 3 lat-long map: 1 over the lit hemisphere, 0 over the other, 1/2 on the
    horizon row (row j at v = j/(H-1); row 0 = +y)."""
    j = np.arange(ENV_H)
    mid = (ENV_H - 1) // 2
    col = np.where(j < mid, 1.0, np.where(j == mid, 0.5, 0.0))
    if not lit_upper:
        col = col[::-1]
    return np.broadcast_to(col[:, None, None], (ENV_H, ENV_W, 3)).astype(np.float32)


@pytest.fixture(scope="module")
def envmaps(tmp_path_factory):
    d = tmp_path_factory.mktemp("slab_env")
    paths = {}
    for side, upper in (("R", True), ("T", False)):
        p = d / f"halfspace_{side}.exr"
        _write_exr(p, halfspace_map(upper))
        paths[side] = str(p)
    return paths


# Index-matched glass: a dielectric of n = 1 on both sides refracts nothing and reflects
# nothing, but it is not a null boundary, so no shadow ray crosses it and the medium is one
# that no light is seen from: volpath then tracks its flights against sigma_s and carries
# absorption as the weight exp(-sigma_a t) ("Absorption as a weight" in volpath.rs).
INDEX_MATCHED_GLASS = {"type": "dielectric", "int_ior": 1.0, "ext_ior": 1.0}

# (albedo, tau, g, N_SPP for R, N_SPP for T) rendered behind INDEX_MATCHED_GLASS; light
# reaches the slab only through BSDF-sampled paths, so R of the forward-scattering case
# needs many more samples.
GLASS_CASES = [
    (0.5, 4.0, 0.0, 4096, 4096),
    (0.7, 2.0, 0.5, 8192, 2048),
    (0.9, 1.0, 0.0, 4096, 2048),
    (0.5, 1.0, 0.9, 65536, 1024),
]


def slab_scene(
    env_file: str, albedo: float | None, tau: float, g: float, spp: int, bsdf: dict | None = None
) -> dict:
    """The scene dict. ``albedo=None``: no slab at all (the camera sees the map). ``bsdf``: the
    slab's boundary (default ``null``)."""
    scene = {
        "type": "scene",
        "integrator": {"type": "volpath", "max_depth": -1, "rr_depth": 5},
        "sensor": {
            "type": "orthographic",
            "to_world": [
                {"scale": [0.01, 0.01, 1.0]},
                {"lookat": {"origin": [0, 5, 0], "target": [0, 0, 0], "up": [0, 0, 1]}},
            ],
            "film": {"type": "hdrfilm", "width": RES, "height": RES, "rfilter": {"type": "box"}},
            "sampler": {"type": "independent", "sample_count": spp},
        },
        "env": {"type": "envmap", "filename": env_file},
    }
    if albedo is not None:
        phase = {"type": "hg", "g": g} if g != 0 else {"type": "isotropic"}
        scene["slab_medium"] = {
            "type": "homogeneous",
            "sigma_t": tau / THICKNESS,
            "albedo": albedo,
            "scale": 1.0,
            "phase": phase,
        }
        scene["slab"] = {
            "type": "cube",
            "to_world": [{"scale": [HALF_WIDTH, THICKNESS / 2, HALF_WIDTH]}],
            "bsdf": bsdf or {"type": "null"},
            "interior": {"type": "ref", "id": "slab_medium"},
        }
    return scene


def measure(
    env_file: str, albedo, tau: float, g: float, spp: int, k: int = K_SEEDS, bsdf: dict | None = None
):
    """(mean Y, sigma from the pixel spread, sigma from the per-seed means)."""
    scene = turbida.load_dict(slab_scene(env_file, albedo, tau, g, spp, bsdf))
    ys = []
    for seed in range(k):
        img = np.asarray(turbida.render(scene, spp=spp, seed=seed), dtype=np.float64)
        assert img.shape == (RES, RES, 3)
        assert np.all(np.isfinite(img)), "non-finite pixels"
        ys.append(rc.rgb_to_xyz(img)[..., 1])
    ys = np.array(ys)
    mean = float(ys.mean())
    sigma_px = float(ys.std(ddof=1) / math.sqrt(ys.size))
    sigma_seed = float(ys.mean(axis=(1, 2)).std(ddof=1) / math.sqrt(k)) if k > 1 else float("nan")
    return mean, sigma_px, sigma_seed


# --- fast checks of the set-up --------------------------------------------------------------


def test_reference_file_covers_cases():
    refs = _refs()
    assert len(CASES) >= 12
    assert {0.0, 0.5, 0.9} <= {c[2] for c in CASES}
    for a, tau, g, *_ in CASES + GLASS_CASES:
        c = refs[(a, tau, g)]
        assert 0 < c["R"] and c["T"] >= math.exp(-tau) and c["R"] + c["T"] <= 1 + 1e-9
        assert c["R_err"] < 1e-4 * c["R"] and c["T_err"] < 1e-4 * c["T"]


def test_reference_matches_stock_iadpython():
    """The stored references agree with iadpython's unmodified quadrature at 24 points (its
    accurate limit), which differs from the converged value by <= 0.25 % (g = 0.9, thin)."""
    iad = pytest.importorskip("iadpython")
    for (a, tau, g), c in _refs().items():
        r, t, _, _ = iad.Sample(a=a, b=tau, g=g, n=1, n_above=1, n_below=1, quad_pts=24).rt()
        assert abs(r / c["R"] - 1) < 5e-3 and abs(t / c["T"] - 1) < 1e-3, (a, tau, g, r, t, c)


def test_halfspace_maps_seen_directly(envmaps):
    """Orientation and normalisation of the maps: looking straight down (-y) with no slab sees
    the lower hemisphere: 0 for the R map, 1 (luminance) for the T map."""
    y_r, s_r, _ = measure(envmaps["R"], None, 0.0, 0.0, 64, k=1)
    y_t, s_t, _ = measure(envmaps["T"], None, 0.0, 0.0, 64, k=1)
    assert abs(y_r) < 1e-6
    assert abs(y_t - 1) < max(3e-3, 4 * s_t), (y_t, s_t)


def test_non_scattering_slab_gives_beer_lambert(envmaps):
    """albedo 0: R = 0 and T = exp(-tau) (the unscattered part that UT1 includes)."""
    tau = 1.0
    y_r, _, _ = measure(envmaps["R"], 0.0, tau, 0.0, 64, k=1)
    y_t, s_t, _ = measure(envmaps["T"], 0.0, tau, 0.0, 1024, k=1)
    assert abs(y_r) < 1e-6
    assert abs(y_t - math.exp(-tau)) < max(REL_TOL * math.exp(-tau), N_SIGMA * s_t), (y_t, s_t)


# --- the comparison -------------------------------------------------------------------------


@pytest.mark.slow
@pytest.mark.parametrize("case", CASES, ids=_case_id)
def test_slab_matches_adding_doubling(envmaps, case):
    check_slab(envmaps, case, None, "")


@pytest.mark.slow
@pytest.mark.parametrize("case", GLASS_CASES, ids=_case_id)
def test_slab_behind_index_matched_glass_matches_adding_doubling(envmaps, case):
    """The same slabs lit only through a boundary that stops shadow rays: the estimator of
    media no light is seen from (absorption as a weight, no next-event estimation)."""
    check_slab(envmaps, case, INDEX_MATCHED_GLASS, " behind index-matched glass")


def check_slab(envmaps, case, bsdf: dict | None, label: str):
    a, tau, g, spp_r, spp_t = case
    ref = _refs()[(a, tau, g)]
    failures = []
    cols = []
    for side, spp in (("R", spp_r), ("T", spp_t)):
        ours, sigma, sigma_seed = measure(envmaps[side], a, tau, g, spp, bsdf=bsdf)
        ad = ref[side]
        tol = max(REL_TOL * ad, N_SIGMA * sigma)
        ok = abs(ours - ad) <= tol
        cols.append(
            f"{side} {ours:.5f} ± {sigma:.5f} (seeds ± {sigma_seed:.5f}) AD {ad:.5f} "
            f"[{(ours / ad - 1) * 100:+.2f} %, {(ours - ad) / sigma:+.1f} σ]"
        )
        if not ok:
            failures.append(f"{side}: ours {ours:.6f} ± {sigma:.6f}, AD {ad:.6f}, |diff| > tol {tol:.6f}")
    print(f"slab{label} a={a} tau={tau} g={g}: " + " | ".join(cols) + ("  PASS" if not failures else "  FAIL"))
    assert not failures, f"a={a} tau={tau} g={g}{label}: " + "; ".join(failures)
