//! A blend of two Henyey–Greenstein lobes, w·HG(g₁) + (1 − w)·HG(g₂) (Kattawar 1975, "A
//! three-parameter analytic phase function"), typically a forward and a backward lobe.

use super::ScatteringCosine;
use super::hg::{check_g, hg_p, hg_sample_cos_theta};

/// Two HG lobes with weight `w` on the first.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoLobeHg {
    g1: f32,
    g2: f32,
    w: f32,
}

impl TwoLobeHg {
    /// `w`·HG(`g1`) + (1 − `w`)·HG(`g2`); |g₁|, |g₂| < 1 and w ∈ [0, 1].
    pub fn new(g1: f32, g2: f32, w: f32) -> Result<Self, String> {
        check_g(g1, "two-lobe HG g1")?;
        check_g(g2, "two-lobe HG g2")?;
        if !(0.0..=1.0).contains(&w) {
            return Err(format!("two-lobe HG weight w must be in [0, 1], got {w}"));
        }
        Ok(Self { g1, g2, w })
    }
    /// The blended value (1/sr).
    #[must_use]
    pub fn p(&self, c: ScatteringCosine) -> f32 {
        self.w * hg_p(self.g1, c) + (1.0 - self.w) * hg_p(self.g2, c)
    }
    /// Pick a lobe with probability w, reuse the remapped number to sample it exactly: the
    /// density of the result is the mixture, i.e. [`Self::p`].
    #[must_use]
    pub fn sample_cos_theta(&self, u: f32) -> f64 {
        let (u, w) = (f64::from(u), f64::from(self.w));
        if u < w {
            hg_sample_cos_theta(f64::from(self.g1), u / w)
        } else {
            hg_sample_cos_theta(f64::from(self.g2), ((u - w) / (1.0 - w)).min(1.0))
        }
    }
    /// w·g₁ + (1 − w)·g₂.
    #[must_use]
    pub fn mean_cosine(&self) -> f32 {
        self.w * self.g1 + (1.0 - self.w) * self.g2
    }
}

#[cfg(test)]
mod tests {
    use super::super::{PhaseFunction, test_util::*};
    use super::*;

    fn two(g1: f32, g2: f32, w: f32) -> PhaseFunction {
        PhaseFunction::TwoLobeHg(TwoLobeHg::new(g1, g2, w).unwrap())
    }

    #[test]
    fn two_lobe_hg_phase() {
        for (g1, g2, w) in [
            (0.8, -0.4, 0.7),
            (0.5, 0.2, 0.3),
            (0.3, -0.3, 0.0),
            (0.3, -0.3, 1.0),
        ] {
            let f = two(g1, g2, w);
            let name = format!("two-lobe ({g1}, {g2}, {w})");
            let g = f64::from(w) * f64::from(g1) + f64::from(1.0 - w) * f64::from(g2);
            assert!((f64::from(f.mean_cosine()) - g).abs() < 1e-6);
            check_quadrature(&f, Some(g), &name);
            check_chi2(&f, RES_PEAKED, &name);
            check_value_equals_pdf(&f, &name);
            check_reciprocity(&f, &name);
        }
    }

    #[test]
    fn two_lobe_hg_scatters_forward() {
        assert!(forward_fraction(&two(0.9, -0.3, 0.8)) > 0.7);
    }

    #[test]
    fn two_lobe_hg_finite_near_extreme_g() {
        check_finite(&two(0.999, -0.999, 0.5), "two-lobe ±0.999");
    }

    #[test]
    fn two_lobe_hg_rejects_bad_parameters() {
        assert!(TwoLobeHg::new(1.0, 0.0, 0.5).is_err());
        assert!(TwoLobeHg::new(0.0, f32::NAN, 0.5).is_err());
        assert!(TwoLobeHg::new(0.0, 0.0, 1.5).unwrap_err().contains('w'));
    }
}
