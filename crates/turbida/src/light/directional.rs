//! Mitsuba 3 `directional`: light arriving from one direction with irradiance `irradiance`
//! on a surface facing it. Turbida extension: `angle` > 0 gives the source an angular radius
//! (a sun disk) of uniform radiance irradiance / solid angle, sampled as a uniform cone.

use super::{LightLiSample, LightSampleContext};
use crate::math::{Frame, Vec2, Vec3};
use crate::sampling::{sample_uniform_cone, uniform_cone_pdf};
use crate::spectrum::{SampledSpectrum, SampledWavelengths, Spectrum};

/// Directional (distant) light.
#[derive(Clone, Debug)]
pub struct DirectionalLight {
    /// Unit direction *towards* the light (minus Mitsuba's `direction`, which is the
    /// direction of propagation).
    w_light: Vec3,
    /// Frame around `w_light` for cone sampling.
    frame: Frame,
    /// Irradiance (W/m²) on a surface facing the light.
    irradiance: Spectrum,
    /// cos of the angular radius (1 for a delta light).
    cos_max: f32,
    /// Radius of the scene's bounding sphere, set by `Light::preprocess`.
    pub(super) scene_radius: f32,
}

impl DirectionalLight {
    /// A light propagating along `direction` (Mitsuba's parameter), with `angle_deg` the
    /// angular radius in degrees, in [0, 90) (0 = delta, Mitsuba's only option).
    pub fn new(direction: Vec3, irradiance: Spectrum, angle_deg: f32) -> Result<Self, String> {
        let w_light = (-direction).try_normalize().ok_or_else(|| {
            format!("directional: `direction` must be non-zero and finite, got {direction}")
        })?;
        if !(0.0..90.0).contains(&angle_deg) {
            return Err(format!(
                "directional: `angle` must be in [0, 90) degrees, got {angle_deg}"
            ));
        }
        Ok(Self {
            w_light,
            frame: Frame::from_z(w_light),
            irradiance,
            cos_max: angle_deg.to_radians().cos(),
            scene_radius: 1.0,
        })
    }

    /// Luminance of the irradiance, for light selection.
    #[must_use]
    pub fn irradiance_luminance(&self) -> f32 {
        super::luminance(&self.irradiance)
    }

    /// Whether the light is a delta direction (`angle` = 0).
    #[must_use]
    pub fn is_delta(&self) -> bool {
        self.cos_max >= 1.0
    }

    /// Radiance inside the disk: irradiance / solid angle, so that ∫ L cosθ dω ≈ E for a
    /// small disk facing the surface.
    fn radiance(&self, wl: &SampledWavelengths) -> SampledSpectrum {
        self.irradiance.sample(wl) * uniform_cone_pdf(self.cos_max)
    }

    pub(super) fn sample_li(
        &self,
        ctx: &LightSampleContext,
        u: Vec2,
        wl: &SampledWavelengths,
    ) -> LightLiSample {
        let (wi, l, pdf) = if self.is_delta() {
            (self.w_light, self.irradiance.sample(wl), 1.0)
        } else {
            let wi = self
                .frame
                .to_world(sample_uniform_cone(u, self.cos_max))
                .normalize();
            (wi, self.radiance(wl), uniform_cone_pdf(self.cos_max))
        };
        // Mitsuba `directional.cpp`: ds.p = it.p + d · 2 · bsphere.radius.
        let p_light = ctx.p + wi * (2.0 * self.scene_radius);
        LightLiSample {
            l,
            wi,
            pdf,
            p_light,
            is_delta: self.is_delta(),
        }
    }

    pub(super) fn pdf_li(&self, wi: Vec3) -> f32 {
        if self.is_delta() || wi.dot(self.w_light) < self.cos_max {
            0.0
        } else {
            uniform_cone_pdf(self.cos_max)
        }
    }

    pub(super) fn le(&self, ray_d: Vec3, wl: &SampledWavelengths) -> SampledSpectrum {
        if self.is_delta() || ray_d.dot(self.w_light) < self.cos_max {
            SampledSpectrum::ZERO
        } else {
            self.radiance(wl)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::light::Light;
    use crate::light::test_util::wl;
    use crate::math::Bounds3;
    use crate::sampling::chi2::{Chi2Test, SphericalDomain};

    /// χ² histogram resolution (cos θ × φ), odd as Mitsuba's.
    const RES: (usize, usize) = (21, 41);
    /// Samples per χ² test.
    const N_SAMPLES: usize = 200_000;
    /// Significance level.
    const ALPHA: f64 = 0.01;
    /// Fixed seed.
    const SEED: u64 = 99;

    #[test]
    fn delta_sample_matches_mitsuba() {
        // Mitsuba 3.9.1: directional, direction (0,−1,0), irradiance 1, empty scene
        // (bsphere radius 1), it.p = 0: weight 1, d = (0,1,0), p = (0,2,0), pdf 1.
        let mut l = Light::Directional(
            DirectionalLight::new(Vec3::new(0.0, -1.0, 0.0), Spectrum::Constant(1.0), 0.0).unwrap(),
        );
        l.preprocess(&Bounds3::new(
            Vec3::splat(-1.0 / 3f32.sqrt()),
            Vec3::splat(1.0 / 3f32.sqrt()),
        ));
        let ctx = LightSampleContext {
            p: Vec3::ZERO,
            n: Vec3::Y,
        };
        let s = l.sample_li(&ctx, Vec2::splat(0.5), 0.5, &wl()).unwrap();
        assert!((s.wi - Vec3::Y).length() < 1e-6 && (s.p_light - 2.0 * Vec3::Y).length() < 1e-5);
        assert!(s.is_delta && s.pdf == 1.0 && (s.l[0] - 1.0).abs() < 1e-6);
        assert!(
            l.is_delta()
                && l.le(-Vec3::Y, &wl()).is_zero()
                && l.pdf_li(&ctx, Vec3::Y, Vec3::ZERO, Vec3::ZERO, 0) == 0.0
        );
    }

    #[test]
    fn chi2_sun_disk() {
        // Cone edge on a cos θ bin edge so the expected counts are integrated exactly.
        let cos_max = 1.0 - 2.0 * 2.0 / RES.0 as f32;
        let l = DirectionalLight::new(
            -Vec3::Z,
            Spectrum::Constant(3.0),
            cos_max.acos().to_degrees(),
        )
        .unwrap();
        let ctx = LightSampleContext {
            p: Vec3::ZERO,
            n: Vec3::ZERO,
        };
        let t = Chi2Test::new(SphericalDomain, RES, N_SAMPLES, SEED);
        let r = t.run(|u| Some(l.sample_li(&ctx, u, &wl()).wi), |w| l.pdf_li(w));
        r.assert_pass(ALPHA, "directional sun disk");
        assert!(
            (r.pdf_integral - 1.0).abs() < 1e-2,
            "∫pdf = {}",
            r.pdf_integral
        );
    }

    #[test]
    fn sun_disk_radiance_integrates_to_irradiance() {
        // ∫_cone L cosθ dω = E (1 + cos_max)/2; value == le, pdf == pdf_li.
        let l = DirectionalLight::new(-Vec3::Z, Spectrum::Constant(3.0), 10.0).unwrap();
        let ctx = LightSampleContext {
            p: Vec3::ZERO,
            n: Vec3::Z,
        };
        let s = l.sample_li(&ctx, Vec2::new(0.3, 0.8), &wl());
        assert!(!s.is_delta && (s.pdf - l.pdf_li(s.wi)).abs() < 1e-3 * s.pdf);
        assert_eq!(s.l, l.le(s.wi, &wl()));
        let cos_max = 10f32.to_radians().cos();
        let e = s.l[0] / s.pdf * (1.0 + cos_max) / 2.0;
        assert!((e - 3.0 * (1.0 + cos_max) / 2.0).abs() < 1e-4);
        assert!(DirectionalLight::new(Vec3::ZERO, Spectrum::Constant(1.0), 0.0).is_err());
        assert!(
            DirectionalLight::new(Vec3::Z, Spectrum::Constant(1.0), 95.0)
                .unwrap_err()
                .contains("angle")
        );
    }
}
