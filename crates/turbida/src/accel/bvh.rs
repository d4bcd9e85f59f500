//! Binned-SAH bounding volume hierarchy (pbrt-v4 `BVHAggregate`, §7.3): 12 bins per split,
//! collapsed into a 4-wide tree (Dammertz et al. 2008, "Shallow Bounding Volume Hierarchies
//! for Fast SIMD Ray Tracing of Incoherent Rays"; Wald et al. 2008, "Getting Rid of Packets")
//! whose nodes hold their children's boxes as structure-of-arrays `Vec4`s, so one ray tests
//! four boxes with a handful of SSE instructions, and whose traversal visits children nearest
//! first by their entry distance.
//!
//! The binary tree built by SAH is kept as the build's output; [`collapse`] pulls each node's
//! grandchildren up (largest surface area first) until it has four children. A binary BVH
//! over small scenes is deep relative to its primitive count (the Cornell box: 43 nodes for
//! 30 primitives, 15 box tests per ray); the wide tree tests the same boxes in a quarter of
//! the steps.
//!
//! Leaves hold their triangles as [`Tri4`] packs, four tested per SSE instruction sequence
//! without branches (Embree's `Triangle4`), and the SAH counts a leaf's triangles in packs
//! ([`leaf_cost`]), so leaves gather up to four triangles where one pack test is cheaper
//! than a further split. On the peer scene `homo_null_envmap` (8,700 triangles, a ray starts
//! inside a sphere mesh) one-triangle-at-a-time leaves tested 16.7 triangles per ray, 2.6
//! per leaf, with a data-dependent branch on each; the packs cut that render by 26 %.
//!
//! Large sliver triangles enter the build as several references with tight boxes
//! ([`presplit`]); a leaf holds each triangle once.
//!
//! Per query (32², 16 spp): homo_dielectric_envmap 9.2 nodes, 2.5 leaves and 4.2 packs,
//! about 1,700 instructions; homo_null_envmap 13.6 / 3.5 / 5.6; homo_obj_inside_medium
//! 15.0 / 4.1 / 6.2; homo_emitter_inside_medium 16.2 / 4.3 / 6.5. Measured and not kept:
//! the binned SAH over all three axes instead of the centroids' longest (instructions −1.8 %
//! on homo_dielectric_envmap, +1.3 % on homo_null_envmap, +2.2 % on
//! homo_emitter_inside_medium); and empty-space skipping by a 64³ grid over the media's
//! shapes (voxels overlapped by a primitive's box, and for the others the chessboard distance
//! to them, followed from empty cube to empty cube): of homo_null_envmap's finite queries it
//! answered 9 %, since a third start on a boundary (after a crossing), a fifth run into the
//! shell's voxels and the shadow rays to the environment leave the grid: at most 3 % of the
//! render to gain before its own cost (a first form, one cube per query, cost +1.8 %).
//! Also not kept: *clear balls*, the largest balls about the centres of the shapes' bounds
//! that no primitive reaches into (exact point–triangle distances by a best-first search of
//! the tree), so that a query from inside one culls every box it leaves before the ball's
//! exit and skips the traversal if it ends before it. Few queries start inside one: 11 % on
//! homo_dielectric_envmap (its flights mostly start on the glass, after a refraction), 19 %
//! on homo_null_envmap, none on homo_emitter_inside_medium (the tori fill its sphere).
//! Instructions +0.5 %, −1.5 % and +3.3 % (32², 16 spp): the distance tests of every query
//! cost as much as the culling saved.

use super::presplit;
use super::segment::SegmentHits;
use super::tri4::{LANES, Ray4, Tri4};
use crate::math::{Bounds3, Ray, Vec3, Vec4, gamma};
use crate::shape::{PrimitiveHit, Shape, SurfaceHit};
use std::sync::Arc;

/// SAH bins per split (pbrt-v4 uses 12).
const N_BINS: usize = 12;
/// Leaves never hold more primitives than this.
const MAX_LEAF: usize = 8;
/// Cost of a traversal step relative to a [`Tri4`] test (pbrt-v4: 1/2 of a triangle test).
/// On `homo_null_envmap` (64², 64 spp, 1 thread) 0.5 gave 2.24–2.30 s, 1 gave 1.98–2.17 s
/// and 2 gave 1.88–1.95 s, but 2 was slower on `homo_obj_inside_medium` (1.96–2.04 s
/// against 1.86–2.03 s): 1 is kept.
const TRAVERSAL_COST: f32 = 1.0;
/// Past this depth splits are by median count, so depth stays below `STACK` (each median
/// split halves the range, adding at most 32 levels).
const MEDIAN_DEPTH: usize = 48;
/// Entries of the traversal stack kept in a fixed array: each wide level leaves at most 3
/// siblings on the stack, so this covers 10 levels (a million primitives in a balanced
/// tree); deeper trees spill to the heap.
const STACK: usize = 32;
/// Children per node of the collapsed tree (one SSE lane each).
const WIDTH: usize = 4;
/// Sub-ranges at least this long are built in parallel.
const PARALLEL_MIN: usize = 32 * 1024;
/// A scene of at most this many triangle packs and [`FLAT_MAX_ANALYTIC`] analytic shapes
/// gets no tree: every query tests them all ([`FlatScene`]).
const FLAT_MAX_PACKS: usize = 4;
/// See [`FLAT_MAX_PACKS`].
const FLAT_MAX_ANALYTIC: usize = 2;

/// A primitive reference: shape index and primitive index within it (8 bytes).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct PrimRef {
    shape: u32,
    prim: u32,
}

/// [`PrimRef::prim`] of an analytic shape (sphere, rectangle, disk: one primitive, index 0),
/// which is tested through its shape rather than as a triangle.
const ANALYTIC: u32 = u32::MAX;
/// [`PrimRef::prim`] of an unused lane of a leaf's last [`Tri4`].
const UNUSED: u32 = u32::MAX - 1;
/// Flag in a leaf's pack count ([`WideNode::count`], [`Entry::count`]): some lane of the leaf
/// is an analytic shape, so its lanes are tested one by one, in order (analytic shapes are
/// few: lights, spheres; their leaves are rare).
const MIXED: u8 = 0x80;

/// Build-time record of a primitive.
#[derive(Clone, Copy)]
struct BuildPrim {
    bounds: Bounds3,
    centroid: Vec3,
    r: PrimRef,
    /// An analytic shape, tested alone, rather than a triangle, tested [`LANES`] at a time.
    analytic: bool,
}

/// SAH cost of intersecting `n_tri` triangles and `n_analytic` analytic shapes, in units of
/// one [`Tri4`] test: triangles go [`LANES`] to a pack, analytic shapes one per test (Embree
/// weighs its leaves in blocks of four the same way).
fn leaf_cost(n_tri: usize, n_analytic: usize) -> f32 {
    (n_tri.div_ceil(LANES) + n_analytic) as f32
}

/// A node of the 4-wide tree (128 bytes, two cache lines): lane `i` is child `i`'s box and,
/// for `count[i] > 0`, a leaf of `count[i] & !MIXED` [`Tri4`] packs from `child[i]` in
/// `packs`, else the interior node `child[i]`. Lanes at or past `n` are unused and masked off.
#[derive(Clone, Copy, Debug)]
struct WideNode {
    /// The lanes' box coordinates: `b[a]` the minima and `b[3 + a]` the maxima along axis
    /// `a`, so that a ray picks its near and far planes by the signs of its direction.
    b: [Vec4; 6],
    child: [u32; WIDTH],
    count: [u8; WIDTH],
    /// Bit `i` is set for a used lane `i`.
    valid: u8,
}

/// What the traversal stack holds: a node or a leaf (as in [`WideNode`]), and the distance
/// at which the ray enters its box (to skip it once a closer hit is known).
#[derive(Clone, Copy, Debug, Default)]
struct Entry {
    child: u32,
    count: u8,
    t: f32,
}

/// The traversal stack: a fixed-capacity array, and a heap spill past [`STACK`] entries (only
/// for pathologically deep trees, whose depth the build bounds only by `MEDIAN_DEPTH` + 33).
/// `ArrayVec` leaves the unused slots uninitialised: zeroing a `[Entry; 32]` on every call
/// cost 9 % of a cloud render (1.04 → 0.95 s), whose rays each test a 12-triangle cube.
struct Stack {
    fixed: arrayvec::ArrayVec<Entry, STACK>,
    spill: Vec<Entry>,
}

impl Stack {
    fn new() -> Self {
        Self {
            fixed: arrayvec::ArrayVec::new(),
            spill: Vec::new(),
        }
    }
    #[inline]
    fn push(&mut self, e: Entry) {
        if let Err(full) = self.fixed.try_push(e) {
            self.spill.push(full.element());
        }
    }
    #[inline]
    fn pop(&mut self) -> Option<Entry> {
        self.spill.pop().or_else(|| self.fixed.pop())
    }
}

/// A ray prepared for four-wide box tests: origin and inverse direction splatted per axis.
struct RayBoxes {
    o: [Vec4; 3],
    inv_d: [Vec4; 3],
    /// Per axis, the index in [`WideNode::b`] of the plane the ray meets first (the minimum
    /// for a positive direction component, the maximum for a negative one), and of the other.
    near: [usize; 3],
    far: [usize; 3],
}

impl RayBoxes {
    fn new(ray: &Ray) -> Self {
        // A zero direction component gives 1/0 = ±∞ and then 0·∞ = NaN for an origin on a
        // slab plane; SSE min/max do not ignore NaN the way `f32::min` does, so such a
        // component is replaced by a tiny one of the same sign (its slab then spans all t,
        // as the exact test would say; Embree and Mitsuba do the same).
        let inv = |d: f32| {
            if d.abs() < 1e-30 {
                1.0 / 1e-30f32.copysign(d)
            } else {
                1.0 / d
            }
        };
        let inv_d = [inv(ray.d.x), inv(ray.d.y), inv(ray.d.z)];
        let near = |a: usize| a + 3 * usize::from(inv_d[a] < 0.0);
        Self {
            o: [
                Vec4::splat(ray.o.x),
                Vec4::splat(ray.o.y),
                Vec4::splat(ray.o.z),
            ],
            inv_d: inv_d.map(Vec4::splat),
            near: [near(0), near(1), near(2)],
            // The other plane of the same axis: a ↔ 3 + a.
            far: [3 - near(0), 5 - near(1), 7 - near(2)],
        }
    }

    /// Slab test of the four child boxes of `n` for t in [0, `t_max`] (with
    /// [`Bounds3::intersect`]'s rounding allowance): a bit mask of the hit lanes and their
    /// entry distances.
    #[inline]
    fn hit(&self, n: &WideNode, t_max: f32) -> (u32, Vec4) {
        // (b − o)/d is monotone in b, so the near plane's t is the smaller of the two: the
        // same values as taking min and max of both, in fewer operations.
        let t = |i: usize, a: usize| (n.b[i] - self.o[a]) * self.inv_d[a];
        let t_near = t(self.near[0], 0)
            .max(t(self.near[1], 1))
            .max(t(self.near[2], 2))
            .max(Vec4::ZERO);
        let t_far = t(self.far[0], 0)
            .min(t(self.far[1], 1))
            .min(t(self.far[2], 2))
            .min(Vec4::splat(t_max))
            * (1.0 + 2.0 * gamma(3));
        (t_near.cmple(t_far).bitmask() & u32::from(n.valid), t_near)
    }
}

enum BuildNode {
    Leaf {
        bounds: Bounds3,
        first: usize,
        count: usize,
    },
    Interior {
        bounds: Bounds3,
        children: Box<[BuildNode; 2]>,
    },
}

/// A scene too small for a tree: its triangles as packs `0..packs`, then its analytic
/// shapes, all tested by every query. Why: a volume's container is often the whole scene (a
/// cloud in a `cube`), and every free flight and shadow ray queries it. With the cube's own
/// box test ([`crate::shape::Cube`]) such a query is one call instead of the traversal's
/// set-up, root-node test and leaf dispatch: the cloud render went 175 → 150 M instructions
/// (32², 15 spp) with both. For triangles alone a flat query is only as fast as the tree
/// (the cube as 12 triangles: 177 vs 175 M), since leaf boxes cull packs a flat query tests.
#[derive(Clone, Debug)]
struct FlatScene {
    packs: u8,
    analytic: Vec<u32>,
}

/// The scene's shapes and a BVH over all their primitives.
#[derive(Clone, Debug)]
pub struct Aggregate {
    shapes: Vec<Arc<Shape>>,
    /// Leaf primitives, [`LANES`] to a pack, in leaf order: for a mesh triangle its vertex
    /// and edges gathered from the mesh at build time, so that testing a leaf reads its packs
    /// alone rather than shape → index → vertex arrays; for an analytic shape or an unused
    /// lane, the zero triangle (never hit).
    packs: Vec<Tri4>,
    /// What lane `i` of pack `k` is: `refs[LANES * k + i]` (read for a leaf with analytic
    /// shapes, and once per ray for the closest hit).
    refs: Vec<PrimRef>,
    /// The 4-wide tree, root first (empty for an empty scene).
    nodes: Vec<WideNode>,
    /// Bounds of everything (the root's box, which no lane holds).
    bounds: Bounds3,
    /// Set for a scene queried without its tree (then `nodes` is empty).
    flat: Option<FlatScene>,
}

/// The closest hit of [`Aggregate::intersect_t`]: enough to build its [`SurfaceHit`] later.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosestHit {
    /// Shape index.
    pub shape: u32,
    /// Primitive within the shape (0 for analytic shapes).
    pub prim: u32,
    /// Distance and shape-specific coordinates.
    pub hit: PrimitiveHit,
}

impl ClosestHit {
    /// Ray parameter of the hit.
    #[must_use]
    pub fn t(&self) -> f32 {
        self.hit.t
    }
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
                    analytic: !matches!(**shape, Shape::Mesh(_)),
                });
            }
        }
        let mut out = Flat {
            shapes,
            prims: &[],
            nodes: Vec::new(),
            packs: Vec::new(),
            refs: Vec::new(),
        };
        let mut bounds = Bounds3::EMPTY;
        let n_analytic = prims.iter().filter(|p| p.analytic).count();
        let n_tri = prims.len() - n_analytic;
        let mut flat = None;
        if !prims.is_empty()
            && n_tri.div_ceil(LANES) <= FLAT_MAX_PACKS
            && n_analytic <= FLAT_MAX_ANALYTIC
        {
            // Triangles first (as packs), then the analytic shapes, each in scene order.
            prims.sort_by_key(|p| p.analytic);
            bounds = prims.iter().fold(Bounds3::EMPTY, |b, p| b.union(p.bounds));
            out.prims = &prims;
            let packs = if n_tri > 0 { out.leaf(0, n_tri).1 } else { 0 };
            flat = Some(FlatScene {
                packs,
                analytic: prims[n_tri..].iter().map(|p| p.r.shape).collect(),
            });
        } else if !prims.is_empty() {
            prims = presplit_slivers(shapes, prims);
            let root = build(&mut prims, 0, 0);
            bounds = root.bounds();
            out.prims = &prims;
            // A root leaf (a single primitive, or a few coincident ones) becomes a one-lane
            // node, so that traversal always starts at an interior node.
            let lanes = match &root {
                BuildNode::Leaf { .. } => vec![&root],
                BuildNode::Interior { .. } => collapse(&root),
            };
            out.node(&lanes);
        }
        let (nodes, packs, refs) = (out.nodes, out.packs, out.refs);
        Self {
            shapes: shapes.to_vec(),
            packs,
            refs,
            nodes,
            bounds,
            flat,
        }
    }

    /// Bounds of everything.
    #[must_use]
    pub fn bounds(&self) -> Bounds3 {
        self.bounds
    }

    /// The shapes, indexed as in [`Aggregate::intersect`]'s result.
    #[must_use]
    pub fn shapes(&self) -> &[Arc<Shape>] {
        &self.shapes
    }

    /// The t-only test of the primitive in slot `i` of `refs`/`packs`, for leaves with
    /// analytic shapes: its triangle, or its analytic shape, or nothing for an unused lane.
    #[inline(never)]
    fn intersect_slot_t(&self, i: usize, ray: &Ray, t_max: f32) -> Option<PrimitiveHit> {
        let r = self.refs[i];
        match r.prim {
            ANALYTIC => self.shapes[r.shape as usize].intersect_primitive_t(0, ray, t_max),
            UNUSED => None,
            _ => self.packs[i / LANES].get(i % LANES).intersect_t(ray, t_max),
        }
    }

    /// Visit leaves the ray may reach, nearest first; `visit(first_pack, count, t_max)`
    /// (`count` as in [`WideNode::count`]) returns a new `t_max` if it found a closer hit and
    /// `true` to stop.
    fn traverse(
        &self,
        ray: &Ray,
        mut t_max: f32,
        mut visit: impl FnMut(usize, u8, f32) -> (f32, bool),
    ) {
        // No separate test of the scene's box: the root node's lanes test it (a scalar slab
        // test with three divisions per ray was 1 % of a render).
        if self.nodes.is_empty() {
            return;
        }
        // Entry distances are compared with the same rounding allowance as the box test.
        let slack = 1.0 + 2.0 * gamma(3);
        let rb = RayBoxes::new(ray);
        let mut stack = Stack::new();
        // The entry to visit next; the nearest hit child goes here rather than through the
        // stack, so a node with one hit child costs no push or pop.
        let mut next = Some(Entry {
            child: 0,
            count: 0,
            t: 0.0,
        });
        loop {
            let Some(e) = next.take().or_else(|| stack.pop()) else {
                return;
            };
            if e.t > t_max * slack {
                continue;
            }
            if e.count > 0 {
                let (t, stop) = visit(e.child as usize, e.count, t_max);
                if stop {
                    return;
                }
                t_max = t;
                continue;
            }
            let node = &self.nodes[e.child as usize];
            let (mut mask, t_near) = rb.hit(node, t_max);
            let lane = |i: usize| Entry {
                child: node.child[i],
                count: node.count[i],
                t: t_near[i],
            };
            if mask & mask.wrapping_sub(1) == 0 {
                // No hit child, or one.
                if mask != 0 {
                    next = Some(lane(mask.trailing_zeros() as usize));
                }
                continue;
            }
            let rest = mask & (mask - 1);
            if rest & rest.wrapping_sub(1) == 0 {
                // Two hit children (the most common case of several): push the farther, the
                // lower lane on a tie, as the sort below orders them (3.5 % fewer
                // instructions on `homo_null_envmap` and `homo_area_light`).
                let a = lane(mask.trailing_zeros() as usize);
                let b = lane(rest.trailing_zeros() as usize);
                let (near, far) = if a.t < b.t { (a, b) } else { (b, a) };
                stack.push(far);
                next = Some(near);
                continue;
            }
            // Sort the hit children by decreasing entry distance (insertion into ≤ 4), push
            // all but the nearest, and visit that one next.
            let mut hits = [Entry::default(); WIDTH];
            let mut n = 0;
            while mask != 0 {
                let new = lane(mask.trailing_zeros() as usize);
                mask &= mask - 1;
                let mut j = n;
                while j > 0 && hits[j - 1].t < new.t {
                    hits[j] = hits[j - 1];
                    j -= 1;
                }
                hits[j] = new;
                n += 1;
            }
            for h in &hits[..n - 1] {
                stack.push(*h);
            }
            next = Some(hits[n - 1]);
        }
    }

    /// The closest hit with t in (0, `t_max`) among the leaf of `count` packs from `first`,
    /// as the slot in `refs` and the hit: of equally near primitives, the first in leaf
    /// order, as testing them one by one in order with a shrinking `t_max` would keep.
    // Always inlined: with a second caller (the flat scene) the compiler kept it out of line
    // in the traversal too, +5.6 % instructions on `homo_null_envmap`.
    #[inline(always)]
    fn leaf_closest(
        &self,
        first: usize,
        count: u8,
        ray: &Ray,
        r4: &Ray4,
        mut t_max: f32,
    ) -> Option<(usize, PrimitiveHit)> {
        let packs = first..first + usize::from(count & !MIXED);
        let mut best = None;
        if count & MIXED != 0 {
            // Unused lanes only pad the leaf's last pack.
            let slots = packs.start * LANES..packs.end * LANES;
            for i in slots.take_while(|&i| self.refs[i].prim != UNUSED) {
                if let Some(h) = self.intersect_slot_t(i, ray, t_max) {
                    best = Some((i, h));
                    t_max = h.t;
                }
            }
        } else {
            for k in packs {
                if let Some((lane, h)) = self.packs[k].intersect(r4, t_max).closest() {
                    best = Some((LANES * k + lane, h));
                    t_max = h.t;
                }
            }
        }
        best
    }

    /// Whether the leaf of `count` packs from `first` has a hit with t in (0, `t_max`).
    #[inline(always)]
    fn leaf_occluded(&self, first: usize, count: u8, ray: &Ray, r4: &Ray4, t_max: f32) -> bool {
        let packs = first..first + usize::from(count & !MIXED);
        if count & MIXED != 0 {
            (packs.start * LANES..packs.end * LANES)
                .take_while(|&i| self.refs[i].prim != UNUSED)
                .any(|i| self.intersect_slot_t(i, ray, t_max).is_some())
        } else {
            packs
                .into_iter()
                .any(|k| self.packs[k].intersect(r4, t_max).mask != 0)
        }
    }

    /// Closest hit with t in (0, `t_max`): the shape index and the hit.
    ///
    /// Candidates are tested for t alone; the [`SurfaceHit`] is built once, for the closest.
    #[must_use]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<(u32, SurfaceHit)> {
        let hit = self.intersect_t(ray, t_max)?;
        Some((hit.shape, self.surface_hit(ray, &hit)))
    }

    /// Closest hit with t in (0, `t_max`), without its [`SurfaceHit`]: a volumetric path
    /// needs only the distance to bound its free flight, and most flights in a dense medium
    /// end before the surface (building the hit was 8 % of a cloud render).
    #[must_use]
    pub fn intersect_t(&self, ray: &Ray, t_max: f32) -> Option<ClosestHit> {
        let r4 = Ray4::new(ray);
        if let Some(f) = &self.flat {
            return self.intersect_flat_t(f, ray, &r4, t_max);
        }
        let mut best = None;
        self.traverse(ray, t_max, |first, count, t_max| {
            match self.leaf_closest(first, count, ray, &r4, t_max) {
                Some(h) => {
                    best = Some(h);
                    (h.1.t, false)
                }
                None => (t_max, false),
            }
        });
        let (i, h) = best?;
        let r = self.refs[i];
        Some(ClosestHit {
            shape: r.shape,
            prim: if r.prim == ANALYTIC { 0 } else { r.prim },
            hit: h,
        })
    }

    /// [`Aggregate::intersect_t`] of a [`FlatScene`]: its packs, then its analytic shapes.
    #[inline(never)]
    fn intersect_flat_t(
        &self,
        f: &FlatScene,
        ray: &Ray,
        r4: &Ray4,
        mut t_max: f32,
    ) -> Option<ClosestHit> {
        let mut best = None;
        if f.packs > 0 {
            if let Some((i, h)) = self.leaf_closest(0, f.packs, ray, r4, t_max) {
                t_max = h.t;
                best = Some(ClosestHit {
                    shape: self.refs[i].shape,
                    prim: self.refs[i].prim,
                    hit: h,
                });
            }
        }
        for &shape in &f.analytic {
            if let Some(h) = self.shapes[shape as usize].intersect_primitive_t(0, ray, t_max) {
                t_max = h.t;
                best = Some(ClosestHit {
                    shape,
                    prim: 0,
                    hit: h,
                });
            }
        }
        best
    }

    /// [`Aggregate::occluded`] of a [`FlatScene`].
    #[inline(never)]
    fn occluded_flat(&self, f: &FlatScene, ray: &Ray, r4: &Ray4, t_max: f32) -> bool {
        (f.packs > 0 && self.leaf_occluded(0, f.packs, ray, r4, t_max))
            || f.analytic.iter().any(|&s| {
                self.shapes[s as usize]
                    .intersect_primitive_t(0, ray, t_max)
                    .is_some()
            })
    }

    /// The surfaces along `ray` with t in (0, `t_max`), nearest first, up to the first whose
    /// shape stops the segment (`stops[shape]`), in one traversal, into `out` (see
    /// [`SegmentHits`]; the caller's, reused across queries).
    pub fn intersect_segment(&self, ray: &Ray, t_max: f32, stops: &[bool], out: &mut SegmentHits) {
        let r4 = Ray4::new(ray);
        out.reset(t_max);
        if let Some(f) = &self.flat {
            // A scene this small gains nothing from collecting (every query tests all of it):
            // its closest hit, reported as the last, and the caller goes on from there
            // (collecting cost homogeneous_box and hg_sphere_sun 3-5 % more instructions).
            if let Some(h) = self.intersect_flat_t(f, ray, &r4, t_max) {
                out.add(h, true);
            }
            return;
        }
        self.traverse(ray, t_max, |first, count, _| {
            self.leaf_segment(first, count, ray, &r4, stops, out);
            (out.complete, false)
        });
    }

    /// Every hit of the leaf of `count` packs from `first` into `out` (an analytic shape's
    /// nearest hit as `last`: its test reports no farther one).
    #[inline(always)]
    fn leaf_segment(
        &self,
        first: usize,
        count: u8,
        ray: &Ray,
        r4: &Ray4,
        stops: &[bool],
        out: &mut SegmentHits,
    ) {
        let packs = first..first + usize::from(count & !MIXED);
        if count & MIXED != 0 {
            let slots = packs.start * LANES..packs.end * LANES;
            for i in slots.take_while(|&i| self.refs[i].prim != UNUSED) {
                if let Some(h) = self.intersect_slot_t(i, ray, out.complete) {
                    let r = self.refs[i];
                    let analytic = r.prim == ANALYTIC;
                    let prim = if analytic { 0 } else { r.prim };
                    let last = analytic || stops[r.shape as usize];
                    out.add(
                        ClosestHit {
                            shape: r.shape,
                            prim,
                            hit: h,
                        },
                        last,
                    );
                }
            }
        } else {
            for k in packs {
                let h4 = self.packs[k].intersect(r4, out.complete);
                let mut m = h4.mask;
                while m != 0 {
                    let lane = m.trailing_zeros() as usize;
                    m &= m - 1;
                    let r = self.refs[LANES * k + lane];
                    let hit = PrimitiveHit {
                        t: h4.t[lane],
                        st: crate::math::Vec2::new(h4.b1[lane], h4.b2[lane]),
                    };
                    let last = stops[r.shape as usize];
                    out.add(
                        ClosestHit {
                            shape: r.shape,
                            prim: r.prim,
                            hit,
                        },
                        last,
                    );
                }
            }
        }
    }

    /// The point and geometric normal of [`Aggregate::surface_hit`] alone (see
    /// [`Shape::point_normal`]).
    #[must_use]
    pub fn point_normal(&self, ray: &Ray, hit: &ClosestHit) -> (Vec3, Vec3) {
        self.shapes[hit.shape as usize].point_normal(hit.prim, ray, hit.hit)
    }

    /// The full hit of an [`Aggregate::intersect_t`] result, for the same `ray`.
    #[must_use]
    pub fn surface_hit(&self, ray: &Ray, hit: &ClosestHit) -> SurfaceHit {
        self.shapes[hit.shape as usize].surface_hit(hit.prim, ray, hit.hit)
    }

    /// Whether anything is hit with t in (0, `t_max`).
    #[must_use]
    pub fn occluded(&self, ray: &Ray, t_max: f32) -> bool {
        let r4 = Ray4::new(ray);
        if let Some(f) = &self.flat {
            return self.occluded_flat(f, ray, &r4, t_max);
        }
        let mut hit = false;
        self.traverse(ray, t_max, |first, count, t_max| {
            hit = self.leaf_occluded(first, count, ray, &r4, t_max);
            (t_max, hit)
        });
        hit
    }
}

/// `prims` with every sliver triangle replaced by the pieces [`presplit::split_boxes`] bounds.
fn presplit_slivers(shapes: &[Arc<Shape>], prims: Vec<BuildPrim>) -> Vec<BuildPrim> {
    let mut areas: Vec<f32> = prims
        .iter()
        .filter(|p| !p.analytic)
        .map(|p| p.bounds.surface_area())
        .collect();
    let min_area = presplit::min_split_area(&mut areas);
    let mut out = Vec::with_capacity(prims.len());
    let mut boxes = Vec::new();
    for p in prims {
        let Shape::Mesh(m) = &*shapes[p.r.shape as usize] else {
            out.push(p);
            continue;
        };
        boxes.clear();
        presplit::split_boxes(m.corners(p.r.prim), min_area, &mut boxes);
        out.extend(boxes.iter().map(|&b| BuildPrim {
            bounds: b,
            centroid: b.centroid(),
            ..p
        }));
    }
    out
}

/// Recursive binned-SAH build over `prims` (which it reorders); `first` is the offset of
/// `prims` in the full array.
fn build(prims: &mut [BuildPrim], first: usize, depth: usize) -> BuildNode {
    let bounds = prims.iter().fold(Bounds3::EMPTY, |b, p| b.union(p.bounds));
    let n = prims.len();
    let n_analytic = prims.iter().filter(|p| p.analytic).count();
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
    } else if depth >= MEDIAN_DEPTH {
        prims.select_nth_unstable_by(n / 2, |a, b| a.centroid[axis].total_cmp(&b.centroid[axis]));
        n / 2
    } else {
        let bin_of = |p: &BuildPrim| {
            let b = ((p.centroid[axis] - lo) / (hi - lo) * N_BINS as f32) as usize;
            b.min(N_BINS - 1)
        };
        // Per bin: triangle and analytic-shape counts, and the bounds.
        let mut counts = [(0usize, 0usize); N_BINS];
        let mut boxes = [Bounds3::EMPTY; N_BINS];
        for p in prims.iter() {
            let b = bin_of(p);
            if p.analytic {
                counts[b].1 += 1;
            } else {
                counts[b].0 += 1;
            }
            boxes[b] = boxes[b].union(p.bounds);
        }
        // Sweep: cost of splitting after bin i, as below-cost·area + above-cost·area.
        let mut cost = [0.0f32; N_BINS - 1];
        let (mut acc_b, mut acc_n) = (Bounds3::EMPTY, (0usize, 0usize));
        for i in 0..N_BINS - 1 {
            acc_b = acc_b.union(boxes[i]);
            acc_n = (acc_n.0 + counts[i].0, acc_n.1 + counts[i].1);
            cost[i] = leaf_cost(acc_n.0, acc_n.1) * acc_b.surface_area();
        }
        let (mut acc_b, mut acc_n) = (Bounds3::EMPTY, (0usize, 0usize));
        for i in (1..N_BINS).rev() {
            acc_b = acc_b.union(boxes[i]);
            acc_n = (acc_n.0 + counts[i].0, acc_n.1 + counts[i].1);
            cost[i - 1] += leaf_cost(acc_n.0, acc_n.1) * acc_b.surface_area();
        }
        let (best, &min_cost) = cost
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))
            .unwrap_or((0, &0.0));
        let sa = bounds.surface_area();
        let split_cost = TRAVERSAL_COST + if sa > 0.0 { min_cost / sa } else { 0.0 };
        // An analytic shape gets a leaf of its own, so that triangle leaves stay all-pack.
        if n <= MAX_LEAF && n_analytic == 0 && split_cost >= leaf_cost(n, 0) {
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

impl BuildNode {
    fn bounds(&self) -> Bounds3 {
        match self {
            Self::Leaf { bounds, .. } | Self::Interior { bounds, .. } => *bounds,
        }
    }
}

/// The up-to-four descendants of interior node `node` that become one wide node's lanes:
/// starting from its two children, the interior one with the largest surface area (the one
/// a random ray most likely enters) is replaced by its own two children until there are
/// four or only leaves remain (Dammertz et al. 2008).
fn collapse(node: &BuildNode) -> Vec<&BuildNode> {
    let BuildNode::Interior { children, .. } = node else {
        return vec![node];
    };
    let mut lanes: Vec<&BuildNode> = vec![&children[0], &children[1]];
    while lanes.len() < WIDTH {
        let widest = lanes
            .iter()
            .enumerate()
            .filter(|(_, c)| matches!(c, BuildNode::Interior { .. }))
            .max_by(|a, b| {
                a.1.bounds()
                    .surface_area()
                    .total_cmp(&b.1.bounds().surface_area())
            })
            .map(|(i, _)| i);
        let Some(i) = widest else { break };
        let BuildNode::Interior { children, .. } = lanes[i] else {
            unreachable!()
        };
        lanes[i] = &children[0];
        lanes.insert(i + 1, &children[1]);
    }
    lanes
}

/// The output of flattening: wide nodes, leaf packs and their primitive references, built
/// from the binary tree over `prims` (in leaf order) of `shapes`.
struct Flat<'a> {
    shapes: &'a [Arc<Shape>],
    prims: &'a [BuildPrim],
    nodes: Vec<WideNode>,
    packs: Vec<Tri4>,
    refs: Vec<PrimRef>,
}

impl Flat<'_> {
    /// Depth-first flattening of a wide node with children `lanes` (and, recursively, of its
    /// interior children); returns the node's index. Parents precede their children.
    fn node(&mut self, lanes: &[&BuildNode]) -> u32 {
        let me = self.nodes.len();
        let lane = |f: fn(&Bounds3) -> f32, i: usize| lanes.get(i).map_or(0.0, |c| f(&c.bounds()));
        let v4 = |f: fn(&Bounds3) -> f32| Vec4::new(lane(f, 0), lane(f, 1), lane(f, 2), lane(f, 3));
        self.nodes.push(WideNode {
            b: [
                v4(|b| b.min.x),
                v4(|b| b.min.y),
                v4(|b| b.min.z),
                v4(|b| b.max.x),
                v4(|b| b.max.y),
                v4(|b| b.max.z),
            ],
            child: [0; WIDTH],
            count: [0; WIDTH],
            valid: (1u8 << lanes.len()) - 1,
        });
        for (i, c) in lanes.iter().enumerate() {
            let (child, count) = match c {
                BuildNode::Leaf { first, count, .. } => self.leaf(*first, *count),
                BuildNode::Interior { .. } => (self.node(&collapse(c)), 0),
            };
            self.nodes[me].child[i] = child;
            self.nodes[me].count[i] = count;
        }
        me as u32
    }

    /// Packs for the leaf of `count` primitives from `first` in `prims`: its first pack and
    /// its pack count, with [`MIXED`] if it holds an analytic shape.
    fn leaf(&mut self, first: usize, count: usize) -> (u32, u8) {
        let start = self.packs.len();
        let mut mixed = 0;
        // Pieces of one pre-split triangle that share the leaf are tested once.
        let mut refs: Vec<PrimRef> = Vec::with_capacity(count);
        for p in &self.prims[first..first + count] {
            if !refs.contains(&p.r) {
                refs.push(p.r);
            }
        }
        for group in refs.chunks(LANES) {
            let mut pack = Tri4::EMPTY;
            for (i, &r) in group.iter().enumerate() {
                if let Shape::Mesh(m) = &*self.shapes[r.shape as usize] {
                    pack.set(i, &m.triangle(r.prim));
                    self.refs.push(r);
                } else {
                    mixed = MIXED;
                    self.refs.push(PrimRef {
                        shape: r.shape,
                        prim: ANALYTIC,
                    });
                }
            }
            for _ in group.len()..LANES {
                self.refs.push(PrimRef {
                    shape: 0,
                    prim: UNUSED,
                });
            }
            self.packs.push(pack);
        }
        let n = self.packs.len() - start;
        debug_assert!(n > 0 && n < usize::from(MIXED));
        (start as u32, n as u8 | mixed)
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
    fn record_sizes() {
        // The memory per primitive stated in the docs: a leaf pack and its references, and
        // per wide node.
        assert_eq!(std::mem::size_of::<Tri4>(), 144);
        assert_eq!(std::mem::size_of::<PrimRef>(), 8);
        assert_eq!(std::mem::size_of::<WideNode>(), 128);
        let shapes = random_scene(&mut Pcg32::new(SEED, 0), 20_000, 0.1, 0);
        let agg = Aggregate::new(&shapes);
        let n_prims = agg.refs.iter().filter(|r| r.prim != UNUSED).count();
        let per_prim = (agg.packs.len() * std::mem::size_of::<Tri4>()
            + agg.refs.len() * std::mem::size_of::<PrimRef>()
            + agg.nodes.len() * std::mem::size_of::<WideNode>()) as f64
            / n_prims as f64;
        eprintln!(
            "{n_prims} primitives in {} packs ({:.2} lanes used of {LANES}), {} wide nodes: \
             {per_prim:.1} bytes per primitive",
            agg.packs.len(),
            n_prims as f64 / agg.packs.len() as f64,
            agg.nodes.len()
        );
    }

    #[test]
    fn bvh_matches_brute_force() {
        let mut rng = Pcg32::new(SEED, 0);
        let shapes = random_scene(&mut rng, 3000, 0.3, 40);
        let bvh = Aggregate::new(&shapes);
        assert!(bvh.flat.is_none());
        let hits = compare_with_brute_force(&bvh, &shapes, &mut rng);
        // Both outcomes must be well represented for the test to mean anything.
        assert!(hits > N_RAYS / 5 && hits < N_RAYS * 4 / 5, "{hits} hits");
        let b = bvh.bounds();
        for s in &shapes {
            assert!(b.contains(s.bounds().min) && b.contains(s.bounds().max));
        }
    }

    /// A mesh of slivers (a disc as a fan of 400 long, thin triangles around its centre,
    /// tilted to all three axes, and 400 random slivers) is pre-split: the tree holds more
    /// references than triangles, never the same one twice in a leaf, and gives the same
    /// closest hits as brute force, also for rays that start on the fan.
    #[test]
    fn presplit_slivers_match_brute_force() {
        /// Triangles of the fan, and random slivers.
        const N_FAN: u32 = 400;
        let mut rng = Pcg32::new(SEED, 11);
        let (mut p, mut idx) = (Vec::new(), Vec::new());
        let tilt = Transform::rotate(Vec3::new(1.0, 2.0, 0.5), 37.0);
        p.push(Vec3::ZERO);
        for i in 0..N_FAN {
            let phi = std::f32::consts::TAU * i as f32 / N_FAN as f32;
            p.push(tilt.point(2.0 * Vec3::new(phi.cos(), phi.sin(), 0.0)));
            idx.push([0, i + 1, (i + 1) % N_FAN + 1]);
        }
        for _ in 0..N_FAN {
            let n = p.len() as u32;
            let a = 4.0 * Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) - 2.0;
            let b = 4.0 * Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) - 2.0;
            let w = 0.02 * (Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) - 0.5);
            p.extend([a, b, 0.5 * (a + b) + w]);
            idx.push([n, n + 1, n + 2]);
        }
        let mesh = TriangleMesh::new(p, None, None, idx, Transform::IDENTITY, false, false);
        let shapes = vec![Arc::new(Shape::Mesh(mesh.unwrap()))];
        let bvh = Aggregate::new(&shapes);
        let n_refs = bvh.refs.iter().filter(|r| r.prim != UNUSED).count();
        assert!(
            n_refs > 2 * N_FAN as usize,
            "{n_refs} references: nothing was split"
        );
        let mut leaves = Vec::new();
        for n in &bvh.nodes {
            for i in 0..WIDTH {
                if n.valid & (1 << i) != 0 && n.count[i] > 0 {
                    leaves.push((n.child[i] as usize, usize::from(n.count[i] & !MIXED)));
                }
            }
        }
        for (first, count) in leaves {
            let refs = &bvh.refs[first * LANES..(first + count) * LANES];
            for (i, r) in refs.iter().enumerate() {
                assert!(
                    r.prim == UNUSED || !refs[..i].contains(r),
                    "{r:?} twice in a leaf"
                );
            }
        }
        let hits = compare_with_brute_force(&bvh, &shapes, &mut rng);
        assert!(hits > N_RAYS / 20, "{hits} hits");
        // Rays from points on the fan, in random directions.
        for k in 0..N_RAYS {
            let r = 2.0 * rng.uniform().sqrt();
            let phi = std::f32::consts::TAU * rng.uniform();
            let o = tilt.point(r * Vec3::new(phi.cos(), phi.sin(), 0.0));
            let ray = Ray::new(o, sample_uniform_sphere(rng.uniform2()));
            let a = bvh.intersect_t(&ray, f32::INFINITY);
            let b = brute_force(&shapes, &ray, f32::INFINITY);
            assert_eq!(
                a.map(|h| (h.prim, h.hit.t)),
                b.map(|h| (h.1.prim, h.1.t)),
                "ray {k} from the fan"
            );
        }
        /// Cosine to the fan's normal below which a ray counts as grazing.
        const MIN_COS: f32 = 0.1;
        let normal = tilt.vector(Vec3::Z).normalize();
        // Rays through the fan, half of them through its centre where 400 triangles meet:
        // each triangle is reported once however many leaves hold its pieces, and the first
        // hit is the closest hit's crossing.
        for k in 0..N_RAYS {
            let o = 3.0 * sample_uniform_sphere(rng.uniform2());
            let target = if k % 2 == 0 {
                Vec3::ZERO
            } else {
                tilt.point(Vec3::new(rng.uniform(), 0.0, 0.0))
            };
            let ray = Ray::new(o, (target - o).normalize());
            let mut s = SegmentHits::new(0.0);
            bvh.intersect_segment(&ray, f32::INFINITY, &[false], &mut s);
            for (i, h) in s.hits.iter().enumerate() {
                assert!(
                    !s.hits[..i].iter().any(|x| x.prim == h.prim),
                    "ray {k}: {s:?}"
                );
            }
            // Through the centre the triangles meeting there give t apart by their rounding,
            // and the closest-hit query's box culling may keep a farther one of them; the
            // segment, reporting all, starts no farther (up to that rounding, away from
            // grazing angles, where it grows past the leaves' boxes).
            if ray.d.dot(normal).abs() < MIN_COS {
                continue;
            }
            let first = s.hits.first().map(ClosestHit::t);
            let closest = bvh.intersect_t(&ray, f32::INFINITY).map(|h| h.t());
            match (first, closest) {
                (Some(a), Some(b)) => assert!(a <= b + 1e-5, "ray {k}: {a} vs {b}"),
                (None, None) => {}
                _ => panic!("ray {k} through the fan: {first:?} vs {closest:?}"),
            }
        }
    }

    /// Scenes of up to [`FLAT_MAX_PACKS`] packs and [`FLAT_MAX_ANALYTIC`] analytic shapes are
    /// queried without a tree, with the same closest hits (shape, primitive, t) as testing
    /// every primitive; one more pack or analytic shape gets the tree.
    #[test]
    fn flat_scenes_match_brute_force() {
        let mut rng = Pcg32::new(SEED, 7);
        let t = Transform::IDENTITY;
        let cube = |flip| Arc::new(Shape::Mesh(TriangleMesh::cube(t, flip).unwrap()));
        let sphere =
            |c: [f32; 3], r| Arc::new(Shape::Sphere(Sphere::new(c.into(), r, t, false).unwrap()));
        let tris = |n: u32| {
            let (mut p, mut idx) = (Vec::new(), Vec::new());
            for i in 0..n {
                let c = Vec3::new(-1.5 + 0.2 * i as f32, 0.3, -0.2);
                p.extend([
                    c,
                    c + Vec3::new(0.5, 0.0, 0.1),
                    c + Vec3::new(0.1, 0.6, 0.3),
                ]);
                idx.push([3 * i, 3 * i + 1, 3 * i + 2]);
            }
            Arc::new(Shape::Mesh(
                TriangleMesh::new(p, None, None, idx, t, false, false).unwrap(),
            ))
        };
        let flat_scenes = [
            vec![cube(true)],
            vec![cube(false)],
            vec![sphere([0.0, 0.0, 0.0], 1.0)],
            vec![
                sphere([0.5, 0.0, 0.0], 0.8),
                cube(true),
                sphere([-0.5, 0.2, 0.0], 0.7),
            ],
            vec![cube(false), tris(4)],
        ];
        for shapes in &flat_scenes {
            let agg = Aggregate::new(shapes);
            assert!(agg.flat.is_some() && agg.nodes.is_empty());
            let hits = compare_with_brute_force(&agg, shapes, &mut rng);
            assert!(hits > N_RAYS / 20 && hits < N_RAYS, "{hits} hits");
            let b = agg.bounds();
            for s in shapes {
                assert!(b.contains(s.bounds().min) && b.contains(s.bounds().max));
            }
        }
        let over = [
            vec![cube(false), tris(5)],
            vec![
                cube(false),
                sphere([0.0; 3], 0.5),
                sphere([0.1; 3], 0.5),
                sphere([0.2; 3], 0.5),
            ],
        ];
        for shapes in &over {
            let agg = Aggregate::new(shapes);
            assert!(agg.flat.is_none());
            compare_with_brute_force(&agg, shapes, &mut rng);
        }
    }

    /// Closest hits and occlusion of `bvh` against testing every primitive of `shapes`, for
    /// [`N_RAYS`] random rays (some axis-aligned, half with a finite `t_max`); returns the
    /// number of rays that hit.
    /// Every hit with t in (0, `t_max`) by testing each primitive (an analytic shape's
    /// nearest only), as `(hit, last)` for [`SegmentHits::add`], nearest first.
    fn brute_force_all(
        shapes: &[Arc<Shape>],
        ray: &Ray,
        t_max: f32,
        stops: &[bool],
    ) -> Vec<(ClosestHit, bool)> {
        let mut all = Vec::new();
        for (s, shape) in shapes.iter().enumerate() {
            let analytic = !matches!(shape.as_ref(), Shape::Mesh(_));
            for i in 0..shape.primitive_count() as u32 {
                if let Some(h) = shape.intersect_primitive_t(i, ray, t_max) {
                    let hit = ClosestHit {
                        shape: s as u32,
                        prim: i,
                        hit: h,
                    };
                    all.push((hit, analytic || stops[s]));
                }
            }
        }
        all.sort_by(|a, b| a.0.t().total_cmp(&b.0.t()));
        all
    }

    /// [`Aggregate::intersect_segment`] against testing every primitive: the same hits, in
    /// the same order, ending at the same place, for random rays through a random soup (its
    /// mesh, every third sphere and the cube stop segments), and the closest hit alone in a
    /// flat scene.
    #[test]
    fn segment_hits_match_brute_force() {
        let mut rng = Pcg32::new(SEED, 21);
        let soup = random_scene(&mut rng, 3000, 0.3, 40);
        let n = soup.len();
        let stops: Vec<bool> = (0..n)
            .map(|s| s == n - 1 || (s > 0 && s % 3 == 0))
            .collect();
        let t = Transform::IDENTITY;
        let small = vec![
            Arc::new(Shape::Mesh(TriangleMesh::cube(t, false).unwrap())),
            Arc::new(Shape::Sphere(
                Sphere::new(Vec3::ZERO, 0.5, t, false).unwrap(),
            )),
        ];
        let mut compared = 0;
        for (shapes, stops) in [(&soup, stops), (&small, vec![false, false])] {
            let bvh = Aggregate::new(shapes);
            for k in 0..N_RAYS {
                let o = 6.0 * Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) - 3.0;
                let ray = Ray::new(o, sample_uniform_sphere(rng.uniform2()));
                let t_max = if k % 2 == 0 { 8.0 } else { 4.0 * rng.uniform() };
                let all = brute_force_all(shapes, &ray, t_max, &stops);
                // Equal distances are listed in the order they were found, which differs.
                if all.windows(2).any(|w| w[0].0.t() == w[1].0.t()) {
                    continue;
                }
                let mut want = SegmentHits::new(t_max);
                if bvh.flat.is_some() {
                    // A flat scene reports its closest hit alone, as the last.
                    if let Some((h, _)) = all.first() {
                        want.add(*h, true);
                    }
                } else {
                    for (h, last) in all {
                        want.add(h, last);
                    }
                }
                let mut got = SegmentHits::new(0.0);
                bvh.intersect_segment(&ray, t_max, &stops, &mut got);
                assert_eq!(got.hits, want.hits, "ray {k}");
                assert_eq!(got.complete, want.complete, "ray {k}");
                compared += 1;
            }
        }
        assert!(compared > 3 * N_RAYS / 2, "{compared} rays compared");
    }

    fn compare_with_brute_force(bvh: &Aggregate, shapes: &[Arc<Shape>], rng: &mut Pcg32) -> usize {
        let (mut hits, mut occl) = (0, 0);
        for k in 0..N_RAYS {
            let o = 6.0 * Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) - 3.0;
            let mut d = sample_uniform_sphere(rng.uniform2());
            if k % 5 == 0 {
                // Along an axis, either way, with ±0 in the other components: the box test
                // picks near and far planes by the sign of each component.
                let axis = k / 5 % 3;
                let sign = if k / 15 % 2 == 0 { 1.0 } else { -1.0 };
                let zero = if k / 30 % 2 == 0 { 0.0 } else { -0.0 };
                d = Vec3::splat(zero);
                d[axis] = sign;
            }
            let ray = Ray::new(o, d);
            let t_max = if k % 2 == 0 {
                f32::INFINITY
            } else {
                4.0 * rng.uniform()
            };
            let a = bvh.intersect(&ray, t_max);
            let b = brute_force(shapes, &ray, t_max);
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
        assert_eq!(occl, hits);
        hits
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

    #[test]
    fn traversal_stack_spills_and_pops_in_order() {
        let mut s = Stack::new();
        let n = 3 * STACK + 1;
        for i in 0..n {
            s.push(Entry {
                child: i as u32,
                count: 0,
                t: i as f32,
            });
        }
        for i in (0..n).rev() {
            assert_eq!(s.pop().map(|e| e.child), Some(i as u32));
        }
        assert!(s.pop().is_none());
    }

    /// Triangles across the x axis at x = 1.5^k: SAH peels one off per level, which gives
    /// a tree as deep as the build allows; closest hits from both ends still match brute force.
    #[test]
    fn bvh_handles_a_deep_tree() {
        let (mut p, mut idx) = (Vec::new(), Vec::new());
        for k in 0..80u32 {
            let x = 1.5f32.powi(k as i32);
            p.extend([
                Vec3::new(x, -1.0, -1.0),
                Vec3::new(x, 3.0, -1.0),
                Vec3::new(x, -1.0, 3.0),
            ]);
            idx.push([3 * k, 3 * k + 1, 3 * k + 2]);
        }
        let t = Transform::IDENTITY;
        let shapes = [Arc::new(Shape::Mesh(
            TriangleMesh::new(p, None, None, idx, t, false, false).unwrap(),
        ))];
        let bvh = Aggregate::new(&shapes);
        let mut rng = Pcg32::new(SEED, 2);
        for _ in 0..1000 {
            // Axis-parallel directions also exercise the zero components of `ray.d`.
            let (y, z) = (0.5 * rng.uniform() - 0.25, 0.5 * rng.uniform() - 0.25);
            let (o, d) = if rng.uniform() < 0.5 {
                (Vec3::new(0.0, y, z), Vec3::X)
            } else {
                (Vec3::new(1e15, y, z), -Vec3::X)
            };
            let ray = Ray::new(o, d);
            let a = bvh.intersect(&ray, f32::INFINITY).map(|(_, h)| h.prim);
            let b = brute_force(&shapes, &ray, f32::INFINITY).map(|(_, h)| h.prim);
            assert_eq!(a, b);
            assert!(a.is_some());
        }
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
