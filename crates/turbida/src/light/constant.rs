//! Mitsuba 3 `constant`: the same radiance from every direction, sampled uniformly over
//! the sphere.

use super::{LightLiSample, LightSampleContext};
use crate::math::Vec2;
use crate::sampling::{sample_uniform_sphere, uniform_sphere_pdf};
use crate::spectrum::{SampledSpectrum, SampledWavelengths, Spectrum};

/// Constant environment light.
#[derive(Clone, Debug)]
pub struct ConstantLight {
    /// Radiance (give RGB as `RgbKind::Illuminant`).
    pub radiance: Spectrum,
    /// Radius of the scene's bounding sphere, set by `Light::preprocess`.
    pub(super) scene_radius: f32,
}

impl ConstantLight {
    /// A constant environment of `radiance`.
    #[must_use]
    pub fn new(radiance: Spectrum) -> Self {
        Self {
            radiance,
            scene_radius: 1.0,
        }
    }

    pub(super) fn sample_li(
        &self,
        ctx: &LightSampleContext,
        u: Vec2,
        wl: &SampledWavelengths,
    ) -> LightLiSample {
        let wi = sample_uniform_sphere(u);
        LightLiSample {
            l: self.le(wl),
            wi,
            pdf: uniform_sphere_pdf(),
            p_light: ctx.p + wi * (2.0 * self.scene_radius),
            is_delta: false,
        }
    }

    pub(super) fn le(&self, wl: &SampledWavelengths) -> SampledSpectrum {
        self.radiance.sample(wl)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::light::Light;
    use crate::light::test_util::wl;
    use crate::math::{Bounds3, INV_4PI, Vec3};
    use crate::sampling::chi2::{Chi2Test, SphericalDomain};

    #[test]
    fn uniform_and_constant() {
        // Mitsuba 3.9.1: constant with radiance 0.5 evaluates to 0.5 in every direction.
        let mut l = Light::Constant(ConstantLight::new(Spectrum::Constant(0.5)));
        l.preprocess(&Bounds3::new(Vec3::ZERO, Vec3::new(2.0, 0.0, 0.0)));
        let ctx = LightSampleContext {
            p: Vec3::X,
            n: Vec3::ZERO,
        };
        let s = l.sample_li(&ctx, Vec2::new(0.2, 0.9), 0.0, &wl()).unwrap();
        assert_eq!(s.l, l.le(s.wi, &wl()));
        assert_eq!(s.l, SampledSpectrum::splat(0.5));
        assert!((s.pdf - INV_4PI).abs() < 1e-7 && !s.is_delta && l.is_infinite());
        assert!(((s.p_light - ctx.p).length() - 2.0).abs() < 1e-5);
        let t = Chi2Test::new(SphericalDomain, (11, 21), 50_000, 3);
        let r = t.run(
            |u| l.sample_li(&ctx, u, 0.0, &wl()).map(|s| s.wi),
            |w| l.pdf_li(&ctx, w, Vec3::ZERO, Vec3::ZERO, 0),
        );
        r.assert_pass(0.01, "constant light");
    }
}
