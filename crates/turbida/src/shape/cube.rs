//! Mitsuba `cube`: the box [-1,1]³ under an affine `to_world`, as Mitsuba's 12-triangle mesh
//! for everything but the ray test, which is one slab test in object space.
//!
//! Why: a cube is what bounds most volumes (a cloud's container, a fog box), so every free
//! flight and every shadow ray in such a scene queries it. As 12 triangles that was three
//! 4-triangle tests a query (with the node test, about 470 instructions and 17 % of a cloud
//! render); the slab test needs two transforms and six products. With the tree-less query of
//! small scenes (`accel::bvh`), the cloud render took 8.6 % fewer instructions and
//! `homogeneous_box` 16 % fewer. The hit is handed to the mesh as the triangle and
//! barycentrics Möller–Trumbore would have found, so point, normals, uv, ∂p/∂u, area sampling
//! and the triangle index are the mesh's own.

use super::mesh::CUBE_FACES;
use super::{PrimitiveHit, ShapeSample, SurfaceHit, TriangleMesh};
use crate::math::{Bounds3, Ray, Transform, Vec2, Vec3};

/// Index into [`CUBE_FACES`] of the face with outward object normal ±axis: `[axis][+]`.
const FACE_OF: [[usize; 2]; 3] = [[4, 2], [0, 1], [5, 3]];

/// Mitsuba's `cube` (see the module documentation).
#[derive(Clone, Debug)]
pub struct Cube {
    mesh: TriangleMesh,
    /// Render space to object space.
    from_world: Transform,
}

impl Cube {
    /// A cube; errors for a non-invertible `to_world`.
    pub fn new(to_world: Transform, flip_normals: bool) -> Result<Self, String> {
        let mesh = TriangleMesh::cube(to_world, flip_normals)?;
        // An invertible transform keeps every triangle; the face → triangle map needs all 12.
        if mesh.triangle_count() != 12 {
            return Err("cube: 'to_world' must be a finite, invertible transform".into());
        }
        Ok(Self {
            mesh,
            from_world: to_world.inverse(),
        })
    }

    /// The cube as Mitsuba's triangle mesh.
    #[must_use]
    pub fn mesh(&self) -> &TriangleMesh {
        &self.mesh
    }

    /// Render-space bounds.
    #[must_use]
    pub fn bounds(&self) -> Bounds3 {
        self.mesh.bounds()
    }

    /// Surface area.
    #[must_use]
    pub fn area(&self) -> f32 {
        self.mesh.area()
    }

    /// Uniform point by area (the mesh's sampling: `uc` picks the triangle).
    #[must_use]
    pub fn sample_area(&self, u: Vec2, uc: f32) -> ShapeSample {
        self.mesh.sample_area(u, uc)
    }

    /// The first crossing of the box surface with t in (0, `t_max`): t and, in `st.x`, the
    /// index of the face in Mitsuba's order (t is the same in object space: the direction is
    /// transformed, not renormalised).
    #[must_use]
    #[inline]
    pub fn intersect_t(&self, ray: &Ray, t_max: f32) -> Option<PrimitiveHit> {
        let o = self.from_world.point(ray.o);
        let d = self.from_world.vector(ray.d);
        let inv = d.recip();
        let t_lo = (Vec3::NEG_ONE - o) * inv;
        let t_hi = (Vec3::ONE - o) * inv;
        // Scalar min/max drop a NaN (0·∞ for a ray in a face's plane, parallel to it).
        let near = t_lo.min(t_hi);
        let far = t_lo.max(t_hi);
        let t0 = near.max_element();
        let t1 = far.min_element();
        if !(t0 <= t1) {
            return None;
        }
        // Entering through the near face, or, from inside, leaving through the far one.
        let (t, axis, positive) = if t0 > 0.0 {
            let a = if near.x == t0 {
                0
            } else if near.y == t0 {
                1
            } else {
                2
            };
            (t0, a, d[a] < 0.0)
        } else {
            let a = if far.x == t1 {
                0
            } else if far.y == t1 {
                1
            } else {
                2
            };
            (t1, a, d[a] > 0.0)
        };
        if !(t > 0.0 && t < t_max) {
            return None;
        }
        Some(PrimitiveHit {
            t,
            st: Vec2::new(FACE_OF[axis][usize::from(positive)] as f32, 0.0),
        })
    }

    /// The mesh triangle and its barycentrics (b1, b2) at an [`Cube::intersect_t`] result.
    fn triangle_hit(&self, ray: &Ray, h: PrimitiveHit) -> (u32, PrimitiveHit) {
        let f = (h.st.x as usize).min(5);
        let (normal, c) = CUBE_FACES[f];
        let axis = normal.iter().position(|&v| v != 0.0).unwrap_or(0);
        let (ua, va) = ((axis + 1) % 3, (axis + 2) % 3);
        let q = self.from_world.point(ray.o) + h.t * self.from_world.vector(ray.d);
        let q = [q[ua].clamp(-1.0, 1.0), q[va].clamp(-1.0, 1.0)];
        // Barycentrics of q in the triangle (a, b, c) of the face plane: q = a + b1·(b − a)
        // + b2·(c − a). The corners are ±1, so the edges and the determinant are exact.
        let bary = |a: [f32; 3], b: [f32; 3], c: [f32; 3]| {
            let (e1, e2) = (
                [b[ua] - a[ua], b[va] - a[va]],
                [c[ua] - a[ua], c[va] - a[va]],
            );
            let w = [q[0] - a[ua], q[1] - a[va]];
            let det = e1[0] * e2[1] - e1[1] * e2[0];
            let b1 = (w[0] * e2[1] - w[1] * e2[0]) / det;
            let b2 = (e1[0] * w[1] - e1[1] * w[0]) / det;
            (b1, b2)
        };
        // Triangles (c0, c1, c2) and (c3, c0, c2), as `TriangleMesh::cube` builds them.
        let (b1, b2) = bary(c[0], c[1], c[2]);
        let (tri, b1, b2) = if b1 >= 0.0 && b2 >= 0.0 && b1 + b2 <= 1.0 {
            (2 * f as u32, b1, b2)
        } else {
            let (b1, b2) = bary(c[3], c[0], c[2]);
            (2 * f as u32 + 1, b1.max(0.0), b2.max(0.0))
        };
        (
            tri,
            PrimitiveHit {
                t: h.t,
                st: Vec2::new(b1, b2),
            },
        )
    }

    /// The surface hit for an [`Cube::intersect_t`] result of `ray`: the mesh's hit on the
    /// triangle there.
    #[must_use]
    pub fn surface_hit(&self, ray: &Ray, h: PrimitiveHit) -> SurfaceHit {
        let (tri, th) = self.triangle_hit(ray, h);
        self.mesh.surface_hit(tri, th)
    }

    /// The point and geometric normal of [`Cube::surface_hit`].
    #[must_use]
    pub fn point_normal(&self, ray: &Ray, h: PrimitiveHit) -> (Vec3, Vec3) {
        let (tri, th) = self.triangle_hit(ray, h);
        self.mesh.point_normal(tri, th)
    }
}
