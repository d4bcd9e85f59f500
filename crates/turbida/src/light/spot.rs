//! Mitsuba 3 `spot`: a point light emitting along its local +z, with full intensity inside
//! `beam_width` and a falloff *linear in angle* to zero at `cutoff_angle` (Mitsuba 3
//! `spot.cpp` `falloff_curve`; note: not pbrt's smoothstep).

use super::{LightLiSample, LightSampleContext, check_transform};
use crate::math::{Transform, Vec3};
use crate::spectrum::{SampledWavelengths, Spectrum};

/// Spot light.
#[derive(Clone, Debug)]
pub struct SpotLight {
    /// Light-to-render transform; the light sits at its origin and points along its +z.
    to_world: Transform,
    /// Radiant intensity on the axis (W/sr).
    intensity: Spectrum,
    /// Cutoff half-angle (radians).
    cutoff: f32,
    /// cos(`cutoff`).
    cos_cutoff: f32,
    /// Full-intensity half-angle (radians).
    beam_width: f32,
    /// cos(`beam_width`).
    cos_beam_width: f32,
}

impl SpotLight {
    /// Mitsuba defaults: `cutoff_angle` 20°, `beam_width` ¾·cutoff (both degrees).
    pub const DEFAULT_CUTOFF_ANGLE: f32 = 20.0;

    /// A spot light. `cutoff_angle_deg` in (0, 180]; `beam_width_deg` (default ¾ of the
    /// cutoff) in [0, cutoff].
    pub fn new(
        to_world: Transform,
        intensity: Spectrum,
        cutoff_angle_deg: f32,
        beam_width_deg: Option<f32>,
    ) -> Result<Self, String> {
        check_transform(&to_world, "spot: `to_world`")?;
        if !(cutoff_angle_deg > 0.0 && cutoff_angle_deg <= 180.0) {
            return Err(format!(
                "spot: `cutoff_angle` must be in (0, 180] degrees, got {cutoff_angle_deg}"
            ));
        }
        let beam = beam_width_deg.unwrap_or(0.75 * cutoff_angle_deg);
        if !(0.0..=cutoff_angle_deg).contains(&beam) {
            return Err(format!(
                "spot: `beam_width` must be in [0, cutoff_angle = {cutoff_angle_deg}] degrees, \
                 got {beam}"
            ));
        }
        let (cutoff, beam_width) = (cutoff_angle_deg.to_radians(), beam.to_radians());
        Ok(Self {
            to_world,
            intensity,
            cutoff,
            cos_cutoff: cutoff.cos(),
            beam_width,
            cos_beam_width: beam_width.cos(),
        })
    }

    /// Estimated luminous power for light selection: luminance of the intensity times the
    /// solid angle of the cone, counting the falloff band half (pbrt-v4 `SpotLight::Phi`).
    #[must_use]
    pub fn power(&self) -> f32 {
        let solid_angle = 2.0
            * std::f32::consts::PI
            * ((1.0 - self.cos_beam_width) + 0.5 * (self.cos_beam_width - self.cos_cutoff));
        solid_angle * super::luminance(&self.intensity)
    }

    /// Render-space position, unit axis, cos(cutoff) and on-axis intensity luminance, for
    /// light selection.
    #[must_use]
    pub fn cone(&self) -> (Vec3, Vec3, f32, f32) {
        let axis = self
            .to_world
            .vector(Vec3::Z)
            .try_normalize()
            .unwrap_or(Vec3::Z);
        (
            self.to_world.point(Vec3::ZERO),
            axis,
            self.cos_cutoff,
            super::luminance(&self.intensity),
        )
    }

    /// Falloff factor in [0, 1] for the local unit direction `w_local` (Mitsuba 3 `spot.cpp`).
    #[must_use]
    pub fn falloff(&self, w_local: Vec3) -> f32 {
        let cos_theta = w_local.z;
        if cos_theta <= self.cos_cutoff {
            0.0
        } else if cos_theta >= self.cos_beam_width {
            1.0
        } else {
            // Only reached when beam_width < cutoff, so the division is safe.
            ((self.cutoff - cos_theta.clamp(-1.0, 1.0).acos()) / (self.cutoff - self.beam_width))
                .clamp(0.0, 1.0)
        }
    }

    /// The light's position.
    #[must_use]
    pub fn position(&self) -> Vec3 {
        self.to_world.point(Vec3::ZERO)
    }

    pub(super) fn sample_li(
        &self,
        ctx: &LightSampleContext,
        wl: &SampledWavelengths,
    ) -> Option<LightLiSample> {
        let p_light = self.to_world.point(Vec3::ZERO);
        let d = p_light - ctx.p;
        let r2 = d.length_squared();
        if r2 <= 0.0 {
            return None;
        }
        let wi = d / r2.sqrt();
        let w_local = self.to_world.inverse().vector(-wi).try_normalize()?;
        let f = self.falloff(w_local);
        if f <= 0.0 {
            return None;
        }
        Some(LightLiSample {
            l: self.intensity.sample(wl) * (f / r2),
            wi,
            pdf: 1.0,
            p_light,
            is_delta: true,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::light::test_util::wl;

    /// Tolerance on falloff values.
    const EPS: f32 = 1e-4;

    fn at_angle(l: &SpotLight, deg: f32, dist: f32) -> f32 {
        let t = deg.to_radians();
        let p = Vec3::new(t.sin(), 0.0, t.cos()) * dist;
        let ctx = LightSampleContext { p, n: Vec3::ZERO };
        l.sample_li(&ctx, &wl()).map_or(0.0, |s| s.l[0])
    }

    #[test]
    fn default_falloff_matches_mitsuba() {
        // Mitsuba 3.9.1 scalar_rgb, spot with defaults and intensity 1, receiver at distance 2:
        // sample_direction weights at these angles (degrees).
        const MITSUBA: [(f32, f32); 9] = [
            (0.0, 0.25),
            (10.0, 0.25),
            (14.0, 0.25),
            (16.0, 0.2),
            (17.5, 0.125),
            (19.0, 0.0499997),
            (19.9, 0.00499996),
            (20.0, 0.0),
            (21.0, 0.0),
        ];
        let l = SpotLight::new(
            Transform::IDENTITY,
            Spectrum::Constant(1.0),
            SpotLight::DEFAULT_CUTOFF_ANGLE,
            None,
        )
        .unwrap();
        for (deg, v) in MITSUBA {
            let got = at_angle(&l, deg, 2.0);
            assert!((got - v).abs() < EPS, "{deg}°: {got} vs Mitsuba {v}");
        }
    }

    #[test]
    fn custom_beam_matches_mitsuba() {
        // Mitsuba 3.9.1: cutoff 30°, beam_width 10°, intensity 2, distance 1.
        const MITSUBA: [(f32, f32); 5] = [
            (5.0, 2.0),
            (10.0, 2.0),
            (20.0, 1.0),
            (25.0, 0.5),
            (29.0, 0.1),
        ];
        let l = SpotLight::new(
            Transform::IDENTITY,
            Spectrum::Constant(2.0),
            30.0,
            Some(10.0),
        )
        .unwrap();
        for (deg, v) in MITSUBA {
            let got = at_angle(&l, deg, 1.0);
            assert!((got - v).abs() < EPS, "{deg}°: {got} vs Mitsuba {v}");
        }
    }

    #[test]
    fn to_world_aims_the_spot() {
        let tw = Transform::look_at(Vec3::new(0.0, 3.0, 0.0), Vec3::ZERO, Vec3::Z).unwrap();
        let l = SpotLight::new(tw, Spectrum::Constant(1.0), 20.0, None).unwrap();
        let ctx = LightSampleContext {
            p: Vec3::ZERO,
            n: Vec3::Y,
        };
        let s = l.sample_li(&ctx, &wl()).unwrap();
        assert!((s.l[0] - 1.0 / 9.0).abs() < 1e-6 && (s.wi - Vec3::Y).length() < 1e-6);
        let off = LightSampleContext {
            p: Vec3::new(3.0, 0.0, 0.0),
            n: Vec3::Y,
        };
        assert!(l.sample_li(&off, &wl()).is_none());
    }

    #[test]
    fn rejects_bad_angles() {
        let s = Spectrum::Constant(1.0);
        assert!(SpotLight::new(Transform::IDENTITY, s.clone(), 0.0, None).is_err());
        let e = SpotLight::new(Transform::IDENTITY, s, 20.0, Some(25.0)).unwrap_err();
        assert!(e.contains("beam_width"), "{e}");
    }
}
