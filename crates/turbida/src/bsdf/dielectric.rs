//! Mitsuba `dielectric`: a smooth interface between two dielectrics, exact Fresnel, lobe
//! chosen with probability R (reflection) or T = 1 − R (refraction).

use super::fresnel::{fresnel_dielectric, reflect_z, refract_m};
use super::{BsdfFlags, BsdfSample, TransportMode};
use crate::math::Vec3;
use crate::spectrum::SampledSpectrum;

/// Smooth dielectric interface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DielectricBsdf {
    /// Relative IOR η_int/η_ext.
    pub eta: f32,
    /// Multiplier of the reflected part.
    pub specular_reflectance: SampledSpectrum,
    /// Multiplier of the transmitted part.
    pub specular_transmittance: SampledSpectrum,
}

impl DielectricBsdf {
    /// Choose reflection with probability R; both sides of the surface are handled.
    #[must_use]
    pub fn sample_f(&self, wo: Vec3, uc: f32, mode: TransportMode) -> Option<BsdfSample> {
        if wo.z == 0.0 {
            return None;
        }
        let fr = fresnel_dielectric(wo.z, self.eta);
        if uc <= fr.r {
            let wi = reflect_z(wo);
            let f = self.specular_reflectance * (fr.r / wi.z.abs());
            return Some(BsdfSample {
                f,
                wi,
                pdf: fr.r,
                flags: BsdfFlags::SPECULAR_REFLECTION,
                eta: 1.0,
            });
        }
        let t = 1.0 - fr.r;
        let wi = refract_m(wo, Vec3::Z, fr.cos_theta_t, fr.eta_ti);
        // Radiance is compressed into the smaller solid angle on the denser side (Veach 1997,
        // eq. 5.12); importance is not.
        let scale = if mode == TransportMode::Radiance {
            fr.eta_ti * fr.eta_ti
        } else {
            1.0
        };
        let f = self.specular_transmittance * (t * scale / wi.z.abs());
        Some(BsdfSample {
            f,
            wi,
            pdf: t,
            flags: BsdfFlags::SPECULAR_TRANSMISSION,
            eta: fr.eta_it,
        })
    }
}
