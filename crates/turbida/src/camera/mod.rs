//! Cameras (Mitsuba 3 sensors): `perspective`, `orthographic`, and two Turbida additions,
//! `fisheye` (equidistant) and `equirectangular` (360° × 180°, the envmap's lat-long layout).
//!
//! Camera space is Mitsuba's: the camera looks along local +z, +y is up and +x is *left* in
//! the image; `p_film` ∈ \[0,1\]² with (0,0) the top-left corner of the image.

mod equirectangular;
mod fisheye;
mod orthographic;
mod perspective;

pub use equirectangular::EquirectangularCamera;
pub use fisheye::FisheyeCamera;
pub use orthographic::OrthographicCamera;
pub use perspective::{FovAxis, PerspectiveCamera, fov_from_focal_length, x_fov_from_axis};

use crate::math::{Mat3, Ray, Transform, Vec2};

/// A camera ray and its clip range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraRay {
    /// Ray in render space, unit direction, origin at the camera's centre of projection
    /// (on the image plane for orthographic cameras).
    pub ray: Ray,
    /// Importance weight (1 for all current cameras).
    pub weight: f32,
    /// Near clip: parameter along the ray where it starts.
    pub t_min: f32,
    /// Far clip: parameter along the ray where it ends.
    pub t_max: f32,
}

/// What every camera shares: placement, resolution and clip planes (Mitsuba `to_world`,
/// `film.width/height`, `near_clip` = 0.01, `far_clip` = 10000).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraBase {
    /// Camera-to-render transform.
    pub to_world: Transform,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Near clip distance.
    pub near_clip: f32,
    /// Far clip distance.
    pub far_clip: f32,
}

impl CameraBase {
    /// Mitsuba's default near clip.
    pub const DEFAULT_NEAR_CLIP: f32 = 0.01;
    /// Mitsuba's default far clip.
    pub const DEFAULT_FAR_CLIP: f32 = 10_000.0;

    /// Validated camera placement: `width, height > 0`, `0 < near_clip < far_clip`, and an
    /// invertible, finite `to_world`.
    pub fn new(
        to_world: Transform,
        width: u32,
        height: u32,
        near_clip: f32,
        far_clip: f32,
    ) -> Result<Self, String> {
        if width == 0 || height == 0 {
            return Err(format!(
                "camera: resolution must be > 0, got {width} × {height}"
            ));
        }
        if !(near_clip > 0.0 && near_clip < far_clip && far_clip.is_finite()) {
            return Err(format!(
                "camera: expected 0 < `near_clip` < `far_clip` < ∞, got {near_clip} and {far_clip}"
            ));
        }
        let det = Mat3::from_mat4(to_world.m).determinant();
        if !to_world.m.is_finite()
            || !to_world.m_inv.is_finite()
            || det.is_nan()
            || det.abs() <= 1e-12
        {
            return Err("camera: `to_world` must be a finite, invertible transform".into());
        }
        Ok(Self {
            to_world,
            width,
            height,
            near_clip,
            far_clip,
        })
    }

    /// Image aspect ratio width / height.
    #[must_use]
    pub fn aspect(&self) -> f32 {
        self.width as f32 / self.height as f32
    }

    /// Ray from the camera origin along the camera-space direction `d_local`, clipped to
    /// `[near_clip, far_clip]` measured along the unit ray.
    fn ray_from_origin(&self, d_local: crate::math::Vec3) -> Option<CameraRay> {
        let d = self.to_world.vector(d_local).try_normalize()?;
        Some(CameraRay {
            ray: Ray::new(self.to_world.point(crate::math::Vec3::ZERO), d),
            weight: 1.0,
            t_min: self.near_clip,
            t_max: self.far_clip,
        })
    }
}

/// A camera (closed family; one file per variant).
#[derive(Clone, Debug)]
pub enum Camera {
    /// Pinhole perspective camera.
    Perspective(PerspectiveCamera),
    /// Orthographic camera.
    Orthographic(OrthographicCamera),
    /// Equidistant fisheye.
    Fisheye(FisheyeCamera),
    /// 360° × 180° lat-long camera.
    Equirectangular(EquirectangularCamera),
}

impl Camera {
    /// The ray through film position `p_film` ∈ \[0,1\]² ((0,0) = top-left); `u_lens` is
    /// reserved for thin-lens cameras. `None` where the film position sees nothing.
    #[must_use]
    pub fn generate_ray(&self, p_film: Vec2, u_lens: Vec2) -> Option<CameraRay> {
        let _ = u_lens;
        match self {
            Self::Perspective(c) => c.generate_ray(p_film),
            Self::Orthographic(c) => c.generate_ray(p_film),
            Self::Fisheye(c) => c.generate_ray(p_film),
            Self::Equirectangular(c) => c.generate_ray(p_film),
        }
    }

    /// The shared placement, resolution and clip planes.
    #[must_use]
    pub fn base(&self) -> &CameraBase {
        match self {
            Self::Perspective(c) => &c.base,
            Self::Orthographic(c) => &c.base,
            Self::Fisheye(c) => &c.base,
            Self::Equirectangular(c) => &c.base,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec3;

    #[test]
    fn base_validates() {
        let id = Transform::IDENTITY;
        assert!(
            CameraBase::new(id, 0, 4, 0.01, 1e4)
                .unwrap_err()
                .contains("resolution")
        );
        assert!(
            CameraBase::new(id, 4, 4, 1.0, 0.5)
                .unwrap_err()
                .contains("near_clip")
        );
        let flat = Transform {
            m: crate::math::Mat4::from_scale(Vec3::new(1.0, 0.0, 1.0)),
            m_inv: id.m,
        };
        assert!(
            CameraBase::new(flat, 4, 4, 0.01, 1e4)
                .unwrap_err()
                .contains("to_world")
        );
        assert!(CameraBase::new(id, 4, 4, 0.01, 1e4).is_ok());
    }
}
