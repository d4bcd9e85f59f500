//! Draine 2003, "Scattering by interstellar dust grains. I." eq. 4:
//! p(μ) = (1/4π)·(1 − g²)/(1 + g² − 2gμ)^{3/2}·(1 + αμ²)/(1 + α(1 + 2g²)/3),
//! an HG lobe times (1 + αμ²). α = 0 is HG, α = 1 is Cornette–Shanks.

use super::ScatteringCosine;
use super::hg::{check_g, hg_cdf, hg_sample_cos_theta};
use crate::math::INV_4PI;

/// Below this |g| the Draine CDF's closed form loses digits (it divides by g³), so g is
/// stored as 0; the function then differs from the requested one by < 3|g| ≤ 0.3 %.
const G_SNAP: f32 = 1e-3;
/// Newton iterations cap for the CDF inversion (it converges in ~4).
const MAX_NEWTON: usize = 40;

/// Draine's phase function with parameters g ∈ (−1, 1) and α > −1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Draine {
    g: f32,
    alpha: f32,
}

impl Draine {
    /// Draine's lobe; errors unless |g| < 1 and α ∈ (−1, 10⁶] (α ≤ −1 makes p negative).
    pub fn new(g: f32, alpha: f32) -> Result<Self, String> {
        check_g(g, "Draine g")?;
        if !(alpha.is_finite() && alpha > -1.0 && alpha <= 1e6) {
            return Err(format!(
                "Draine alpha must be finite and in (-1, 1e6], got {alpha}"
            ));
        }
        let g = if g.abs() < G_SNAP { 0.0 } else { g };
        Ok(Self { g, alpha })
    }
    /// The HG parameter g (not the mean cosine unless α = 0).
    #[must_use]
    pub fn g(&self) -> f32 {
        self.g
    }
    /// The parameter α.
    #[must_use]
    pub fn alpha(&self) -> f32 {
        self.alpha
    }
    fn norm(self) -> f64 {
        let (g, a) = (f64::from(self.g), f64::from(self.alpha));
        1.0 + a * (1.0 + 2.0 * g * g) / 3.0
    }
    /// The value (1/sr).
    #[must_use]
    pub fn p(&self, c: ScatteringCosine) -> f32 {
        let (g, a) = (self.g, self.alpha);
        let mu = c.cos();
        let d = c.hg_denominator(g);
        INV_4PI * (1.0 - g * g) / (d * d.sqrt()) * (1.0 + a * mu * mu)
            / (1.0 + a * (1.0 + 2.0 * g * g) / 3.0)
    }
    /// ∫₋₁^μ t² HG(t) dt (HG as a density in t): with z² = 1 + g² − 2gt the integrand is a
    /// Laurent polynomial in z, G(z) = −a²/z − 2az + z³/3 with a = 1 + g², and the integral
    /// is (1 − g²)/(8g³)·(G(1 + g) − G(z)).
    fn hg_second_moment_to(self, mu: f64) -> f64 {
        let g = f64::from(self.g);
        if g == 0.0 {
            return (mu * mu * mu + 1.0) / 6.0;
        }
        let a = 1.0 + g * g;
        let big_g = |z: f64| -a * a / z - 2.0 * a * z + z * z * z / 3.0;
        let z = (a - 2.0 * g * mu).max(0.0).sqrt();
        (1.0 - g * g) / (8.0 * g * g * g) * (big_g(1.0 + g) - big_g(z))
    }
    /// The CDF in μ: (F_HG(μ) + α·M₂(μ)) / (1 + α(1 + 2g²)/3).
    fn cdf(self, mu: f64) -> f64 {
        (hg_cdf(f64::from(self.g), mu) + f64::from(self.alpha) * self.hg_second_moment_to(mu))
            / self.norm()
    }
    /// Exact inversion of the CDF (Jendersie & d'Eon 2023 give it in closed form as the root
    /// of a quartic in z; its nested radicals lose digits for small α or g). We solve the same
    /// equation F(μ) = u in f64 by safeguarded Newton in v = F_HG(μ): there the derivative
    /// dF/dv = (1 + αμ²)/(1 + α(1 + 2g²)/3) is bounded on both sides, so even g = 0.999
    /// converges in a few steps, and the result is exact to rounding.
    #[must_use]
    pub fn sample_cos_theta(&self, u: f32) -> f64 {
        let (g, alpha, norm) = (f64::from(self.g), f64::from(self.alpha), self.norm());
        let u = f64::from(u);
        let (mut lo, mut hi, mut v) = (0.0, 1.0, u);
        let mut mu = hg_sample_cos_theta(g, v);
        for _ in 0..MAX_NEWTON {
            let f = self.cdf(mu) - u;
            if f > 0.0 {
                hi = v;
            } else {
                lo = v;
            }
            let step = f / ((1.0 + alpha * mu * mu) / norm);
            let mut v_new = v - step;
            if !(v_new > lo && v_new < hi) {
                v_new = 0.5 * (lo + hi);
            }
            let done = (v_new - v).abs() < 1e-13;
            v = v_new;
            mu = hg_sample_cos_theta(g, v);
            if done {
                break;
            }
        }
        mu
    }
    /// ⟨μ⟩ = g(1 + α(3 + 2g²)/5)/(1 + α(1 + 2g²)/3) (Draine 2003 eq. 5; ⟨μ³⟩_HG =
    /// g(3 + 2g²)/5 from the Legendre expansion of HG).
    #[must_use]
    pub fn mean_cosine(&self) -> f32 {
        let (g, a) = (f64::from(self.g), f64::from(self.alpha));
        (g * (1.0 + a * (3.0 + 2.0 * g * g) / 5.0) / self.norm()) as f32
    }
}

#[cfg(test)]
mod tests {
    use super::super::{PhaseFunction, test_util::*};
    use super::*;

    /// (g, α) pairs covering HG-like, Rayleigh-like, fitted-fog and backward cases.
    const CASES: [(f32, f32); 6] = [
        (0.0, 1.0),
        (0.5, 0.5),
        (0.3, 10.0),
        (-0.4, 2.0),
        (0.6, 250.0),
        (0.8, -0.5),
    ];

    fn draine(g: f32, a: f32) -> PhaseFunction {
        PhaseFunction::Draine(Draine::new(g, a).unwrap())
    }

    #[test]
    fn draine_normalised_with_closed_form_mean_cosine() {
        for (g, a) in CASES {
            let f = draine(g, a);
            check_quadrature(
                &f,
                Some(f64::from(f.mean_cosine())),
                &format!("Draine {g} {a}"),
            );
        }
        // Hand-computed: g = 0.5, α = 0.5: 0.5(1 + 0.5·3.5/5)/(1 + 0.5·1.5/3) = 0.54.
        assert!((draine(0.5, 0.5).mean_cosine() - 0.54).abs() < 1e-6);
    }

    #[test]
    fn draine_chi2_and_value_equals_pdf() {
        for (g, a) in CASES {
            let f = draine(g, a);
            let name = format!("Draine {g} {a}");
            check_chi2(&f, RES_PEAKED, &name);
            check_value_equals_pdf(&f, &name);
            check_reciprocity(&f, &name);
        }
    }

    #[test]
    fn draine_cdf_is_consistent() {
        for (g, a) in CASES {
            let d = Draine::new(g, a).unwrap();
            assert!(
                d.cdf(-1.0).abs() < 1e-12 && (d.cdf(1.0) - 1.0).abs() < 1e-9,
                "{g} {a}"
            );
            // M₂(1) = ⟨μ²⟩_HG = (1 + 2g²)/3.
            let m2 = d.hg_second_moment_to(1.0);
            let gf = f64::from(d.g);
            assert!((m2 - (1.0 + 2.0 * gf * gf) / 3.0).abs() < 1e-9, "{g}: {m2}");
            for k in 1..10 {
                let u = k as f32 / 10.0;
                assert!((d.cdf(d.sample_cos_theta(u)) - f64::from(u)).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn draine_scatters_forward_and_stays_finite() {
        assert!(forward_fraction(&draine(0.8, 1.0)) > 0.9);
        assert!(forward_fraction(&draine(-0.8, 1.0)) < 0.1);
        for g in [-0.999, 0.999] {
            check_finite(&draine(g, 3.0), &format!("Draine g={g}"));
        }
    }

    #[test]
    fn draine_rejects_bad_parameters() {
        assert!(Draine::new(1.0, 1.0).is_err());
        assert!(Draine::new(0.5, -1.0).unwrap_err().contains("alpha"));
        assert!(Draine::new(0.5, f32::NAN).is_err());
    }
}
