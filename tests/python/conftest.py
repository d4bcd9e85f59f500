"""Shared fixtures and helpers of turbida's Python test suite.

Run everything fast:         pytest tests/python
Run the image comparisons:   pytest tests/python -m slow      (or --runslow for all)

Tests marked ``slow`` (Mitsuba reference comparisons) are skipped unless ``-m`` selects them or
``--runslow`` is given, so a plain run stays under a minute.
"""

from __future__ import annotations

import os
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

import _refcheck as rc

REPO = Path(__file__).resolve().parents[2]
SCENES_DIR = REPO / "scenes"
REFS_DIR = REPO / "tests" / "refs"
ERROR_DIR = Path(__file__).resolve().parent / "error_output"


def pytest_addoption(parser):
    parser.addoption("--runslow", action="store_true", default=False, help="also run tests marked slow")


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: image comparisons against Mitsuba references (minutes)")


def pytest_collection_modifyitems(config, items):
    if config.getoption("--runslow") or "slow" in (config.getoption("-m") or ""):
        return
    skip = pytest.mark.skip(reason="slow test: run with `pytest -m slow` or --runslow")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)


# --- paths ----------------------------------------------------------------------------------


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


@pytest.fixture(scope="session")
def scenes_dir() -> Path:
    return SCENES_DIR


@pytest.fixture(scope="session")
def refs_dir() -> Path:
    return REFS_DIR


@pytest.fixture(scope="session")
def peer_dir() -> Path:
    """The Mitsuba media test data (env ``TURBIDA_PEER_DIR``, default ``<repo>/../shared/peer/mitsuba-media``).
    May not exist: tests using it skip then."""
    return Path(os.environ.get("TURBIDA_PEER_DIR", REPO.parent / "shared" / "peer" / "mitsuba-media"))


def find_turbida_bin() -> str | None:
    """``$TURBIDA_BIN``, else target/release/turbida, else target/debug/turbida, else PATH."""
    env = os.environ.get("TURBIDA_BIN")
    if env:
        return env
    for sub in ("release", "debug"):
        p = REPO / "target" / sub / "turbida"
        if p.is_file() and os.access(p, os.X_OK):
            return str(p)
    return shutil.which("turbida")


@pytest.fixture(scope="session")
def turbida_bin() -> str:
    b = find_turbida_bin()
    if b is None:
        pytest.fail("no turbida binary: set TURBIDA_BIN or build target/{release,debug}/turbida")
    return b


# --- images ---------------------------------------------------------------------------------


def read_exr(path: Path) -> np.ndarray:
    """Read a 3-channel EXR as float64 (H, W, 3). turbida's reader first; Mitsuba's Bitmap
    (dev dependency) if turbida cannot read it, so a reader bug cannot masquerade as a
    rendering bug."""
    import turbida

    try:
        return np.asarray(turbida.read_image(path), dtype=np.float64)
    except Exception:  # noqa: BLE001
        try:
            import mitsuba as mi
        except ImportError:
            raise
        if mi.variant() is None:
            mi.set_variant("scalar_rgb")
        return np.array(mi.Bitmap(str(path)), dtype=np.float64)[..., :3]


def _safe_name(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name)


def write_error_images(name: str, ours_rgb, ref_rgb, var_xyz, res: rc.ZTestResult) -> Path:
    """Write ours / ref / variance / |z| / fail mask (all EXR) to tests/python/error_output/."""
    import turbida

    ERROR_DIR.mkdir(parents=True, exist_ok=True)
    base = ERROR_DIR / _safe_name(name)
    images = {
        "ours": np.asarray(ours_rgb, np.float32),
        "ref": np.asarray(ref_rgb, np.float32),
        "var_xyz": np.asarray(var_xyz, np.float32),
        "absz_xyz": np.minimum(res.z, 1e6).astype(np.float32),
        "fail_xyz": (res.p <= res.alpha_px).astype(np.float32),
        "error": np.abs(np.asarray(ours_rgb, np.float32) - np.asarray(ref_rgb, np.float32)),
    }
    for suffix, img in images.items():
        out = Path(f"{base}_{suffix}.exr")
        try:
            turbida.write_image(out, img)
        except Exception:  # noqa: BLE001  (keep the data even if our writer is broken)
            np.save(out.with_suffix(".npy"), img)
    return ERROR_DIR


def assert_z_test(name: str, ours_rgb, ref_rgb, var_xyz, spp: int) -> rc.ZTestResult:
    """Mitsuba's Z-test (peer README sec. 6) on our RGB render against a reference mean (RGB)
    and per-sample XYZ variance; writes error images and fails on rejection."""
    ours_rgb = np.asarray(ours_rgb, np.float64)
    ref_rgb = np.asarray(ref_rgb, np.float64)
    assert ours_rgb.shape == ref_rgb.shape, f"{name}: shape {ours_rgb.shape} != reference {ref_rgb.shape}"
    res = rc.z_test(rc.rgb_to_xyz(ours_rgb), rc.rgb_to_xyz(ref_rgb), var_xyz, spp)
    print(f"{name}: {res.summary()}")
    if not res.passed:
        out = write_error_images(name, ours_rgb, ref_rgb, var_xyz, res)
        pytest.fail(f"{name}: {res.summary()}; images in {out}")
    return res
