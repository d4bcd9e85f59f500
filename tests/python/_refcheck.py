"""Numerical helpers for comparing renders with Mitsuba references (no pytest, no Mitsuba).

Shared by the pytest suite (``conftest.py``) and ``bench/gen_mitsuba_refs.py`` (which runs the
same checks on an independent Mitsuba render, to show the tolerances pass a correct renderer).

The Z-test is Mitsuba 3's ``test_renders.py`` check, as described in the peer README sec. 6:
compare in CIE XYZ; z = |ours - ref| * sqrt(spp / max(var_ref, VAR_FLOOR)) per (pixel,
channel) entry with var_ref the reference's *per-sample* variance; p = 2 (1 - Phi(z));
alpha = 0.01 with a Sidak correction over the pixel count; pass when
(passing entries) / 3 >= PASS_FRACTION * pixel_count.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

# Linear Rec.709 (D65) -> CIE XYZ, the matrix Mitsuba's test uses (peer README).
RGB_TO_XYZ = np.array(
    [[0.412453, 0.357580, 0.180423], [0.212671, 0.715160, 0.072169], [0.019334, 0.119193, 0.950227]]
)
XYZ_TO_RGB = np.linalg.inv(RGB_TO_XYZ)

Z_ALPHA = 0.01  # family-wise significance level, Sidak-corrected over pixels
VAR_FLOOR = 1e-4  # lower clamp on the reference's per-sample variance
PASS_FRACTION = 0.9975  # fraction of (pixel, channel) entries that must pass


def rgb_to_xyz(rgb: np.ndarray) -> np.ndarray:
    return np.asarray(rgb, dtype=np.float64) @ RGB_TO_XYZ.T


def xyz_to_rgb(xyz: np.ndarray) -> np.ndarray:
    return np.asarray(xyz, dtype=np.float64) @ XYZ_TO_RGB.T


@dataclass
class ZTestResult:
    z: np.ndarray  # |z| per entry, (H, W, 3), XYZ
    p: np.ndarray  # two-sided p-value per entry
    alpha_px: float  # Sidak-corrected per-entry threshold
    n_fail: int
    n_entries: int
    n_allowed: int  # most failing entries that still pass
    passed: bool

    @property
    def min_p(self) -> float:
        return float(self.p.min())

    def summary(self) -> str:
        return (
            f"Z-test: {self.n_fail}/{self.n_entries} entries fail (allowed {self.n_allowed}), "
            f"min p = {self.min_p:.3g}, alpha_px = {self.alpha_px:.3g}, max |z| = {self.z.max():.2f}"
        )


def z_test(ours_xyz: np.ndarray, ref_xyz: np.ndarray, var_xyz: np.ndarray, spp: int) -> ZTestResult:
    """Mitsuba's per-entry Z-test. All inputs (H, W, 3) in XYZ; ``var_xyz`` per sample."""
    ours_xyz = np.asarray(ours_xyz, np.float64)
    ref_xyz = np.asarray(ref_xyz, np.float64)
    var_xyz = np.asarray(var_xyz, np.float64)
    assert ours_xyz.shape == ref_xyz.shape == var_xyz.shape, (ours_xyz.shape, ref_xyz.shape, var_xyz.shape)
    pixel_count = ours_xyz.shape[0] * ours_xyz.shape[1]
    z = np.abs(ours_xyz - ref_xyz) * np.sqrt(spp / np.maximum(var_xyz, VAR_FLOOR))
    z = np.where(np.isfinite(z), z, np.inf)  # NaN in our image counts as a failure
    p = np.vectorize(lambda v: math.erfc(v / math.sqrt(2.0)), otypes=[np.float64])(z)  # 2(1 - Phi(z))
    alpha_px = 1.0 - (1.0 - Z_ALPHA) ** (1.0 / pixel_count)
    success = p > alpha_px
    n_entries = z.size
    n_fail = int(n_entries - np.count_nonzero(success))
    passed = bool(np.count_nonzero(success) / 3 >= PASS_FRACTION * pixel_count)
    n_allowed = int(math.floor(n_entries - 3 * PASS_FRACTION * pixel_count + 1e-9))
    return ZTestResult(z, p, alpha_px, n_fail, n_entries, n_allowed, passed)


def mean_ratio(ours_rgb: np.ndarray, ref_rgb: np.ndarray) -> np.ndarray:
    """Per-channel ratio of image means (RGB)."""
    return np.asarray(ours_rgb, np.float64).reshape(-1, 3).mean(0) / np.asarray(ref_rgb, np.float64).reshape(-1, 3).mean(0)


def rmse_xyz(ours_xyz: np.ndarray, ref_xyz: np.ndarray) -> float:
    return float(np.sqrt(np.mean((np.asarray(ours_xyz, np.float64) - ref_xyz) ** 2)))


def expected_rmse_xyz(var_xyz: np.ndarray, spp: int, ref_spp: int | None = None) -> float:
    """sqrt(E[RMSE^2]) of an unbiased render at ``spp`` against the reference: the mean of
    sigma^2 / spp over the entries, plus the reference's own sigma^2 / ref_spp."""
    v = float(np.mean(np.maximum(np.asarray(var_xyz, np.float64), 0.0)))
    return math.sqrt(v / spp + (v / ref_spp if ref_spp else 0.0))


def mean_stderr_rel(var_xyz: np.ndarray, ref_xyz: np.ndarray, spp: int) -> np.ndarray:
    """Standard error of the image mean, relative to the mean, per XYZ channel (pixels are
    independent): sqrt(sum var / spp) / (P * mean)."""
    v = np.maximum(np.asarray(var_xyz, np.float64), 0).reshape(-1, 3)
    m = np.asarray(ref_xyz, np.float64).reshape(-1, 3)
    return np.sqrt(v.sum(0) / spp) / (m.shape[0] * np.maximum(m.mean(0), 1e-12))


# --- settings of the surface-scene comparison (tests/python/test_mitsuba_compare.py) ----------
# Also used by bench/gen_mitsuba_refs.py --selfcheck, which applies the same checks to an
# independent Mitsuba render to show that a correct renderer passes them.
COMPARE_SCENES = ("cornell_box", "glass_sphere", "envmap", "mesh")
COMPARE_RES = 64
COMPARE_SPP = 1024  # turbida samples per pixel: 1 % on the image mean is >= 4.8 sigma in every scene
COMPARE_SEED = 7
MEAN_RATIO_TOL = 0.01  # |mean(ours) / mean(ref) - 1| per RGB channel
# RMSE (over all XYZ entries) must stay below RMSE_FACTOR x the RMSE an unbiased renderer is
# expected to reach, sqrt(mean(sigma^2) / spp + mean(sigma^2) / ref_spp), with sigma^2 the
# reference's per-sample XYZ variance. 1.5 leaves room for heavy-tailed (caustic, sun) noise.
RMSE_FACTOR = 1.5
