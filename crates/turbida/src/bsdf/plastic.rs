//! Mitsuba `plastic`: a diffuse base under a smooth dielectric coating. Specular reflection
//! by exact Fresnel; the base's light is refracted out, with the infinite series of internal
//! reflections summed through the hemispherical internal reflectance F_dr (Weidlich & Wilkie
//! 2007; Mitsuba `plastic.cpp`).

use super::fresnel::{fresnel_dielectric, reflect_z};
use super::{BsdfFlags, BsdfSample};
use crate::math::{INV_PI, Vec2, Vec3};
use crate::sampling::{cosine_hemisphere_pdf, sample_cosine_hemisphere};
use crate::spectrum::SampledSpectrum;

/// Smooth plastic.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlasticBsdf {
    /// Reflectance of the diffuse base.
    pub diffuse_reflectance: SampledSpectrum,
    /// Multiplier of the specular coating reflection.
    pub specular_reflectance: SampledSpectrum,
    /// Relative IOR η_int/η_ext of the coating.
    pub eta: f32,
    /// Internal diffuse Fresnel reflectance F_dr(1/η) of the coating.
    pub fdr_int: f32,
    /// Mitsuba's `specular_sampling_weight` = mean(specular)/(mean(diffuse) + mean(specular)).
    pub specular_sampling_weight: f32,
    /// Mitsuba `nonlinear`: account for colour shifts of internal scattering (F_dr·R).
    pub nonlinear: bool,
}

/// Probability of sampling the specular lobe given the coating's reflectance `f_o` toward
/// `wo` (Mitsuba's steering of samples by Fresnel and the sampling weight).
pub(super) fn specular_probability(f_o: f32, specular_sampling_weight: f32) -> f32 {
    let p_s = f_o * specular_sampling_weight;
    let p_d = (1.0 - f_o) * (1.0 - specular_sampling_weight);
    if p_s + p_d > 0.0 {
        p_s / (p_s + p_d)
    } else {
        0.0
    }
}

impl PlasticBsdf {
    /// The diffuse part's albedo term R/(1 − F_dr·[R]) (Mitsuba `plastic.cpp`).
    fn diffuse_term(&self) -> SampledSpectrum {
        let d = self.diffuse_reflectance;
        let denom = if self.nonlinear {
            SampledSpectrum::ONE - d * self.fdr_int
        } else {
            SampledSpectrum::splat(1.0 - self.fdr_int)
        };
        d.safe_div(denom)
    }

    /// Diffuse part of the value (the specular part is a delta), without |cos θi|.
    #[must_use]
    pub fn f(&self, wo: Vec3, wi: Vec3) -> SampledSpectrum {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return SampledSpectrum::ZERO;
        }
        let f_o = fresnel_dielectric(wo.z, self.eta).r;
        let f_i = fresnel_dielectric(wi.z, self.eta).r;
        self.diffuse_term() * (INV_PI / (self.eta * self.eta) * (1.0 - f_o) * (1.0 - f_i))
    }

    /// Density of the diffuse part of [`Self::sample_f`].
    #[must_use]
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return 0.0;
        }
        let f_o = fresnel_dielectric(wo.z, self.eta).r;
        let p_d = 1.0 - specular_probability(f_o, self.specular_sampling_weight);
        p_d * cosine_hemisphere_pdf(wi.z)
    }

    /// Choose the specular lobe or the diffuse one, then sample it.
    #[must_use]
    pub fn sample_f(&self, wo: Vec3, uc: f32, u: Vec2) -> Option<BsdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        let f_o = fresnel_dielectric(wo.z, self.eta).r;
        let p_s = specular_probability(f_o, self.specular_sampling_weight);
        if uc < p_s {
            let wi = reflect_z(wo);
            return Some(BsdfSample {
                f: self.specular_reflectance * (f_o / wi.z),
                wi,
                pdf: p_s,
                flags: BsdfFlags::SPECULAR_REFLECTION,
                eta: 1.0,
            });
        }
        let wi = sample_cosine_hemisphere(u);
        let pdf = (1.0 - p_s) * cosine_hemisphere_pdf(wi.z);
        (pdf > 0.0).then(|| BsdfSample {
            f: self.f(wo, wi),
            wi,
            pdf,
            flags: BsdfFlags::DIFFUSE_REFLECTION,
            eta: 1.0,
        })
    }
}
