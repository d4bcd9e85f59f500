//! Mitsuba `roughplastic`: a diffuse base under a rough dielectric coating (Weidlich & Wilkie
//! 2007). The coating's specular lobe is the rough-dielectric reflection; the base's light is
//! attenuated by the coating's directional transmittance T(μ) both ways and by the internal
//! reflectance of the coating, both precomputed per material as Mitsuba does.

use super::fresnel::{fresnel_dielectric, reflect_m, refract_m};
use super::microfacet::MicrofacetDistribution;
use super::plastic::specular_probability;
use super::{BsdfFlags, BsdfSample};
use crate::math::{INV_PI, Vec2, Vec3};
use crate::sampling::{cosine_hemisphere_pdf, sample_cosine_hemisphere};
use crate::spectrum::SampledSpectrum;
use rayon::prelude::*;
use std::sync::Arc;

/// Resolution of the transmittance table in cos θ (Mitsuba `MI_ROUGH_TRANSMITTANCE_RES`).
pub const TRANSMITTANCE_RES: usize = 64;
/// Quadrature points per dimension for the tables (midpoint rule in primary sample space).
const N_QUAD: usize = 64;

/// Precomputed coating quantities of one rough plastic material.
#[derive(Clone, Debug, PartialEq)]
pub struct RoughPlasticTables {
    /// T(μ) of the rough interface from outside at μ = max(10⁻⁶, i/(RES−1)).
    pub external_transmittance: [f32; TRANSMITTANCE_RES],
    /// Mitsuba's internal reflectance: 2·mean over the same μ of R_int(μ)·μ at IOR 1/η.
    pub internal_reflectance: f32,
}

/// Directional reflectance (`transmit` = false) or transmittance of a rough interface of
/// relative IOR `eta` lit from `wi` (upper hemisphere): ∫ D_wi(m) F G1(w', m) dm over visible
/// normals D_wi (Heitz 2014, eq. 15), by importance sampling the distribution on a grid.
fn directional_albedo(distr: &MicrofacetDistribution, wi: Vec3, eta: f32, transmit: bool) -> f32 {
    let mut sum = 0.0f64;
    for a in 0..N_QUAD {
        for b in 0..N_QUAD {
            let u = Vec2::new(
                (a as f32 + 0.5) / N_QUAD as f32,
                (b as f32 + 0.5) / N_QUAD as f32,
            );
            let Some((m, pdf)) = distr.sample(wi, u) else {
                continue;
            };
            let i_m = wi.dot(m);
            if i_m <= 0.0 {
                continue;
            }
            let d_wi = distr.smith_g1(wi, m) * i_m * distr.d(m) / wi.z;
            let fr = fresnel_dielectric(i_m, eta);
            let (w, f) = if transmit {
                (refract_m(wi, m, fr.cos_theta_t, fr.eta_ti), 1.0 - fr.r)
            } else {
                (reflect_m(wi, m), fr.r)
            };
            sum += f64::from(d_wi / pdf * f * distr.smith_g1(w, m));
        }
    }
    (sum / (N_QUAD * N_QUAD) as f64) as f32
}

impl RoughPlasticTables {
    /// Tabulate for isotropic `distr` and relative IOR `eta` (Mitsuba `roughplastic.cpp`).
    #[must_use]
    pub fn new(distr: &MicrofacetDistribution, eta: f32) -> Self {
        let mu = |i: usize| (i as f32 / (TRANSMITTANCE_RES - 1) as f32).max(1e-6);
        let dir = |mu: f32| Vec3::new((1.0 - mu * mu).max(0.0).sqrt(), 0.0, mu);
        // 2 × 64 directions of 64² quadrature points each, about 0.25 s on one core: the
        // directions in parallel (each value is computed alone, then summed in order, so the
        // tables do not depend on the thread count).
        let albedos: Vec<(f32, f32)> = (0..TRANSMITTANCE_RES)
            .into_par_iter()
            .map(|i| {
                let wi = dir(mu(i));
                (
                    directional_albedo(distr, wi, eta, true),
                    directional_albedo(distr, wi, 1.0 / eta, false),
                )
            })
            .collect();
        let external_transmittance = std::array::from_fn(|i| albedos[i].0);
        let internal_reflectance = 2.0
            * (0..TRANSMITTANCE_RES)
                .map(|i| albedos[i].1 * mu(i))
                .sum::<f32>()
            / TRANSMITTANCE_RES as f32;
        Self {
            external_transmittance,
            internal_reflectance,
        }
    }

    /// T(μ) by linear interpolation (Mitsuba `lerp_gather`).
    #[must_use]
    pub fn transmittance(&self, mu: f32) -> f32 {
        let x = mu.clamp(0.0, 1.0) * (TRANSMITTANCE_RES - 1) as f32;
        let i = (x as usize).min(TRANSMITTANCE_RES - 2);
        let w1 = x - i as f32;
        (1.0 - w1) * self.external_transmittance[i] + w1 * self.external_transmittance[i + 1]
    }
}

/// Rough plastic.
#[derive(Clone, Debug, PartialEq)]
pub struct RoughPlasticBsdf {
    /// Isotropic microfacet distribution of the coating.
    pub distr: MicrofacetDistribution,
    /// Reflectance of the diffuse base.
    pub diffuse_reflectance: SampledSpectrum,
    /// Multiplier of the specular lobe.
    pub specular_reflectance: SampledSpectrum,
    /// Relative IOR η_int/η_ext.
    pub eta: f32,
    /// Precomputed coating tables.
    pub tables: Arc<RoughPlasticTables>,
    /// Mitsuba's `specular_sampling_weight`.
    pub specular_sampling_weight: f32,
    /// Mitsuba `nonlinear`.
    pub nonlinear: bool,
}

impl RoughPlasticBsdf {
    /// BSDF value (specular + diffuse), without |cos θi|.
    #[must_use]
    pub fn f(&self, wo: Vec3, wi: Vec3) -> SampledSpectrum {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return SampledSpectrum::ZERO;
        }
        let m = (wo + wi).normalize();
        let d = self.distr.d(m);
        let fr = fresnel_dielectric(wo.dot(m), self.eta).r;
        let g = self.distr.g(wo, wi, m);
        let spec = self.specular_reflectance * (fr * d * g / (4.0 * wo.z * wi.z));
        let r = self.diffuse_reflectance;
        let r_int = self.tables.internal_reflectance;
        let denom = if self.nonlinear {
            SampledSpectrum::ONE - r * r_int
        } else {
            SampledSpectrum::splat(1.0 - r_int)
        };
        let t = self.tables.transmittance(wo.z) * self.tables.transmittance(wi.z);
        spec + r.safe_div(denom) * (INV_PI / (self.eta * self.eta) * t)
    }

    /// Probability of the specular lobe for `wo`: 1 − T(μo) steered by the sampling weight.
    fn p_specular(&self, wo: Vec3) -> f32 {
        specular_probability(
            1.0 - self.tables.transmittance(wo.z),
            self.specular_sampling_weight,
        )
    }

    /// Solid-angle density of [`Self::sample_f`] (mixture of both lobes).
    #[must_use]
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return 0.0;
        }
        let m = (wo + wi).normalize();
        let i_m = wi.dot(m);
        let p_s = self.p_specular(wo);
        let spec = if i_m > 0.0 {
            self.distr.pdf(wo, m) / (4.0 * i_m)
        } else {
            0.0
        };
        p_s * spec + (1.0 - p_s) * cosine_hemisphere_pdf(wi.z)
    }

    /// Choose the glossy or the diffuse lobe, sample it, and weight by the mixture pdf.
    #[must_use]
    pub fn sample_f(&self, wo: Vec3, uc: f32, u: Vec2) -> Option<BsdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        let (wi, flags) = if uc < self.p_specular(wo) {
            let (m, _) = self.distr.sample(wo, u)?;
            (
                reflect_m(wo, m).try_normalize()?,
                BsdfFlags::GLOSSY_REFLECTION,
            )
        } else {
            (sample_cosine_hemisphere(u), BsdfFlags::DIFFUSE_REFLECTION)
        };
        if wi.z <= 0.0 {
            return None;
        }
        let pdf = self.pdf(wo, wi);
        (pdf > 0.0).then(|| BsdfSample {
            f: self.f(wo, wi),
            wi,
            pdf,
            flags,
            eta: 1.0,
        })
    }
}
