//! Triangle meshes (Mitsuba `cube`, `obj`, `ply`), stored in render space.

use super::{PrimitiveHit, ShapeSample, SurfaceHit, check_transform};
use crate::math::{Bounds3, Ray, Transform, Vec2, Vec3};
use crate::sampling::sample_uniform_triangle;
use std::path::Path;

/// An indexed triangle mesh in render space. Barycentrics follow Mitsuba:
/// p = (1 − b1 − b2)·p0 + b1·p1 + b2·p2, and without texture coordinates uv = (b1, b2).
#[derive(Clone, Debug)]
pub struct TriangleMesh {
    positions: Vec<Vec3>,
    /// Unit shading normals per vertex (zero where undefined); `None` with `face_normals`.
    normals: Option<Vec<Vec3>>,
    uvs: Option<Vec<Vec2>>,
    indices: Vec<[u32; 3]>,
    /// Normalised cumulative triangle areas (last entry 1) for picking a triangle by area.
    area_cdf: Vec<f32>,
    area: f32,
    bounds: Bounds3,
    flip_normals: bool,
}

/// A triangle as the intersection test reads it: vertex p0 and edges e1 = p1 − p0,
/// e2 = p2 − p0 (36 bytes). The BVH keeps these in leaf order, so that a candidate test reads
/// one contiguous record instead of the mesh's index and vertex arrays; the edges are the
/// same f32 differences [`TriangleMesh::intersect_triangle_t`] takes, so both give the same
/// bits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Triangle {
    /// First vertex.
    pub p0: Vec3,
    /// p1 − p0.
    pub e1: Vec3,
    /// p2 − p0.
    pub e2: Vec3,
}

impl Triangle {
    /// Möller–Trumbore intersection for t in (0, `t_max`): t and the barycentrics (b1, b2).
    #[must_use]
    #[inline]
    pub fn intersect_t(&self, ray: &Ray, t_max: f32) -> Option<PrimitiveHit> {
        let (p0, e1, e2) = (self.p0, self.e1, self.e2);
        let pvec = ray.d.cross(e2);
        let det = e1.dot(pvec);
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let inv_det = 1.0 / det;
        let tvec = ray.o - p0;
        let b1 = tvec.dot(pvec) * inv_det;
        if !(0.0..=1.0).contains(&b1) {
            return None;
        }
        let qvec = tvec.cross(e1);
        let b2 = ray.d.dot(qvec) * inv_det;
        if b2 < 0.0 || b1 + b2 > 1.0 {
            return None;
        }
        let t = e2.dot(qvec) * inv_det;
        if !(t > 0.0 && t < t_max) {
            return None;
        }
        Some(PrimitiveHit {
            t,
            st: Vec2::new(b1, b2),
        })
    }
}

/// The uvs of each face's 4 corners of [`CUBE_FACES`] (Mitsuba's `cube`).
pub(super) const CUBE_UV: [[f32; 2]; 4] = [[0., 1.], [1., 1.], [1., 0.], [0., 0.]];

/// Mitsuba's `cube` per face: the outward normal, then the 4 corners in Mitsuba's order (the
/// face's triangles are corners (0, 1, 2) and (3, 0, 2); uvs repeat per face).
pub(super) const CUBE_FACES: [([f32; 3], [[f32; 3]; 4]); 6] = [
    (
        [0., -1., 0.],
        [
            [1., -1., -1.],
            [1., -1., 1.],
            [-1., -1., 1.],
            [-1., -1., -1.],
        ],
    ),
    (
        [0., 1., 0.],
        [[1., 1., -1.], [-1., 1., -1.], [-1., 1., 1.], [1., 1., 1.]],
    ),
    (
        [1., 0., 0.],
        [[1., -1., -1.], [1., 1., -1.], [1., 1., 1.], [1., -1., 1.]],
    ),
    (
        [0., 0., 1.],
        [[1., -1., 1.], [1., 1., 1.], [-1., 1., 1.], [-1., -1., 1.]],
    ),
    (
        [-1., 0., 0.],
        [
            [-1., -1., 1.],
            [-1., 1., 1.],
            [-1., 1., -1.],
            [-1., -1., -1.],
        ],
    ),
    (
        [0., 0., -1.],
        [
            [1., 1., -1.],
            [1., -1., -1.],
            [-1., -1., -1.],
            [-1., 1., -1.],
        ],
    ),
];

impl TriangleMesh {
    /// A mesh from object-space data, transformed to render space by `to_world`.
    ///
    /// Errors for non-finite positions/normals/uvs, attribute arrays whose length differs from
    /// `positions`, out-of-range indices, or a mesh without any non-degenerate triangle;
    /// degenerate (zero-area) triangles are dropped. Without `normals` and unless
    /// `face_normals`, smooth vertex normals are computed as Mitsuba's
    /// `Mesh::recompute_vertex_normals` does (angle-weighted, Thürmer & Wüthrich 1998).
    pub fn new(
        positions: Vec<Vec3>,
        normals: Option<Vec<Vec3>>,
        uvs: Option<Vec<Vec2>>,
        indices: Vec<[u32; 3]>,
        to_world: Transform,
        flip_normals: bool,
        face_normals: bool,
    ) -> Result<Self, String> {
        check_transform(&to_world, "mesh")?;
        let nv = positions.len();
        if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
            return Err(format!(
                "mesh: vertex {i} has a non-finite position {}",
                positions[i]
            ));
        }
        if let Some(n) = &normals {
            if n.len() != nv {
                return Err(format!("mesh: {} normals for {nv} vertices", n.len()));
            }
            if let Some(i) = n.iter().position(|v| !v.is_finite()) {
                return Err(format!("mesh: vertex {i} has a non-finite normal"));
            }
        }
        if let Some(t) = &uvs {
            if t.len() != nv {
                return Err(format!(
                    "mesh: {} texture coordinates for {nv} vertices",
                    t.len()
                ));
            }
            if let Some(i) = t.iter().position(|v| !v.is_finite()) {
                return Err(format!(
                    "mesh: vertex {i} has non-finite texture coordinates"
                ));
            }
        }
        if let Some((f, tri)) = indices
            .iter()
            .enumerate()
            .find(|(_, t)| t.iter().any(|&i| i as usize >= nv))
        {
            return Err(format!(
                "mesh: face {f} has vertex indices {tri:?}, out of range for {nv} vertices"
            ));
        }
        let positions: Vec<Vec3> = positions.into_iter().map(|p| to_world.point(p)).collect();
        let indices: Vec<[u32; 3]> = indices
            .into_iter()
            .filter(|t| {
                let [p0, p1, p2] = t.map(|i| positions[i as usize]);
                let a = (p1 - p0).cross(p2 - p0).length();
                a.is_finite() && a > 0.0
            })
            .collect();
        if indices.is_empty() {
            return Err("mesh: no non-degenerate triangles".into());
        }
        let normals = if face_normals {
            None
        } else if let Some(n) = normals {
            Some(
                n.into_iter()
                    .map(|n| to_world.normal(n).normalize_or_zero())
                    .collect(),
            )
        } else {
            Some(vertex_normals(&positions, &indices))
        };
        let mut acc = 0.0f64;
        let mut area_cdf: Vec<f32> = indices
            .iter()
            .map(|t| {
                let [p0, p1, p2] = t.map(|i| positions[i as usize]);
                acc += 0.5 * f64::from((p1 - p0).cross(p2 - p0).length());
                acc as f32
            })
            .collect();
        for c in &mut area_cdf {
            *c = (f64::from(*c) / acc) as f32;
        }
        if let Some(last) = area_cdf.last_mut() {
            *last = 1.0;
        }
        let bounds = positions
            .iter()
            .fold(Bounds3::EMPTY, |b, &p| b.with_point(p));
        Ok(Self {
            positions,
            normals,
            uvs,
            indices,
            area_cdf,
            area: acc as f32,
            bounds,
            flip_normals,
        })
    }

    /// Mitsuba's `cube`: [-1,1]³ as 12 triangles on 24 vertices, with Mitsuba's face order,
    /// winding, per-face normals and uvs (read from Mitsuba 3.9.1's `vertex_*_buffer()`).
    pub fn cube(to_world: Transform, flip_normals: bool) -> Result<Self, String> {
        const UV: [[f32; 2]; 4] = CUBE_UV;
        let (mut p, mut n, mut uv, mut idx) = (vec![], vec![], vec![], vec![]);
        for (f, (normal, corners)) in CUBE_FACES.iter().enumerate() {
            let b = 4 * f as u32;
            for (c, t) in corners.iter().zip(UV) {
                p.push(Vec3::from(*c));
                n.push(Vec3::from(*normal));
                uv.push(Vec2::from(t));
            }
            idx.push([b, b + 1, b + 2]);
            idx.push([b + 3, b, b + 2]);
        }
        Self::new(p, Some(n), Some(uv), idx, to_world, flip_normals, false)
    }

    /// A mesh from a loader's data; errors are prefixed with the file name.
    fn from_file_data(
        path: &Path,
        d: MeshData,
        to_world: Transform,
        flip_normals: bool,
        face_normals: bool,
    ) -> Result<Self, String> {
        Self::new(
            d.positions,
            d.normals,
            d.uvs,
            d.indices,
            to_world,
            flip_normals,
            face_normals,
        )
        .map_err(|e| format!("{}: {e}", path.display()))
    }

    /// Load a Wavefront OBJ file (see [`TriangleMesh::new`] for the semantics).
    pub fn load_obj(
        path: &Path,
        to_world: Transform,
        flip_normals: bool,
        face_normals: bool,
    ) -> Result<Self, String> {
        Self::from_file_data(
            path,
            super::obj::read_obj(path)?,
            to_world,
            flip_normals,
            face_normals,
        )
    }

    /// Load a PLY file, ascii or binary (see [`TriangleMesh::new`] for the semantics).
    pub fn load_ply(
        path: &Path,
        to_world: Transform,
        flip_normals: bool,
        face_normals: bool,
    ) -> Result<Self, String> {
        Self::from_file_data(
            path,
            super::ply::read_ply(path)?,
            to_world,
            flip_normals,
            face_normals,
        )
    }

    /// Number of triangles.
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.indices.len()
    }

    /// Render-space vertex positions.
    #[must_use]
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// Render-space bounds.
    #[must_use]
    pub fn bounds(&self) -> Bounds3 {
        self.bounds
    }

    /// Total area.
    #[must_use]
    pub fn area(&self) -> f32 {
        self.area
    }

    #[inline]
    /// The corners of triangle `i`.
    #[must_use]
    pub fn corners(&self, i: u32) -> [Vec3; 3] {
        // Written out rather than `[u32; 3]::map`, which the compiler does not always inline
        // here (it showed as its own 4 % in profiles of the Cornell box).
        let [a, b, c] = self.indices[i as usize];
        [
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        ]
    }

    /// Bounds of triangle `i`.
    #[must_use]
    pub fn triangle_bounds(&self, i: u32) -> Bounds3 {
        let [p0, p1, p2] = self.corners(i);
        Bounds3::new(p0, p1).with_point(p2)
    }

    /// The common unit normal when every triangle lies in one plane facing one way (a quad
    /// light from an OBJ file), else `None`.
    #[must_use]
    pub fn planar_normal(&self) -> Option<Vec3> {
        /// |n_i · n_0| above this counts as parallel.
        const PARALLEL: f32 = 0.9999;
        let n0 = self.face_normal(0);
        if !n0.is_finite() {
            return None;
        }
        let p0 = self.corners(0)[0];
        let size = self.bounds.diagonal().length();
        for i in 0..self.indices.len() as u32 {
            let n = self.face_normal(i);
            // Same orientation and same plane (vertices at distance ≈ 0 from n0's plane).
            let in_plane = self
                .corners(i)
                .iter()
                .all(|&p| (p - p0).dot(n0).abs() <= 1e-4 * size);
            if !(n.dot(n0) > PARALLEL) || !in_plane {
                return None;
            }
        }
        Some(n0)
    }

    /// Winding normal of triangle `i`, after `flip_normals`.
    pub(crate) fn face_normal(&self, i: u32) -> Vec3 {
        let [p0, p1, p2] = self.corners(i);
        let n = (p1 - p0).cross(p2 - p0).normalize();
        if self.flip_normals { -n } else { n }
    }

    /// The point and geometric normal of [`TriangleMesh::surface_hit`].
    #[must_use]
    pub fn point_normal(&self, i: u32, h: PrimitiveHit) -> (Vec3, Vec3) {
        let [p0, p1, p2] = self.corners(i);
        let (b1, b2) = (h.st.x, h.st.y);
        let b0 = 1.0 - b1 - b2;
        (b0 * p0 + b1 * p1 + b2 * p2, self.face_normal(i))
    }

    /// Point, normals, uv and ∂p/∂u of triangle `i` at barycentrics (b1, b2).
    fn surface_at(&self, i: u32, b1: f32, b2: f32) -> (Vec3, Vec3, Vec3, Vec2, Vec3) {
        let tri = self.indices[i as usize];
        let [p0, p1, p2] = self.corners(i);
        let b0 = 1.0 - b1 - b2;
        let p = b0 * p0 + b1 * p1 + b2 * p2;
        let ng = self.face_normal(i);
        let mut ns = ng;
        if let Some(n) = &self.normals {
            let [n0, n1, n2] = tri.map(|v| n[v as usize]);
            let mut s = (b0 * n0 + b1 * n1 + b2 * n2).normalize_or_zero();
            if self.flip_normals {
                s = -s;
            }
            // Keep ns in ng's hemisphere (our convention; Mitsuba leaves it as interpolated).
            if s != Vec3::ZERO {
                ns = if s.dot(ng) < 0.0 { -s } else { s };
            }
        }
        let (uv, t) = match &self.uvs {
            Some(uvs) => {
                let t = tri.map(|v| uvs[v as usize]);
                (b0 * t[0] + b1 * t[1] + b2 * t[2], t)
            }
            None => (Vec2::new(b1, b2), [Vec2::ZERO, Vec2::X, Vec2::Y]),
        };
        // ∂p/∂u from the uv parameterisation (pbrt-v4 `Triangle::InteractionFromIntersection`).
        let (duv02, duv12) = (t[0] - t[2], t[1] - t[2]);
        let det = duv02.x * duv12.y - duv02.y * duv12.x;
        let dpdu = if det.abs() > 1e-12 {
            (duv12.y * (p0 - p2) - duv02.y * (p1 - p2)) / det
        } else {
            p1 - p0
        };
        (p, ng, ns, uv, dpdu)
    }

    /// Triangle `i` as its first vertex and two edges, what [`Triangle::intersect_t`] needs.
    #[must_use]
    #[inline]
    pub fn triangle(&self, i: u32) -> Triangle {
        let [p0, p1, p2] = self.corners(i);
        Triangle {
            p0,
            e1: p1 - p0,
            e2: p2 - p0,
        }
    }

    /// Möller–Trumbore intersection with triangle `i` for t in (0, `t_max`): t and the
    /// barycentrics (b1, b2).
    #[must_use]
    #[inline]
    pub fn intersect_triangle_t(&self, i: u32, ray: &Ray, t_max: f32) -> Option<PrimitiveHit> {
        self.triangle(i).intersect_t(ray, t_max)
    }

    /// The surface hit of triangle `i` at a [`TriangleMesh::intersect_triangle_t`] result.
    #[must_use]
    pub fn surface_hit(&self, i: u32, h: PrimitiveHit) -> SurfaceHit {
        let (p, ng, ns, uv, dpdu) = self.surface_at(i, h.st.x, h.st.y);
        SurfaceHit {
            t: h.t,
            p,
            ng,
            ns,
            uv,
            dpdu,
            prim: i,
        }
    }

    /// Möller–Trumbore intersection with triangle `i` for t in (0, `t_max`).
    #[must_use]
    pub fn intersect_triangle(&self, i: u32, ray: &Ray, t_max: f32) -> Option<SurfaceHit> {
        let h = self.intersect_triangle_t(i, ray, t_max)?;
        Some(self.surface_hit(i, h))
    }

    /// Uniform point by area on triangle `i` (density per unit area: 1/its area).
    #[must_use]
    pub fn sample_triangle(&self, i: u32, u: Vec2) -> ShapeSample {
        let [_, b1, b2] = sample_uniform_triangle(u);
        let (p, ng, _, uv, _) = self.surface_at(i, b1, b2);
        let [p0, p1, p2] = self.corners(i);
        ShapeSample {
            p,
            n: ng,
            uv,
            pdf: 1.0 / (0.5 * (p1 - p0).cross(p2 - p0).length()),
        }
    }

    /// Uniform point by area: `uc` picks the triangle from the area CDF, `u` the point.
    #[must_use]
    pub fn sample_area(&self, u: Vec2, uc: f32) -> ShapeSample {
        let i = self
            .area_cdf
            .partition_point(|&c| c <= uc)
            .min(self.indices.len() - 1);
        let [_, b1, b2] = sample_uniform_triangle(u);
        let (p, ng, _, uv, _) = self.surface_at(i as u32, b1, b2);
        ShapeSample {
            p,
            n: ng,
            uv,
            pdf: 1.0 / self.area,
        }
    }
}

/// Angle-weighted vertex normals (Mitsuba `Mesh::recompute_vertex_normals`); zero for
/// vertices no triangle uses.
fn vertex_normals(positions: &[Vec3], indices: &[[u32; 3]]) -> Vec<Vec3> {
    let mut normals = vec![Vec3::ZERO; positions.len()];
    for tri in indices {
        let v = tri.map(|i| positions[i as usize]);
        let n = (v[1] - v[0]).cross(v[2] - v[0]).normalize_or_zero();
        for j in 0..3 {
            let a = (v[(j + 1) % 3] - v[j]).normalize_or_zero();
            let b = (v[(j + 2) % 3] - v[j]).normalize_or_zero();
            normals[tri[j] as usize] += n * a.angle_between(b);
        }
    }
    normals.iter().map(|n| n.normalize_or_zero()).collect()
}

/// Object-space mesh data as read from a file.
pub(super) struct MeshData {
    pub positions: Vec<Vec3>,
    pub normals: Option<Vec<Vec3>>,
    pub uvs: Option<Vec<Vec2>>,
    pub indices: Vec<[u32; 3]>,
}
