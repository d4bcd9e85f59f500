//! Shapes: analytic surfaces and triangle meshes, their intersection and sampling.
//!
//! INTERFACE STUB: the geometry engineer replaces the bodies.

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
    /// Placeholder until the geometry lands.
    Stub,
}

impl Shape {
    /// Render-space bounds.
    #[must_use]
    pub fn bounds(&self) -> Bounds3 {
        Bounds3::EMPTY
    }
    /// Number of primitives the accelerator should see (1 for analytic shapes).
    #[must_use]
    pub fn primitive_count(&self) -> usize {
        0
    }
    /// Bounds of primitive `i`.
    #[must_use]
    pub fn primitive_bounds(&self, _i: u32) -> Bounds3 {
        Bounds3::EMPTY
    }
    /// Intersect primitive `i` with `ray` for t in (0, `t_max`).
    #[must_use]
    pub fn intersect_primitive(&self, _i: u32, _ray: &Ray, _t_max: f32) -> Option<SurfaceHit> {
        None
    }
    /// Total surface area.
    #[must_use]
    pub fn area(&self) -> f32 {
        0.0
    }
    /// Uniform point by area; pdf = 1/area. `uc` picks the primitive.
    #[must_use]
    pub fn sample_area(&self, _u: Vec2, _uc: f32) -> ShapeSample {
        ShapeSample {
            p: Vec3::ZERO,
            n: Vec3::Z,
            uv: Vec2::ZERO,
            pdf: 0.0,
        }
    }
    /// Point sampled as seen from `ref_p`, pdf per steradian (spheres sample their visible cone).
    #[must_use]
    pub fn sample_solid_angle(&self, _ref_p: Vec3, _u: Vec2, _uc: f32) -> Option<ShapeSample> {
        None
    }
    /// Solid-angle density of [`Shape::sample_solid_angle`] for the direction from `ref_p`
    /// that reaches the shape at `p_hit` with normal `n_hit`.
    #[must_use]
    pub fn pdf_solid_angle(&self, _ref_p: Vec3, _p_hit: Vec3, _n_hit: Vec3) -> f32 {
        0.0
    }
}
