//! Microfacet distributions as Mitsuba 3 defines them (`render/microfacet.h`): Beckmann and
//! GGX (Trowbridge–Reitz), anisotropic, with Smith's separable shadowing-masking.
//!
//! Sampling: with `sample_visible` (the default, as Mitsuba) both families sample the
//! distribution of visible normals D_wi(m) = G1(wi, m)·max(0, wi·m)·D(m)/cos θi (Heitz &
//! d'Eon 2014, "Importance Sampling Microfacet-Based BSDFs using the Distribution of Visible
//! Normals"): GGX by Heitz 2018 ("Sampling the GGX Distribution of Visible Normals"), Beckmann
//! by sampling the slopes of the stretched α = 1 configuration (Heitz & d'Eon 2014 §4; the
//! slope marginal inverted in erf space as in Jakob 2014, "An Improved Visible Normal Sampling
//! Routine for the Beckmann Distribution"). Without `sample_visible` both sample D(m)·cos θm
//! (Walter et al. 2007, eqs. 28, 35). Every pdf returned is the exact density of its sampler,
//! so the estimator is unbiased whichever is used: the Beckmann visible-normal pdf therefore
//! uses the exact Smith G1 (erfc form), not the rational approximation of [`smith_g1`] that
//! the BSDF values use as Mitsuba does (they differ by < 0.5 %).
//!
//! [`smith_g1`]: MicrofacetDistribution::smith_g1

use crate::math::{PI, Vec2, Vec3, safe_sqrt};

/// Which normal distribution function.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MicrofacetType {
    /// Beckmann (Mitsuba's default).
    Beckmann,
    /// GGX / Trowbridge–Reitz.
    Ggx,
}

impl MicrofacetType {
    /// From Mitsuba's `distribution` string ("beckmann" or "ggx").
    pub fn from_name(name: &str) -> Result<Self, String> {
        match name {
            "beckmann" => Ok(Self::Beckmann),
            "ggx" => Ok(Self::Ggx),
            _ => Err(format!(
                "distribution: expected \"beckmann\" or \"ggx\", got {name:?}"
            )),
        }
    }
}

/// An anisotropic microfacet distribution with roughnesses `alpha_u` (along local x) and
/// `alpha_v` (along y).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MicrofacetDistribution {
    /// NDF family.
    pub kind: MicrofacetType,
    /// Roughness along x.
    pub alpha_u: f32,
    /// Roughness along y.
    pub alpha_v: f32,
    /// Sample visible normals (see the module docs).
    pub sample_visible: bool,
}

impl MicrofacetDistribution {
    /// A distribution; alphas are validated by the material constructors.
    #[must_use]
    pub fn new(kind: MicrofacetType, alpha_u: f32, alpha_v: f32, sample_visible: bool) -> Self {
        Self {
            kind,
            alpha_u,
            alpha_v,
            sample_visible,
        }
    }

    /// Same distribution with both roughnesses multiplied by `s` (Walter et al. 2007, §5.3:
    /// sampling a slightly wider lobe bounds the weights).
    #[must_use]
    pub fn scaled(&self, s: f32) -> Self {
        Self {
            alpha_u: self.alpha_u * s,
            alpha_v: self.alpha_v * s,
            ..*self
        }
    }

    /// Whether [`Self::sample`] uses visible normals.
    #[must_use]
    pub fn samples_visible(&self) -> bool {
        self.sample_visible
    }

    /// The NDF D(m), normalised so that ∫ D(m) cos θm dm = 1.
    #[must_use]
    pub fn d(&self, m: Vec3) -> f32 {
        let cos2 = m.z * m.z;
        if m.z <= 0.0 {
            return 0.0;
        }
        let (xu, yv) = (m.x / self.alpha_u, m.y / self.alpha_v);
        let r = match self.kind {
            MicrofacetType::Beckmann => {
                (-(xu * xu + yv * yv) / cos2).exp()
                    / (PI * self.alpha_u * self.alpha_v * cos2 * cos2)
            }
            MicrofacetType::Ggx => {
                let t = xu * xu + yv * yv + cos2;
                1.0 / (PI * self.alpha_u * self.alpha_v * t * t)
            }
        };
        // Mitsuba drops tiny values to avoid denormals downstream.
        if r * m.z > 1e-20 { r } else { 0.0 }
    }

    /// Smith's G1(v, m), 0 when `v` sees the back of `m` (Mitsuba `smith_g1`; Beckmann by
    /// Walter et al. 2007's rational approximation, eq. 27, as Mitsuba).
    #[must_use]
    pub fn smith_g1(&self, v: Vec3, m: Vec3) -> f32 {
        if v.dot(m) * v.z <= 0.0 {
            return 0.0;
        }
        let xy2 = (self.alpha_u * v.x).powi(2) + (self.alpha_v * v.y).powi(2);
        if xy2 == 0.0 {
            return 1.0;
        }
        let tan2 = xy2 / (v.z * v.z);
        match self.kind {
            MicrofacetType::Beckmann => {
                let a = 1.0 / tan2.sqrt();
                if a >= 1.6 {
                    1.0
                } else {
                    (3.535 * a + 2.181 * a * a) / (1.0 + 2.276 * a + 2.577 * a * a)
                }
            }
            MicrofacetType::Ggx => 2.0 / (1.0 + (1.0 + tan2).sqrt()),
        }
    }

    /// Exact Smith G1(v, m) = 1/(1 + Λ) (Heitz 2014, "Understanding the Masking-Shadowing
    /// Function", eq. 43; Beckmann Λ in [`beckmann_lambda`]): the normalisation of the
    /// visible-normal density, so that [`Self::pdf`] is the exact density of [`Self::sample`].
    fn smith_g1_exact(&self, v: Vec3, m: Vec3) -> f32 {
        match self.kind {
            MicrofacetType::Ggx => self.smith_g1(v, m),
            MicrofacetType::Beckmann => {
                if v.dot(m) * v.z <= 0.0 {
                    return 0.0;
                }
                let xy2 = (self.alpha_u * v.x).powi(2) + (self.alpha_v * v.y).powi(2);
                if xy2 == 0.0 {
                    return 1.0;
                }
                1.0 / (1.0 + beckmann_lambda(v.z.abs() / xy2.sqrt()))
            }
        }
    }

    /// Separable shadowing-masking G(wi, wo, m) = G1(wi, m)·G1(wo, m).
    #[must_use]
    pub fn g(&self, wi: Vec3, wo: Vec3, m: Vec3) -> f32 {
        self.smith_g1(wi, m) * self.smith_g1(wo, m)
    }

    /// Density of [`Self::sample`] for normal `m` given `wi` in the upper hemisphere.
    #[must_use]
    pub fn pdf(&self, wi: Vec3, m: Vec3) -> f32 {
        if self.samples_visible() {
            if wi.z <= 0.0 {
                return 0.0;
            }
            self.d(m) * self.smith_g1_exact(wi, m) * wi.dot(m).max(0.0) / wi.z
        } else {
            self.d(m) * m.z.max(0.0)
        }
    }

    /// Sample a microfacet normal for `wi` (upper hemisphere); returns (m, pdf).
    #[must_use]
    pub fn sample(&self, wi: Vec3, u: Vec2) -> Option<(Vec3, f32)> {
        let m = if self.samples_visible() {
            match self.kind {
                MicrofacetType::Ggx => self.sample_ggx_vndf(wi, u),
                MicrofacetType::Beckmann => self.sample_beckmann_vndf(wi, u),
            }
        } else {
            self.sample_d_cos(u)
        };
        let pdf = self.pdf(wi, m);
        (pdf > 0.0 && m.is_finite()).then_some((m, pdf))
    }

    /// Heitz 2018, listing 1.
    fn sample_ggx_vndf(&self, wi: Vec3, u: Vec2) -> Vec3 {
        let vh = Vec3::new(self.alpha_u * wi.x, self.alpha_v * wi.y, wi.z).normalize();
        let lensq = vh.x * vh.x + vh.y * vh.y;
        let t1 = if lensq > 0.0 {
            Vec3::new(-vh.y, vh.x, 0.0) / lensq.sqrt()
        } else {
            Vec3::X
        };
        let t2 = vh.cross(t1);
        let r = u.x.sqrt();
        let phi = 2.0 * PI * u.y;
        let p1 = r * phi.cos();
        let s = 0.5 * (1.0 + vh.z);
        let p2 = (1.0 - s) * safe_sqrt(1.0 - p1 * p1) + s * r * phi.sin();
        let nh = p1 * t1 + p2 * t2 + safe_sqrt(1.0 - p1 * p1 - p2 * p2) * vh;
        Vec3::new(self.alpha_u * nh.x, self.alpha_v * nh.y, nh.z.max(0.0)).normalize()
    }

    /// Visible normals of Beckmann (Heitz & d'Eon 2014, §4): stretch `wi` to the α = 1
    /// configuration, sample the visible slopes there for `wi` rotated into the xz plane,
    /// rotate back, unstretch the slopes by (α_u, α_v) and turn them into a normal.
    fn sample_beckmann_vndf(&self, wi: Vec3, u: Vec2) -> Vec3 {
        let ws = Vec3::new(self.alpha_u * wi.x, self.alpha_v * wi.y, wi.z).normalize();
        let (cos_t, sin_t) = (ws.z, (ws.x * ws.x + ws.y * ws.y).sqrt());
        let (cos_p, sin_p) = if sin_t > 0.0 {
            (ws.x / sin_t, ws.y / sin_t)
        } else {
            (1.0, 0.0)
        };
        let (sx, sy) = beckmann_visible_slopes(cos_t, sin_t, u);
        let (rx, ry) = (cos_p * sx - sin_p * sy, sin_p * sx + cos_p * sy);
        let (x, y) = (self.alpha_u * rx, self.alpha_v * ry);
        let inv = 1.0 / (1.0 + x * x + y * y).sqrt();
        Vec3::new(-x * inv, -y * inv, inv)
    }

    /// Sample D(m)·cos θm (Walter et al. 2007, eqs. 28, 35; anisotropic φ as Mitsuba).
    fn sample_d_cos(&self, u: Vec2) -> Vec3 {
        let (sin_phi, cos_phi, alpha2) = if self.alpha_u == self.alpha_v {
            let (s, c) = (2.0 * PI * u.y).sin_cos();
            (s, c, self.alpha_u * self.alpha_u)
        } else {
            // Invert the φ marginal of the elliptical lobe: tan φ = (α_v/α_u) tan(2πu).
            let phi = (self.alpha_v / self.alpha_u * (PI + 2.0 * PI * u.y).tan()).atan()
                + PI * (2.0 * u.y + 0.5).floor();
            let (s, c) = phi.sin_cos();
            (
                s,
                c,
                1.0 / ((c / self.alpha_u).powi(2) + (s / self.alpha_v).powi(2)),
            )
        };
        let tan2 = match self.kind {
            MicrofacetType::Beckmann => -alpha2 * (1.0 - u.x).ln(),
            MicrofacetType::Ggx => alpha2 * u.x / (1.0 - u.x),
        };
        let cos_theta = 1.0 / (1.0 + tan2).sqrt();
        let sin_theta = safe_sqrt(1.0 - cos_theta * cos_theta);
        Vec3::new(sin_theta * cos_phi, sin_theta * sin_phi, cos_theta)
    }
}

/// Beckmann Smith Λ(a) for a = cot θ/α (Heitz 2014, eq. 83):
/// Λ = (erf(a) − 1)/2 + e^{−a²}/(2a√π) = (e^{−a²}/(a√π) − erfc(a))/2.
fn beckmann_lambda(a: f32) -> f32 {
    0.5 * ((-a * a).exp() / (a * SQRT_PI) - erfc(a))
}

/// √π.
const SQRT_PI: f32 = 1.772_453_9;

/// Complementary error function by the Chebyshev fit of Press et al. ("Numerical Recipes",
/// §6.2, `erfcc`; fractional error < 1.2·10⁻⁷ everywhere in exact arithmetic), evaluated in
/// single precision: accurate in both tails, which Λ and the slope CDF below need (the f32
/// rounding of the exponent −z² + … adds up to 2·10⁻⁵ relative error far out, near z = 9
/// where erfc ≈ 4·10⁻³⁷).
fn erfc(x: f32) -> f32 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let poly = -z * z - 1.265_512_2
        + t * (1.000_023_7
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_204
                                + t * (1.488_515_9 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    let r = t * poly.exp();
    if x >= 0.0 { r } else { 2.0 - r }
}

/// Largest argument magnitude of [`erfinv`]: the f32 just below 1, where erfinv ≈ 3.83.
const ERFINV_MAX_ARG: f32 = 1.0 - f32::EPSILON / 2.0;

/// Inverse error function on (−1, 1), arguments clamped to ±[`ERFINV_MAX_ARG`]: Giles'
/// single-precision approximation ("Approximating the erfinv function", GPU Computing Gems,
/// 2010), as Mitsuba 3 and pbrt-v4 use, with one logarithm and no Newton polish (the round
/// trip erf(erfinv(y)) is within `tests::ERFINV_MAX_ABS_ERR` of y).
fn erfinv(y: f32) -> f32 {
    let y = y.clamp(-ERFINV_MAX_ARG, ERFINV_MAX_ARG);
    let w = -((1.0 - y) * (1.0 + y)).ln();
    let p = if w < 5.0 {
        let w = w - 2.5;
        let mut p = 2.810_226_4e-8;
        for c in [
            3.432_739_4e-7,
            -3.523_387_7e-6,
            -4.391_506_5e-6,
            0.000_218_580_87,
            -0.001_253_725,
            -0.004_177_681_6,
            0.246_640_73,
            1.501_409_4,
        ] {
            p = c + p * w;
        }
        p
    } else {
        let w = w.sqrt() - 3.0;
        let mut p = -0.000_200_214_26;
        for c in [
            0.000_100_950_56,
            0.001_349_343_2,
            -0.003_673_428_4,
            0.005_739_507_7,
            -0.007_622_461,
            0.009_438_870_5,
            1.001_674_1,
            2.832_976_8,
        ] {
            p = c + p * w;
        }
        p
    };
    p * y
}

/// Newton/bisection iterations at most of [`beckmann_visible_slopes`] (the tests count
/// them: a handful in practice).
const SLOPE_MAX_ITER: usize = 24;
/// Convergence tolerance of [`beckmann_visible_slopes`] in b = erf(x): Newton converges
/// quadratically, so the last step leaves an error far below f32 resolution.
const SLOPE_TOL: f32 = 1e-6;

/// Residual of [`invert_slope_cdf`] that ends the iteration, relative to the CDF's range:
/// a few f32 roundings of the CDF, whose noise a further Newton step could not beat where the
/// density is small (near x̃ = cot θ).
const SLOPE_CDF_EPS: f32 = 4e-7;

/// Slopes (x̃, ỹ) of visible normals of the α = 1 Beckmann distribution for a direction
/// (sin θ, 0, cos θ), the normal being (−x̃, −ỹ, 1) normalised. The visible slope density is
/// ∝ max(0, cos θ − x̃ sin θ)·e^{−x̃²−ỹ²}, so ỹ is an independent Gaussian of variance ½ and
/// x̃ has the CDF F(x) = cos θ·(√π/2)·erfc(−x) + (sin θ/2)·e^{−x²} on x < cot θ, normalised
/// by F(cot θ). F is inverted by Newton's method in b = erf(x), where dF/db = (√π/2)·(c − s·x)
/// with c, s the cosine and sine, which is smooth and monotone, safeguarded by bisection.
/// Single precision throughout: the CDF of the samples is within `tests::SLOPE_CDF_TOL` of
/// the exact one (checked against a double-precision erf).
fn beckmann_visible_slopes(cos_t: f32, sin_t: f32, u: Vec2) -> (f32, f32) {
    let (b, _) = invert_slope_cdf(cos_t.max(0.0), sin_t, u.x);
    (erfinv(b), erfinv(2.0 * u.y - 1.0))
}

/// b = erf(x̃) with F(x̃) = u·F(cot θ) (see [`beckmann_visible_slopes`]) for c = cos θ ≥ 0,
/// s = sin θ, and the number of iterations taken.
fn invert_slope_cdf(c: f32, s: f32, u: f32) -> (f32, usize) {
    let half_c = 0.5 * SQRT_PI * c;
    // Upper end x_max = cot θ (+∞ near normal incidence, where erf(x_max) = 1 and the mass
    // beyond cot θ > 6 is below e^{−36}).
    let (b_max, norm) = if s * 6.0 < c {
        (1.0, 2.0 * half_c)
    } else {
        let x_max = c / s;
        let b_max = 1.0 - erfc(x_max);
        (
            b_max,
            half_c * (1.0 + b_max) + 0.5 * s * (-x_max * x_max).exp(),
        )
    };
    let target = u * norm;
    let (mut lo, mut hi) = (-1.0_f32, b_max);
    // Initial guess: Mitsuba 3's fit (`microfacet.h`, `sample_visible_11`) of the inverse CDF,
    // b = b_max − (1 + b_max)(1 − u)^p(θ), exact at normal incidence (p = 1: b = 2u − 1);
    // about 2.5-3 iterations on average and at most 4 over θ and u (2u − 1 alone takes 4.4
    // and 9 at grazing angles).
    let theta = c.acos();
    let p = 1.0 + theta * (-0.876 + theta * (0.4265 - 0.0594 * theta));
    let mut b = (b_max - (1.0 + b_max) * (1.0 - u).powf(p)).clamp(lo, hi);
    for it in 1..=SLOPE_MAX_ITER {
        let x = erfinv(b);
        let g = half_c * (1.0 + b) + 0.5 * s * (-x * x).exp() - target;
        if g.abs() <= SLOPE_CDF_EPS * norm {
            return (b, it);
        }
        if g > 0.0 {
            hi = b;
        } else {
            lo = b;
        }
        let slope = 0.5 * SQRT_PI * (c - s * x);
        let mut next = if slope > 0.0 { b - g / slope } else { f32::NAN };
        if !(next >= lo && next <= hi) {
            next = 0.5 * (lo + hi);
        }
        let done = (next - b).abs() < SLOPE_TOL || hi - lo < SLOPE_TOL;
        b = next;
        if done {
            return (b, it);
        }
    }
    (b, SLOPE_MAX_ITER)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::chi2::{Chi2Test, SphericalDomain};

    /// χ² bins (cos θ × φ).
    const RES: (usize, usize) = (21, 41);
    /// Samples per χ² test.
    const N_SAMPLES: usize = 200_000;
    /// Significance level.
    const ALPHA: f64 = 0.01;
    /// Seed.
    const SEED: u64 = 7;

    fn distributions() -> Vec<MicrofacetDistribution> {
        vec![
            MicrofacetDistribution::new(MicrofacetType::Beckmann, 0.3, 0.3, true),
            MicrofacetDistribution::new(MicrofacetType::Beckmann, 0.2, 0.5, true),
            MicrofacetDistribution::new(MicrofacetType::Ggx, 0.3, 0.3, true),
            // Narrower lobes near the pole exceed the harness's integration accuracy.
            MicrofacetDistribution::new(MicrofacetType::Ggx, 0.5, 0.25, true),
            MicrofacetDistribution::new(MicrofacetType::Ggx, 0.4, 0.2, false),
            MicrofacetDistribution::new(MicrofacetType::Beckmann, 0.3, 0.2, false),
        ]
    }

    /// Incidence angles of the Beckmann visible-normal χ² tests (degrees).
    const VNDF_THETAS: [f32; 3] = [0.0, 45.0, 80.0];
    /// Azimuth of those directions (degrees), off the anisotropy axes.
    const VNDF_PHI: f32 = 30.0;
    /// Midpoint subdivisions of the expected counts: at grazing incidence the density's edge
    /// wi·m = 0 crosses the pole cells, whose default 8×8 rule is off by ~20 % there (χ² = 175,
    /// dof 89 at θ = 80° with 8; 98, p = 0.25 with 40).
    const VNDF_SUBDIVISIONS: usize = 40;

    #[test]
    fn chi2_beckmann_visible_normals() {
        let cases = [
            MicrofacetDistribution::new(MicrofacetType::Beckmann, 0.3, 0.3, true),
            MicrofacetDistribution::new(MicrofacetType::Beckmann, 0.2, 0.5, true),
        ];
        for d in cases {
            assert!(d.samples_visible());
            for theta in VNDF_THETAS {
                let (t, p) = (theta.to_radians(), VNDF_PHI.to_radians());
                let wi = Vec3::new(t.sin() * p.cos(), t.sin() * p.sin(), t.cos());
                let t = Chi2Test::new(SphericalDomain, RES, N_SAMPLES, SEED)
                    .with_subdivisions(VNDF_SUBDIVISIONS);
                let r = t.run(|u| d.sample(wi, u).map(|s| s.0), |m| d.pdf(wi, m));
                let what = format!("{d:?} θ={theta}");
                r.assert_pass(ALPHA, &what);
                eprintln!(
                    "{what}: χ² = {:.1}, dof {}, p = {:.3}, ∫pdf = {:.5}",
                    r.statistic, r.dof, r.p_value, r.pdf_integral
                );
                assert!(
                    (r.pdf_integral - 1.0).abs() < 0.01,
                    "{what}: ∫pdf = {}",
                    r.pdf_integral
                );
                // Every sample is a normal that `wi` sees from the front.
                let mut rng = crate::sampling::Pcg32::new(SEED, 1);
                for _ in 0..1000 {
                    let (m, pdf) = d.sample(wi, rng.uniform2()).expect("sample");
                    assert!(
                        m.z > 0.0 && wi.dot(m) >= -1e-6 && pdf > 0.0,
                        "{what}: {m:?}"
                    );
                }
            }
        }
    }

    /// Largest relative error of the rational Beckmann G1 (what `f` uses, as Mitsuba) against
    /// the exact Smith G1 that normalises the visible-normal pdf.
    const G1_APPROX_TOL: f32 = 0.005;

    #[test]
    fn g1_approximation_error() {
        let d = MicrofacetDistribution::new(MicrofacetType::Beckmann, 1.0, 1.0, true);
        let mut worst = 0.0f32;
        for i in 1..2000 {
            let theta = 0.5 * PI * i as f32 / 2000.0;
            let v = Vec3::new(theta.sin(), 0.0, theta.cos());
            let (a, e) = (d.smith_g1(v, Vec3::Z), d.smith_g1_exact(v, Vec3::Z));
            worst = worst.max((a / e - 1.0).abs());
        }
        eprintln!("max |G1_rational/G1_exact − 1| = {worst}");
        assert!(worst < G1_APPROX_TOL, "{worst}");
    }

    /// erf in double precision to ~1e-16 absolute: e^{−x²}·(2/√π)·Σ 2ⁿx^{2n+1}/(2n+1)!!
    /// (Abramowitz & Stegun 7.1.6), a series of positive terms, so without cancellation.
    fn erf_ref(x: f64) -> f64 {
        if x.abs() > 6.5 {
            return x.signum();
        }
        let (mut term, mut sum, mut n) = (x, x, 0.0);
        while term.abs() > 1e-18 * sum.abs() {
            n += 1.0;
            term *= 2.0 * x * x / (2.0 * n + 1.0);
            sum += term;
        }
        sum * (-x * x).exp() * 2.0 / std::f64::consts::PI.sqrt()
    }

    /// Largest |erf(erfinv(y)) − y| over f32 arguments in (−1, 1), erf in double precision.
    pub(super) const ERFINV_MAX_ABS_ERR: f64 = 2e-7;
    /// Largest relative error of the single-precision [`erfc`] on [−4, 9]: the fit's 1.2e-7
    /// plus the f32 rounding of the exponent −z² + …, ~1.6e-5 at z = 9 where erfc ≈ 4e-37
    /// (Λ and the slope CDF need absolute accuracy there).
    const ERFC_MAX_REL_ERR: f64 = 2e-5;

    #[test]
    fn erf_helpers() {
        // The reference against tabulated values (Abramowitz & Stegun, table 7.1).
        assert!((erf_ref(0.5) - (1.0 - 0.479_500_122_186_95)).abs() < 1e-14);
        assert!(((1.0 - erf_ref(2.0)) / 0.004_677_734_981_047_27 - 1.0).abs() < 1e-10);
        let mut worst = 0.0f64;
        for i in -4000..=9000 {
            let x = f64::from(i) / 1000.0;
            let e = f64::from(erfc(x as f32));
            let r = if x > 3.0 {
                // Continued fraction of erfc for large x (A&S 7.1.14), to 1e-12 relative here.
                let mut f = 0.0;
                for k in (1..=60).rev() {
                    f = f64::from(k) / 2.0 / (x + f);
                }
                (-x * x).exp() / std::f64::consts::PI.sqrt() / (x + f)
            } else {
                1.0 - erf_ref(x)
            };
            worst = worst.max((e / r - 1.0).abs());
        }
        eprintln!("erfc: max relative error {worst:.3e}");
        assert!(worst < ERFC_MAX_REL_ERR, "{worst}");

        let mut worst = (0.0f64, 0.0f32);
        let mut check = |y: f32| {
            let err = (erf_ref(f64::from(erfinv(y))) - f64::from(y)).abs();
            if err > worst.0 {
                worst = (err, y);
            }
        };
        for i in -100_000..=100_000 {
            check(i as f32 / 100_000.0 * ERFINV_MAX_ARG);
        }
        // The tails, down to the last f32 below 1.
        for k in 1..=1000 {
            let d = 10f32.powf(-7.3 * k as f32 / 1000.0);
            check(1.0 - d);
            check(d - 1.0);
        }
        eprintln!(
            "erfinv: max |erf(erfinv(y)) − y| = {:.3e} at y = {}",
            worst.0, worst.1
        );
        assert!(worst.0 < ERFINV_MAX_ABS_ERR, "{worst:?}");
        assert_eq!(erfinv(0.0), 0.0);
        assert!(erfinv(1.0).is_finite() && erfinv(-1.0) == -erfinv(1.0));
    }

    /// Largest |F(x̃(u)) − u| of the slope sampler, F the exact normalised CDF of the visible
    /// slopes (double-precision erf): the Kolmogorov distance between the distribution sampled
    /// and the one [`MicrofacetDistribution::pdf`] states, at f32 resolution.
    const SLOPE_CDF_TOL: f64 = 1e-6;
    /// Largest iteration count of the slope CDF inversion over the test grid.
    const SLOPE_ITER_MAX_SEEN: usize = 4;

    #[test]
    fn slope_sampler_inverts_its_cdf() {
        let (mut worst, mut most, mut total, mut n) = (0.0f64, 0, 0, 0);
        for ti in 0..=90 {
            let theta = (f64::from(ti) * 0.999).to_radians();
            let (c, s) = (theta.cos() as f32, theta.sin() as f32);
            let (cd, sd) = (f64::from(c), f64::from(s));
            let cdf =
                |x: f64| cd * 0.5 * SQRT_PI_F64 * (1.0 + erf_ref(x)) + 0.5 * sd * (-x * x).exp();
            let norm = if sd * 6.0 < cd {
                cd * SQRT_PI_F64
            } else {
                cdf(cd / sd)
            };
            for ui in 0..=2000 {
                let u = (ui as f32 / 2000.0).min(1.0 - f32::EPSILON / 2.0);
                let (b, it) = invert_slope_cdf(c, s, u);
                let x = f64::from(erfinv(b));
                let err = (cdf(x) / norm - f64::from(u)).abs();
                worst = worst.max(err);
                most = most.max(it);
                total += it;
                n += 1;
            }
        }
        eprintln!(
            "slope sampler: max |F(x) − u| = {worst:.3e}, iterations mean {:.2}, max {most}",
            total as f64 / f64::from(n)
        );
        assert!(worst < SLOPE_CDF_TOL, "{worst}");
        assert!(most <= SLOPE_ITER_MAX_SEEN, "{most}");
    }

    /// √π in double precision.
    const SQRT_PI_F64: f64 = 1.772_453_850_905_516;

    #[test]
    fn chi2_normal_sampling() {
        let wi = Vec3::new(0.5, 0.2, 0.6).normalize();
        for d in distributions() {
            let t = Chi2Test::new(SphericalDomain, RES, N_SAMPLES, SEED);
            let r = t.run(|u| d.sample(wi, u).map(|s| s.0), |m| d.pdf(wi, m));
            r.assert_pass(ALPHA, &format!("{d:?}"));
            assert!(
                (r.pdf_integral - 1.0).abs() < 0.01,
                "{d:?}: ∫pdf = {}",
                r.pdf_integral
            );
        }
    }

    #[test]
    fn projected_area_is_one() {
        // ∫ D(m) cos θm dm = 1 (midpoint rule in (cos θ, φ)).
        const N: usize = 800;
        for d in distributions() {
            let mut s = 0.0f64;
            for i in 0..N {
                let c = (i as f32 + 0.5) / N as f32;
                for j in 0..N {
                    let phi = 2.0 * PI * (j as f32 + 0.5) / N as f32;
                    let st = safe_sqrt(1.0 - c * c);
                    let m = Vec3::new(st * phi.cos(), st * phi.sin(), c);
                    s += f64::from(d.d(m) * c) * (2.0 * std::f64::consts::PI) / (N * N) as f64;
                }
            }
            assert!((s - 1.0).abs() < 0.01, "{d:?}: {s}");
        }
    }
}
