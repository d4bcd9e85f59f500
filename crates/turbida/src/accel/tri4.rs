//! Four triangles tested against one ray at once: Möller–Trumbore in structure-of-arrays
//! form, one triangle per SSE lane (glam `Vec4`), as Wald et al. 2008 ("Getting Rid of
//! Packets") and Embree's `Triangle4` do for the leaves of a wide BVH.
//!
//! Each lane performs exactly the f32 operations of the scalar [`Triangle::intersect_t`], in
//! the same order (the cross and dot products spelled out as glam's `Vec3::cross` and
//! `Vec3::dot` evaluate them, and the division a true IEEE `divps`, not a reciprocal
//! estimate), so a lane's t and barycentrics carry the same bits as the scalar test's. Rust
//! does not contract `a * b + c` into a fused multiply-add, for scalars or vectors, so the
//! two cannot round differently. The scalar test's early exits only skip work whose results
//! it would discard; here every lane runs to the end and the exits become lane masks.

use crate::math::{Ray, Vec3, Vec4};
use crate::shape::{PrimitiveHit, Triangle};
use glam::BVec4A;

/// Lanes (triangles) per [`Tri4`].
pub const LANES: usize = 4;

/// Four triangles as structure of arrays (144 bytes): vertex p0 and edges e1 = p1 − p0,
/// e2 = p2 − p0, one `Vec4` per coordinate, lane `i` being triangle `i`. An unused lane holds
/// the zero triangle, which no ray hits (its determinant is 0, or NaN for a non-finite
/// direction), so a pack needs no lane count.
#[derive(Clone, Copy, Debug)]
pub struct Tri4 {
    p0: [Vec4; 3],
    e1: [Vec4; 3],
    e2: [Vec4; 3],
}

/// A ray splatted per axis for [`Tri4::intersect`] (origin and direction).
pub struct Ray4 {
    o: [Vec4; 3],
    d: [Vec4; 3],
}

impl Ray4 {
    /// `ray`, splatted.
    #[must_use]
    #[inline]
    pub fn new(ray: &Ray) -> Self {
        Self {
            o: [
                Vec4::splat(ray.o.x),
                Vec4::splat(ray.o.y),
                Vec4::splat(ray.o.z),
            ],
            d: [
                Vec4::splat(ray.d.x),
                Vec4::splat(ray.d.y),
                Vec4::splat(ray.d.z),
            ],
        }
    }
}

/// Which lanes of a [`Tri4`] a ray hits with t in (0, t_max), and each lane's t and
/// barycentrics (meaningful only in hit lanes).
pub struct Hits4 {
    /// Bit `i` set: lane `i` is hit.
    pub mask: u32,
    /// Ray parameters.
    pub t: Vec4,
    /// Barycentric b1 (weight of p1).
    pub b1: Vec4,
    /// Barycentric b2 (weight of p2).
    pub b2: Vec4,
}

impl Hits4 {
    /// The hit lane of least t, the lowest such lane on a tie: the one the scalar test run
    /// over the lanes in order, each with the previous hit's t as its `t_max`, would keep.
    #[must_use]
    #[inline]
    pub fn closest(&self) -> Option<(usize, PrimitiveHit)> {
        let mut m = self.mask;
        let mut best: Option<(usize, f32)> = None;
        // Usually one bit is set; a short loop beats a horizontal minimum then.
        while m != 0 {
            let i = m.trailing_zeros() as usize;
            m &= m - 1;
            if best.is_none_or(|(_, t)| self.t[i] < t) {
                best = Some((i, self.t[i]));
            }
        }
        best.map(|(i, t)| {
            (
                i,
                PrimitiveHit {
                    t,
                    st: crate::math::Vec2::new(self.b1[i], self.b2[i]),
                },
            )
        })
    }
}

impl Tri4 {
    /// The zero pack (every lane unused).
    pub const EMPTY: Self = Self {
        p0: [Vec4::ZERO; 3],
        e1: [Vec4::ZERO; 3],
        e2: [Vec4::ZERO; 3],
    };

    /// Up to [`LANES`] triangles, in lane order; the remaining lanes are unused.
    ///
    /// # Panics
    /// If more than [`LANES`] triangles are given.
    #[cfg(test)]
    #[must_use]
    pub fn new(tris: &[Triangle]) -> Self {
        assert!(tris.len() <= LANES, "{} triangles in one Tri4", tris.len());
        let mut p = Self::EMPTY;
        for (i, t) in tris.iter().enumerate() {
            p.set(i, t);
        }
        p
    }

    /// Put triangle `t` in lane `i`.
    pub fn set(&mut self, i: usize, t: &Triangle) {
        for (dst, src) in [
            (&mut self.p0, t.p0),
            (&mut self.e1, t.e1),
            (&mut self.e2, t.e2),
        ] {
            dst[0][i] = src.x;
            dst[1][i] = src.y;
            dst[2][i] = src.z;
        }
    }

    /// The triangle in lane `i` (the zero triangle for an unused lane).
    #[must_use]
    pub fn get(&self, i: usize) -> Triangle {
        let v = |a: &[Vec4; 3]| Vec3::new(a[0][i], a[1][i], a[2][i]);
        Triangle {
            p0: v(&self.p0),
            e1: v(&self.e1),
            e2: v(&self.e2),
        }
    }

    /// Möller–Trumbore for all four lanes and t in (0, `t_max`); lane by lane the same
    /// result as [`Triangle::intersect_t`] (see the module docs).
    #[must_use]
    #[inline]
    pub fn intersect(&self, ray: &Ray4, t_max: f32) -> Hits4 {
        let [dx, dy, dz] = ray.d;
        let [e1x, e1y, e1z] = self.e1;
        let [e2x, e2y, e2z] = self.e2;
        // pvec = d × e2
        let px = dy * e2z - e2y * dz;
        let py = dz * e2x - e2z * dx;
        let pz = dx * e2y - e2x * dy;
        // det = e1 · pvec; the scalar test rejects 0 and non-finite values.
        let det = (e1x * px) + (e1y * py) + (e1z * pz);
        let ok = det.cmpne(Vec4::ZERO) & det.abs().cmplt(Vec4::INFINITY);
        let inv_det = Vec4::ONE / det;
        // tvec = o − p0; b1 = (tvec · pvec) / det must lie in [0, 1] (NaN fails).
        let tx = ray.o[0] - self.p0[0];
        let ty = ray.o[1] - self.p0[1];
        let tz = ray.o[2] - self.p0[2];
        let b1 = ((tx * px) + (ty * py) + (tz * pz)) * inv_det;
        let ok = ok & b1.cmpge(Vec4::ZERO) & b1.cmple(Vec4::ONE);
        // qvec = tvec × e1; the scalar test rejects b2 < 0 or b1 + b2 > 1, which a NaN b2
        // passes, so these are negated comparisons rather than b2 >= 0 and b1 + b2 <= 1.
        let qx = ty * e1z - e1y * tz;
        let qy = tz * e1x - e1z * tx;
        let qz = tx * e1y - e1x * ty;
        let b2 = ((dx * qx) + (dy * qy) + (dz * qz)) * inv_det;
        let ok = ok & !(b2.cmplt(Vec4::ZERO) | (b1 + b2).cmpgt(Vec4::ONE));
        // t = (e2 · qvec) / det in (0, t_max) (NaN fails).
        let t = ((e2x * qx) + (e2y * qy) + (e2z * qz)) * inv_det;
        let ok: BVec4A = ok & t.cmpgt(Vec4::ZERO) & t.cmplt(Vec4::splat(t_max));
        Hits4 {
            mask: ok.bitmask(),
            t,
            b1,
            b2,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::{Pcg32, sample_uniform_sphere};

    /// Random ray/pack comparisons.
    const N_TRIALS: usize = 200_000;
    /// Fixed seed.
    const SEED: u64 = 7;

    /// A random triangle near the origin: mostly ordinary, sometimes degenerate (collinear or
    /// coincident vertices), tiny, huge, or sharing a vertex with `prev` (rays through shared
    /// edges and vertices are where rounding decides).
    fn random_triangle(rng: &mut Pcg32, prev: &Triangle) -> Triangle {
        let mut v = || 2.0 * Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) - 1.0;
        let (p0, mut p1, mut p2) = (v(), v(), v());
        let kind = (rng.uniform() * 6.0) as u32;
        match kind {
            0 => p2 = p0 + 0.5 * (p1 - p0),
            1 => p1 = p0,
            2 => {
                p1 = p0 + 1e-6 * (p1 - p0);
                p2 = p0 + 1e-6 * (p2 - p0);
            }
            3 => {
                p1 = p0 + 1e6 * (p1 - p0);
                p2 = p0 + 1e6 * (p2 - p0);
            }
            4 => p1 = prev.p0,
            _ => {}
        }
        Triangle {
            p0,
            e1: p1 - p0,
            e2: p2 - p0,
        }
    }

    /// Every lane's mask bit, t and barycentrics equal the scalar test's, bit for bit.
    #[test]
    fn tri4_matches_scalar_lane_by_lane() {
        let mut rng = Pcg32::new(SEED, 0);
        let mut prev = Triangle {
            p0: Vec3::ZERO,
            e1: Vec3::X,
            e2: Vec3::Y,
        };
        let (mut hits, mut misses) = (0, 0);
        for k in 0..N_TRIALS {
            let n = 1 + k % LANES;
            let tris: Vec<Triangle> = (0..n)
                .map(|_| {
                    prev = random_triangle(&mut rng, &prev);
                    prev
                })
                .collect();
            let pack = Tri4::new(&tris);
            // Origins around the triangles, aimed at a random point of one of them (so that
            // about half the rays hit), with axis-aligned directions now and then.
            let o = 4.0 * Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) - 2.0;
            let tri = &tris[k % n];
            let (b1, b2) = (rng.uniform(), rng.uniform());
            let target = tri.p0 + b1 * tri.e1 + b2 * tri.e2;
            let mut d = (target - o).normalize_or(Vec3::X);
            if k % 7 == 0 {
                d = sample_uniform_sphere(rng.uniform2());
            }
            if k % 11 == 0 {
                d.x = 0.0;
            }
            let ray = Ray::new(o, d);
            let t_max = if k % 3 == 0 {
                f32::INFINITY
            } else {
                3.0 * rng.uniform()
            };
            let h = pack.intersect(&Ray4::new(&ray), t_max);
            for i in 0..LANES {
                let scalar = if i < n {
                    tris[i].intersect_t(&ray, t_max)
                } else {
                    None
                };
                assert_eq!(
                    pack.get(i),
                    if i < n { tris[i] } else { Tri4::EMPTY.get(0) }
                );
                match scalar {
                    Some(s) => {
                        assert!(
                            h.mask & (1 << i) != 0,
                            "trial {k} lane {i}: scalar hit {s:?}"
                        );
                        assert_eq!(h.t[i].to_bits(), s.t.to_bits(), "trial {k} lane {i}");
                        assert_eq!(h.b1[i].to_bits(), s.st.x.to_bits(), "trial {k} lane {i}");
                        assert_eq!(h.b2[i].to_bits(), s.st.y.to_bits(), "trial {k} lane {i}");
                        hits += 1;
                    }
                    None => {
                        assert!(h.mask & (1 << i) == 0, "trial {k} lane {i}: scalar miss");
                        misses += 1;
                    }
                }
            }
        }
        assert!(
            hits > N_TRIALS / 10 && misses > N_TRIALS,
            "{hits} hits, {misses} misses"
        );
    }

    /// [`Hits4::closest`] keeps the lowest of equally near lanes, like the scalar loop.
    #[test]
    fn closest_prefers_the_lower_lane_on_ties() {
        let t = Triangle {
            p0: Vec3::new(-1.0, -1.0, 1.0),
            e1: Vec3::new(2.0, 0.0, 0.0),
            e2: Vec3::new(0.0, 2.0, 0.0),
        };
        let far = Triangle {
            p0: t.p0 + Vec3::Z,
            ..t
        };
        let pack = Tri4::new(&[far, t, t, far]);
        let ray = Ray::new(Vec3::ZERO, Vec3::Z);
        let h = pack.intersect(&Ray4::new(&ray), f32::INFINITY);
        assert_eq!(h.mask, 0b1111);
        let (lane, hit) = h.closest().unwrap();
        assert_eq!(
            (lane, hit),
            (1, t.intersect_t(&ray, f32::INFINITY).unwrap())
        );
        // Nothing before t_max.
        let h = pack.intersect(&Ray4::new(&ray), 0.5);
        assert!(h.mask == 0 && h.closest().is_none());
    }
}
