//! Mitsuba 3 `point`: an isotropic point light of radiant intensity `intensity`.

use super::{LightLiSample, LightSampleContext};
use crate::math::Vec3;
use crate::spectrum::{SampledWavelengths, Spectrum};

/// Point light at `position` with radiant intensity `intensity` (W/sr).
#[derive(Clone, Debug)]
pub struct PointLight {
    /// Position (render space).
    pub position: Vec3,
    /// Radiant intensity (give RGB as `RgbKind::Illuminant`).
    pub intensity: Spectrum,
}

impl PointLight {
    /// A point light; `position` must be finite.
    pub fn new(position: Vec3, intensity: Spectrum) -> Result<Self, String> {
        if !position.is_finite() {
            return Err(format!("point: `position` must be finite, got {position}"));
        }
        Ok(Self {
            position,
            intensity,
        })
    }

    /// Delta sample: I / r² towards the light (pbrt-v4 `PointLight::SampleLi`).
    pub(super) fn sample_li(
        &self,
        ctx: &LightSampleContext,
        wl: &SampledWavelengths,
    ) -> Option<LightLiSample> {
        let d = self.position - ctx.p;
        let r2 = d.length_squared();
        if r2 <= 0.0 {
            return None;
        }
        Some(LightLiSample {
            l: self.intensity.sample(wl) / r2,
            wi: d / r2.sqrt(),
            pdf: 1.0,
            p_light: self.position,
            is_delta: true,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::light::test_util::wl;

    #[test]
    fn inverse_square_law() {
        // Mitsuba 3.9.1, scalar_rgb: point at (1,2,3), intensity (1,2,3), seen from (1,2,5):
        // sample_direction → weight (0.25, 0.5, 0.75), d = (0,0,−1)·(−1) towards the light.
        let l = PointLight::new(Vec3::new(1.0, 2.0, 3.0), Spectrum::Constant(2.0)).unwrap();
        let ctx = LightSampleContext {
            p: Vec3::new(1.0, 2.0, 5.0),
            n: Vec3::ZERO,
        };
        let s = l.sample_li(&ctx, &wl()).unwrap();
        assert!((s.l[0] - 0.5).abs() < 1e-6 && s.is_delta && s.pdf == 1.0);
        assert!((s.wi - Vec3::new(0.0, 0.0, -1.0)).length() < 1e-6);
        assert!(PointLight::new(Vec3::NAN, Spectrum::Constant(1.0)).is_err());
    }
}
