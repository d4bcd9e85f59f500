//! `equirectangular` (Turbida; Mitsuba 3 has none): a 360° × 180° camera using the envmap's
//! lat-long layout ([`crate::light::equirect_uv`]), so that at the origin with the identity
//! transform it sees an `envmap` as the map itself. The image centre looks along camera +z.

use super::{CameraBase, CameraRay};
use crate::light::{equirect_direction, equirect_uv};
use crate::math::{Vec2, Vec3};

/// Lat-long panorama camera.
#[derive(Clone, Debug)]
pub struct EquirectangularCamera {
    /// Placement, resolution, clip planes.
    pub base: CameraBase,
}

impl EquirectangularCamera {
    /// A panorama camera.
    #[must_use]
    pub fn new(base: CameraBase) -> Self {
        Self { base }
    }

    pub(super) fn generate_ray(&self, p: Vec2) -> Option<CameraRay> {
        self.base.ray_from_origin(equirect_direction(p))
    }

    /// Film position that sees render-space direction `d`.
    #[must_use]
    pub fn project(&self, d: Vec3) -> Option<Vec2> {
        let l = self
            .base
            .to_world
            .m_inv
            .transform_vector3(d)
            .try_normalize()?;
        Some(equirect_uv(l))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::light::{EnvMap, Light};
    use crate::math::Transform;
    use crate::sampling::Pcg32;
    use crate::spectrum::{RgbKind, SampledWavelengths, Spectrum};

    #[test]
    fn round_trip_pixel_direction_pixel() {
        let tw = Transform::look_at(Vec3::new(1.0, 2.0, 3.0), Vec3::ZERO, Vec3::Y).unwrap();
        let c = EquirectangularCamera::new(CameraBase::new(tw, 64, 32, 0.01, 1e4).unwrap());
        let mut rng = Pcg32::new(13, 0);
        for _ in 0..2000 {
            // Stay off the poles, where u is undefined.
            let p = Vec2::new(rng.uniform(), 0.01 + 0.98 * rng.uniform());
            let back = c.project(c.generate_ray(p).unwrap().ray.d).unwrap();
            let du = (back.x - p.x).abs();
            assert!(
                du.min(1.0 - du) < 1e-4 && (back.y - p.y).abs() < 1e-4,
                "{p} → {back}"
            );
        }
        let centre = c.generate_ray(Vec2::splat(0.5)).unwrap().ray.d;
        assert!((centre + Vec3::new(1.0, 2.0, 3.0).normalize()).length() < 1e-5);
    }

    #[test]
    fn reproduces_an_envmap() {
        // Texel (i, j) of Mitsuba's map sits at u = (i + ½)/W, v = j/(H − 1); the camera
        // ray through that film position must see exactly that texel.
        let (w, h) = (8, 5);
        let rgb: Vec<[f32; 3]> = (0..w * h)
            .map(|k| [(k % w) as f32 * 0.1 + 0.05, (k / w) as f32 * 0.2, 0.3])
            .collect();
        let env = Light::EnvMap(EnvMap::new(w, h, rgb.clone(), 1.0, Transform::IDENTITY).unwrap());
        let c = EquirectangularCamera::new(
            CameraBase::new(Transform::IDENTITY, w as u32, h as u32, 0.01, 1e4).unwrap(),
        );
        let wl = SampledWavelengths::fixed([450.0, 520.0, 600.0, 680.0]);
        for j in 1..h - 1 {
            for i in 0..w {
                let p = Vec2::new((i as f32 + 0.5) / w as f32, j as f32 / (h - 1) as f32);
                let l = env.le(c.generate_ray(p).unwrap().ray.d, &wl);
                let expect = Spectrum::from_rgb(rgb[j * w + i], RgbKind::Illuminant).sample(&wl);
                for k in 0..4 {
                    assert!(
                        (l[k] - expect[k]).abs() < 1e-3 * expect[k].max(1e-3),
                        "texel ({i},{j})"
                    );
                }
            }
        }
    }
}
