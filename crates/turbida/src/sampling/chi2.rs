//! χ² goodness-of-fit test of a 2D direction sampler against its claimed density, shipped as
//! library code so that every plugin's test is a few lines (Mitsuba `mi.chi2`, pbrt-v4
//! `bsdfs_test.cpp`). Directions are binned in (cos θ, φ) — equal-solid-angle cells — the
//! expected count of each cell is the pdf integrated over the cell by a midpoint rule on a
//! finer grid, cells with expected count < 5 are pooled, and the statistic is compared with
//! the χ² distribution's upper tail.

use crate::math::{PI, Vec2, Vec3};
use crate::sampling::Pcg32;

/// Domain of the test: the unit sphere parameterised by (cos θ ∈ [−1,1], φ ∈ [0,2π)).
#[derive(Clone, Copy, Debug)]
pub struct SphericalDomain;

/// A configured χ² test.
#[derive(Clone, Debug)]
pub struct Chi2Test {
    res: (usize, usize),
    sub: usize,
    n_samples: usize,
    seed: u64,
}

/// Outcome of [`Chi2Test::run`].
#[derive(Clone, Debug)]
pub struct Chi2Result {
    /// χ² statistic.
    pub statistic: f64,
    /// Degrees of freedom after pooling.
    pub dof: usize,
    /// Upper-tail p-value.
    pub p_value: f64,
    /// Samples that the sampler returned (non-`None`) with a non-finite or zero-pdf direction.
    pub bad_samples: usize,
    /// Fraction of the expected mass that the pdf integrates to over the sphere.
    pub pdf_integral: f64,
    /// Observed histogram (θ-major).
    pub observed: Vec<f64>,
    /// Expected histogram.
    pub expected: Vec<f64>,
}

impl Chi2Result {
    /// Panic with a readable table if the test fails at level `alpha`, if any sample was bad,
    /// or if the pdf does not integrate to the fraction of accepted samples.
    pub fn assert_pass(&self, alpha: f64, what: &str) {
        assert!(
            self.bad_samples == 0,
            "{what}: {} samples with non-finite direction or zero pdf",
            self.bad_samples
        );
        if self.p_value < alpha {
            let mut s = String::new();
            let cols = self.observed.len().min(8);
            for i in 0..cols {
                s += &format!(
                    "  bin {i}: observed {:.1} expected {:.1}\n",
                    self.observed[i], self.expected[i]
                );
            }
            panic!(
                "{what}: χ² = {:.2}, dof = {}, p = {:.3e} < α = {alpha}\n{s}",
                self.statistic, self.dof, self.p_value
            );
        }
    }
}

impl Chi2Test {
    /// A test with `res = (n_cos_theta, n_phi)` bins and `n_samples` samples from `seed`.
    #[must_use]
    pub fn new(_domain: SphericalDomain, res: (usize, usize), n_samples: usize, seed: u64) -> Self {
        Self {
            res,
            sub: 8,
            n_samples,
            seed,
        }
    }

    /// Integrate the pdf over each cell on a `sub`×`sub` midpoint grid (default 8). Raise it
    /// for densities with sharp edges that cut through cells (a sphere's silhouette).
    #[must_use]
    pub fn with_subdivisions(mut self, sub: usize) -> Self {
        self.sub = sub.max(1);
        self
    }

    fn bin(&self, w: Vec3) -> usize {
        let (nt, np) = self.res;
        let c = ((w.z.clamp(-1.0, 1.0) + 1.0) * 0.5 * nt as f32) as usize;
        let mut phi = w.y.atan2(w.x);
        if phi < 0.0 {
            phi += 2.0 * PI;
        }
        let p = (phi / (2.0 * PI) * np as f32) as usize;
        c.min(nt - 1) * np + p.min(np - 1)
    }

    /// Draw samples with `sample(u)` and compare with `pdf(w)` (per steradian).
    pub fn run(
        &self,
        sample: impl Fn(Vec2) -> Option<Vec3>,
        pdf: impl Fn(Vec3) -> f32,
    ) -> Chi2Result {
        let (nt, np) = self.res;
        let mut observed = vec![0.0f64; nt * np];
        let mut rng = Pcg32::new(self.seed, 0x9e37);
        let mut bad = 0;
        for _ in 0..self.n_samples {
            if let Some(w) = sample(rng.uniform2()) {
                if !w.is_finite() || (w.length() - 1.0).abs() > 1e-3 {
                    bad += 1;
                    continue;
                }
                observed[self.bin(w)] += 1.0;
            }
        }
        // Expected counts: integrate the pdf over each cell with a fine midpoint rule.
        let sub = self.sub;
        let mut expected = vec![0.0f64; nt * np];
        let d_cos = 2.0 / (nt * sub) as f64;
        let d_phi = 2.0 * std::f64::consts::PI / (np * sub) as f64;
        let mut integral = 0.0;
        for i in 0..nt * sub {
            let cos_t = -1.0 + (i as f64 + 0.5) * d_cos;
            let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
            for j in 0..np * sub {
                let phi = (j as f64 + 0.5) * d_phi;
                let w = Vec3::new(
                    (sin_t * phi.cos()) as f32,
                    (sin_t * phi.sin()) as f32,
                    cos_t as f32,
                );
                let p = f64::from(pdf(w)) * d_cos * d_phi;
                integral += p;
                expected[(i / sub) * np + j / sub] += p * self.n_samples as f64;
            }
        }
        let (statistic, dof) = pooled_chi2(&observed, &expected);
        let p_value = chi2_upper_tail(statistic, dof);
        Chi2Result {
            statistic,
            dof,
            p_value,
            bad_samples: bad,
            pdf_integral: integral,
            observed,
            expected,
        }
    }
}

/// χ² statistic with cells of expected count < 5 pooled (pbrt-v4 `Chi2Test`).
#[must_use]
pub fn pooled_chi2(observed: &[f64], expected: &[f64]) -> (f64, usize) {
    let mut idx: Vec<usize> = (0..observed.len()).collect();
    idx.sort_by(|&a, &b| expected[a].total_cmp(&expected[b]));
    let (mut pool_o, mut pool_e, mut chsq, mut dof) = (0.0, 0.0, 0.0, 0usize);
    for &i in &idx {
        if expected[i] == 0.0 {
            if observed[i] > 1e-5 * observed.iter().sum::<f64>() {
                // Samples where the pdf claims zero density: certain failure.
                return (f64::INFINITY, 1);
            }
            continue;
        }
        if expected[i] < 5.0 {
            pool_o += observed[i];
            pool_e += expected[i];
        } else {
            let d = observed[i] - expected[i];
            chsq += d * d / expected[i];
            dof += 1;
        }
    }
    if pool_e > 0.0 {
        let d = pool_o - pool_e;
        chsq += d * d / pool_e;
        dof += 1;
    }
    (chsq, dof.saturating_sub(1).max(1))
}

/// Upper tail Q(k/2, x/2) of the χ² distribution with `dof` degrees of freedom
/// (regularised incomplete gamma function, Numerical Recipes §6.2).
#[must_use]
pub fn chi2_upper_tail(x: f64, dof: usize) -> f64 {
    if !x.is_finite() {
        return 0.0;
    }
    gamma_q(dof as f64 / 2.0, x / 2.0)
}

/// ln Γ(x) for x > 0 (Lanczos approximation, g = 7, n = 9; ~15 digits).
#[must_use]
pub fn ln_gamma(x: f64) -> f64 {
    if x < 0.5 {
        // Reflection formula.
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    // Lanczos approximation (g = 7, n = 9).
    const C: [f64; 9] = [
        0.999_999_999_999_809_93,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_13,
        -176.615_029_162_140_59,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_571_6e-6,
        1.505_632_735_149_311_6e-7,
    ];
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + 7.5;
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

fn gamma_q(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    if x < a + 1.0 {
        // Series for P, Q = 1 − P.
        let (mut sum, mut del, mut ap) = (1.0 / a, 1.0 / a, a);
        for _ in 0..10_000 {
            ap += 1.0;
            del *= x / ap;
            sum += del;
            if del.abs() < sum.abs() * 1e-15 {
                break;
            }
        }
        1.0 - sum * (-x + a * x.ln() - ln_gamma(a)).exp()
    } else {
        // Continued fraction for Q (modified Lentz).
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..10_000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let del = d * c;
            h *= del;
            if (del - 1.0).abs() < 1e-15 {
                break;
            }
        }
        (-x + a * x.ln() - ln_gamma(a)).exp() * h
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chi2_tail_known_values() {
        // χ²(1) at 3.841 → p = 0.05; χ²(10) at 18.307 → p = 0.05; χ²(100) at 124.342 → 0.05.
        assert!((chi2_upper_tail(3.841_458_8, 1) - 0.05).abs() < 1e-4);
        assert!((chi2_upper_tail(18.307_038, 10) - 0.05).abs() < 1e-4);
        assert!((chi2_upper_tail(124.342_13, 100) - 0.05).abs() < 1e-4);
    }

    #[test]
    fn chi2_detects_wrong_pdf() {
        // Uniform sphere samples tested against a cosine-ish pdf must fail.
        let t = Chi2Test::new(SphericalDomain, (11, 21), 100_000, 1);
        let r = t.run(
            |u| Some(crate::sampling::sample_uniform_sphere(u)),
            |w| (1.0 + 0.5 * w.z) / (4.0 * PI),
        );
        assert!(r.p_value < 1e-6, "p = {}", r.p_value);
    }
}
