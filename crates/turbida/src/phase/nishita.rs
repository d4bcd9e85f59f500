//! Nishita et al. 1987, "A shading model for atmospheric scattering considering luminous
//! intensity distribution of light sources" (after Klassen 1987): two empirical fits of Mie
//! scattering by aerosols, ∝ ½ + k·((1 + μ)/2)ⁿ, "hazy" (k = 4.5, n = 8) and "murky"
//! (k = 16.5, n = 32). With 2k/(n + 1) = 1 both terms carry half the mass, so dividing by 4π
//! normalises them, and the sum is sampled exactly as a 50/50 mixture.

use super::ScatteringCosine;
use crate::math::INV_4PI;

/// One of Nishita's fits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Nishita {
    k: f32,
    n: i32,
}

/// Hazy atmosphere: ½ + 4.5((1 + μ)/2)⁸.
pub(super) const HAZY: Nishita = Nishita { k: 4.5, n: 8 };
/// Murky atmosphere: ½ + 16.5((1 + μ)/2)³².
pub(super) const MURKY: Nishita = Nishita { k: 16.5, n: 32 };

impl Nishita {
    /// The value (1/sr).
    pub(super) fn p(self, c: ScatteringCosine) -> f32 {
        INV_4PI * (0.5 + self.k * (0.5 * c.one_plus).powi(self.n))
    }
    /// With probability ½ uniform μ; otherwise s = (1 + μ)/2 with density ∝ sⁿ, s = u^{1/(n+1)}.
    pub(super) fn sample_cos_theta(self, u: f32) -> f64 {
        let u = f64::from(u);
        if u < 0.5 {
            4.0 * u - 1.0
        } else {
            let s = (2.0 * u - 1.0).powf(1.0 / f64::from(self.n + 1));
            (2.0 * s - 1.0).clamp(-1.0, 1.0)
        }
    }
    /// ⟨μ⟩ = k·n/((n + 1)(n + 2)): 0.4 (hazy) and 8/17 (murky).
    pub(super) fn mean_cosine(self) -> f32 {
        let n = self.n as f32;
        self.k * n / ((n + 1.0) * (n + 2.0))
    }
}

#[cfg(test)]
mod tests {
    use super::super::{PhaseFunction, test_util::*};

    #[test]
    fn nishita_phase() {
        for (f, g, name) in [
            (PhaseFunction::NishitaHazy, 0.4, "hazy"),
            (PhaseFunction::NishitaMurky, 8.0 / 17.0, "murky"),
        ] {
            assert!((f64::from(f.mean_cosine()) - g).abs() < 1e-6, "{name}");
            check_quadrature(&f, Some(g), name);
            check_chi2(&f, RES_PEAKED, name);
            check_value_equals_pdf(&f, name);
            check_reciprocity(&f, name);
            assert!(forward_fraction(&f) > 0.6, "{name} scatters forward");
        }
    }
}
