//! Mitsuba `disk`: the unit disk in the z = 0 plane of object space, normal +z.

use super::{PrimitiveHit, ShapeSample, SurfaceHit, check_transform};
use crate::math::{Bounds3, PI, Ray, Transform, Vec2, Vec3};
use crate::sampling::sample_uniform_disk_concentric;

/// A disk (an ellipse after an affine `to_world`); uv = (r, φ/2π) in object space with
/// φ ∈ [0, 2π), as Mitsuba.
#[derive(Clone, Debug)]
pub struct Disk {
    to_world: Transform,
    o: Vec3,
    ex: Vec3,
    ey: Vec3,
    n: Vec3,
    area: f32,
}

impl Disk {
    /// A disk; errors for a non-invertible `to_world`.
    pub fn new(to_world: Transform, flip_normals: bool) -> Result<Self, String> {
        check_transform(&to_world, "disk")?;
        let (o, ex, ey) = (
            to_world.point(Vec3::ZERO),
            to_world.vector(Vec3::X),
            to_world.vector(Vec3::Y),
        );
        let n = to_world.normal(Vec3::Z).normalize();
        let area = PI * ex.cross(ey).length();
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

    /// uv = (r, φ/2π) and ∂p/∂u = ∂p/∂r for an object-space point (Mitsuba `Disk`).
    fn uv_dpdu(&self, local: Vec3) -> (Vec2, Vec3) {
        let r = local.x.hypot(local.y);
        let mut v = local.y.atan2(local.x) / (2.0 * PI);
        if v < 0.0 {
            v += 1.0;
        }
        let radial = if r > 0.0 {
            Vec3::new(local.x / r, local.y / r, 0.0)
        } else {
            Vec3::X
        };
        (Vec2::new(r, v), self.to_world.vector(radial))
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
        if local.x * local.x + local.y * local.y > 1.0 {
            return None;
        }
        Some(PrimitiveHit {
            t,
            st: Vec2::new(local.x, local.y),
        })
    }

    /// The surface hit for a [`Disk::intersect_t`] result of `ray`.
    #[must_use]
    pub fn surface_hit(&self, ray: &Ray, h: PrimitiveHit) -> SurfaceHit {
        let (uv, dpdu) = self.uv_dpdu(Vec3::new(h.st.x, h.st.y, 0.0));
        SurfaceHit {
            t: h.t,
            p: ray.at(h.t),
            ng: self.n,
            ns: self.n,
            uv,
            dpdu,
            prim: 0,
        }
    }

    /// Intersection with t in (0, `t_max`).
    #[must_use]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<SurfaceHit> {
        let h = self.intersect_t(ray, t_max)?;
        Some(self.surface_hit(ray, h))
    }

    /// Uniform point by Shirley–Chiu's concentric map (as Mitsuba's `Disk::sample_position`).
    #[must_use]
    pub fn sample_area(&self, u: Vec2) -> ShapeSample {
        let d = sample_uniform_disk_concentric(u);
        let p = self.o + d.x * self.ex + d.y * self.ey;
        let (uv, _) = self.uv_dpdu(Vec3::new(d.x, d.y, 0.0));
        ShapeSample {
            p,
            n: self.n,
            uv,
            pdf: 1.0 / self.area,
        }
    }
}
