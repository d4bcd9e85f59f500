//! Binned-SAH bounding volume hierarchy (pbrt-v4 `BVHAggregate`, §7.3): 12 bins per split,
//! flattened depth-first nodes, traversal ordered by the ray direction's sign.

use crate::math::{Bounds3, Ray, Vec3};
use crate::shape::{Shape, SurfaceHit};
use std::sync::Arc;

/// SAH bins per split (pbrt-v4 uses 12).
const N_BINS: usize = 12;
/// Leaves never hold more primitives than this.
const MAX_LEAF: usize = 8;
/// Cost of a traversal step relative to a primitive test (pbrt-v4: 1/2).
const TRAVERSAL_COST: f32 = 0.5;
/// Past this depth splits are by median count, so depth stays below `STACK` (each median
/// split halves the range, adding at most 32 levels).
const MEDIAN_DEPTH: usize = 48;
/// Traversal stack size.
const STACK: usize = 96;
/// Sub-ranges at least this long are built in parallel.
const PARALLEL_MIN: usize = 32 * 1024;

/// A primitive reference: shape index and primitive index within it (8 bytes).
#[derive(Clone, Copy, Debug)]
struct PrimRef {
    shape: u32,
    prim: u32,
}

/// Build-time record of a primitive.
#[derive(Clone, Copy)]
struct BuildPrim {
    bounds: Bounds3,
    centroid: Vec3,
    r: PrimRef,
}

/// Flattened node (32 bytes): a leaf holds `count` primitives from `offset`; an interior
/// node's first child follows it, its second child is at `offset`, and `axis` is its split.
#[derive(Clone, Copy, Debug)]
struct LinearNode {
    bounds: Bounds3,
    offset: u32,
    count: u16,
    axis: u8,
}

enum BuildNode {
    Leaf {
        bounds: Bounds3,
        first: usize,
        count: usize,
    },
    Interior {
        bounds: Bounds3,
        axis: u8,
        children: Box<[BuildNode; 2]>,
    },
}

/// The scene's shapes and a BVH over all their primitives.
#[derive(Clone, Debug)]
pub struct Aggregate {
    shapes: Vec<Arc<Shape>>,
    refs: Vec<PrimRef>,
    nodes: Vec<LinearNode>,
}

impl Aggregate {
    /// Build over every primitive of `shapes`; primitives with empty or non-finite bounds
    /// are skipped. Large sub-trees build in parallel (rayon).
    #[must_use]
    pub fn new(shapes: &[Arc<Shape>]) -> Self {
        let mut prims = Vec::new();
        for (s, shape) in shapes.iter().enumerate() {
            for i in 0..shape.primitive_count() as u32 {
                let b = shape.primitive_bounds(i);
                if b.is_empty() || !b.min.is_finite() || !b.max.is_finite() {
                    continue;
                }
                prims.push(BuildPrim {
                    bounds: b,
                    centroid: b.centroid(),
                    r: PrimRef {
                        shape: s as u32,
                        prim: i,
                    },
                });
            }
        }
        let mut nodes = Vec::new();
        if !prims.is_empty() {
            let root = build(&mut prims, 0, 0);
            nodes.reserve(2 * prims.len() / MAX_LEAF.max(1) + 1);
            flatten(&root, &mut nodes);
        }
        let refs = prims.iter().map(|p| p.r).collect();
        Self {
            shapes: shapes.to_vec(),
            refs,
            nodes,
        }
    }

    /// Bounds of everything.
    #[must_use]
    pub fn bounds(&self) -> Bounds3 {
        self.nodes.first().map_or(Bounds3::EMPTY, |n| n.bounds)
    }

    /// The shapes, indexed as in [`Aggregate::intersect`]'s result.
    #[must_use]
    pub fn shapes(&self) -> &[Arc<Shape>] {
        &self.shapes
    }

    /// Visit leaves the ray may reach, nearest first; `visit(prim_ref, t_max)` returns a new
    /// `t_max` if it found a closer hit and `true` to stop.
    fn traverse(
        &self,
        ray: &Ray,
        mut t_max: f32,
        mut visit: impl FnMut(PrimRef, f32) -> (f32, bool),
    ) {
        if self.nodes.is_empty() {
            return;
        }
        let inv_d = ray.d.recip();
        let dir_is_neg = [inv_d.x < 0.0, inv_d.y < 0.0, inv_d.z < 0.0];
        let mut stack = [0u32; STACK];
        let mut sp = 0;
        let mut current = 0usize;
        loop {
            let node = &self.nodes[current];
            if node.bounds.intersect(ray.o, inv_d, t_max).is_some() {
                if node.count > 0 {
                    let first = node.offset as usize;
                    for r in &self.refs[first..first + node.count as usize] {
                        let (t, stop) = visit(*r, t_max);
                        if stop {
                            return;
                        }
                        t_max = t;
                    }
                } else if dir_is_neg[node.axis as usize] {
                    // Visit the far-side (second) child first when the ray goes towards −axis.
                    stack[sp] = current as u32 + 1;
                    sp += 1;
                    current = node.offset as usize;
                    continue;
                } else {
                    stack[sp] = node.offset;
                    sp += 1;
                    current += 1;
                    continue;
                }
            }
            if sp == 0 {
                return;
            }
            sp -= 1;
            current = stack[sp] as usize;
        }
    }

    /// Closest hit with t in (0, `t_max`): the shape index and the hit.
    ///
    /// Candidates are tested for t alone; the [`SurfaceHit`] is built once, for the closest.
    #[must_use]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<(u32, SurfaceHit)> {
        let mut best = None;
        self.traverse(ray, t_max, |r, t_max| {
            match self.shapes[r.shape as usize].intersect_primitive_t(r.prim, ray, t_max) {
                Some(h) => {
                    best = Some((r, h));
                    (h.t, false)
                }
                None => (t_max, false),
            }
        });
        let (r, h) = best?;
        Some((
            r.shape,
            self.shapes[r.shape as usize].surface_hit(r.prim, ray, h),
        ))
    }

    /// Whether anything is hit with t in (0, `t_max`).
    #[must_use]
    pub fn occluded(&self, ray: &Ray, t_max: f32) -> bool {
        let mut hit = false;
        self.traverse(ray, t_max, |r, t_max| {
            hit = self.shapes[r.shape as usize]
                .intersect_primitive_t(r.prim, ray, t_max)
                .is_some();
            (t_max, hit)
        });
        hit
    }
}

/// Recursive binned-SAH build over `prims` (which it reorders); `first` is the offset of
/// `prims` in the full array.
fn build(prims: &mut [BuildPrim], first: usize, depth: usize) -> BuildNode {
    let bounds = prims.iter().fold(Bounds3::EMPTY, |b, p| b.union(p.bounds));
    let n = prims.len();
    let leaf = BuildNode::Leaf {
        bounds,
        first,
        count: n,
    };
    if n == 1 {
        return leaf;
    }
    let cb = prims
        .iter()
        .fold(Bounds3::EMPTY, |b, p| b.with_point(p.centroid));
    let axis = cb.max_axis();
    let (lo, hi) = (cb.min[axis], cb.max[axis]);
    let mid = if hi <= lo {
        // All centroids coincide: SAH cannot separate them.
        if n <= MAX_LEAF {
            return leaf;
        }
        n / 2
    } else if depth >= MEDIAN_DEPTH || n <= 2 {
        prims.select_nth_unstable_by(n / 2, |a, b| a.centroid[axis].total_cmp(&b.centroid[axis]));
        n / 2
    } else {
        let bin_of = |p: &BuildPrim| {
            let b = ((p.centroid[axis] - lo) / (hi - lo) * N_BINS as f32) as usize;
            b.min(N_BINS - 1)
        };
        let mut counts = [0usize; N_BINS];
        let mut boxes = [Bounds3::EMPTY; N_BINS];
        for p in prims.iter() {
            let b = bin_of(p);
            counts[b] += 1;
            boxes[b] = boxes[b].union(p.bounds);
        }
        // Sweep: cost of splitting after bin i, as below-count·area + above-count·area.
        let mut cost = [0.0f32; N_BINS - 1];
        let (mut acc_b, mut acc_n) = (Bounds3::EMPTY, 0usize);
        for i in 0..N_BINS - 1 {
            acc_b = acc_b.union(boxes[i]);
            acc_n += counts[i];
            cost[i] = acc_n as f32 * acc_b.surface_area();
        }
        let (mut acc_b, mut acc_n) = (Bounds3::EMPTY, 0usize);
        for i in (1..N_BINS).rev() {
            acc_b = acc_b.union(boxes[i]);
            acc_n += counts[i];
            cost[i - 1] += acc_n as f32 * acc_b.surface_area();
        }
        let (best, &min_cost) = cost
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))
            .unwrap_or((0, &0.0));
        let sa = bounds.surface_area();
        let split_cost = TRAVERSAL_COST + if sa > 0.0 { min_cost / sa } else { 0.0 };
        if n <= MAX_LEAF && split_cost >= n as f32 {
            return leaf;
        }
        let m = partition(prims, |p| bin_of(p) <= best);
        if m == 0 || m == n {
            prims.select_nth_unstable_by(n / 2, |a, b| {
                a.centroid[axis].total_cmp(&b.centroid[axis])
            });
            n / 2
        } else {
            m
        }
    };
    let (left, right) = prims.split_at_mut(mid);
    let (a, b) = if n >= PARALLEL_MIN {
        rayon::join(
            || build(left, first, depth + 1),
            || build(right, first + mid, depth + 1),
        )
    } else {
        (
            build(left, first, depth + 1),
            build(right, first + mid, depth + 1),
        )
    };
    BuildNode::Interior {
        bounds,
        axis: axis as u8,
        children: Box::new([a, b]),
    }
}

/// In-place partition; returns the number of elements for which `pred` holds (placed first).
fn partition(prims: &mut [BuildPrim], pred: impl Fn(&BuildPrim) -> bool) -> usize {
    let mut m = 0;
    for i in 0..prims.len() {
        if pred(&prims[i]) {
            prims.swap(i, m);
            m += 1;
        }
    }
    m
}

/// Depth-first flattening: an interior node's first child directly follows it.
fn flatten(node: &BuildNode, out: &mut Vec<LinearNode>) {
    match node {
        BuildNode::Leaf {
            bounds,
            first,
            count,
        } => {
            out.push(LinearNode {
                bounds: *bounds,
                offset: *first as u32,
                count: *count as u16,
                axis: 0,
            });
        }
        BuildNode::Interior {
            bounds,
            axis,
            children,
        } => {
            let me = out.len();
            out.push(LinearNode {
                bounds: *bounds,
                offset: 0,
                count: 0,
                axis: *axis,
            });
            flatten(&children[0], out);
            out[me].offset = out.len() as u32;
            flatten(&children[1], out);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Transform;
    use crate::sampling::{Pcg32, sample_uniform_sphere};
    use crate::shape::{Sphere, TriangleMesh};

    /// Rays per comparison test.
    const N_RAYS: usize = 10_000;
    /// Fixed seed.
    const SEED: u64 = 99;

    /// Random triangles of edge ≲ `size` in [-2,2]³, random spheres and a flipped cube.
    fn random_scene(
        rng: &mut Pcg32,
        n_tris: usize,
        size: f32,
        n_spheres: usize,
    ) -> Vec<Arc<Shape>> {
        let mut p = Vec::new();
        let mut idx = Vec::new();
        for i in 0..n_tris as u32 {
            let c = 4.0 * Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) - 2.0;
            for _ in 0..3 {
                p.push(c + size * (Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) - 0.5));
            }
            idx.push([3 * i, 3 * i + 1, 3 * i + 2]);
        }
        let t = Transform::IDENTITY;
        let mut shapes = vec![Arc::new(Shape::Mesh(
            TriangleMesh::new(p, None, None, idx, t, false, false).unwrap(),
        ))];
        for _ in 0..n_spheres {
            let c = 4.0 * Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) - 2.0;
            let s = Sphere::new(c, 0.05 + 0.2 * rng.uniform(), t, false).unwrap();
            shapes.push(Arc::new(Shape::Sphere(s)));
        }
        shapes.push(Arc::new(Shape::Mesh(TriangleMesh::cube(t, true).unwrap())));
        shapes
    }

    fn brute_force(shapes: &[Arc<Shape>], ray: &Ray, t_max: f32) -> Option<(u32, SurfaceHit)> {
        let mut best: Option<(u32, SurfaceHit)> = None;
        for (s, shape) in shapes.iter().enumerate() {
            for i in 0..shape.primitive_count() as u32 {
                let t = best.map_or(t_max, |b| b.1.t);
                if let Some(h) = shape.intersect_primitive(i, ray, t) {
                    best = Some((s as u32, h));
                }
            }
        }
        best
    }

    #[test]
    fn bvh_matches_brute_force() {
        let mut rng = Pcg32::new(SEED, 0);
        let shapes = random_scene(&mut rng, 3000, 0.3, 40);
        let bvh = Aggregate::new(&shapes);
        let (mut hits, mut occl) = (0, 0);
        for k in 0..N_RAYS {
            let o = 6.0 * Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) - 3.0;
            let ray = Ray::new(o, sample_uniform_sphere(rng.uniform2()));
            let t_max = if k % 2 == 0 {
                f32::INFINITY
            } else {
                4.0 * rng.uniform()
            };
            let a = bvh.intersect(&ray, t_max);
            let b = brute_force(&shapes, &ray, t_max);
            match (a, b) {
                (Some((sa, ha)), Some((sb, hb))) => {
                    assert!(
                        sa == sb && ha.prim == hb.prim && ha.t == hb.t,
                        "ray {k}: {a:?} vs {b:?}"
                    );
                    hits += 1;
                }
                (None, None) => {}
                _ => panic!("ray {k}: bvh {a:?} vs brute force {b:?}"),
            }
            let o = bvh.occluded(&ray, t_max);
            assert_eq!(o, b.is_some(), "ray {k}: occluded");
            occl += usize::from(o);
        }
        // Both outcomes must be well represented for the test to mean anything.
        assert!(hits > N_RAYS / 5 && hits < N_RAYS * 4 / 5, "{hits} hits");
        assert_eq!(occl, hits);
        let b = bvh.bounds();
        for s in &shapes {
            assert!(b.contains(s.bounds().min) && b.contains(s.bounds().max));
        }
    }

    #[test]
    fn bvh_handles_empty_and_coincident_scenes() {
        let empty = Aggregate::new(&[]);
        let ray = Ray::new(Vec3::ZERO, Vec3::Z);
        assert!(empty.intersect(&ray, f32::INFINITY).is_none());
        assert!(!empty.occluded(&ray, f32::INFINITY));
        assert!(empty.bounds().is_empty());
        // 100 copies of one triangle: centroids coincide, so SAH cannot split.
        let p = vec![
            Vec3::new(-1.0, -1.0, 1.0),
            Vec3::new(1.0, -1.0, 1.0),
            Vec3::new(0.0, 1.0, 1.0),
        ];
        let idx = vec![[0, 1, 2]; 100];
        let m = TriangleMesh::new(p, None, None, idx, Transform::IDENTITY, false, false).unwrap();
        let bvh = Aggregate::new(&[Arc::new(Shape::Mesh(m))]);
        let (s, h) = bvh.intersect(&ray, f32::INFINITY).unwrap();
        assert!(s == 0 && (h.t - 1.0).abs() < 1e-6);
        assert!(bvh.occluded(&ray, 2.0) && !bvh.occluded(&ray, 0.5));
    }

    /// Time the build over `shapes` and the closest-hit throughput of `rays`.
    fn bench(what: &str, shapes: &[Arc<Shape>], rays: &[Ray]) {
        let t0 = std::time::Instant::now();
        let bvh = Aggregate::new(shapes);
        let build = t0.elapsed();
        let t0 = std::time::Instant::now();
        let hits = rays
            .iter()
            .filter(|r| bvh.intersect(r, f32::INFINITY).is_some())
            .count();
        let dt = t0.elapsed().as_secs_f64();
        println!(
            "{what}: build {build:?} ({} nodes); {:.3} M rays/s single-threaded ({hits} of {} hit)",
            bvh.nodes.len(),
            rays.len() as f64 / dt / 1e6,
            rays.len()
        );
    }

    /// Build time and ray throughput for 1 M triangles, as a tessellated height field and as
    /// a random soup: `cargo test -p turbida bvh_bench -- --ignored --nocapture`.
    #[test]
    #[ignore = "benchmark"]
    fn bvh_bench_1m_triangles() {
        const N_RAYS: usize = 200_000;
        const GRID: u32 = 708; // 2·707² ≈ 1 M triangles
        let mut rng = Pcg32::new(SEED, 1);
        let mut p = Vec::new();
        let mut idx = Vec::new();
        for j in 0..GRID {
            for i in 0..GRID {
                let (x, y) = (
                    4.0 * i as f32 / (GRID - 1) as f32 - 2.0,
                    4.0 * j as f32 / (GRID - 1) as f32 - 2.0,
                );
                p.push(Vec3::new(x, y, 0.3 * (3.0 * x).sin() * (2.0 * y).cos()));
                if i + 1 < GRID && j + 1 < GRID {
                    let v = j * GRID + i;
                    idx.push([v, v + 1, v + GRID + 1]);
                    idx.push([v, v + GRID + 1, v + GRID]);
                }
            }
        }
        let t = Transform::IDENTITY;
        let grid = [Arc::new(Shape::Mesh(
            TriangleMesh::new(p, None, None, idx, t, false, false).unwrap(),
        ))];
        let rays: Vec<Ray> = (0..N_RAYS)
            .map(|_| {
                let o = Vec3::new(4.0 * rng.uniform() - 2.0, 4.0 * rng.uniform() - 2.0, 1.0);
                Ray::new(o, sample_uniform_sphere(rng.uniform2()))
            })
            .collect();
        bench("1 M-triangle height field", &grid, &rays);
        // Edge ~ the mean spacing: a worst case of overlapping boxes.
        let soup = random_scene(&mut rng, 1_000_000, 4.0 / 100.0, 0);
        let rays: Vec<Ray> = (0..N_RAYS)
            .map(|_| {
                let o = 6.0 * Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) - 3.0;
                Ray::new(o, sample_uniform_sphere(rng.uniform2()))
            })
            .collect();
        bench("1 M-triangle random soup", &soup, &rays);
    }
}
