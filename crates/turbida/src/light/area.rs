//! Mitsuba 3 `area`: a shape emitting constant radiance from the side its normal points to
//! (Mitsuba's area lights are one-sided: `cos_theta(si.wi) > 0`). Textured radiance
//! (evaluated at the hit's uv) is future work; `uv` is already plumbed through `l`.

use std::sync::Arc;

use super::emitter_tree::{EmitterTree, EmitterTriangle};
use super::{LightLiSample, LightSampleContext};
use crate::math::{Vec2, Vec3};
use crate::shape::Shape;
use crate::spectrum::{SampledSpectrum, SampledWavelengths, Spectrum};

/// Meshes of at most this many triangles are sampled among the triangles that face the
/// reference point (see [`AreaLight::sample_li`]); larger ones through a tree over their
/// triangles by the estimated irradiance of each ([`EmitterTree`]). Mitsuba samples both by
/// area over the whole mesh.
pub const FACING_MAX_TRIANGLES: usize = 32;

/// A triangle of a small emitting mesh: a point of its plane, its normal and its area.
#[derive(Clone, Copy, Debug)]
struct FacingTriangle {
    p0: Vec3,
    n: Vec3,
    area: f32,
}

/// Area light on a shape.
#[derive(Clone, Debug)]
pub struct AreaLight {
    /// The emitting shape (shared with the scene geometry).
    pub shape: Arc<Shape>,
    /// Emitted radiance (give RGB as `RgbKind::Illuminant`).
    pub radiance: Spectrum,
    /// The triangles of a mesh of at most [`FACING_MAX_TRIANGLES`].
    facing: Option<Arc<[FacingTriangle]>>,
    /// The tree over the triangles of a larger mesh.
    tree: Option<Arc<EmitterTree>>,
}

impl AreaLight {
    /// An area light emitting `radiance` from `shape`.
    #[must_use]
    pub fn new(shape: Arc<Shape>, radiance: Spectrum) -> Self {
        let facing = match &*shape {
            Shape::Mesh(m) if m.triangle_count() <= FACING_MAX_TRIANGLES => Some(
                (0..m.triangle_count() as u32)
                    .map(|i| {
                        let [p0, p1, p2] = m.corners(i);
                        let c = (p1 - p0).cross(p2 - p0);
                        let n = m
                            .point_normal(
                                i,
                                crate::shape::PrimitiveHit {
                                    t: 0.0,
                                    st: Vec2::ZERO,
                                },
                            )
                            .1;
                        FacingTriangle {
                            p0,
                            n,
                            area: 0.5 * c.length(),
                        }
                    })
                    .collect(),
            ),
            _ => None,
        };
        let tree = match &*shape {
            Shape::Mesh(m) if m.triangle_count() > FACING_MAX_TRIANGLES => {
                let tris: Vec<EmitterTriangle> = (0..m.triangle_count() as u32)
                    .map(|i| {
                        let [p0, p1, p2] = m.corners(i);
                        EmitterTriangle {
                            bounds: m.triangle_bounds(i),
                            n: m.face_normal(i),
                            area: 0.5 * (p1 - p0).cross(p2 - p0).length(),
                        }
                    })
                    .collect();
                Some(Arc::new(EmitterTree::new(&tris)))
            }
            _ => None,
        };
        Self {
            shape,
            radiance,
            facing,
            tree,
        }
    }

    /// The area of the triangles of a small mesh whose emitting side `p` lies on, into
    /// `areas` (0 for the others), and their sum.
    fn facing_areas(
        tris: &[FacingTriangle],
        p: Vec3,
        areas: &mut [f32; FACING_MAX_TRIANGLES],
    ) -> f32 {
        let mut total = 0.0;
        for (a, t) in areas.iter_mut().zip(tris) {
            *a = if t.n.dot(p - t.p0) > 0.0 && t.area.is_finite() {
                t.area
            } else {
                0.0
            };
            total += *a;
        }
        total
    }

    /// Radiance leaving `p` (normal `n`) in direction `w`: zero behind the surface.
    #[must_use]
    pub fn l(
        &self,
        _p: Vec3,
        n: Vec3,
        _uv: Vec2,
        w: Vec3,
        wl: &SampledWavelengths,
    ) -> SampledSpectrum {
        if n.dot(w) <= 0.0 {
            SampledSpectrum::ZERO
        } else {
            self.radiance.sample(wl)
        }
    }

    pub(super) fn sample_li(
        &self,
        ctx: &LightSampleContext,
        u: Vec2,
        uc: f32,
        wl: &SampledWavelengths,
    ) -> Option<LightLiSample> {
        let ss = match (&self.facing, &*self.shape) {
            // A small mesh: a triangle among those whose emitting side faces p, by area, then
            // a uniform point on it: density 1/(their area) per unit area. A closed mesh shows
            // at most half its area to any point, and a point behind a triangle gets no light
            // from it (area lights are one-sided), so sampling all of it wasted half the
            // samples or more (the angled cube of Mitsuba's area-light scenes: 3 of 6 faces).
            (Some(tris), Shape::Mesh(mesh)) => {
                let mut areas = [0.0; FACING_MAX_TRIANGLES];
                let total = Self::facing_areas(tris, ctx.p, &mut areas);
                if !(total > 0.0) {
                    return None;
                }
                let target = uc * total;
                let mut acc = 0.0;
                let mut pick = None;
                for (i, &a) in areas[..tris.len()].iter().enumerate() {
                    if a > 0.0 {
                        pick = Some(i);
                        acc += a;
                        if target < acc {
                            break;
                        }
                    }
                }
                let s = mesh.sample_triangle(pick? as u32, u);
                let d = s.p - ctx.p;
                let dist2 = d.length_squared();
                let cos_light = s.n.dot(d).abs() / dist2.sqrt();
                let pdf = dist2 / (cos_light * total);
                if !(pdf > 0.0 && pdf.is_finite()) {
                    return None;
                }
                crate::shape::ShapeSample { pdf, ..s }
            }
            // A larger mesh: a triangle from the tree, then a uniform point on it.
            (None, Shape::Mesh(mesh)) if self.tree.is_some() => {
                let tree = self.tree.as_ref()?;
                let (i, pmf) = tree.sample(ctx.p, ctx.n, uc)?;
                let s = mesh.sample_triangle(i, u);
                let d = s.p - ctx.p;
                let dist2 = d.length_squared();
                let cos_light = s.n.dot(d).abs() / dist2.sqrt();
                let pdf = pmf * s.pdf * dist2 / cos_light;
                if !(pdf > 0.0 && pdf.is_finite()) {
                    return None;
                }
                crate::shape::ShapeSample { pdf, ..s }
            }
            _ => self.shape.sample_solid_angle(ctx.p, u, uc)?,
        };
        if ss.pdf.is_nan() || ss.pdf <= 0.0 {
            return None;
        }
        let wi = (ss.p - ctx.p).try_normalize()?;
        let l = self.l(ss.p, ss.n, ss.uv, -wi, wl);
        // No radiance (back side): skip the shadow ray, as pbrt-v4 `DiffuseAreaLight::SampleLi`.
        if l.is_zero() {
            return None;
        }
        Some(LightLiSample {
            l,
            wi,
            pdf: ss.pdf,
            p_light: ss.p,
            is_delta: false,
        })
    }

    /// Solid-angle density of [`Self::sample_li`] at the point `p_hit` (normal `n_hit`) of
    /// primitive `prim` (a mesh's triangle; 0 for other shapes).
    pub(super) fn pdf_li(
        &self,
        ctx: &LightSampleContext,
        p_hit: Vec3,
        n_hit: Vec3,
        prim: u32,
    ) -> f32 {
        if let (Some(tree), Shape::Mesh(mesh)) = (&self.tree, &*self.shape) {
            if prim as usize >= mesh.triangle_count() {
                return 0.0;
            }
            let [p0, p1, p2] = mesh.corners(prim);
            let area = 0.5 * (p1 - p0).cross(p2 - p0).length();
            let d = p_hit - ctx.p;
            let dist2 = d.length_squared();
            let cos_light = n_hit.dot(d).abs() / dist2.sqrt();
            let pdf = tree.pmf(ctx.p, ctx.n, prim) * dist2 / (cos_light * area);
            return if pdf.is_finite() { pdf } else { 0.0 };
        }
        if let Some(tris) = &self.facing {
            let mut areas = [0.0; FACING_MAX_TRIANGLES];
            let total = Self::facing_areas(tris, ctx.p, &mut areas);
            let d = p_hit - ctx.p;
            let dist2 = d.length_squared();
            let cos_light = n_hit.dot(d).abs() / dist2.sqrt();
            let pdf = dist2 / (cos_light * total);
            return if total > 0.0 && pdf.is_finite() {
                pdf
            } else {
                0.0
            };
        }
        self.shape.pdf_solid_angle(ctx.p, p_hit, n_hit)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::light::test_util::wl;
    use crate::sampling::chi2::{Chi2Test, SphericalDomain};

    /// χ² histogram resolution (cos θ × φ).
    const RES: (usize, usize) = (21, 41);
    /// Samples per χ² test.
    const N_SAMPLES: usize = 200_000;
    /// Centre of the unit test sphere: on the equator of the χ² parameterisation, where its
    /// cone of directions spans several bins in both cos θ and φ.
    const SPHERE_C: Vec3 = Vec3::new(3.0, 0.0, 0.0);
    /// Midpoint grid per χ² cell: the sphere's silhouette cuts through cells.
    const SILHOUETTE_SUB: usize = 64;
    /// The same for the tree test, whose pdf costs a query of every triangle.
    const TREE_SUB: usize = 40;
    /// Significance level.
    const ALPHA: f64 = 0.01;
    /// Fixed seed.
    const SEED: u64 = 5;

    #[test]
    fn emits_on_the_normal_side_only() {
        let l = AreaLight::new(Arc::new(test_sphere()), Spectrum::Constant(2.0));
        let (p, n, uv) = (Vec3::ZERO, Vec3::Z, Vec2::ZERO);
        assert_eq!(
            l.l(p, n, uv, Vec3::new(0.0, 0.6, 0.8), &wl()),
            SampledSpectrum::splat(2.0)
        );
        assert!(l.l(p, n, uv, Vec3::new(0.0, 0.6, -0.8), &wl()).is_zero());
        assert!(l.l(p, n, uv, Vec3::X, &wl()).is_zero());
    }

    /// The shape for the χ² test: a unit sphere at (0, 0, 3) seen from the origin, so every
    /// sampled point faces the reference point.
    fn test_sphere() -> Shape {
        Shape::Sphere(
            crate::shape::Sphere::new(SPHERE_C, 1.0, crate::math::Transform::IDENTITY, false)
                .unwrap(),
        )
    }

    #[test]
    fn chi2_sample_li_vs_pdf_li() {
        let l = AreaLight::new(Arc::new(test_sphere()), Spectrum::Constant(1.0));
        let ctx = LightSampleContext {
            p: Vec3::ZERO,
            n: Vec3::ZERO,
        };
        let n_ok = std::cell::Cell::new(0usize);
        let t =
            Chi2Test::new(SphericalDomain, RES, N_SAMPLES, SEED).with_subdivisions(SILHOUETTE_SUB);
        let r = t.run(
            |u| {
                let s = l.sample_li(&ctx, u, 0.5, &wl())?;
                n_ok.set(n_ok.get() + 1);
                // The pdf reported must equal pdf_li at the sampled point.
                let pdf = l.pdf_li(&ctx, s.p_light, (s.p_light - SPHERE_C).normalize(), 0);
                assert!(
                    (pdf - s.pdf).abs() <= 1e-3 * s.pdf,
                    "pdf {} vs pdf_li {pdf}",
                    s.pdf
                );
                Some(s.wi)
            },
            |w| {
                // Where the ray from the origin along w first hits the sphere (|p − c| = 1).
                let c = SPHERE_C;
                let b = w.dot(c);
                let disc = b * b - (c.length_squared() - 1.0);
                // No hit, or the sphere lies behind the origin along w.
                if disc < 0.0 || b - disc.sqrt() <= 0.0 {
                    return 0.0;
                }
                let p = w * (b - disc.sqrt());
                l.pdf_li(&ctx, p, (p - c).normalize(), 0)
            },
        );
        assert!(n_ok.get() > N_SAMPLES / 2, "only {} samples", n_ok.get());
        r.assert_pass(ALPHA, "area light (sphere)");
    }

    /// A small emitting mesh: Mitsuba's cube (12 triangles), scaled to a box of unequal faces,
    /// rotated and moved to (3, 0.5, −0.3) and seen from the origin, so that three of its
    /// faces, of three sizes, face the point. Sampling
    /// chooses among the facing triangles with the uniform `uc` of its own stream.
    fn test_cube() -> crate::shape::TriangleMesh {
        let t = crate::math::Transform::translate(Vec3::new(3.0, 0.5, -0.3))
            .compose(&crate::math::Transform::rotate(
                Vec3::new(1.0, 2.0, 0.5),
                35.0,
            ))
            .compose(&crate::math::Transform::scale(Vec3::new(0.6, 0.3, 0.9)));
        crate::shape::TriangleMesh::cube(t, false).unwrap()
    }

    /// Whether the sample's pdf is `pdf_li` at its point for some triangle whose plane passes
    /// through it (the triangle it was drawn on; on a shared edge either).
    fn pdf_of_a_face_through(
        l: &AreaLight,
        ctx: &LightSampleContext,
        mesh: &crate::shape::TriangleMesh,
        s: &LightLiSample,
    ) -> bool {
        (0..mesh.triangle_count() as u32)
            .map(|i| {
                let [p0, p1, p2] = mesh.corners(i);
                (i, p0, (p1 - p0).cross(p2 - p0).normalize())
            })
            .filter(|(_, p0, n)| n.dot(s.p_light - *p0).abs() < 1e-5)
            .any(|(i, _, n)| (l.pdf_li(ctx, s.p_light, n, i) - s.pdf).abs() <= 1e-3 * s.pdf)
    }

    /// χ² of the facing-triangle sampling of a small mesh against `pdf_li`, with
    /// sample pdf == `pdf_li` at the sample and every sample on a facing triangle.
    #[test]
    fn chi2_small_mesh_samples_its_facing_triangles() {
        let mesh = test_cube();
        assert!(mesh.triangle_count() <= FACING_MAX_TRIANGLES);
        let l = AreaLight::new(Arc::new(Shape::Mesh(mesh.clone())), Spectrum::Constant(1.0));
        let ctx = LightSampleContext {
            p: Vec3::ZERO,
            n: Vec3::ZERO,
        };
        let uc_rng = std::cell::RefCell::new(crate::sampling::Pcg32::new(SEED, 9));
        let n_ok = std::cell::Cell::new(0usize);
        let t =
            Chi2Test::new(SphericalDomain, RES, N_SAMPLES, SEED).with_subdivisions(SILHOUETTE_SUB);
        let first_hit = |w: Vec3| {
            let ray = crate::math::Ray::new(Vec3::ZERO, w);
            (0..mesh.triangle_count() as u32)
                .filter_map(|i| mesh.intersect_triangle(i, &ray, f32::INFINITY))
                .min_by(|a, b| a.t.total_cmp(&b.t))
        };
        let r = t.run(
            |u| {
                let uc = uc_rng.borrow_mut().uniform();
                let s = l.sample_li(&ctx, u, uc, &wl())?;
                n_ok.set(n_ok.get() + 1);
                let h = first_hit(s.wi).expect("a sampled direction hits the cube");
                assert!(h.ng.dot(-s.wi) > 0.0, "a sample on a triangle facing away");
                // The pdf reported equals pdf_li there (on an edge, either face's: u on the
                // unit square's border puts the point on a triangle's edge).
                assert!(
                    pdf_of_a_face_through(&l, &ctx, &mesh, &s),
                    "pdf {} is pdf_li with no face through the point",
                    s.pdf
                );
                Some(s.wi)
            },
            |w| first_hit(w).map_or(0.0, |h| l.pdf_li(&ctx, h.p, h.ng, h.prim)),
        );
        // Every sample lands on a face that emits towards the origin.
        assert_eq!(n_ok.get(), N_SAMPLES, "samples without a facing triangle");
        r.assert_pass(ALPHA, "area light (small mesh, facing triangles)");
    }

    /// A mesh larger than [`FACING_MAX_TRIANGLES`]: a UV sphere of 12 × 6 quads (radius 1
    /// at [`SPHERE_C`]; 120 triangles), wound so that its normals point out.
    fn test_uv_sphere() -> crate::shape::TriangleMesh {
        const N_PHI: u32 = 12;
        const N_THETA: u32 = 6;
        let mut positions = Vec::new();
        for i in 0..=N_THETA {
            let theta = std::f32::consts::PI * i as f32 / N_THETA as f32;
            // Exact poles: the triangles that meet there are degenerate and dropped, not
            // slivers with arbitrary normals.
            let sin_theta = if i == 0 || i == N_THETA {
                0.0
            } else {
                theta.sin()
            };
            for j in 0..N_PHI {
                let phi = std::f32::consts::TAU * j as f32 / N_PHI as f32;
                positions.push(
                    SPHERE_C + Vec3::new(sin_theta * phi.cos(), sin_theta * phi.sin(), theta.cos()),
                );
            }
        }
        let at = |i: u32, j: u32| i * N_PHI + j % N_PHI;
        let mut indices = Vec::new();
        for i in 0..N_THETA {
            for j in 0..N_PHI {
                let (a, b, c, d) = (at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i + 1, j));
                indices.push([a, d, c]);
                indices.push([a, c, b]);
            }
        }
        crate::shape::TriangleMesh::new(
            positions,
            None,
            None,
            indices,
            crate::math::Transform::IDENTITY,
            false,
            true,
        )
        .unwrap()
    }

    /// χ² of the tree sampling of a larger mesh against `pdf_li` (at the first hit of each
    /// direction, with that triangle's index), with the sample's pdf == `pdf_li` there; the
    /// sphere is convex, so every sample that faces the point is the first hit along its
    /// direction.
    #[test]
    fn chi2_large_mesh_samples_its_tree() {
        let mesh = test_uv_sphere();
        assert!(mesh.triangle_count() > FACING_MAX_TRIANGLES);
        let l = AreaLight::new(Arc::new(Shape::Mesh(mesh.clone())), Spectrum::Constant(1.0));
        assert!(l.tree.is_some());
        let first_hit = |w: Vec3| {
            let ray = crate::math::Ray::new(Vec3::ZERO, w);
            (0..mesh.triangle_count() as u32)
                .filter_map(|i| mesh.intersect_triangle(i, &ray, f32::INFINITY))
                .min_by(|a, b| a.t.total_cmp(&b.t))
        };
        // In a medium (no normal) and on a surface whose normal is tilted from the sphere.
        for n in [Vec3::ZERO, Vec3::new(0.6, 0.8, 0.0)] {
            let ctx = LightSampleContext { p: Vec3::ZERO, n };
            let uc_rng = std::cell::RefCell::new(crate::sampling::Pcg32::new(SEED, 10));
            let n_ok = std::cell::Cell::new(0usize);
            // Samples whose first hit is a neighbouring triangle (on a shared edge).
            let n_edge = std::cell::Cell::new(0usize);
            let t =
                Chi2Test::new(SphericalDomain, RES, N_SAMPLES, SEED).with_subdivisions(TREE_SUB);
            let r = t.run(
                |u| {
                    let uc = uc_rng.borrow_mut().uniform();
                    let s = l.sample_li(&ctx, u, uc, &wl())?;
                    n_ok.set(n_ok.get() + 1);
                    let h = first_hit(s.wi).expect("a sampled direction hits the sphere");
                    assert!((h.p - s.p_light).length() < 1e-4, "the sample is hidden");
                    // The sample's triangle: the hit's, or on an edge a neighbour's.
                    assert!(
                        pdf_of_a_face_through(&l, &ctx, &mesh, &s),
                        "pdf {} is pdf_li of no face through the point",
                        s.pdf
                    );
                    if (l.pdf_li(&ctx, h.p, h.ng, h.prim) - s.pdf).abs() > 1e-3 * s.pdf {
                        n_edge.set(n_edge.get() + 1);
                    }
                    Some(s.wi)
                },
                |w| first_hit(w).map_or(0.0, |h| l.pdf_li(&ctx, h.p, h.ng, h.prim)),
            );
            assert!(n_ok.get() > N_SAMPLES / 2, "only {} samples", n_ok.get());
            assert!(
                n_edge.get() < N_SAMPLES / 1000,
                "{} samples hit a neighbour",
                n_edge.get()
            );
            r.assert_pass(ALPHA, "area light (large mesh, tree)");
        }
    }

    /// The density over directions integrates to 1 (midpoint rule over the sphere of
    /// directions), where sampling the whole mesh by area integrates to the share of its area
    /// that faces the point.
    #[test]
    fn small_mesh_density_integrates_to_one() {
        /// Grid cells per dimension (cos θ × φ) of the quadrature.
        const GRID: usize = 1500;
        let mesh = test_cube();
        let l = AreaLight::new(Arc::new(Shape::Mesh(mesh.clone())), Spectrum::Constant(1.0));
        let ctx = LightSampleContext {
            p: Vec3::ZERO,
            n: Vec3::ZERO,
        };
        let (mut integral, mut whole) = (0.0f64, 0.0f64);
        for i in 0..GRID {
            let z = -1.0 + 2.0 * (i as f32 + 0.5) / GRID as f32;
            for j in 0..GRID {
                let phi = 2.0 * std::f32::consts::PI * (j as f32 + 0.5) / GRID as f32;
                let r = (1.0 - z * z).max(0.0).sqrt();
                let w = Vec3::new(r * phi.cos(), r * phi.sin(), z);
                let ray = crate::math::Ray::new(Vec3::ZERO, w);
                if let Some(h) = (0..mesh.triangle_count() as u32)
                    .filter_map(|k| mesh.intersect_triangle(k, &ray, f32::INFINITY))
                    .min_by(|a, b| a.t.total_cmp(&b.t))
                {
                    integral += f64::from(l.pdf_li(&ctx, h.p, h.ng, h.prim));
                    whole += f64::from(l.shape.pdf_solid_angle(ctx.p, h.p, h.ng));
                }
            }
        }
        let dw = 4.0 * std::f64::consts::PI / (GRID * GRID) as f64;
        integral *= dw;
        whole *= dw;
        assert!((integral - 1.0).abs() < 5e-3, "∫ pdf dω = {integral}");
        let mut areas = [0.0; FACING_MAX_TRIANGLES];
        let tris = l.facing.as_ref().unwrap();
        let facing = AreaLight::facing_areas(tris, ctx.p, &mut areas);
        let share = f64::from(facing / mesh.area());
        assert!(share < 0.6, "the test point sees {share} of the area");
        assert!(
            (whole - share).abs() < 5e-3,
            "area sampling: ∫ pdf dω = {whole}, facing share {share}"
        );
    }
}
