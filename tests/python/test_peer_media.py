"""Mitsuba 3's participating-media render tests, run on turbida (``pytest -m slow``).

The 12 mainline scenes of the peer folder (``$TURBIDA_PEER_DIR``, default
``<repo>/../shared/peer/mitsuba-media``) are loaded from their own XML, unchanged, with
``spp=868`` (Mitsuba's 2,000,000 // 48^2) and ``integrator=<file-name suffix>``, rendered with
seed 0 and compared by Mitsuba's Z-test with the ``_spectral`` references. The reference
variance EXRs hold XYZ variances put through XYZ->RGB (peer README, "Reference image
conventions"), so they are converted back to XYZ here. Skips when the folder is absent.
"""

from __future__ import annotations

import numpy as np
import pytest

import _refcheck as rc
from conftest import assert_z_test, read_exr

import turbida

pytestmark = pytest.mark.slow

PEER_RES = 48
PEER_SPP = 2_000_000 // (PEER_RES * PEER_RES)  # 868, as Mitsuba's test_renders.py
PEER_SEED = 0
SCENE_SUBDIR = ("tests", "scenes", "participating_media")
MAINLINE = (
    "test_hetero_sigmat_albedo_volpath",
    "test_hetero_sigmat_volpath",
    "test_hetero_spectral_sigmat_no_scattering_volpath",
    "test_hetero_spectral_sigmat_volpathmis",
    "test_homo_area_light_volpath",
    "test_homo_dielectric_envmap_volpath",
    "test_homo_emitter_inside_medium_volpath",
    "test_homo_null_envmap_volpath",
    "test_homo_obj_inside_medium_volpath",
    "test_homo_roughdielectric_spot_volpath",
    "test_homo_spectral_sigmat_volpathmis",
    "test_surf_area_light_volpath",
)
PR17_SUBDIR = ("pr17-emissive", *SCENE_SUBDIR)
PR17 = (
    "test_hetero_sigmat_albedo_emissive_volpath",
    "test_homo_emissive_sphere_volpath",
    "test_homo_emitter_inside_emissive_medium_volpath",
)
assert PEER_SPP == 868


def test_scene_list_matches_the_folder(peer_dir):
    d = peer_dir.joinpath(*SCENE_SUBDIR)
    if not d.is_dir():
        pytest.skip(f"peer media folder not found at {d} (set TURBIDA_PEER_DIR)")
    assert sorted(p.stem for p in d.glob("test_*.xml")) == sorted(MAINLINE)


# Known failures, tracked in issue #3 (a case we cannot pass is a bug to fix, never dropped:
# it still renders and reports its Z-test here; strict=False so a fix shows up as XPASS).
# Empty since volpath weights real collisions by the albedo instead of absorbing at the hero
# wavelength (that had 2-3x Mitsuba's per-sample variance in hetero_sigmat_albedo: 27 fails).
KNOWN_FAILURES: dict[str, str] = {}


def _params(stems):
    return [
        pytest.param(s, marks=pytest.mark.xfail(reason=KNOWN_FAILURES[s], strict=False)) if s in KNOWN_FAILURES else s
        for s in stems
    ]


def _render_and_check(d, stem):
    xml = d / f"{stem}.xml"
    if not xml.is_file():
        pytest.skip(f"peer media scene not found: {xml} (set TURBIDA_PEER_DIR to the mitsuba-media folder)")
    base, integrator = stem.rsplit("_", 1)
    ref_rgb = read_exr(d / "refs" / f"{base}_ref_spectral.exr")
    var_xyz = rc.rgb_to_xyz(read_exr(d / "refs" / f"{base}_ref_spectral_var.exr"))
    assert ref_rgb.shape == (PEER_RES, PEER_RES, 3)
    scene = turbida.load_file(xml, spp=PEER_SPP, integrator=integrator)
    ours = np.asarray(turbida.render(scene, spp=PEER_SPP, seed=PEER_SEED), dtype=np.float64)
    assert ours.shape == ref_rgb.shape
    print(f"{stem}: mean ratio {np.round(rc.mean_ratio(ours, ref_rgb), 4).tolist()}")
    assert_z_test(f"peer_{stem}", ours, ref_rgb, var_xyz, PEER_SPP)


@pytest.mark.parametrize("stem", _params(MAINLINE))
def test_peer_scene(peer_dir, stem):
    _render_and_check(peer_dir.joinpath(*SCENE_SUBDIR), stem)


@pytest.mark.parametrize("stem", _params(PR17))
def test_pr17_emissive_scene(peer_dir, stem):
    _render_and_check(peer_dir.joinpath(*PR17_SUBDIR), stem)


def test_pr17_scene_list_matches_the_folder(peer_dir):
    d = peer_dir.joinpath(*PR17_SUBDIR)
    if not d.is_dir():
        pytest.skip(f"pr17-emissive folder not found at {d} (set TURBIDA_PEER_DIR)")
    assert sorted(p.stem for p in d.glob("test_*.xml")) == sorted(PR17)
