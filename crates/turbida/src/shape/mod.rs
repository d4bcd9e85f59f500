//! Shapes: analytic surfaces and triangle meshes, their intersection and sampling.
//!
//! Every shape follows Mitsuba 3's definition and uv convention exactly (our images are
//! compared pixel by pixel with Mitsuba renders): `sphere`, `rectangle`, `disk`, triangle
//! meshes (`obj`, `ply`), and `cube`, Mitsuba's 12-triangle mesh with a box's ray test. Each
//! has a `to_world` transform and `flip_normals`; meshes are transformed to render space when
//! they are built.
//!
//! Sampling: [`Shape::sample_area`] is uniform by area; [`Shape::sample_solid_angle`] samples
//! the cone a sphere subtends from an outside point (pbrt-v4 `Sphere::Sample(ctx)`) and
//! converts an area sample to solid angle for every other case.

mod cube;
mod disk;
mod mesh;
mod obj;
mod ply;
mod rectangle;
mod sphere;

pub use cube::Cube;
pub use disk::Disk;
pub use mesh::{Triangle, TriangleMesh};
pub use rectangle::Rectangle;
pub use sphere::Sphere;

use crate::math::{Bounds3, Ray, Vec2, Vec3};

/// A ray–surface intersection in render space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceHit {
    /// Ray parameter of the hit.
    pub t: f32,
    /// Hit point.
    pub p: Vec3,
    /// Unit geometric normal: the shape's outward normal (after `flip_normals`), *not*
    /// flipped towards the ray.
    pub ng: Vec3,
    /// Unit shading normal (interpolated for meshes with normals), same hemisphere as `ng`.
    pub ns: Vec3,
    /// Surface parameterisation (Mitsuba's convention per shape).
    pub uv: Vec2,
    /// ∂p/∂u (for a consistent tangent frame; may be zero).
    pub dpdu: Vec3,
    /// Index of the primitive (triangle) within the shape.
    pub prim: u32,
}

/// The cheap part of a ray–primitive test: the ray parameter and the two numbers each shape
/// needs to finish the hit later in [`Shape::surface_hit`] (barycentrics (b1, b2) for a
/// triangle, the object-space (x, y) for a rectangle or disk, nothing for a sphere).
///
/// The accelerator tests many candidates per ray but keeps only the closest (and a shadow
/// ray keeps none), so normals, uv and ∂p/∂u are built once per ray instead of once per
/// candidate (pbrt-v4 splits `Triangle::Intersect` from `InteractionFromIntersection` for
/// the same reason).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrimitiveHit {
    /// Ray parameter of the hit.
    pub t: f32,
    /// Shape-specific surface coordinates of the hit (see above).
    pub st: Vec2,
}

/// A point sampled on a shape.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShapeSample {
    /// Sampled point.
    pub p: Vec3,
    /// Unit outward normal there.
    pub n: Vec3,
    /// Surface parameterisation there.
    pub uv: Vec2,
    /// Density: per unit area for `sample_area`, per steradian for `sample_solid_angle`.
    pub pdf: f32,
}

/// A shape (closed family; one file per variant).
#[derive(Clone, Debug)]
pub enum Shape {
    /// Mitsuba `sphere`.
    Sphere(Sphere),
    /// Mitsuba `rectangle`.
    Rectangle(Rectangle),
    /// Mitsuba `disk`.
    Disk(Disk),
    /// Mitsuba `cube`: its triangle mesh, intersected as a box.
    Cube(Cube),
    /// Triangle mesh (Mitsuba `obj`, `ply`, inline meshes).
    Mesh(TriangleMesh),
}

impl Shape {
    /// Render-space bounds.
    #[must_use]
    pub fn bounds(&self) -> Bounds3 {
        match self {
            Self::Sphere(s) => s.bounds(),
            Self::Rectangle(s) => s.bounds(),
            Self::Disk(s) => s.bounds(),
            Self::Cube(s) => s.bounds(),
            Self::Mesh(s) => s.bounds(),
        }
    }
    /// Number of primitives the accelerator should see (1 for analytic shapes).
    #[must_use]
    pub fn primitive_count(&self) -> usize {
        match self {
            Self::Sphere(_) | Self::Rectangle(_) | Self::Disk(_) | Self::Cube(_) => 1,
            Self::Mesh(s) => s.triangle_count(),
        }
    }
    /// Bounds of primitive `i`.
    #[must_use]
    pub fn primitive_bounds(&self, i: u32) -> Bounds3 {
        match self {
            Self::Sphere(s) => s.bounds(),
            Self::Rectangle(s) => s.bounds(),
            Self::Disk(s) => s.bounds(),
            Self::Cube(s) => s.bounds(),
            Self::Mesh(s) => s.triangle_bounds(i),
        }
    }
    /// Intersect primitive `i` with `ray` for t in (0, `t_max`).
    #[must_use]
    pub fn intersect_primitive(&self, i: u32, ray: &Ray, t_max: f32) -> Option<SurfaceHit> {
        let h = self.intersect_primitive_t(i, ray, t_max)?;
        Some(self.surface_hit(i, ray, h))
    }
    /// The ray test alone: where `ray` hits primitive `i` for t in (0, `t_max`), without
    /// building the [`SurfaceHit`].
    #[must_use]
    #[inline]
    pub fn intersect_primitive_t(&self, i: u32, ray: &Ray, t_max: f32) -> Option<PrimitiveHit> {
        match self {
            Self::Sphere(s) => s.intersect_t(ray, t_max),
            Self::Rectangle(s) => s.intersect_t(ray, t_max),
            Self::Disk(s) => s.intersect_t(ray, t_max),
            Self::Cube(s) => s.intersect_t(ray, t_max),
            Self::Mesh(s) => s.intersect_triangle_t(i, ray, t_max),
        }
    }
    /// The full hit for a [`PrimitiveHit`] that [`Shape::intersect_primitive_t`] returned
    /// for primitive `i` and the same `ray`.
    #[must_use]
    pub fn surface_hit(&self, i: u32, ray: &Ray, h: PrimitiveHit) -> SurfaceHit {
        match self {
            Self::Sphere(s) => s.surface_hit(ray, h),
            Self::Rectangle(s) => s.surface_hit(ray, h),
            Self::Disk(s) => s.surface_hit(ray, h),
            Self::Cube(s) => s.surface_hit(ray, h),
            Self::Mesh(s) => s.surface_hit(i, h),
        }
    }
    /// The point and geometric normal of [`Shape::surface_hit`] alone (the same values), for
    /// crossing a null boundary, which needs nothing else: a mesh skips its shading normal,
    /// uv and ∂p/∂u (building the full hit was 5 % of a cloud render, whose rays cross a
    /// 12-triangle box).
    #[must_use]
    pub fn point_normal(&self, i: u32, ray: &Ray, h: PrimitiveHit) -> (Vec3, Vec3) {
        match self {
            Self::Mesh(s) => s.point_normal(i, h),
            Self::Cube(s) => s.point_normal(ray, h),
            _ => {
                let s = self.surface_hit(i, ray, h);
                (s.p, s.ng)
            }
        }
    }
    /// The normal of a flat shape whose every point faces one way (rectangle, disk, a
    /// planar mesh), else `None`.
    #[must_use]
    pub fn planar_normal(&self) -> Option<Vec3> {
        match self {
            Self::Sphere(_) | Self::Cube(_) => None,
            Self::Rectangle(s) => Some(s.normal()),
            Self::Disk(s) => Some(s.normal()),
            Self::Mesh(s) => s.planar_normal(),
        }
    }
    /// Total surface area.
    #[must_use]
    pub fn area(&self) -> f32 {
        match self {
            Self::Sphere(s) => s.area(),
            Self::Rectangle(s) => s.area(),
            Self::Disk(s) => s.area(),
            Self::Cube(s) => s.area(),
            Self::Mesh(s) => s.area(),
        }
    }
    /// Uniform point by area; pdf = 1/area. `uc` picks the primitive.
    #[must_use]
    pub fn sample_area(&self, u: Vec2, uc: f32) -> ShapeSample {
        match self {
            Self::Sphere(s) => s.sample_area(u),
            Self::Rectangle(s) => s.sample_area(u),
            Self::Disk(s) => s.sample_area(u),
            Self::Cube(s) => s.sample_area(u, uc),
            Self::Mesh(s) => s.sample_area(u, uc),
        }
    }
    /// Point sampled as seen from `ref_p`, pdf per steradian (spheres sample their visible cone).
    #[must_use]
    pub fn sample_solid_angle(&self, ref_p: Vec3, u: Vec2, uc: f32) -> Option<ShapeSample> {
        match self {
            Self::Sphere(s) => s.sample_solid_angle(ref_p, u),
            _ => area_to_solid_angle(ref_p, self.sample_area(u, uc)),
        }
    }
    /// Solid-angle density of [`Shape::sample_solid_angle`] for the direction from `ref_p`
    /// that reaches the shape at `p_hit` with normal `n_hit`.
    #[must_use]
    pub fn pdf_solid_angle(&self, ref_p: Vec3, p_hit: Vec3, n_hit: Vec3) -> f32 {
        match self {
            Self::Sphere(s) => s.pdf_solid_angle(ref_p, p_hit, n_hit),
            _ => area_pdf_to_solid_angle(ref_p, p_hit, n_hit, self.area()),
        }
    }
}

/// Convert a uniform-by-area sample to a density per steradian as seen from `ref_p`:
/// dω = |cos θ_light| dA / dist² (pbrt-v4 `Triangle::Sample(ctx)`); `None` where that
/// density is 0 or infinite (grazing or coincident points).
fn area_to_solid_angle(ref_p: Vec3, s: ShapeSample) -> Option<ShapeSample> {
    if s.pdf <= 0.0 {
        return None;
    }
    let pdf = area_pdf_to_solid_angle(ref_p, s.p, s.n, 1.0 / s.pdf);
    (pdf > 0.0 && pdf.is_finite()).then_some(ShapeSample { pdf, ..s })
}

/// Solid-angle density dist²/(|cos θ_light|·area) of a uniform area sample; 0 where undefined.
fn area_pdf_to_solid_angle(ref_p: Vec3, p: Vec3, n: Vec3, area: f32) -> f32 {
    let d = p - ref_p;
    let dist2 = d.length_squared();
    if dist2 <= 0.0 || area <= 0.0 {
        return 0.0;
    }
    let cos_light = n.dot(d).abs() / dist2.sqrt();
    let pdf = dist2 / (cos_light * area);
    if pdf.is_finite() { pdf } else { 0.0 }
}

/// Validate a user transform: finite, invertible.
fn check_transform(to_world: &crate::math::Transform, what: &str) -> Result<(), String> {
    let ok = to_world.m.is_finite() && to_world.m_inv.is_finite();
    let det = crate::math::Mat3::from_mat4(to_world.m).determinant();
    if ok && det.is_finite() && det.abs() > 1e-12 {
        Ok(())
    } else {
        Err(format!(
            "{what}: 'to_world' must be a finite, invertible transform"
        ))
    }
}

#[cfg(test)]
mod tests;
