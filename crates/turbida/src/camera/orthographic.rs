//! Mitsuba 3 `orthographic`: parallel rays along local +z from the camera-space rectangle
//! x ∈ [−1, 1], y ∈ [−1/aspect, 1/aspect] (before `to_world`, which usually scales it).

use super::{CameraBase, CameraRay};
use crate::math::{Ray, Vec2, Vec3};

/// Orthographic camera.
#[derive(Clone, Debug)]
pub struct OrthographicCamera {
    /// Placement, resolution, clip planes.
    pub base: CameraBase,
}

impl OrthographicCamera {
    /// An orthographic camera.
    #[must_use]
    pub fn new(base: CameraBase) -> Self {
        Self { base }
    }

    pub(super) fn generate_ray(&self, p: Vec2) -> Option<CameraRay> {
        let tw = &self.base.to_world;
        let o_local = Vec3::new(1.0 - 2.0 * p.x, (1.0 - 2.0 * p.y) / self.base.aspect(), 0.0);
        let d = tw.vector(Vec3::Z).try_normalize()?;
        // Mitsuba starts the ray at to_world(x, y, near_clip) and gives it a length of
        // far_clip − near_clip in render units.
        let t_min = tw.vector(Vec3::new(0.0, 0.0, self.base.near_clip)).length();
        Some(CameraRay {
            ray: Ray::new(tw.point(o_local), d),
            weight: 1.0,
            t_min,
            t_max: t_min + (self.base.far_clip - self.base.near_clip),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Transform;

    #[test]
    fn corners_match_mitsuba() {
        // Mitsuba 3.9.1 scalar_rgb, orthographic, 64×32, defaults, to_world = look_at((0,0.5,4),
        // (0,−0.5,0), +y): sample_ray(position) → ray.o (on the near plane); ray.d is
        // (0, −0.242536, −0.970143) everywhere, maxt 9999.99.
        const MITSUBA: [([f32; 2], [f32; 3]); 5] = [
            ([0.5, 0.5], [0.0, 0.497575, 3.9903]),
            ([0.0, 0.0], [-1.0, 0.982646, 3.86903]),
            ([1.0, 0.0], [1.0, 0.982646, 3.86903]),
            ([0.0, 1.0], [-1.0, 0.0125035, 4.11157]),
            ([0.25, 0.75], [-0.5, 0.255039, 4.05093]),
        ];
        let tw = Transform::look_at(Vec3::new(0.0, 0.5, 4.0), Vec3::new(0.0, -0.5, 0.0), Vec3::Y)
            .unwrap();
        let c = OrthographicCamera::new(CameraBase::new(tw, 64, 32, 0.01, 1e4).unwrap());
        for (p, o) in MITSUBA {
            let r = c.generate_ray(Vec2::from(p)).unwrap();
            assert!(
                (r.ray.at(r.t_min) - Vec3::from(o)).length() < 1e-4,
                "{p:?}: {}",
                r.ray.at(r.t_min)
            );
            assert!((r.ray.d - Vec3::new(0.0, -0.242_536, -0.970_143)).length() < 1e-5);
            assert!((r.t_max - r.t_min - 9999.99).abs() < 1e-2);
        }
    }

    #[test]
    fn tall_image_matches_mitsuba() {
        // Mitsuba 3.9.1: 32×64, near_clip 0.5, identity: (0,0) → o (1, 2, 0.5),
        // (1,1) → o (−1, −2, 0.5), maxt 9999.5.
        let c = OrthographicCamera::new(
            CameraBase::new(Transform::IDENTITY, 32, 64, 0.5, 1e4).unwrap(),
        );
        let r = c.generate_ray(Vec2::ZERO).unwrap();
        assert!((r.ray.at(r.t_min) - Vec3::new(1.0, 2.0, 0.5)).length() < 1e-5);
        let r = c.generate_ray(Vec2::ONE).unwrap();
        assert!((r.ray.at(r.t_min) - Vec3::new(-1.0, -2.0, 0.5)).length() < 1e-5);
        assert!((r.t_max - r.t_min - 9999.5).abs() < 1e-2);
    }
}
