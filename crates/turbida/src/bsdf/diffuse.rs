//! Mitsuba `diffuse`: an ideal Lambertian reflector, one-sided (black from below, as
//! Mitsuba: wrap it in `twosided` for a two-sided surface).

use super::{BsdfFlags, BsdfSample};
use crate::math::{INV_PI, Vec2, Vec3};
use crate::sampling::{cosine_hemisphere_pdf, sample_cosine_hemisphere};
use crate::spectrum::SampledSpectrum;

/// Lambertian BSDF f = R/π on the upper hemisphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiffuseBsdf {
    /// Reflectance R at the path's wavelengths.
    pub reflectance: SampledSpectrum,
}

impl DiffuseBsdf {
    /// BSDF value (0 unless both directions are above the surface).
    #[must_use]
    pub fn f(&self, wo: Vec3, wi: Vec3) -> SampledSpectrum {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return SampledSpectrum::ZERO;
        }
        self.reflectance * INV_PI
    }

    /// Cosine-weighted hemisphere sample.
    #[must_use]
    pub fn sample_f(&self, wo: Vec3, u: Vec2) -> Option<BsdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        let wi = sample_cosine_hemisphere(u);
        let pdf = cosine_hemisphere_pdf(wi.z);
        (pdf > 0.0).then(|| BsdfSample {
            f: self.reflectance * INV_PI,
            wi,
            pdf,
            flags: BsdfFlags::DIFFUSE_REFLECTION,
            eta: 1.0,
        })
    }

    /// Density of [`Self::sample_f`].
    #[must_use]
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            0.0
        } else {
            cosine_hemisphere_pdf(wi.z)
        }
    }
}
