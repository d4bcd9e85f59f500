//! Pre-splitting of triangles that their bounding boxes fit badly ("early split clipping",
//! Ernst & Greiner 2007, "Early Split Clipping for Bounding Volume Hierarchies"): a long,
//! thin triangle lying diagonally to the axes fills a small part of its box, so every ray
//! through the box tests it, and the boxes of its neighbours overlap it. Splitting the
//! triangle at the middle of its box's longest axis, clipping each part and bounding the
//! parts separately (recursively) gives the BVH builder references with tight boxes; each
//! reference still names the whole triangle, which a leaf tests once.
//!
//! The peer scenes' pedestal mesh (`sphere_base.obj`, 5,632 triangles) is made of such
//! slivers: the median triangle's box has 22 times its area (a sphere mesh's: 8), and a ray
//! starting on it tested 47 triangles in 15 wide nodes. Pre-splitting cut the instructions of
//! `homo_null_envmap` by 14 % (521 → 449 M, 32², 15 spp) and `homo_obj_inside_medium` by
//! 11 % (514 → 455 M), with bit-identical images.

use arrayvec::ArrayVec;

use crate::math::{Bounds3, Vec3};

/// A piece is split while its box's surface area exceeds this many times the piece's area.
/// A triangle in an axis plane has a ratio of 4 to 8, one tilted to all three axes about 7 to
/// 10 (the sphere meshes of the peer scenes: median 8.4, 90th percentile 9.5).
pub const SPLIT_RATIO: f32 = 10.0;
/// A piece is split only while its box's surface area also exceeds this many times the
/// median triangle box's of the scene: splitting pays for boxes that many rays enter. A soup
/// of 1 M small random triangles (most of them slivers of one size) got 2.8 times the nodes
/// and lost 20 % of its ray throughput when every sliver was split; with this bound it gets
/// 4 % more nodes. On the peer scenes 1, 2 and 4 gave 448, 449 and 462 M instructions
/// (`homo_null_envmap`, 32², 15 spp; 521 M unsplit).
pub const SPLIT_MEDIAN: f32 = 2.0;
/// Splits per triangle are at most this deep: at most 2^`MAX_DEPTH` pieces.
pub const MAX_DEPTH: u32 = 3;

/// A convex polygon: a triangle clipped by at most [`MAX_DEPTH`] planes, one corner more each.
type Polygon = ArrayVec<Vec3, 8>;
const _: () = assert!(
    3 + MAX_DEPTH as usize <= 8,
    "a clipped piece must fit a Polygon"
);

/// The boxes of the pieces of triangle `p`, appended to `out`: one box (the triangle's own)
/// for a triangle its box fits well or that is small (box area at most `min_area`), up to
/// 2^[`MAX_DEPTH`] smaller ones for a large sliver. The boxes together cover the triangle.
pub fn split_boxes(p: [Vec3; 3], min_area: f32, out: &mut Vec<Bounds3>) {
    split(&p.into_iter().collect(), min_area, 0, out);
}

/// The area below which [`split_boxes`] splits nothing, for a scene whose triangles' boxes
/// have the surface areas `areas` (reordered): [`SPLIT_MEDIAN`] times their median.
pub fn min_split_area(areas: &mut [f32]) -> f32 {
    if areas.is_empty() {
        return f32::INFINITY;
    }
    let mid = areas.len() / 2;
    let (_, median, _) = areas.select_nth_unstable_by(mid, f32::total_cmp);
    SPLIT_MEDIAN * *median
}

fn split(poly: &Polygon, min_area: f32, depth: u32, out: &mut Vec<Bounds3>) {
    let bounds = poly.iter().fold(Bounds3::EMPTY, |b, &v| b.with_point(v));
    let sa = bounds.surface_area();
    if depth == MAX_DEPTH || sa <= min_area || sa <= SPLIT_RATIO * area(poly) {
        out.push(bounds);
        return;
    }
    let axis = bounds.max_axis();
    let mid = bounds.centroid()[axis];
    let (below, above) = clip(poly, axis, mid);
    // A polygon touching the plane only at a corner or an edge leaves a degenerate part.
    for part in [below, above] {
        if part.len() >= 3 {
            split(&part, min_area, depth + 1, out);
        }
    }
}

/// Area of a convex polygon (a fan from its first corner).
fn area(poly: &Polygon) -> f32 {
    let mut n = Vec3::ZERO;
    for w in poly[1..].windows(2) {
        n += (w[0] - poly[0]).cross(w[1] - poly[0]);
    }
    0.5 * n.length()
}

/// The parts of `poly` with coordinate `axis` ≤ `at` and ≥ `at` (Sutherland–Hodgman against
/// one plane, both sides at once). Crossing points are clamped onto the plane, so rounding
/// cannot push a part's box past it.
fn clip(poly: &Polygon, axis: usize, at: f32) -> (Polygon, Polygon) {
    let (mut below, mut above) = (Polygon::new(), Polygon::new());
    for (i, &a) in poly.iter().enumerate() {
        let b = poly[(i + 1) % poly.len()];
        let (da, db) = (a[axis] - at, b[axis] - at);
        if da <= 0.0 {
            below.push(a);
        }
        if da >= 0.0 {
            above.push(a);
        }
        if (da < 0.0 && db > 0.0) || (da > 0.0 && db < 0.0) {
            let mut x = a + (b - a) * (da / (da - db));
            x[axis] = at;
            below.push(x);
            above.push(x);
        }
    }
    (below, above)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Pcg32;

    /// Random triangles per test.
    const N_TRIS: usize = 2_000;
    /// Fixed seed.
    const SEED: u64 = 7;

    fn random_triangle(rng: &mut Pcg32, sliver: bool) -> [Vec3; 3] {
        let mut v = || Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 4.0 - 2.0;
        let (a, b) = (v(), v());
        let c = if sliver {
            // Close to the segment ab: a long, thin triangle.
            a + (b - a) * 0.5 + v() * 0.01
        } else {
            v()
        };
        [a, b, c]
    }

    /// The pieces' boxes cover the triangle: every point of it (random barycentrics, and the
    /// corners) lies in some box; each box lies within the triangle's own box; a triangle
    /// its box fits is not split; slivers are, into at most 2^MAX_DEPTH pieces whose boxes'
    /// total area is below the whole box's.
    #[test]
    fn pieces_cover_the_triangle_with_tighter_boxes() {
        let mut rng = Pcg32::new(SEED, 0);
        let mut split_any = false;
        for k in 0..N_TRIS {
            let sliver = k % 2 == 0;
            let p = random_triangle(&mut rng, sliver);
            let whole = Bounds3::new(p[0], p[1]).with_point(p[2]);
            let mut boxes = Vec::new();
            split_boxes(p, 0.0, &mut boxes);
            let mut kept = Vec::new();
            split_boxes(p, whole.surface_area(), &mut kept);
            assert_eq!(
                kept,
                [whole],
                "a triangle at the minimum area is kept whole"
            );
            assert!(!boxes.is_empty() && boxes.len() <= 1 << MAX_DEPTH);
            let eps = 1e-5 * whole.diagonal().length();
            let inside = |b: &Bounds3, x: Vec3| {
                (b.min - Vec3::splat(eps)).cmple(x).all() && x.cmple(b.max + Vec3::splat(eps)).all()
            };
            for b in &boxes {
                assert!(
                    inside(&whole, b.min) && inside(&whole, b.max),
                    "{b:?} outside {whole:?}"
                );
            }
            for j in 0..64 {
                let (mut u, mut v) = (rng.uniform(), rng.uniform());
                if u + v > 1.0 {
                    (u, v) = (1.0 - u, 1.0 - v);
                }
                let x = if j < 3 {
                    p[j]
                } else {
                    p[0] + (p[1] - p[0]) * u + (p[2] - p[0]) * v
                };
                assert!(boxes.iter().any(|b| inside(b, x)), "{x} of {p:?} in no box");
            }
            let tri_area = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).length();
            if whole.surface_area() <= SPLIT_RATIO * tri_area {
                assert_eq!(boxes.len(), 1);
                assert_eq!(boxes[0], whole);
            } else {
                split_any = true;
                assert!(boxes.len() > 1);
                let total: f32 = boxes.iter().map(Bounds3::surface_area).sum();
                assert!(
                    total < whole.surface_area(),
                    "{total} vs {}",
                    whole.surface_area()
                );
            }
        }
        assert!(split_any);
    }

    /// The minimum split area is [`SPLIT_MEDIAN`] times the median.
    #[test]
    fn min_split_area_is_a_multiple_of_the_median() {
        let mut a = [5.0, 1.0, 3.0, 2.0, 4.0];
        assert_eq!(min_split_area(&mut a), SPLIT_MEDIAN * 3.0);
        assert_eq!(min_split_area(&mut []), f32::INFINITY);
    }

    /// Clipping keeps the area: the two parts of a random triangle add up to it.
    #[test]
    fn clipping_keeps_the_area() {
        let mut rng = Pcg32::new(SEED, 1);
        for _ in 0..N_TRIS {
            let p = random_triangle(&mut rng, false);
            let poly: Polygon = p.into_iter().collect();
            let axis = (rng.uniform() * 3.0) as usize % 3;
            let at = rng.uniform() * 4.0 - 2.0;
            let (a, b) = clip(&poly, axis, at);
            let parts = [a, b]
                .iter()
                .map(|q| if q.len() >= 3 { area(q) } else { 0.0 })
                .sum::<f32>();
            let whole = area(&poly);
            assert!(
                (parts - whole).abs() <= 1e-4 * whole.max(1e-3),
                "{parts} vs {whole}"
            );
        }
    }
}
