//! A tabulated phase function: values at nodes of μ = cos Θ, linear in μ between them,
//! optionally one table per wavelength (linear in λ between tables, clamped outside). The
//! piecewise-linear density is normalised on construction and sampled exactly by inverting its
//! piecewise-quadratic CDF, so the sampling pdf *is* the evaluated function (at the hero
//! wavelength).

use super::ScatteringCosine;

/// A phase function tabulated in cos Θ (forward = +1), per wavelength or grey.
#[derive(Clone, Debug, PartialEq)]
pub struct Tabulated {
    /// Ascending nodes of cos Θ from −1 to 1.
    cos_theta: Vec<f64>,
    /// Ascending wavelengths (nm); one entry for a grey table.
    lambda: Vec<f32>,
    /// Per wavelength: the normalised values (1/sr) at the nodes.
    values: Vec<Vec<f64>>,
    /// Per wavelength: the CDF at the nodes (0 … 1).
    cdf: Vec<Vec<f64>>,
    /// Per wavelength: the mean cosine of the piecewise-linear function.
    g: Vec<f64>,
}

/// `n + 1` nodes of cos Θ for tabulating peaked lobes: θ = π·t²(3 − 2t) on a uniform t grid, so
/// nodes crowd quadratically at both the forward (θ = 0) and the backward (θ = π) ends, where
/// Mie lobes have their peak and glory.
#[must_use]
pub fn scattering_cosine_grid(n: usize) -> Vec<f64> {
    let n = n.max(2);
    let mut mu: Vec<f64> = (0..=n)
        .map(|k| {
            let t = k as f64 / n as f64;
            (std::f64::consts::PI * t * t * (3.0 - 2.0 * t)).cos()
        })
        .collect();
    mu.reverse();
    mu[0] = -1.0;
    mu[n] = 1.0;
    mu
}

impl Tabulated {
    /// A grey table: `values` (any positive scale, per steradian) at ascending `cos_theta`
    /// nodes that start at −1 and end at 1.
    pub fn new(cos_theta: &[f64], values: &[f64]) -> Result<Self, String> {
        Self::new_spectral(&[550.0], cos_theta, &[values.to_vec()])
    }

    /// One table per wavelength `lambda_nm` (ascending), all on the same `cos_theta` nodes.
    pub fn new_spectral(
        lambda_nm: &[f32],
        cos_theta: &[f64],
        values: &[Vec<f64>],
    ) -> Result<Self, String> {
        let n = cos_theta.len();
        if n < 2 {
            return Err(format!(
                "tabulated phase function needs >= 2 cos_theta nodes, got {n}"
            ));
        }
        if (cos_theta[0] + 1.0).abs() > 1e-9 || (cos_theta[n - 1] - 1.0).abs() > 1e-9 {
            return Err(format!(
                "tabulated phase function cos_theta must run from -1 to 1, got {} .. {}",
                cos_theta[0],
                cos_theta[n - 1]
            ));
        }
        if !cos_theta.windows(2).all(|w| w[1] > w[0]) || cos_theta.iter().any(|c| !c.is_finite()) {
            return Err(
                "tabulated phase function cos_theta must be finite and strictly ascending".into(),
            );
        }
        if lambda_nm.is_empty() || lambda_nm.len() != values.len() {
            return Err(format!(
                "tabulated phase function needs one table per wavelength: {} wavelengths, {} tables",
                lambda_nm.len(),
                values.len()
            ));
        }
        if !lambda_nm.windows(2).all(|w| w[1] > w[0])
            || lambda_nm.iter().any(|l| !(l.is_finite() && *l > 0.0))
        {
            return Err(
                "tabulated phase function wavelengths must be positive and strictly ascending"
                    .into(),
            );
        }
        let mut mu = cos_theta.to_vec();
        (mu[0], mu[n - 1]) = (-1.0, 1.0);
        let mut t = Self {
            cos_theta: mu,
            lambda: lambda_nm.to_vec(),
            values: vec![],
            cdf: vec![],
            g: vec![],
        };
        for (j, v) in values.iter().enumerate() {
            if v.len() != n {
                return Err(format!(
                    "tabulated phase function table {j} has {} values, expected {n}",
                    v.len()
                ));
            }
            if v.iter().any(|x| !(x.is_finite() && *x >= 0.0)) {
                return Err(format!(
                    "tabulated phase function table {j} has a negative or non-finite value"
                ));
            }
            // Trapezoid rule: exact for the piecewise-linear function; 2π from the azimuth.
            let mut cdf = vec![0.0; n];
            let mut mean = 0.0;
            for i in 0..n - 1 {
                let h = t.cos_theta[i + 1] - t.cos_theta[i];
                let (a, b) = (t.cos_theta[i], t.cos_theta[i + 1]);
                cdf[i + 1] = cdf[i] + std::f64::consts::TAU * 0.5 * (v[i] + v[i + 1]) * h;
                // ∫ μ·(linear) dμ over the segment, exactly.
                mean +=
                    std::f64::consts::TAU * h * (v[i] * (2.0 * a + b) + v[i + 1] * (a + 2.0 * b))
                        / 6.0;
            }
            let total = cdf[n - 1];
            if !(total > 0.0 && total.is_finite()) {
                return Err(format!(
                    "tabulated phase function table {j} integrates to {total}, not > 0"
                ));
            }
            t.values.push(v.iter().map(|x| x / total).collect());
            t.cdf.push(cdf.iter().map(|c| c / total).collect());
            t.g.push(mean / total);
        }
        Ok(t)
    }

    /// A grey table of `p(cos Θ)` on [`scattering_cosine_grid`]`(n)`.
    pub fn from_fn(n: usize, p: impl Fn(f64) -> f64) -> Result<Self, String> {
        let mu = scattering_cosine_grid(n);
        let v: Vec<f64> = mu.iter().map(|&m| p(m)).collect();
        Self::new(&mu, &v)
    }

    /// The nodes of cos Θ.
    #[must_use]
    pub fn cos_theta(&self) -> &[f64] {
        &self.cos_theta
    }
    /// The wavelengths (nm) of the tables.
    #[must_use]
    pub fn lambda(&self) -> &[f32] {
        &self.lambda
    }

    /// (lower table index, weight of the upper one) for wavelength `l`, clamped to the range.
    fn lambda_weight(&self, l: f32) -> (usize, f64) {
        let n = self.lambda.len();
        if n == 1 || l <= self.lambda[0] {
            return (0, 0.0);
        }
        if l >= self.lambda[n - 1] {
            return (n - 1, 0.0);
        }
        let j = self.lambda.partition_point(|&x| x <= l) - 1;
        (
            j,
            f64::from((l - self.lambda[j]) / (self.lambda[j + 1] - self.lambda[j])),
        )
    }

    fn value_in(&self, j: usize, i: usize, mu: f64) -> f64 {
        let v = &self.values[j];
        let (a, b) = (self.cos_theta[i], self.cos_theta[i + 1]);
        v[i] + (v[i + 1] - v[i]) * ((mu - a) / (b - a)).clamp(0.0, 1.0)
    }

    /// The value (1/sr) at wavelength `lambda` (nm).
    #[must_use]
    pub fn p(&self, lambda: f32, c: ScatteringCosine) -> f32 {
        let mu = c.cos_f64();
        let i =
            (self.cos_theta.partition_point(|&x| x <= mu).max(1) - 1).min(self.cos_theta.len() - 2);
        let (j, t) = self.lambda_weight(lambda);
        let mut p = self.value_in(j, i, mu);
        if t > 0.0 {
            p = (1.0 - t) * p + t * self.value_in(j + 1, i, mu);
        }
        p as f32
    }

    /// Sample cos Θ at wavelength `lambda`: choose one of the two bracketing tables with its
    /// interpolation weight (so the density is the interpolated table, i.e. [`Self::p`]),
    /// then invert that table's CDF, quadratic within a segment.
    #[must_use]
    pub fn sample_cos_theta(&self, lambda: f32, u: f32) -> f64 {
        let (mut j, t) = self.lambda_weight(lambda);
        let mut u = f64::from(u);
        if t > 0.0 {
            if u < 1.0 - t {
                u /= 1.0 - t;
            } else {
                u = ((u - (1.0 - t)) / t).min(1.0);
                j += 1;
            }
        }
        let cdf = &self.cdf[j];
        let n = cdf.len();
        let i = (cdf.partition_point(|&c| c <= u).max(1) - 1).min(n - 2);
        let (a, b) = (self.cos_theta[i], self.cos_theta[i + 1]);
        let h = b - a;
        // Densities in μ (2π from the azimuth) at the segment's ends; solve
        // f0·s + (f1 − f0)s²/(2h) = r for s in the rationalised form, stable when f1 ≈ f0.
        let tau = std::f64::consts::TAU;
        let (f0, f1) = (tau * self.values[j][i], tau * self.values[j][i + 1]);
        let r = (u - cdf[i]).max(0.0);
        let den = f0 + (f0 * f0 + 2.0 * (f1 - f0) * r / h).max(0.0).sqrt();
        let s = if den > 0.0 {
            (2.0 * r / den).min(h)
        } else {
            0.0
        };
        (a + s).clamp(-1.0, 1.0)
    }

    /// Mean cosine of the table at `lambda` (interpolated like the values).
    #[must_use]
    pub fn mean_cosine_at(&self, lambda: f32) -> f32 {
        let (j, t) = self.lambda_weight(lambda);
        let g = if t > 0.0 {
            (1.0 - t) * self.g[j] + t * self.g[j + 1]
        } else {
            self.g[j]
        };
        g as f32
    }
}

#[cfg(test)]
mod tests {
    use super::super::{HenyeyGreenstein, PhaseFunction, ScatteringCosine, test_util::*};
    use super::*;
    use crate::math::Vec3;
    use crate::spectrum::SampledWavelengths;
    use std::sync::Arc;

    /// Nodes for the tabulated tests.
    const N_NODES: usize = 2048;

    fn hg_table(g: f64) -> Tabulated {
        Tabulated::from_fn(N_NODES, |mu| {
            (1.0 - g * g) / (1.0 + g * g - 2.0 * g * mu).powf(1.5)
        })
        .unwrap()
    }

    /// Tables at 400 and 700 nm: forward HG at the short end, backward at the long end.
    fn spectral() -> Tabulated {
        let mu = scattering_cosine_grid(N_NODES);
        let hg = |g: f64| {
            mu.iter()
                .map(|&m| (1.0 - g * g) / (1.0 + g * g - 2.0 * g * m).powf(1.5))
                .collect()
        };
        Tabulated::new_spectral(&[400.0, 700.0], &mu, &[hg(0.7), hg(-0.3)]).unwrap()
    }

    #[test]
    fn tabulated_hg_matches_hg() {
        let t = hg_table(0.8);
        assert!(
            (t.mean_cosine_at(550.0) - 0.8).abs() < 1e-3,
            "{}",
            t.mean_cosine_at(550.0)
        );
        let hg = HenyeyGreenstein::new(0.8).unwrap();
        for k in 0..=40 {
            let wi = crate::phase::direction_from_scattering(Vec3::Z, -1.0 + k as f64 / 20.0, 0.1);
            let c = ScatteringCosine::new(Vec3::Z, wi);
            let (a, b) = (t.p(550.0, c), hg.p(c));
            assert!((a / b - 1.0).abs() < 2e-3, "μ = {}: {a} vs {b}", c.cos());
        }
    }

    #[test]
    fn tabulated_phase() {
        for (f, name) in [
            (
                PhaseFunction::Tabulated(Arc::new(hg_table(0.6))),
                "tabulated HG 0.6",
            ),
            (
                PhaseFunction::Tabulated(Arc::new(hg_table(-0.4))),
                "tabulated HG -0.4",
            ),
            (
                PhaseFunction::Tabulated(Arc::new(spectral())),
                "tabulated spectral",
            ),
        ] {
            let g = f64::from(f.mean_cosine());
            check_quadrature(&f, Some(g), name);
            check_chi2(&f, RES_PEAKED, name);
            check_value_equals_pdf(&f, name);
            check_reciprocity(&f, name);
        }
        // Wavelength-dependent: at 550 nm (t = 0.5) g is the average of 0.7 and −0.3.
        let g = spectral().mean_cosine_at(550.0);
        assert!((g - 0.2).abs() < 2e-3, "{g}");
    }

    #[test]
    fn tabulated_spectral_samples_hero_and_evaluates_each_wavelength() {
        let f = PhaseFunction::Tabulated(Arc::new(spectral()));
        // Hero at 400 nm: forward; hero at 700 nm: backward.
        let blue = SampledWavelengths::fixed([400.0, 700.0, 550.0, 600.0]);
        let red = SampledWavelengths::fixed([700.0, 400.0, 550.0, 600.0]);
        let mut rng = crate::sampling::Pcg32::new(SEED, 9);
        let (mut fwd_blue, mut fwd_red) = (0, 0);
        for _ in 0..N_CHECK {
            let s = f.sample(Vec3::Z, rng.uniform2(), &blue).unwrap();
            fwd_blue += usize::from(s.wi.z < 0.0);
            assert_eq!(s.p[0], s.pdf);
            assert_ne!(s.p[0], s.p[1]);
            fwd_red += usize::from(f.sample(Vec3::Z, rng.uniform2(), &red).unwrap().wi.z < 0.0);
        }
        assert!(fwd_blue as f64 / N_CHECK as f64 > 0.8, "{fwd_blue}");
        assert!((fwd_red as f64 / N_CHECK as f64) < 0.5, "{fwd_red}");
    }

    #[test]
    fn tabulated_coarse_table_is_sampled_linearly() {
        // Three nodes, so each segment's linear slope is far above χ² resolution: a sampler
        // that were piecewise constant within segments fails here.
        let t = Tabulated::new(&[-1.0, 0.2, 1.0], &[0.1, 1.0, 3.0]).unwrap();
        let f = PhaseFunction::Tabulated(Arc::new(t));
        check_chi2(&f, RES_SMOOTH, "coarse table");
        check_value_equals_pdf(&f, "coarse table");
        check_quadrature(&f, Some(f64::from(f.mean_cosine())), "coarse table");
    }

    #[test]
    fn tabulated_rejects_bad_tables() {
        assert!(Tabulated::new(&[-1.0], &[1.0]).is_err());
        assert!(
            Tabulated::new(&[-1.0, 0.5], &[1.0, 1.0])
                .unwrap_err()
                .contains("-1 to 1")
        );
        assert!(Tabulated::new(&[-1.0, 0.0, 0.0, 1.0], &[1.0; 4]).is_err());
        assert!(Tabulated::new(&[-1.0, 1.0], &[1.0, -1.0]).is_err());
        assert!(Tabulated::new(&[-1.0, 1.0], &[0.0, 0.0]).is_err());
        assert!(Tabulated::new(&[-1.0, 1.0], &[1.0]).is_err());
        assert!(
            Tabulated::new_spectral(&[500.0, 400.0], &[-1.0, 1.0], &[vec![1.0; 2], vec![1.0; 2]])
                .is_err()
        );
    }
}
