//! Jendersie & d'Eon 2023, "An Approximate Mie Scattering Function for Fog and Cloud
//! Rendering" (SIGGRAPH Talks): water-droplet Mie scattering, averaged over the
//! size distribution the paper assumes, approximated by (1 − w_D)·HG(g_HG) + w_D·Draine(g_D, α),
//! with the four parameters fitted as functions of the droplet diameter d in µm.

use super::hg::{hg_p, hg_sample_cos_theta};
use super::{Draine, HenyeyGreenstein, ScatteringCosine};

/// Largest diameter covered by the paper's fits (µm).
pub const MAX_DIAMETER_UM: f32 = 50.0;

/// The approximate Mie phase function for droplets of diameter `d` µm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JendersieDeon {
    d: f32,
    hg: HenyeyGreenstein,
    draine: Draine,
    w_d: f32,
}

/// The paper's fitted (g_HG, g_D, α, w_D) at diameter d (µm), by range of d.
fn fit(d: f32) -> (f32, f32, f32, f32) {
    let d = f64::from(d);
    let (g_hg, g_d, alpha, w_d) = if d <= 0.1 {
        // Eqs. 4–7 (0 < d ≤ 0.1 µm): Rayleigh-like.
        (
            13.8 * d * d,
            1.1456 * d * (9.29044 * d).sin(),
            250.0,
            0.252977 - 312.983 * d.powf(4.3),
        )
    } else if d < 1.5 {
        // Eqs. 8–11 (0.1 < d < 1.5 µm).
        let l = d.ln();
        (
            0.862 - 0.143 * l * l,
            0.379685
                * (1.19692 * (((l - 0.238604) * (l + 1.00667)) / (0.507522 - 0.15677 * l)).cos()
                    + 1.37932 * l
                    + 0.0625835)
                    .cos()
                + 0.344213,
            250.0,
            0.146209 * (3.38707 * l + 2.11193).cos() + 0.316072 + 0.0778917 * l,
        )
    } else if d < 5.0 {
        // Eqs. 12–15 (1.5 ≤ d < 5 µm).
        let l = d.ln();
        let ll = l.ln();
        (
            0.0604931 * ll + 0.940256,
            0.500411 - 0.081287 / (-2.0 * l + l.tan() + 1.27551),
            7.30354 * l + 6.31675,
            0.026914 * (l - (5.68947 * (ll - 0.0292149)).cos()) + 0.376475,
        )
    } else {
        // Eqs. 16–19 (5 ≤ d ≤ 50 µm).
        (
            (-0.0990567 / (d - 1.67154)).exp(),
            (-2.20679 / (d + 3.91029) - 0.428934).exp(),
            (3.62489 - 8.29288 / (d + 5.52825)).exp(),
            (-0.599085 / (d - 0.641583) - 0.665888).exp(),
        )
    };
    (g_hg as f32, g_d as f32, alpha as f32, w_d as f32)
}

impl JendersieDeon {
    /// The fit for droplet diameter `d_um` ∈ (0, 50] µm.
    pub fn new(d_um: f32) -> Result<Self, String> {
        if !(d_um.is_finite() && d_um > 0.0 && d_um <= MAX_DIAMETER_UM) {
            return Err(format!(
                "Jendersie-d'Eon droplet diameter must be in (0, {MAX_DIAMETER_UM}] um, got {d_um}"
            ));
        }
        let (g_hg, g_d, alpha, w_d) = fit(d_um);
        let ctx = |e: String| format!("Jendersie-d'Eon fit at d = {d_um} um: {e}");
        if !(0.0..=1.0).contains(&w_d) {
            return Err(ctx(format!("w_D = {w_d} outside [0, 1]")));
        }
        Ok(Self {
            d: d_um,
            hg: HenyeyGreenstein::new(g_hg).map_err(ctx)?,
            draine: Draine::new(g_d, alpha).map_err(ctx)?,
            w_d,
        })
    }
    /// Droplet diameter (µm).
    #[must_use]
    pub fn diameter(&self) -> f32 {
        self.d
    }
    /// The fitted parameters (g_HG, g_D, α, w_D).
    #[must_use]
    pub fn parameters(&self) -> (f32, f32, f32, f32) {
        (self.hg.g(), self.draine.g(), self.draine.alpha(), self.w_d)
    }
    /// The value (1/sr).
    #[must_use]
    pub fn p(&self, c: ScatteringCosine) -> f32 {
        (1.0 - self.w_d) * hg_p(self.hg.g(), c) + self.w_d * self.draine.p(c)
    }
    /// Pick the Draine lobe with probability w_D, else HG, and sample it exactly.
    #[must_use]
    pub fn sample_cos_theta(&self, u: f32) -> f64 {
        let (u64_, w) = (f64::from(u), f64::from(self.w_d));
        if u64_ < w {
            self.draine.sample_cos_theta((u64_ / w) as f32)
        } else {
            hg_sample_cos_theta(f64::from(self.hg.g()), ((u64_ - w) / (1.0 - w)).min(1.0))
        }
    }
    /// (1 − w_D)·g_HG + w_D·⟨μ⟩_Draine.
    #[must_use]
    pub fn mean_cosine(&self) -> f32 {
        (1.0 - self.w_d) * self.hg.g() + self.w_d * self.draine.mean_cosine()
    }
}

#[cfg(test)]
mod tests {
    use super::super::{PhaseFunction, test_util::*};
    use super::*;

    /// Diameters (µm) spanning all four fitted ranges.
    const DIAMETERS: [f32; 6] = [0.05, 0.5, 1.2, 3.0, 10.0, 40.0];

    fn jd(d: f32) -> PhaseFunction {
        PhaseFunction::JendersieDeon(JendersieDeon::new(d).unwrap())
    }

    #[test]
    fn jendersie_deon_fit_is_valid_everywhere() {
        for k in 1..=500 {
            let d = k as f32 * 0.1;
            assert!(
                JendersieDeon::new(d).is_ok(),
                "d = {d}: {:?}",
                JendersieDeon::new(d)
            );
        }
        // The paper's Fig. 1 regime: 10 µm fog is strongly forward, g ≈ 0.8–0.9.
        let g = jd(10.0).mean_cosine();
        assert!((0.75..0.95).contains(&g), "g(10 µm) = {g}");
    }

    #[test]
    fn jendersie_deon_phase() {
        for d in DIAMETERS {
            let f = jd(d);
            let name = format!("Jendersie-d'Eon d={d}");
            check_quadrature(&f, Some(f64::from(f.mean_cosine())), &name);
            check_value_equals_pdf(&f, &name);
            check_reciprocity(&f, &name);
            assert!(forward_fraction(&f) > 0.5, "{name} scatters forward");
        }
        // χ² on a moderately peaked and the Rayleigh-like case (larger d's peaks are narrower
        // than the χ² grid's integration of the expected counts resolves).
        for d in [0.05, 1.2, 3.0] {
            check_chi2(&jd(d), RES_PEAKED, &format!("Jendersie-d'Eon d={d}"));
        }
    }

    #[test]
    fn jendersie_deon_rejects_bad_diameter() {
        for d in [0.0, -1.0, 60.0, f32::NAN] {
            assert!(JendersieDeon::new(d).unwrap_err().contains("diameter"));
        }
    }
}
