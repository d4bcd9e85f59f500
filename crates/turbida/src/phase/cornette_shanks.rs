//! Cornette & Shanks 1992, "Physically reasonable analytic expression for the single-scattering
//! phase function", eq. 8: p(μ) = 3/(8π)·(1 − g²)(1 + μ²)/((2 + g²)(1 + g² − 2gμ)^{3/2}).
//! It is Draine's function with α = 1 (Draine 2003), so it is sampled exactly by Draine's
//! inversion rather than through a table.

use super::{Draine, ScatteringCosine};
use crate::math::PI;

/// The Cornette–Shanks phase function with parameter g ∈ (−1, 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CornetteShanks {
    draine: Draine,
}

impl CornetteShanks {
    /// The lobe with parameter `g` (|g| < 1); its mean cosine is not g, see
    /// [`Self::mean_cosine`].
    pub fn new(g: f32) -> Result<Self, String> {
        Ok(Self {
            draine: Draine::new(g, 1.0).map_err(|e| e.replace("Draine", "Cornette-Shanks"))?,
        })
    }
    /// The parameter g.
    #[must_use]
    pub fn g(&self) -> f32 {
        self.draine.g()
    }
    /// The value (1/sr), by the paper's formula.
    #[must_use]
    pub fn p(&self, c: ScatteringCosine) -> f32 {
        let g = self.g();
        let mu = c.cos();
        let d = c.hg_denominator(g);
        3.0 / (8.0 * PI) * (1.0 - g * g) * (1.0 + mu * mu) / ((2.0 + g * g) * d * d.sqrt())
    }
    /// Draine's exact inversion with α = 1.
    #[must_use]
    pub fn sample_cos_theta(&self, u: f32) -> f64 {
        self.draine.sample_cos_theta(u)
    }
    /// ⟨μ⟩ = 3g(4 + g²)/(5(2 + g²)) (Cornette & Shanks 1992; Draine's formula at α = 1).
    #[must_use]
    pub fn mean_cosine(&self) -> f32 {
        let g = self.g();
        3.0 * g * (4.0 + g * g) / (5.0 * (2.0 + g * g))
    }
}

#[cfg(test)]
mod tests {
    use super::super::{PhaseFunction, test_util::*};
    use super::*;

    fn cs(g: f32) -> PhaseFunction {
        PhaseFunction::CornetteShanks(CornetteShanks::new(g).unwrap())
    }

    #[test]
    fn cornette_shanks_phase() {
        for g in [-0.5, 0.0, 0.4, 0.76, 0.9] {
            let f = cs(g);
            let name = format!("Cornette-Shanks g={g}");
            let mc =
                3.0 * f64::from(g) * (4.0 + f64::from(g * g)) / (5.0 * (2.0 + f64::from(g * g)));
            check_quadrature(&f, Some(mc), &name);
            check_chi2(&f, RES_PEAKED, &name);
            check_value_equals_pdf(&f, &name);
            check_reciprocity(&f, &name);
        }
    }

    #[test]
    fn cornette_shanks_is_draine_alpha_one() {
        let wl = wl();
        let (a, b) = (
            cs(0.7),
            PhaseFunction::Draine(Draine::new(0.7, 1.0).unwrap()),
        );
        for k in 0..=100 {
            let wi =
                crate::phase::direction_from_scattering(wo_tilted(), -1.0 + k as f64 / 50.0, 0.3);
            let (pa, pb) = (
                a.eval(wo_tilted(), wi, &wl)[0],
                b.eval(wo_tilted(), wi, &wl)[0],
            );
            assert!((pa / pb - 1.0).abs() < 1e-5, "{pa} vs {pb}");
        }
    }

    #[test]
    fn cornette_shanks_scatters_forward_and_stays_finite() {
        assert!(forward_fraction(&cs(0.8)) > 0.9);
        check_finite(&cs(0.999), "Cornette-Shanks 0.999");
        check_finite(&cs(-0.999), "Cornette-Shanks -0.999");
        assert!(
            CornetteShanks::new(1.0)
                .unwrap_err()
                .contains("Cornette-Shanks g")
        );
    }
}
