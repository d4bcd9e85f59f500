//! Henyey & Greenstein 1941, "Diffuse radiation in the Galaxy": the one-parameter lobe
//! p(μ) = (1 − g²) / (4π (1 + g² − 2gμ)^{3/2}), μ = cos Θ, whose mean cosine is g.

use super::ScatteringCosine;
use crate::math::INV_4PI;

/// The Henyey–Greenstein phase function with asymmetry g ∈ (−1, 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HenyeyGreenstein {
    g: f32,
}

impl HenyeyGreenstein {
    /// A lobe with mean cosine `g`; g > 0 scatters forward. Errors unless g is finite and
    /// |g| < 1 (at |g| = 1 the lobe is a delta).
    pub fn new(g: f32) -> Result<Self, String> {
        check_g(g, "Henyey-Greenstein g")?;
        Ok(Self { g })
    }
    /// The asymmetry parameter (= mean cosine).
    #[must_use]
    pub fn g(&self) -> f32 {
        self.g
    }
    /// p at scattering angle `c` (1/sr).
    #[must_use]
    pub fn p(&self, c: ScatteringCosine) -> f32 {
        hg_p(self.g, c)
    }
    /// Exact inversion of the CDF, see `hg_sample_cos_theta`.
    #[must_use]
    pub fn sample_cos_theta(&self, u: f32) -> f64 {
        hg_sample_cos_theta(f64::from(self.g), f64::from(u))
    }
}

/// Validate an asymmetry parameter: finite and |g| < 1.
pub(super) fn check_g(g: f32, what: &str) -> Result<(), String> {
    if g.is_finite() && g.abs() < 1.0 {
        Ok(())
    } else {
        Err(format!("{what} must be finite with |g| < 1, got {g}"))
    }
}

/// The HG value (1/sr); the denominator is formed without cancellation
/// ([`ScatteringCosine::hg_denominator`]).
pub(super) fn hg_p(g: f32, c: ScatteringCosine) -> f32 {
    let d = c.hg_denominator(g);
    INV_4PI * (1.0 - g * g) / (d * d.sqrt())
}

/// The HG CDF in μ = cos Θ, F(μ) = (1 − g)(1 + μ) / (z (1 + g + z)) with
/// z = √(1 + g² − 2gμ): the textbook (1 − g²)/(2g)·(1/z − 1/(1 + g)) with the g in the
/// denominator cancelled by hand, so g → 0 is exact.
pub(super) fn hg_cdf(g: f64, mu: f64) -> f64 {
    let z = (1.0 + g * g - 2.0 * g * mu).max(0.0).sqrt();
    (1.0 - g) * (1.0 + mu) / (z * (1.0 + g + z))
}

/// Inverse of [`hg_cdf`]: z = (1 − g²)/(1 − g + 2gu) and
/// μ = (1 + g)·u·(1 + g + z)/(1 − g + 2gu) − 1, which is (1 + g² − z²)/(2g) (pbrt-v4
/// `SampleHenyeyGreenstein`, in the physical μ) rewritten without the division by g, so no
/// |g| < 1e-3 special case is needed.
pub(super) fn hg_sample_cos_theta(g: f64, u: f64) -> f64 {
    let den = 1.0 - g + 2.0 * g * u;
    let z = (1.0 - g * g) / den;
    ((1.0 + g) * u * (1.0 + g + z) / den - 1.0).clamp(-1.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::super::{PhaseFunction, test_util::*};
    use super::*;

    fn hg(g: f32) -> PhaseFunction {
        PhaseFunction::HenyeyGreenstein(HenyeyGreenstein::new(g).unwrap())
    }

    #[test]
    fn hg_normalised_with_mean_cosine_g() {
        for g in [-0.7, -0.3, 0.0, 0.2, 0.5, 0.9, 0.99] {
            check_quadrature(&hg(g), Some(f64::from(g)), &format!("HG g={g}"));
        }
    }

    #[test]
    fn hg_chi2() {
        for g in [-0.5, 0.0, 0.3, 0.7] {
            check_chi2(&hg(g), RES_SMOOTH, &format!("HG g={g}"));
        }
        check_chi2(&hg(0.9), RES_PEAKED, "HG g=0.9");
    }

    #[test]
    fn hg_value_equals_pdf_and_reciprocal() {
        for g in [-0.8, 0.0, 0.6, 0.999] {
            check_value_equals_pdf(&hg(g), &format!("HG g={g}"));
            check_reciprocity(&hg(g), &format!("HG g={g}"));
        }
    }

    #[test]
    fn hg_positive_g_scatters_forward() {
        // wo = +z, g = 0.9: wi mostly points along −wo (conventions.rs).
        let fwd = forward_fraction(&hg(0.9));
        assert!(fwd > 0.95, "forward fraction {fwd}");
        let back = forward_fraction(&hg(-0.9));
        assert!(back < 0.05, "g = −0.9 forward fraction {back}");
        // And the value peaks at wi = −wo, as pbrt-v4's HG(Dot(wo, wi), g).
        let wl = wl();
        let f = hg(0.9);
        assert!(f.eval(Vec3::Z, -Vec3::Z, &wl)[0] > 100.0 * f.eval(Vec3::Z, Vec3::Z, &wl)[0]);
    }

    #[test]
    fn hg_finite_near_extreme_g() {
        for g in [-0.999, 0.999, 1e-7, -1e-7] {
            check_finite(&hg(g), &format!("HG g={g}"));
        }
        // Peak value (1 + g)/(4π(1 − g)²) to f32 precision at g = 0.999.
        let p = hg(0.999).eval(Vec3::Z, -Vec3::Z, &wl())[0];
        let want = 1.999 / (4.0 * std::f32::consts::PI * 1e-6);
        assert!((p / want - 1.0).abs() < 1e-3, "{p} vs {want}");
    }

    #[test]
    fn hg_cdf_inverts() {
        for g in [-0.9, -1e-5, 0.0, 0.4, 0.95] {
            for u in [0.0, 0.1, 0.5, 0.77, 1.0] {
                let mu = hg_sample_cos_theta(g, u);
                assert!((hg_cdf(g, mu) - u).abs() < 1e-9, "g={g} u={u}");
            }
        }
    }

    #[test]
    fn hg_rejects_bad_g() {
        for g in [1.0, -1.0, 1.5, f32::NAN, f32::INFINITY] {
            let e = HenyeyGreenstein::new(g).unwrap_err();
            assert!(e.contains("g"), "{e}");
        }
    }

    use crate::math::Vec3;
}
