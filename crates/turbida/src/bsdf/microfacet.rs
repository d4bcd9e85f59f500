//! Microfacet distributions as Mitsuba 3 defines them (`render/microfacet.h`): Beckmann and
//! GGX (Trowbridge–Reitz), anisotropic, with Smith's separable shadowing-masking.
//!
//! Sampling: GGX uses visible normals (Heitz 2018, "Sampling the GGX Distribution of Visible
//! Normals") when `sample_visible`; Beckmann, and GGX without `sample_visible`, sample
//! D(m)·cos θm (Walter et al. 2007, eqs. 28, 35). Every pdf returned is the exact density of
//! its sampler, so the estimator is unbiased whichever is used.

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
    /// Sample visible normals (used for GGX; see the module docs).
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
        self.sample_visible && self.kind == MicrofacetType::Ggx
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
            self.d(m) * self.smith_g1(wi, m) * wi.dot(m).abs() / wi.z
        } else {
            self.d(m) * m.z.max(0.0)
        }
    }

    /// Sample a microfacet normal for `wi` (upper hemisphere); returns (m, pdf).
    #[must_use]
    pub fn sample(&self, wi: Vec3, u: Vec2) -> Option<(Vec3, f32)> {
        let m = if self.samples_visible() {
            self.sample_ggx_vndf(wi, u)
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
        ]
    }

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
