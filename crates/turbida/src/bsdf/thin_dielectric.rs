//! Mitsuba `thindielectric`: a thin slab with two parallel smooth interfaces, all internal
//! bounces summed: R' = R + T²R/(1 − R²), T' = 1 − R', and transmission leaves undeflected.

use super::fresnel::{fresnel_dielectric, reflect_z};
use super::{BsdfFlags, BsdfSample};
use crate::math::Vec3;
use crate::spectrum::SampledSpectrum;

/// Thin dielectric sheet.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThinDielectricBsdf {
    /// Relative IOR η_int/η_ext.
    pub eta: f32,
    /// Multiplier of the reflected part.
    pub specular_reflectance: SampledSpectrum,
    /// Multiplier of the transmitted part.
    pub specular_transmittance: SampledSpectrum,
}

impl ThinDielectricBsdf {
    /// Reflectance R' of the slab for incidence cosine `cos_theta` (geometric series of the
    /// inter-reflections, Mitsuba `thindielectric.cpp`).
    #[must_use]
    pub fn reflectance(&self, cos_theta: f32) -> f32 {
        let r = fresnel_dielectric(cos_theta.abs(), self.eta).r;
        let t = 1.0 - r;
        if r < 1.0 {
            r + t * t * r / (1.0 - r * r)
        } else {
            r
        }
    }

    /// Choose reflection with probability R', else pass straight through.
    #[must_use]
    pub fn sample_f(&self, wo: Vec3, uc: f32) -> Option<BsdfSample> {
        if wo.z == 0.0 {
            return None;
        }
        let r = self.reflectance(wo.z);
        let t = 1.0 - r;
        let cos = wo.z.abs();
        if uc <= r {
            Some(BsdfSample {
                f: self.specular_reflectance * (r / cos),
                wi: reflect_z(wo),
                pdf: r,
                flags: BsdfFlags::SPECULAR_REFLECTION,
                eta: 1.0,
            })
        } else {
            // Mitsuba flags this lobe `Null`: the direction is unchanged and there is no
            // net refraction, so no 1/η² radiance scaling either.
            Some(BsdfSample {
                f: self.specular_transmittance * (t / cos),
                wi: -wo,
                pdf: t,
                flags: BsdfFlags::SPECULAR_TRANSMISSION | BsdfFlags::NULL,
                eta: 1.0,
            })
        }
    }

    /// Straight-through transmittance T' (Mitsuba `eval_null_transmission`).
    #[must_use]
    pub fn null_transmission(&self, wo: Vec3) -> SampledSpectrum {
        self.specular_transmittance * (1.0 - self.reflectance(wo.z))
    }
}
