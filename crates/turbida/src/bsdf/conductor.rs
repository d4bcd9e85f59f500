//! Mitsuba `conductor`: a smooth metal, complex Fresnel reflection (perfect mirror with the
//! default material "none", η = 0, k = 1).

use super::fresnel::{fresnel_conductor_spectrum, reflect_z};
use super::{BsdfFlags, BsdfSample};
use crate::math::Vec3;
use crate::spectrum::SampledSpectrum;

/// Smooth conductor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConductorBsdf {
    /// Real part of the relative IOR.
    pub eta: SampledSpectrum,
    /// Imaginary part (absorption coefficient).
    pub k: SampledSpectrum,
    /// Multiplier of the reflectance (Mitsuba `specular_reflectance`).
    pub specular_reflectance: SampledSpectrum,
}

impl ConductorBsdf {
    /// Delta reflection about z; one-sided as Mitsuba.
    #[must_use]
    pub fn sample_f(&self, wo: Vec3) -> Option<BsdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        let r = fresnel_conductor_spectrum(wo.z, self.eta, self.k) * self.specular_reflectance;
        Some(BsdfSample {
            f: r / wo.z,
            wi: reflect_z(wo),
            pdf: 1.0,
            flags: BsdfFlags::SPECULAR_REFLECTION,
            eta: 1.0,
        })
    }
}
