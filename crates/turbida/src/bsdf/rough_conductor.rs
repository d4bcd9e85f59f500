//! Mitsuba `roughconductor`: Cook–Torrance microfacet reflection with complex Fresnel
//! (Walter et al. 2007, eq. 20), one-sided.

use super::fresnel::{fresnel_conductor_spectrum, reflect_m};
use super::microfacet::MicrofacetDistribution;
use super::{BsdfFlags, BsdfSample};
use crate::math::{Vec2, Vec3};
use crate::spectrum::SampledSpectrum;

/// Rough conductor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoughConductorBsdf {
    /// Microfacet distribution.
    pub distr: MicrofacetDistribution,
    /// Real part of the relative IOR.
    pub eta: SampledSpectrum,
    /// Imaginary part.
    pub k: SampledSpectrum,
    /// Multiplier of the reflectance.
    pub specular_reflectance: SampledSpectrum,
}

impl RoughConductorBsdf {
    /// BSDF value F·D·G/(4 cos θo cos θi), without |cos θi|.
    #[must_use]
    pub fn f(&self, wo: Vec3, wi: Vec3) -> SampledSpectrum {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return SampledSpectrum::ZERO;
        }
        let m = (wo + wi).normalize();
        let d = self.distr.d(m);
        if d == 0.0 {
            return SampledSpectrum::ZERO;
        }
        let g = self.distr.g(wo, wi, m);
        let fr = fresnel_conductor_spectrum(wo.dot(m), self.eta, self.k);
        fr * self.specular_reflectance * (d * g / (4.0 * wo.z * wi.z))
    }

    /// Solid-angle density of [`Self::sample_f`].
    #[must_use]
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return 0.0;
        }
        let m = (wo + wi).normalize();
        let i_m = wi.dot(m);
        if i_m <= 0.0 || wo.dot(m) <= 0.0 {
            return 0.0;
        }
        self.distr.pdf(wo, m) / (4.0 * i_m)
    }

    /// Sample a microfacet normal and reflect `wo` about it.
    #[must_use]
    pub fn sample_f(&self, wo: Vec3, u: Vec2) -> Option<BsdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        let (m, _) = self.distr.sample(wo, u)?;
        let wi = reflect_m(wo, m).try_normalize()?;
        if wi.z <= 0.0 {
            return None;
        }
        let pdf = self.pdf(wo, wi);
        (pdf > 0.0).then(|| BsdfSample {
            f: self.f(wo, wi),
            wi,
            pdf,
            flags: BsdfFlags::GLOSSY_REFLECTION,
            eta: 1.0,
        })
    }
}
