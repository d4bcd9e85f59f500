"""The comparison helpers themselves (no renderer): the Z-test accepts an unbiased estimate,
rejects a biased one, and the colour matrices are inverse to each other."""

from __future__ import annotations

import numpy as np
import pytest

import _refcheck as rc

RES = 48
SPP = 868
RNG_SEED = 12345
BIAS = 0.2  # 20 % too bright: mean z ~ 0.2 * 0.55 * sqrt(868 / 0.275) ~ 6 > 4.59


def _synthetic(rng, bias=0.0):
    ref_xyz = rng.uniform(0.1, 1.0, size=(RES, RES, 3))
    var_xyz = rng.uniform(0.05, 0.5, size=(RES, RES, 3))
    ours = ref_xyz * (1 + bias) + rng.standard_normal(ref_xyz.shape) * np.sqrt(var_xyz / SPP)
    return ours, ref_xyz, var_xyz


def test_sidak_threshold_matches_mitsuba():
    res = rc.z_test(*_synthetic(np.random.default_rng(RNG_SEED)), SPP)
    assert res.alpha_px == pytest.approx(4.36e-6, rel=1e-2)  # peer README sec. 6
    assert res.n_allowed == 17


def test_unbiased_estimate_passes():
    res = rc.z_test(*_synthetic(np.random.default_rng(RNG_SEED)), SPP)
    assert res.passed, res.summary()


def test_biased_estimate_fails():
    res = rc.z_test(*_synthetic(np.random.default_rng(RNG_SEED), bias=BIAS), SPP)
    assert not res.passed, res.summary()


def test_nan_counts_as_failure():
    ours, ref, var = _synthetic(np.random.default_rng(RNG_SEED))
    ours[:5, :5] = np.nan
    res = rc.z_test(ours, ref, var, SPP)
    assert res.n_fail >= 75 and not res.passed


def test_colour_matrices_round_trip():
    x = np.random.default_rng(RNG_SEED).uniform(0, 2, size=(7, 3))
    np.testing.assert_allclose(rc.xyz_to_rgb(rc.rgb_to_xyz(x)), x, rtol=1e-12, atol=1e-12)
    # White (1, 1, 1) in Rec.709 is D65: Y = 1.
    assert rc.rgb_to_xyz(np.ones(3))[1] == pytest.approx(1.0, abs=1e-5)


def test_expected_rmse():
    var = np.full((4, 4, 3), 0.25)
    assert rc.expected_rmse_xyz(var, 100) == pytest.approx(0.05)
    assert rc.expected_rmse_xyz(var, 100, 100) == pytest.approx(0.05 * np.sqrt(2))
