//! The surfaces along a shadow segment, nearest first, from one traversal
//! ([`super::Aggregate::intersect_segment`]).
//!
//! Why: a shadow ray through media boundaries used to restart a closest-hit query after every
//! boundary it crossed. The restarted query begins on the surface it left, inside the boxes
//! of that surface's leaves and of the tree's upper nodes, so it tested them all again: in
//! `homo_null_envmap` a segment after a crossing visited 18 nodes and 9 triangle packs inside
//! the medium and 10 and 4 outside, against 12 and 4 for the first segment.
//!
//! Every surface is reported, also two hits of one crossing (the triangles of an edge or
//! vertex the ray passes through); the caller merges those by their distance from the
//! previous crossing's plane, as the origin offset of a restarted query did.

use super::ClosestHit;

/// The most surfaces one query reports; a segment that crosses more is continued by a new
/// query from the last one reported.
pub const SEGMENT_HITS: usize = 8;

/// What [`super::Aggregate::intersect_segment`] found: every surface with t in
/// (0, `complete`), and the one at `complete` itself if `complete` is below the query's
/// `t_max` (a surface that stops the segment, an analytic shape, whose test reports only its
/// nearest hit, or the last of [`SEGMENT_HITS`] hits). Past `complete` nothing is known.
#[derive(Clone, Debug)]
pub struct SegmentHits {
    /// Nearest first.
    pub hits: arrayvec::ArrayVec<ClosestHit, SEGMENT_HITS>,
    /// Up to where `hits` holds every surface.
    pub complete: f32,
}

impl SegmentHits {
    /// Nothing found yet on `ray` up to `t_max`.
    #[must_use]
    pub fn new(t_max: f32) -> Self {
        Self {
            hits: arrayvec::ArrayVec::new(),
            complete: t_max,
        }
    }

    /// Empty again, for a query up to `t_max`.
    #[inline]
    pub(super) fn reset(&mut self, t_max: f32) {
        self.hits.clear();
        self.complete = t_max;
    }

    /// Record hit `h`; with `last`, nothing past it is to be reported (it stops the segment,
    /// or its shape's farther hits are unknown).
    #[inline]
    pub(super) fn add(&mut self, h: ClosestHit, last: bool) {
        let t = h.t();
        if !(t < self.complete) {
            return;
        }
        // A pre-split triangle's pieces lie in several leaves: its hit comes once per leaf
        // the ray reaches, with the same bits.
        if self
            .hits
            .iter()
            .any(|x| x.shape == h.shape && x.prim == h.prim)
        {
            return;
        }
        let pos = self.hits.partition_point(|x| x.t() <= t);
        if self.hits.is_full() {
            // `complete` is the last hit's t, so `pos` is within the list.
            self.hits.pop();
        }
        self.hits.insert(pos, h);
        if last {
            self.hits.truncate(pos + 1);
            self.complete = t;
        } else if self.hits.is_full() {
            self.complete = self.hits[SEGMENT_HITS - 1].t();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec2;
    use crate::sampling::Pcg32;
    use crate::shape::PrimitiveHit;

    fn hit(shape: u32, prim: u32, t: f32) -> ClosestHit {
        ClosestHit {
            shape,
            prim,
            hit: PrimitiveHit { t, st: Vec2::ZERO },
        }
    }

    /// Against the definition: for random hit sets added in random order, the list is the
    /// hits with t < the nearest `last` hit (inclusive) and the [`SEGMENT_HITS`] nearest,
    /// sorted, and `complete` says where it ends.
    #[test]
    fn keeps_the_nearest_hits_up_to_the_first_last_one() {
        /// Random cases.
        const CASES: usize = 20_000;
        let mut rng = Pcg32::new(3, 0);
        for _ in 0..CASES {
            let n = (rng.uniform() * 20.0) as usize;
            // Distinct shapes, so that no two are one crossing.
            let all: Vec<(ClosestHit, bool)> = (0..n)
                .map(|i| {
                    (
                        hit(i as u32, 0, 0.01 + rng.uniform() * 10.0),
                        rng.uniform() < 0.15,
                    )
                })
                .collect();
            let t_max = 8.0;
            let mut s = SegmentHits::new(t_max);
            for (h, last) in &all {
                s.add(*h, *last);
            }
            let mut want: Vec<(ClosestHit, bool)> =
                all.iter().copied().filter(|(h, _)| h.t() < t_max).collect();
            want.sort_by(|a, b| a.0.t().total_cmp(&b.0.t()));
            if let Some(k) = want.iter().position(|(_, last)| *last) {
                want.truncate(k + 1);
            }
            want.truncate(SEGMENT_HITS);
            let got: Vec<ClosestHit> = s.hits.to_vec();
            let want_hits: Vec<ClosestHit> = want.iter().map(|(h, _)| *h).collect();
            assert_eq!(got, want_hits);
            let stopped = want.last().is_some_and(|(_, last)| *last);
            if stopped || want.len() == SEGMENT_HITS {
                assert_eq!(s.complete, want.last().unwrap().0.t());
            } else {
                assert_eq!(s.complete, t_max);
            }
        }
    }

    #[test]
    fn a_triangle_through_several_leaves_is_reported_once() {
        let mut s = SegmentHits::new(10.0);
        s.add(hit(0, 5, 2.0), false);
        s.add(hit(0, 5, 2.0), false);
        // Its edge neighbour and another shape there are other surfaces.
        s.add(hit(0, 6, 2.0), false);
        s.add(hit(1, 5, 2.0), false);
        let got: Vec<(u32, u32)> = s.hits.iter().map(|h| (h.shape, h.prim)).collect();
        assert_eq!(got, [(0, 5), (0, 6), (1, 5)]);
    }
}
