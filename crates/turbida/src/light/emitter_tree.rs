//! Which triangle of a large emitting mesh a point samples: a tree over the triangles, each
//! node bounding its triangles' positions (a box), emitting directions (a cone of normals)
//! and area, descended by the estimated irradiance of each child at the point (pbrt-v4
//! `BVHLightSampler` and `LightBounds::Importance`, §12.6.3, after Conty Estevez & Kulla
//! 2018, "Importance Sampling of Many Lights with Adaptive Tree Splitting"; here over the
//! triangles of one mesh, as Cycles' light tree splits mesh lights into their triangles).
//!
//! Why: Mitsuba samples a mesh light by area over the whole mesh. From a point beside a
//! torus lamp (the peer scene `homo_emitter_inside_medium`: 2,320 triangles in a medium of
//! σt 5), most of that area is far, faces away or lies behind the tube, so most samples bring
//! almost nothing. Choosing each triangle in proportion to A·cos θ_light/d² *exactly* (an
//! O(n) measurement, not kept) cut that scene's MSE by 21 %; the tree approximates it in
//! O(log n) and cut it by 17 % (64², 64 spp, 6 seeds: 2.045 → 1.690 e-4) for 11 % more
//! render instructions (473 → 525 M at 32², 16 spp), part of which are the shadow rays of
//! samples that area sampling had drawn on the back of the tube and dropped.
//!
//! The importance of a node at p, without a receiver normal in media: A·cos θ′/d², with A the
//! node's area (one mesh: one radiance), d the distance from p to the node's box, floored at
//! [`NEAR_FRACTION`] of its diagonal, and θ′ = max(0, θ_w − θ_o − θ_b), where θ_w is the
//! angle between the cone's axis and the direction from the box's centre to p, θ_o the
//! cone's half-angle and θ_b the half-angle that the box's bounding sphere subtends from p.
//! pbrt-v4 takes d to the box's centre, clamped below by half its diagonal; that says
//! nothing about which half of a ring p lies nearer to while p is inside both halves'
//! spheres, and it gave 1.921e-4 on the torus scene. Emission is one-sided (cos θ > 0), so a
//! node is 0 where θ′ ≥ π/2: no point of it emits towards p. That bound is conservative, so
//! the choice is unbiased. At a surface that only reflects, the factor cos θ′_i of its normal
//! (pbrt's, two-sided: |cos|) is applied too. A descent can meet a node whose children all
//! face away although its looser bound did not; the sample then fails (pbrt-v4 alike), and
//! Σ pmf < 1 there.
//!
//! The tree is built binary (median splits on the longest axis of the triangles' centres)
//! and collapsed to four children per node, whose importances are computed in one pass of
//! SSE lanes. Every triangle is a leaf (a cone of θ_o = 0), so a triangle's probability is
//! the product of the choices on its path, which [`EmitterTree::pmf`] recomputes from the
//! triangle's trail of lanes (pbrt's `bitTrail`) for MIS.

use crate::math::{Bounds3, Vec3, Vec4, safe_sqrt};

/// A cone of directions: unit axis `w` and the cosine of its half-angle.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Cone {
    w: Vec3,
    cos_theta: f32,
}

impl Cone {
    /// The smallest cone holding both (pbrt-v4 `Union(DirectionCone, DirectionCone)`).
    fn union(a: Cone, b: Cone) -> Cone {
        let whole = Cone {
            w: Vec3::Z,
            cos_theta: -1.0,
        };
        let theta_a = a.cos_theta.clamp(-1.0, 1.0).acos();
        let theta_b = b.cos_theta.clamp(-1.0, 1.0).acos();
        let theta_d = angle_between(a.w, b.w);
        if (theta_d + theta_b).min(std::f32::consts::PI) <= theta_a {
            return a;
        }
        if (theta_d + theta_a).min(std::f32::consts::PI) <= theta_b {
            return b;
        }
        let theta_o = (theta_a + theta_d + theta_b) / 2.0;
        if theta_o >= std::f32::consts::PI {
            return whole;
        }
        // Rotate a's axis towards b's by θ_o − θ_a (Rodrigues).
        let theta_r = theta_o - theta_a;
        let Some(k) = a.w.cross(b.w).try_normalize() else {
            return whole;
        };
        let (s, c) = theta_r.sin_cos();
        let w = a.w * c + k.cross(a.w) * s + k * k.dot(a.w) * (1.0 - c);
        Cone {
            w: w.normalize(),
            cos_theta: theta_o.cos(),
        }
    }
}

/// The angle between unit vectors, accurate near 0 and π (pbrt-v4 `AngleBetween`).
fn angle_between(a: Vec3, b: Vec3) -> f32 {
    if a.dot(b) < 0.0 {
        std::f32::consts::PI - 2.0 * ((a + b).length() / 2.0).clamp(0.0, 1.0).asin()
    } else {
        2.0 * ((b - a).length() / 2.0).clamp(0.0, 1.0).asin()
    }
}

/// Floor of the distance from a point to a node's box, relative to the box's diagonal: a
/// point on or in the box is not infinitely near all of it. Sweep on
/// `homo_emitter_inside_medium` (MSE, 64², 64 spp, 6 seeds): 0 / 0.01 / 0.025 / 0.05 / 0.2
/// / 0.5 → 1.708 / 1.697 / 1.699 / 1.712 / 1.885 / 1.991 e-4; pbrt-v4's distance to the
/// box's centre, clamped below by half its diagonal, gave 1.921e-4 (area sampling: 2.045).
const NEAR_FRACTION: f32 = 0.05;

/// Children per node of the tree that is descended (one SSE lane each).
const WIDTH: usize = 4;

/// A node of the binary build: its triangles' bounds, normal cone and area, and either a
/// triangle or two children.
#[derive(Clone, Copy, Debug)]
struct BuildNode {
    bounds: Bounds3,
    cone: Cone,
    area: f32,
    kind: BuildKind,
}

#[derive(Clone, Copy, Debug)]
enum BuildKind {
    Leaf(u32),
    Interior(u32, u32),
}

/// What a lane of a [`WideNode`] leads to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Child {
    /// An unused lane (its area is 0, so it is never chosen).
    Empty,
    Triangle(u32),
    Node(u32),
}

/// Up to four children's bounds as structure-of-arrays lanes, so that one point's
/// importance for all four is one pass of SSE arithmetic.
#[derive(Clone, Debug)]
struct WideNode {
    min: [Vec4; 3],
    max: [Vec4; 3],
    /// The boxes' centres, and the radii of their bounding spheres and their squares.
    centre: [Vec4; 3],
    r: Vec4,
    r2: Vec4,
    /// The floor of the squared distance to each box ([`NEAR_FRACTION`]).
    d2_min: Vec4,
    /// The normal cones' axes, and the cosines and sines of their half-angles.
    w: [Vec4; 3],
    cos_o: Vec4,
    sin_o: Vec4,
    area: Vec4,
    child: [Child; WIDTH],
}

impl WideNode {
    fn new(children: &[(BuildNode, Child)]) -> Self {
        let mut lanes = [[0.0f32; WIDTH]; 17];
        let mut child = [Child::Empty; WIDTH];
        for (i, (b, c)) in children.iter().enumerate() {
            let diag2 = b.bounds.diagonal().length_squared();
            let centre = b.bounds.centroid();
            let cos_o = b.cone.cos_theta.clamp(-1.0, 1.0);
            let values = [
                b.bounds.min.x,
                b.bounds.min.y,
                b.bounds.min.z,
                b.bounds.max.x,
                b.bounds.max.y,
                b.bounds.max.z,
                centre.x,
                centre.y,
                centre.z,
                diag2 / 4.0,
                (NEAR_FRACTION * NEAR_FRACTION * diag2).max(f32::MIN_POSITIVE),
                b.cone.w.x,
                b.cone.w.y,
                b.cone.w.z,
                cos_o,
                safe_sqrt(1.0 - cos_o * cos_o),
                b.area,
            ];
            for (lane, v) in lanes.iter_mut().zip(values) {
                lane[i] = v;
            }
            child[i] = *c;
        }
        let v = |k: usize| Vec4::from_array(lanes[k]);
        // Unused lanes: a unit box at the origin of area 0 (finite arithmetic, importance 0).
        let mut node = Self {
            min: [v(0), v(1), v(2)],
            max: [v(3), v(4), v(5)],
            centre: [v(6), v(7), v(8)],
            r: v(9).sqrt(),
            r2: v(9),
            d2_min: v(10),
            w: [v(11), v(12), v(13)],
            cos_o: v(14),
            sin_o: v(15),
            area: v(16),
            child,
        };
        for i in children.len()..WIDTH {
            node.r[i] = 1.0;
            node.r2[i] = 1.0;
            node.d2_min[i] = 1.0;
            node.cos_o[i] = -1.0;
        }
        node
    }

    /// The estimated irradiance of each child at `p` (normal `n`, or zero): see the module
    /// documentation. 0 in unused lanes.
    #[inline]
    fn importance(&self, p: Vec3, n: Vec3) -> [f32; WIDTH] {
        let (px, py, pz) = (Vec4::splat(p.x), Vec4::splat(p.y), Vec4::splat(p.z));
        // Squared distance to the boxes, floored.
        let dx = px - px.clamp(self.min[0], self.max[0]);
        let dy = py - py.clamp(self.min[1], self.max[1]);
        let dz = pz - pz.clamp(self.min[2], self.max[2]);
        let d2 = (dx * dx + dy * dy + dz * dz).max(self.d2_min);
        let mut importance = self.area / d2;
        // From the centres to p.
        let (vx, vy, vz) = (
            px - self.centre[0],
            py - self.centre[1],
            pz - self.centre[2],
        );
        let dist2 = vx * vx + vy * vy + vz * vz;
        // Inside a bounding sphere every direction may emit towards p (θ_b = π).
        let outside = dist2.cmpgt(self.r2);
        let dist2 = Vec4::select(outside, dist2, Vec4::ONE);
        let inv_dist = dist2.sqrt().recip();
        let sin_b = Vec4::select(outside, self.r * inv_dist, Vec4::ZERO);
        let cos_b = (Vec4::ONE - sin_b * sin_b).max(Vec4::ZERO).sqrt();
        let one = Vec4::ONE;
        // cos(max(0, a − b)) and sin(max(0, a − b)) (pbrt-v4 `cosSubClamped`, `sinSubClamped`).
        let cos_sub = |sa: Vec4, ca: Vec4, sb: Vec4, cb: Vec4| {
            Vec4::select(ca.cmpgt(cb), one, ca * cb + sa * sb)
        };
        let sin_sub = |sa: Vec4, ca: Vec4, sb: Vec4, cb: Vec4| {
            Vec4::select(ca.cmpgt(cb), Vec4::ZERO, sa * cb - ca * sb)
        };
        let cos_w = (self.w[0] * vx + self.w[1] * vy + self.w[2] * vz) * inv_dist;
        let sin_w = (one - cos_w * cos_w).max(Vec4::ZERO).sqrt();
        let cos_x = cos_sub(sin_w, cos_w, self.sin_o, self.cos_o);
        let sin_x = sin_sub(sin_w, cos_w, self.sin_o, self.cos_o);
        let cos_p = cos_sub(sin_x, cos_x, sin_b, cos_b);
        // A cone of every direction, or p inside the sphere: no bound.
        let unbounded = self.cos_o.cmple(Vec4::splat(-1.0)) | !outside;
        let cos_p = Vec4::select(unbounded, one, cos_p);
        importance = Vec4::select(cos_p.cmple(Vec4::ZERO), Vec4::ZERO, importance * cos_p);
        if n != Vec3::ZERO {
            let cos_i = ((vx * n.x + vy * n.y + vz * n.z) * inv_dist).abs();
            let sin_i = (one - cos_i * cos_i).max(Vec4::ZERO).sqrt();
            let f = Vec4::select(outside, cos_sub(sin_i, cos_i, sin_b, cos_b), one);
            importance *= f.max(Vec4::ZERO);
        }
        // Non-finite values (a degenerate box) would poison the sum: they count 0.
        let finite = importance.cmple(Vec4::splat(f32::MAX));
        Vec4::select(finite, importance, Vec4::ZERO).to_array()
    }
}

/// A triangle as the build sees it.
#[derive(Clone, Copy, Debug)]
pub struct EmitterTriangle {
    /// Its corners' bounds.
    pub bounds: Bounds3,
    /// The normal of its emitting side.
    pub n: Vec3,
    /// Its area.
    pub area: f32,
}

/// The tree over a mesh's triangles (module documentation).
#[derive(Clone, Debug)]
pub struct EmitterTree {
    nodes: Vec<WideNode>,
    /// Per triangle, the lanes chosen from the root to it, two bits per level.
    trails: Vec<u64>,
}

impl EmitterTree {
    /// The tree over `tris` (at least one), split at the median of the longest axis of the
    /// triangles' centres, then collapsed to [`WIDTH`] children per node.
    #[must_use]
    pub fn new(tris: &[EmitterTriangle]) -> Self {
        let mut order: Vec<u32> = (0..tris.len() as u32).collect();
        let mut build = Vec::with_capacity(2 * tris.len());
        Self::build(tris, &mut order, &mut build);
        let mut tree = Self {
            nodes: Vec::new(),
            trails: vec![0; tris.len()],
        };
        let root = build.len() - 1;
        tree.collapse(&build, root, 0, 0);
        tree
    }

    /// Builds the subtree over `order` into `out` (children before parents) and returns its
    /// index.
    /// Median splits halve the count, so a mesh of at most 2³² triangles (u32 indices) is
    /// at most 32 levels deep, and the collapsed tree, each of whose levels takes at least one
    /// binary level, fits its trails of two bits per level in 64 bits.
    fn build(tris: &[EmitterTriangle], order: &mut [u32], out: &mut Vec<BuildNode>) -> u32 {
        if order.len() == 1 {
            let t = tris[order[0] as usize];
            out.push(BuildNode {
                bounds: t.bounds,
                cone: Cone {
                    w: t.n,
                    cos_theta: 1.0,
                },
                area: t.area,
                kind: BuildKind::Leaf(order[0]),
            });
            return (out.len() - 1) as u32;
        }
        let centres = order.iter().fold(Bounds3::EMPTY, |b, &i| {
            b.with_point(tris[i as usize].bounds.centroid())
        });
        let axis = centres.max_axis();
        let mid = order.len() / 2;
        order.select_nth_unstable_by(mid, |&a, &b| {
            let ca = tris[a as usize].bounds.centroid()[axis];
            let cb = tris[b as usize].bounds.centroid()[axis];
            ca.total_cmp(&cb)
        });
        let (lo, hi) = order.split_at_mut(mid);
        let a = Self::build(tris, lo, out);
        let b = Self::build(tris, hi, out);
        let (na, nb) = (out[a as usize], out[b as usize]);
        out.push(BuildNode {
            bounds: na.bounds.union(nb.bounds),
            cone: Cone::union(na.cone, nb.cone),
            area: na.area + nb.area,
            kind: BuildKind::Interior(a, b),
        });
        (out.len() - 1) as u32
    }

    /// Makes the wide node for build node `at` (pulling up grandchildren, largest area
    /// first, until it has [`WIDTH`] children) and returns its index.
    fn collapse(&mut self, build: &[BuildNode], at: usize, level: u32, trail: u64) -> u32 {
        let mut group: Vec<usize> = match build[at].kind {
            BuildKind::Interior(a, b) => vec![a as usize, b as usize],
            BuildKind::Leaf(_) => vec![at],
        };
        while group.len() < WIDTH {
            let Some(k) = (0..group.len())
                .filter(|&k| matches!(build[group[k]].kind, BuildKind::Interior(..)))
                .max_by(|&x, &y| build[group[x]].area.total_cmp(&build[group[y]].area))
            else {
                break;
            };
            let BuildKind::Interior(a, b) = build[group[k]].kind else {
                unreachable!()
            };
            group[k] = a as usize;
            group.push(b as usize);
        }
        debug_assert!(level < 32, "trail bits exhausted");
        let index = self.nodes.len();
        self.nodes.push(WideNode::new(&[]));
        let mut children = Vec::with_capacity(WIDTH);
        for (lane, &g) in group.iter().enumerate() {
            let t = trail | (lane as u64) << (2 * level);
            let child = match build[g].kind {
                BuildKind::Leaf(tri) => {
                    self.trails[tri as usize] = t;
                    Child::Triangle(tri)
                }
                BuildKind::Interior(..) => Child::Node(self.collapse(build, g, level + 1, t)),
            };
            children.push((build[g], child));
        }
        self.nodes[index] = WideNode::new(&children);
        index as u32
    }

    /// A triangle for point `p` (receiver normal `n` or zero) from the uniform `u`, and its
    /// probability; `None` where the descent meets a node none of whose children emit
    /// towards `p`.
    #[must_use]
    pub fn sample(&self, p: Vec3, n: Vec3, mut u: f32) -> Option<(u32, f32)> {
        let mut node = 0;
        let mut pmf = 1.0;
        loop {
            let nd = &self.nodes[node];
            let imp = nd.importance(p, n);
            let total: f32 = imp.iter().sum();
            if !(total > 0.0) {
                return None;
            }
            let target = u * total;
            let mut acc = 0.0;
            let mut lane = WIDTH;
            for (i, &w) in imp.iter().enumerate() {
                if w > 0.0 {
                    lane = i;
                    if target < acc + w {
                        break;
                    }
                    acc += w;
                }
            }
            let w = imp[lane];
            u = ((target - acc) / w).clamp(0.0, 1.0 - f32::EPSILON / 2.0);
            pmf *= w / total;
            match nd.child[lane] {
                Child::Triangle(t) => return (pmf > 0.0).then_some((t, pmf)),
                Child::Node(c) => node = c as usize,
                Child::Empty => return None,
            }
        }
    }

    /// The probability that [`Self::sample`] at `p` (normal `n`) returns triangle `tri`.
    #[must_use]
    pub fn pmf(&self, p: Vec3, n: Vec3, tri: u32) -> f32 {
        let Some(&trail) = self.trails.get(tri as usize) else {
            return 0.0;
        };
        let mut node = 0;
        let mut pmf = 1.0;
        let mut level = 0;
        loop {
            let nd = &self.nodes[node];
            let imp = nd.importance(p, n);
            let total: f32 = imp.iter().sum();
            let lane = (trail >> (2 * level) & 3) as usize;
            if !(total > 0.0) || imp[lane] <= 0.0 {
                return 0.0;
            }
            pmf *= imp[lane] / total;
            match nd.child[lane] {
                Child::Triangle(t) if t == tri => return pmf,
                Child::Node(c) => node = c as usize,
                _ => return 0.0,
            }
            level += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Pcg32;
    use crate::sampling::chi2::{chi2_upper_tail, pooled_chi2};

    /// Points at which the tree is tested.
    const N_POINTS: usize = 64;
    /// Samples of the frequency test.
    const N_SAMPLES: usize = 400_000;
    /// Significance level of the χ² test.
    const ALPHA: f64 = 0.01;
    /// Fixed seed.
    const SEED: u64 = 11;

    /// A torus (major radius 1, minor 0.3) of `n_u` × `n_v` quads as triangles, normals out.
    fn torus(n_u: usize, n_v: usize) -> Vec<[Vec3; 3]> {
        let at = |i: usize, j: usize| {
            let (u, v) = (
                std::f32::consts::TAU * i as f32 / n_u as f32,
                std::f32::consts::TAU * j as f32 / n_v as f32,
            );
            let r = 1.0 + 0.3 * v.cos();
            Vec3::new(r * u.cos(), 0.3 * v.sin(), r * u.sin())
        };
        let mut t = Vec::new();
        for i in 0..n_u {
            for j in 0..n_v {
                let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
                t.push([a, c, b]);
                t.push([a, d, c]);
            }
        }
        t
    }

    fn emitter_triangles(t: &[[Vec3; 3]]) -> Vec<EmitterTriangle> {
        t.iter()
            .map(|&[a, b, c]| {
                let x = (b - a).cross(c - a);
                EmitterTriangle {
                    bounds: Bounds3::new(a, b).with_point(c),
                    n: x.normalize(),
                    area: 0.5 * x.length(),
                }
            })
            .collect()
    }

    fn points() -> Vec<Vec3> {
        let mut rng = Pcg32::new(SEED, 1);
        (0..N_POINTS)
            .map(|_| {
                Vec3::new(
                    rng.uniform() * 4.0 - 2.0,
                    rng.uniform() * 2.0 - 1.0,
                    rng.uniform() * 4.0 - 2.0,
                )
            })
            .collect()
    }

    #[test]
    fn the_torus_normals_point_out() {
        for [a, b, c] in torus(24, 12) {
            let centre = (a + b + c) / 3.0;
            let ring = Vec3::new(centre.x, 0.0, centre.z).normalize();
            let n = (b - a).cross(c - a);
            assert!(n.dot(centre - ring) > 0.0);
        }
    }

    /// Σ pmf ≤ 1 (the rest is the chance that the descent meets a node whose children both
    /// face away, where `sample` returns `None`, as pbrt-v4's does), and a triangle that
    /// faces the point from any of its corners always has pmf > 0, so the choice is unbiased.
    #[test]
    fn pmf_is_at_most_one_and_zero_only_behind() {
        let t = torus(40, 16);
        let tris = emitter_triangles(&t);
        let tree = EmitterTree::new(&tris);
        for p in points() {
            for n in [Vec3::ZERO, Vec3::new(0.3, 0.9, -0.2).normalize()] {
                let pmfs: Vec<f32> = (0..tris.len() as u32).map(|i| tree.pmf(p, n, i)).collect();
                let sum: f64 = pmfs.iter().map(|&x| f64::from(x)).sum();
                assert!(sum <= 1.0 + 1e-4 && sum > 0.0, "Σ pmf = {sum} at {p}");
                for (i, (&m, [a, b, c])) in pmfs.iter().zip(&t).enumerate() {
                    // A triangle never chosen emits towards p from none of its points.
                    if m == 0.0 {
                        let nrm = (*b - *a).cross(*c - *a);
                        for q in [*a, *b, *c] {
                            assert!(nrm.dot(p - q) <= 1e-6, "triangle {i} faces {p}, pmf 0");
                        }
                    }
                }
            }
        }
    }

    /// The triangles drawn at a point follow the pmf (χ² over the triangles and `None`, with
    /// probability 1 − Σ pmf; sparse cells pooled), and the probability `sample` reports is
    /// `pmf`'s.
    #[test]
    fn sampled_triangles_follow_the_pmf_chi2() {
        let t = torus(24, 10);
        let tris = emitter_triangles(&t);
        let tree = EmitterTree::new(&tris);
        let mut rng = Pcg32::new(SEED, 2);
        for p in [
            Vec3::new(1.4, 0.2, 0.3),
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(0.2, 1.5, -2.0),
        ] {
            let n = Vec3::ZERO;
            // The last cell counts `None`.
            let mut counts = vec![0usize; tris.len() + 1];
            for _ in 0..N_SAMPLES {
                match tree.sample(p, n, rng.uniform()) {
                    Some((i, pmf)) => {
                        let exact = tree.pmf(p, n, i);
                        assert!((pmf - exact).abs() <= 1e-4 * exact, "{pmf} vs pmf {exact}");
                        counts[i as usize] += 1;
                    }
                    None => counts[tris.len()] += 1,
                }
            }
            let pmfs: Vec<f64> = (0..tris.len() as u32)
                .map(|i| f64::from(tree.pmf(p, n, i)))
                .collect();
            let none = (1.0 - pmfs.iter().sum::<f64>()).max(0.0);
            let observed: Vec<f64> = counts.iter().map(|&c| c as f64).collect();
            let expected: Vec<f64> = (0..counts.len())
                .map(|i| pmfs.get(i).copied().unwrap_or(none) * N_SAMPLES as f64)
                .collect();
            // Cells of expected count < 5 pooled; dof is the cells' count − 1.
            let (chi2, dof) = pooled_chi2(&observed, &expected);
            let p_value = chi2_upper_tail(chi2, dof);
            assert!(
                p_value > ALPHA,
                "χ² {chi2} for {dof} dof at {p}: p = {p_value}"
            );
        }
    }

    /// Near a point, the tree prefers the triangles that face it and are near: the chosen
    /// triangles' mean A·cos/d² beats area sampling's by a wide margin.
    #[test]
    fn near_facing_triangles_are_preferred() {
        let t = torus(40, 16);
        let tris = emitter_triangles(&t);
        let tree = EmitterTree::new(&tris);
        let p = Vec3::new(1.45, 0.1, 0.0);
        let solid = |i: usize| {
            let [a, b, c] = t[i];
            let centre = (a + b + c) / 3.0;
            let d = p - centre;
            (tris[i].n.dot(d) / d.length()).max(0.0) * tris[i].area / d.length_squared()
        };
        let total_area: f32 = tris.iter().map(|x| x.area).sum();
        let by_area: f32 = (0..tris.len())
            .map(|i| solid(i) * tris[i].area / total_area)
            .sum();
        let by_tree: f32 = (0..tris.len())
            .map(|i| solid(i) * tree.pmf(p, Vec3::ZERO, i as u32))
            .sum();
        assert!(by_tree > 5.0 * by_area, "tree {by_tree} vs area {by_area}");
    }

    #[test]
    fn cone_union_holds_both() {
        let mut rng = Pcg32::new(SEED, 3);
        let dir = |rng: &mut Pcg32| {
            Vec3::new(
                rng.uniform() - 0.5,
                rng.uniform() - 0.5,
                rng.uniform() - 0.5,
            )
            .normalize()
        };
        for _ in 0..1000 {
            let a = Cone {
                w: dir(&mut rng),
                cos_theta: rng.uniform() * 2.0 - 1.0,
            };
            let b = Cone {
                w: dir(&mut rng),
                cos_theta: rng.uniform() * 2.0 - 1.0,
            };
            let u = Cone::union(a, b);
            if u.cos_theta <= -1.0 {
                continue; // the whole sphere holds anything
            }
            let theta_u = u.cos_theta.clamp(-1.0, 1.0).acos();
            for c in [a, b] {
                let theta = c.cos_theta.clamp(-1.0, 1.0).acos();
                assert!(
                    angle_between(u.w, c.w) + theta <= theta_u + 1e-3,
                    "{u:?} does not hold {c:?}"
                );
            }
        }
    }
}
