//! Rayleigh scattering by particles much smaller than the wavelength (unpolarised):
//! p(μ) = 3/(16π)·(1 + μ²) (Chandrasekhar 1950, "Radiative Transfer", §17; Frisvad 2011,
//! "Importance sampling the Rayleigh phase function", for the inversion below).

use super::ScatteringCosine;
use crate::math::PI;

/// The value 3(1 + cos²Θ)/(16π).
pub(super) fn p(c: ScatteringCosine) -> f32 {
    let mu = c.cos();
    3.0 / (16.0 * PI) * (1.0 + mu * mu)
}

/// Exact inversion. The CDF is F(μ) = (μ³ + 3μ + 4)/8, so μ solves the depressed cubic
/// μ³ + 3μ + (4 − 8u) = 0, whose discriminant is positive: one real root, by Cardano
/// μ = A − 1/A with A = ∛(w + √(w² + 1)), w = 4u − 2 (the two cube roots multiply to −1).
/// For w < 0 we use the odd symmetry μ(−w) = −μ(w), so A ≥ 1 and nothing cancels.
pub(super) fn sample_cos_theta(u: f32) -> f64 {
    let w = 4.0 * f64::from(u) - 2.0;
    let a = (w.abs() + (w * w + 1.0).sqrt()).cbrt();
    ((a - 1.0 / a) * w.signum()).clamp(-1.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::super::{PhaseFunction, test_util::*};
    use super::*;

    #[test]
    fn rayleigh_phase() {
        let f = PhaseFunction::Rayleigh;
        check_quadrature(&f, Some(0.0), "Rayleigh");
        check_chi2(&f, RES_SMOOTH, "Rayleigh");
        check_value_equals_pdf(&f, "Rayleigh");
        check_reciprocity(&f, "Rayleigh");
        // Symmetric: as much forward as backward.
        let fwd = forward_fraction(&f);
        assert!((fwd - 0.5).abs() < 0.02, "{fwd}");
    }

    #[test]
    fn rayleigh_cubic_inverts_cdf() {
        for k in 0..=20 {
            let u = k as f32 / 20.0;
            let mu = sample_cos_theta(u);
            let cdf = (mu * mu * mu + 3.0 * mu + 4.0) / 8.0;
            assert!((cdf - f64::from(u)).abs() < 1e-12, "u={u} cdf={cdf}");
        }
    }
}
