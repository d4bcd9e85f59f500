//! `fisheye` (Turbida; Mitsuba 3 has none): equidistant projection, r ∝ θ, with the image
//! circle inscribed in the smaller image extent and `fov` (default 180°) across its diameter.

use super::{CameraBase, CameraRay};
use crate::math::{Vec2, Vec3};

/// Equidistant fisheye camera.
#[derive(Clone, Debug)]
pub struct FisheyeCamera {
    /// Placement, resolution, clip planes.
    pub base: CameraBase,
    /// Half the field of view (radians): θ at the rim of the image circle.
    half_fov: f32,
}

impl FisheyeCamera {
    /// Default field of view (degrees).
    pub const DEFAULT_FOV: f32 = 180.0;

    /// A fisheye with `fov_deg` ∈ (0, 360] across the image circle.
    pub fn new(base: CameraBase, fov_deg: f32) -> Result<Self, String> {
        if !(fov_deg > 0.0 && fov_deg <= 360.0) {
            return Err(format!(
                "fisheye: `fov` must be in (0, 360] degrees, got {fov_deg}"
            ));
        }
        Ok(Self {
            base,
            half_fov: 0.5 * fov_deg.to_radians(),
        })
    }

    /// Film → image-circle coordinates: unit radius on the smaller extent, +x left, +y up.
    fn scale(&self) -> Vec2 {
        let (w, h) = (self.base.width as f32, self.base.height as f32);
        Vec2::new(w, h) / w.min(h)
    }

    pub(super) fn generate_ray(&self, p: Vec2) -> Option<CameraRay> {
        let q = (Vec2::ONE - 2.0 * p) * self.scale();
        let r = q.length();
        if r > 1.0 {
            return None;
        }
        let theta = r * self.half_fov;
        let phi = q.y.atan2(q.x);
        let (s, c) = theta.sin_cos();
        self.base
            .ray_from_origin(Vec3::new(s * phi.cos(), s * phi.sin(), c))
    }

    /// Film position that sees render-space direction `d`, or `None` outside the fov.
    #[must_use]
    pub fn project(&self, d: Vec3) -> Option<Vec2> {
        let l = self
            .base
            .to_world
            .m_inv
            .transform_vector3(d)
            .try_normalize()?;
        let theta = l.z.clamp(-1.0, 1.0).acos();
        if theta > self.half_fov {
            return None;
        }
        let r = theta / self.half_fov;
        let phi = l.y.atan2(l.x);
        let q = Vec2::new(r * phi.cos(), r * phi.sin()) / self.scale();
        Some((Vec2::ONE - q) * 0.5)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Transform;
    use crate::sampling::Pcg32;

    fn cam(w: u32, h: u32, fov: f32) -> FisheyeCamera {
        let tw = Transform::look_at(Vec3::new(1.0, 2.0, 3.0), Vec3::ZERO, Vec3::Y).unwrap();
        FisheyeCamera::new(CameraBase::new(tw, w, h, 0.01, 1e4).unwrap(), fov).unwrap()
    }

    #[test]
    fn round_trip_pixel_direction_pixel() {
        let c = cam(48, 32, FisheyeCamera::DEFAULT_FOV);
        let mut rng = Pcg32::new(11, 0);
        let mut n = 0;
        for _ in 0..2000 {
            let p = rng.uniform2();
            let Some(r) = c.generate_ray(p) else { continue };
            n += 1;
            let back = c.project(r.ray.d).unwrap();
            assert!((back - p).length() < 1e-4, "{p} → {back}");
        }
        // The unit image circle covers π/(3·2) ≈ 52 % of the 3:2 film ([−1.5,1.5]×[−1,1]).
        assert!(
            (n as f32 / 2000.0 - std::f32::consts::PI / 6.0).abs() < 0.05,
            "{n}"
        );
    }

    #[test]
    fn centre_rim_and_outside() {
        let c = cam(32, 32, 180.0);
        let fwd = (Vec3::ZERO - Vec3::new(1.0, 2.0, 3.0)).normalize();
        let centre = c.generate_ray(Vec2::splat(0.5)).unwrap();
        assert!((centre.ray.d - fwd).length() < 1e-6);
        // Left edge midpoint: θ = 90°, towards camera +x (image left).
        let rim = c.generate_ray(Vec2::new(0.0, 0.5)).unwrap();
        assert!(rim.ray.d.dot(fwd).abs() < 1e-5);
        assert!((rim.ray.d - c.base.to_world.vector(Vec3::X).normalize()).length() < 1e-5);
        assert!(
            c.generate_ray(Vec2::ZERO).is_none(),
            "corner lies outside the image circle"
        );
        assert!(c.project(-fwd).is_none());
        assert!(FisheyeCamera::new(c.base, 0.0).unwrap_err().contains("fov"));
    }
}
