//! Mitsuba `cube`: the box [-1,1]³ under an affine `to_world`, as Mitsuba's 12-triangle mesh
//! for everything but the ray test, which is one slab test in object space.
//!
//! Why: a cube is what bounds most volumes (a cloud's container, a fog box), so every free
//! flight and every shadow ray in such a scene queries it. As 12 triangles that was three
//! 4-triangle tests a query (with the node test, about 470 instructions and 17 % of a cloud
//! render); the slab test needs two transforms and six products. With the tree-less query of
//! small scenes (`accel::bvh`), the cloud render took 14 % fewer instructions (175 → 150 M at
//! 32², 15 spp). The hit's normal, uv and ∂p/∂u are the mesh's (each is constant or affine on
//! a face, so they are precomputed per face from the mesh's corners), area sampling is the
//! mesh's, and the triangle index is the one the mesh would report.

use super::mesh::{CUBE_FACES, CUBE_UV};
use super::{PrimitiveHit, ShapeSample, SurfaceHit, TriangleMesh};
use crate::math::{Bounds3, Mat3, Ray, Transform, Vec2, Vec3};

/// Index into [`CUBE_FACES`] of the face with outward object normal ±axis: `[axis][+]`.
const FACE_OF: [[usize; 2]; 3] = [[4, 2], [0, 1], [5, 3]];

/// What a hit on one face needs, precomputed from the mesh's corners.
#[derive(Clone, Copy, Debug)]
struct Face {
    /// The axis the face is normal to, and the two in-plane axes (x, y below).
    axis: usize,
    /// Unit geometric normal in render space: the mesh's winding normal (after
    /// `flip_normals`), which is also its shading normal on a flat face.
    n: Vec3,
    /// uv as an affine function of the object point: u = c·(1, x, y), v = c'·(1, x, y).
    uv: [Vec3; 2],
    /// ∂p/∂u in render space (constant on the face).
    dpdu: Vec3,
}

/// Mitsuba's `cube` (see the module documentation).
#[derive(Clone, Debug)]
pub struct Cube {
    mesh: TriangleMesh,
    /// Render space to object space.
    from_world: Transform,
    faces: [Face; 6],
}

impl Cube {
    /// A cube; errors for a non-invertible `to_world`.
    pub fn new(to_world: Transform, flip_normals: bool) -> Result<Self, String> {
        let mesh = TriangleMesh::cube(to_world, flip_normals)?;
        // An invertible transform keeps every triangle; the face → triangle map needs all 12.
        if mesh.triangle_count() != 12 {
            return Err("cube: 'to_world' must be a finite, invertible transform".into());
        }
        let faces = std::array::from_fn(|f| {
            let (normal, c) = CUBE_FACES[f];
            let axis = normal.iter().position(|&v| v != 0.0).unwrap_or(0);
            let (xa, ya) = ((axis + 1) % 3, (axis + 2) % 3);
            // The mesh's winding normal of the face's first triangle (c0, c1, c2).
            let [p0, p1, p2] = [c[0], c[1], c[2]].map(|q| to_world.point(Vec3::from(q)));
            let n = (p1 - p0).cross(p2 - p0).normalize();
            let n = if flip_normals { -n } else { n };
            // uv is affine on the face: fit it through corners 0, 1 and 3.
            let rows = Mat3::from_cols(
                Vec3::ONE,
                Vec3::new(c[0][xa], c[1][xa], c[3][xa]),
                Vec3::new(c[0][ya], c[1][ya], c[3][ya]),
            )
            .inverse();
            let fit = |k: usize| rows * Vec3::new(CUBE_UV[0][k], CUBE_UV[1][k], CUBE_UV[3][k]);
            let uv = [fit(0), fit(1)];
            // ∂(x, y)/∂u from the inverse of the linear part of (x, y) ↦ (u, v).
            let det = uv[0].y * uv[1].z - uv[0].z * uv[1].y;
            let mut dq = Vec3::ZERO;
            dq[xa] = uv[1].z / det;
            dq[ya] = -uv[1].y / det;
            Face {
                axis,
                n,
                uv,
                dpdu: to_world.vector(dq),
            }
        });
        Ok(Self {
            mesh,
            from_world: to_world.inverse(),
            faces,
        })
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

    /// The face of an [`Cube::intersect_t`] result.
    fn face(h: PrimitiveHit) -> usize {
        (h.st.x as usize).min(5)
    }

    /// The surface hit for an [`Cube::intersect_t`] result of `ray`: the point on the ray,
    /// the face's normal, its affine uv and ∂p/∂u, and the mesh triangle there.
    #[must_use]
    pub fn surface_hit(&self, ray: &Ray, h: PrimitiveHit) -> SurfaceHit {
        let f = Self::face(h);
        let face = &self.faces[f];
        let p = ray.at(h.t);
        let q = self.from_world.point(p);
        let (xa, ya) = ((face.axis + 1) % 3, (face.axis + 2) % 3);
        let (x, y) = (q[xa].clamp(-1.0, 1.0), q[ya].clamp(-1.0, 1.0));
        let q1 = Vec3::new(1.0, x, y);
        // Triangles (c0, c1, c2) and (c3, c0, c2), as `TriangleMesh::cube` builds them: the
        // point is in the first on c1's side of the diagonal c0–c2 (corners are ±1, so the
        // side test is exact).
        let c = CUBE_FACES[f].1;
        let side = |k: usize| {
            (c[2][xa] - c[0][xa]) * (c[k][ya] - c[0][ya])
                - (c[2][ya] - c[0][ya]) * (c[k][xa] - c[0][xa])
        };
        let here = (c[2][xa] - c[0][xa]) * (y - c[0][ya]) - (c[2][ya] - c[0][ya]) * (x - c[0][xa]);
        let first = here * side(1) >= 0.0;
        SurfaceHit {
            t: h.t,
            p,
            ng: face.n,
            ns: face.n,
            uv: Vec2::new(face.uv[0].dot(q1), face.uv[1].dot(q1)),
            dpdu: face.dpdu,
            prim: 2 * f as u32 + u32::from(!first),
        }
    }

    /// The point and geometric normal of [`Cube::surface_hit`].
    #[must_use]
    pub fn point_normal(&self, ray: &Ray, h: PrimitiveHit) -> (Vec3, Vec3) {
        (ray.at(h.t), self.faces[Self::face(h)].n)
    }
}
