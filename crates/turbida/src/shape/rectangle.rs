//! Mitsuba `rectangle`: [-1,1]² in the z = 0 plane of object space, normal +z.

use super::{PrimitiveHit, ShapeSample, SurfaceHit, check_transform};
use crate::math::{Bounds3, Ray, Transform, Vec2, Vec3};

/// A rectangle (a parallelogram after an affine `to_world`); uv = (x/2 + 1/2, y/2 + 1/2)
/// in object space, as Mitsuba.
#[derive(Clone, Debug)]
pub struct Rectangle {
    to_world: Transform,
    /// Render-space centre and half-edge vectors (images of the object x and y axes).
    o: Vec3,
    ex: Vec3,
    ey: Vec3,
    /// Unit outward normal (after `flip_normals`).
    n: Vec3,
    area: f32,
}

impl Rectangle {
    /// A rectangle; errors for a non-invertible `to_world`.
    pub fn new(to_world: Transform, flip_normals: bool) -> Result<Self, String> {
        check_transform(&to_world, "rectangle")?;
        let (o, ex, ey) = (
            to_world.point(Vec3::ZERO),
            to_world.vector(Vec3::X),
            to_world.vector(Vec3::Y),
        );
        let n = to_world.normal(Vec3::Z).normalize();
        let area = 4.0 * ex.cross(ey).length();
        Ok(Self {
            to_world,
            o,
            ex,
            ey,
            n: if flip_normals { -n } else { n },
            area,
        })
    }

    /// Render-space bounds.
    #[must_use]
    pub fn bounds(&self) -> Bounds3 {
        self.to_world.bounds(&Bounds3::new(
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
        ))
    }

    /// Unit normal (after `flip_normals`).
    #[must_use]
    pub fn normal(&self) -> Vec3 {
        self.n
    }

    /// Surface area.
    #[must_use]
    pub fn area(&self) -> f32 {
        self.area
    }

    /// Intersection with t in (0, `t_max`): t and the object-space (x, y) of the hit.
    #[must_use]
    #[inline]
    pub fn intersect_t(&self, ray: &Ray, t_max: f32) -> Option<PrimitiveHit> {
        let t = (self.o - ray.o).dot(self.n) / ray.d.dot(self.n);
        if !(t > 0.0 && t < t_max) {
            return None;
        }
        let local = self.to_world.inverse().point(ray.at(t));
        if local.x.abs() > 1.0 || local.y.abs() > 1.0 {
            return None;
        }
        Some(PrimitiveHit {
            t,
            st: Vec2::new(local.x, local.y),
        })
    }

    /// The surface hit for an [`Rectangle::intersect_t`] result of `ray`.
    #[must_use]
    pub fn surface_hit(&self, ray: &Ray, h: PrimitiveHit) -> SurfaceHit {
        SurfaceHit {
            t: h.t,
            p: ray.at(h.t),
            ng: self.n,
            ns: self.n,
            uv: h.st * 0.5 + 0.5,
            dpdu: 2.0 * self.ex,
            prim: 0,
        }
    }

    /// Intersection with t in (0, `t_max`).
    #[must_use]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<SurfaceHit> {
        let h = self.intersect_t(ray, t_max)?;
        Some(self.surface_hit(ray, h))
    }

    /// Uniform point: object point (2u − 1, 0), uv = u.
    #[must_use]
    pub fn sample_area(&self, u: Vec2) -> ShapeSample {
        let p = self.o + (2.0 * u.x - 1.0) * self.ex + (2.0 * u.y - 1.0) * self.ey;
        ShapeSample {
            p,
            n: self.n,
            uv: u,
            pdf: 1.0 / self.area,
        }
    }
}
