//! Fractional Brownian motion (fBm) of Perlin gradient noise or of Worley cellular noise.
//!
//! density(p) = max(0, offset + Σ_{i<octaves} gainⁱ · basis(frequency·lacunarityⁱ·p + sᵢ)),
//! p in medium space, sᵢ a fixed per-octave shift that decorrelates the octaves' lattices.
//! * Perlin: "improved noise" (Perlin 2002: quintic fade, 12 edge gradients), permutation
//!   shuffled from `seed`; values in [−2, 2] (|g·d| ≤ 2 for the edge gradients, Σ weights = 1).
//! * Worley (1996): 1 − F1, F1 the distance to the nearest of one feature point per lattice
//!   cell (hashed from `seed`), clamped at 0; values in [0, 1].
//!
//! **Majorant** ([`FbmNoise::max_over`]): rigorous, by sampling plus a Lipschitz margin. The
//! box is sampled at the centres of `SAMPLES_PER_AXIS`³ sub-boxes, so every point is within
//! r = ½·|sub-box diagonal| of a sample, and octave i can differ from its value there by at
//! most Aᵢ·min(range, L·fᵢ·r) (Aᵢ = gainⁱ, fᵢ its frequency). L is a Lipschitz constant of the
//! basis per lattice unit: Worley 1 (a distance function); Perlin |∂n/∂x| ≤ 2·1.875·2 + 1 =
//! 8.5 (fade′ ≤ 15/8, |g·d| ≤ 2, Σ weights = 1), so |∇n| ≤ 8.5·√3 < 14.8. The result is also
//! capped by the global bound offset + Σ Aᵢ·max(basis). max(0, ·) is monotone, so the bound
//! carries over to the density.

use crate::math::{Bounds3, floor3};
use crate::sampling::Pcg32;
use glam::Vec3;

/// Samples per axis in each majorant cell (see module docs).
const SAMPLES_PER_AXIS: usize = 8;
/// Lipschitz constant of Perlin improved noise per lattice unit (module docs).
const PERLIN_LIPSCHITZ: f32 = 14.8;
/// |Perlin noise| ≤ 2.
const PERLIN_MAX: f32 = 2.0;

/// The noise summed by the fBm.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NoiseBasis {
    /// Perlin improved gradient noise, in [−2, 2].
    Perlin,
    /// Worley cellular noise 1 − F1, in [0, 1].
    Worley,
}

impl NoiseBasis {
    /// (min, max) of one octave.
    fn range(self) -> (f32, f32) {
        match self {
            Self::Perlin => (-PERLIN_MAX, PERLIN_MAX),
            Self::Worley => (0.0, 1.0),
        }
    }
    /// Lipschitz constant per lattice unit.
    fn lipschitz(self) -> f32 {
        match self {
            Self::Perlin => PERLIN_LIPSCHITZ,
            Self::Worley => 1.0,
        }
    }
}

/// An fBm noise density.
#[derive(Clone, Debug, PartialEq)]
pub struct FbmNoise {
    basis: NoiseBasis,
    frequency: f32,
    octaves: u32,
    lacunarity: f32,
    gain: f32,
    offset: f32,
    seed: u64,
    perm: Vec<u8>,
}

impl FbmNoise {
    /// Validated fBm: `frequency` > 0 (lattice cells per scene unit), `octaves` in 1..=16,
    /// `lacunarity` ≥ 1 (frequency ratio of successive octaves, typically 2), `gain` in
    /// [0, 1] (amplitude ratio, typically ½), `offset` finite (added before clamping at 0),
    /// `seed` any.
    pub fn new(
        basis: NoiseBasis,
        frequency: f32,
        octaves: u32,
        lacunarity: f32,
        gain: f32,
        offset: f32,
        seed: u64,
    ) -> Result<Self, String> {
        if !(frequency.is_finite() && frequency > 0.0) {
            return Err(format!(
                "noise frequency: expected a finite value > 0, got {frequency}"
            ));
        }
        if !(1..=16).contains(&octaves) {
            return Err(format!("noise octaves: expected 1..=16, got {octaves}"));
        }
        if !(lacunarity.is_finite() && lacunarity >= 1.0) {
            return Err(format!(
                "noise lacunarity: expected a finite value >= 1, got {lacunarity}"
            ));
        }
        if !(0.0..=1.0).contains(&gain) {
            return Err(format!(
                "noise gain: expected a value in [0, 1], got {gain}"
            ));
        }
        if !offset.is_finite() {
            return Err(format!(
                "noise offset: expected a finite value, got {offset}"
            ));
        }
        // Permutation of 0..=255 (Fisher–Yates), doubled to avoid index wrapping.
        let mut rng = Pcg32::new(seed, 0x006e_6f69_7365);
        let mut p: Vec<u8> = (0..=255).collect();
        for i in (1..256).rev() {
            let j = (rng.next_u32() % (i as u32 + 1)) as usize;
            p.swap(i, j);
        }
        let perm = p.iter().chain(p.iter()).copied().collect();
        Ok(Self {
            basis,
            frequency,
            octaves,
            lacunarity,
            gain,
            offset,
            seed,
            perm,
        })
    }
    /// Per-octave shift sᵢ (irrational-ish steps so octave lattices do not align).
    fn shift(i: u32) -> Vec3 {
        i as f32 * Vec3::new(17.13, 31.71, 47.37)
    }
    /// One octave of the basis at lattice-space point `q`.
    fn basis_at(&self, q: Vec3) -> f32 {
        match self.basis {
            NoiseBasis::Perlin => self.perlin(q),
            NoiseBasis::Worley => self.worley(q),
        }
    }
    /// Σ gainⁱ·basis over the octaves, without offset or clamp.
    fn fbm(&self, p: Vec3) -> f32 {
        let (mut f, mut a, mut sum) = (self.frequency, 1.0, 0.0);
        for i in 0..self.octaves {
            sum += a * self.basis_at(p * f + Self::shift(i));
            f *= self.lacunarity;
            a *= self.gain;
        }
        sum
    }
    /// Density at medium-space `p`.
    #[must_use]
    pub fn density(&self, p: Vec3) -> f32 {
        (self.offset + self.fbm(p)).max(0.0)
    }
    /// Conservative maximum over a medium-space box (module docs).
    #[must_use]
    pub fn max_over(&self, b: Bounds3) -> f32 {
        let (lo, hi) = self.basis.range();
        let l = self.basis.lipschitz();
        let h = b.diagonal() / SAMPLES_PER_AXIS as f32;
        let r = 0.5 * h.length();
        let (mut f, mut a, mut margin, mut cap) = (self.frequency, 1.0_f32, 0.0_f32, self.offset);
        for _ in 0..self.octaves {
            margin += a * (hi - lo).min(l * f * r);
            cap += a * hi;
            f *= self.lacunarity;
            a *= self.gain;
        }
        let mut m = f32::NEG_INFINITY;
        let n = SAMPLES_PER_AXIS;
        for z in 0..n {
            for y in 0..n {
                for x in 0..n {
                    let c = Vec3::new(x as f32 + 0.5, y as f32 + 0.5, z as f32 + 0.5);
                    m = m.max(self.offset + self.fbm(b.min + h * c));
                }
            }
        }
        // Relative pad for the rounding of the sums themselves.
        ((m + margin).min(cap) * (1.0 + 1e-5) + 1e-6).max(0.0)
    }
    /// The seed it was built with.
    #[must_use]
    pub fn seed(&self) -> u64 {
        self.seed
    }
    /// Perlin improved noise (Perlin 2002, "Improving Noise").
    fn perlin(&self, q: Vec3) -> f32 {
        let c = floor3(q);
        let d = q - c;
        let (xi, yi, zi) = (
            (c.x as i64 & 255) as usize,
            (c.y as i64 & 255) as usize,
            (c.z as i64 & 255) as usize,
        );
        let fade = |t: f32| t * t * t * (t * (t * 6.0 - 15.0) + 10.0);
        let (u, v, w) = (fade(d.x), fade(d.y), fade(d.z));
        let p = &self.perm;
        let hash = |x: usize, y: usize, z: usize| p[p[p[x] as usize + y] as usize + z];
        // Gradient = one of the 12 cube edge directions, picked by the low 4 bits.
        let grad = |h: u8, x: f32, y: f32, z: f32| {
            let h = h & 15;
            let a = if h < 8 { x } else { y };
            let b = if h < 4 {
                y
            } else if h == 12 || h == 14 {
                x
            } else {
                z
            };
            (if h & 1 == 0 { a } else { -a }) + (if h & 2 == 0 { b } else { -b })
        };
        let lerp = |t: f32, a: f32, b: f32| a + t * (b - a);
        let g = |dx: usize, dy: usize, dz: usize| {
            grad(
                hash(xi + dx, yi + dy, zi + dz),
                d.x - dx as f32,
                d.y - dy as f32,
                d.z - dz as f32,
            )
        };
        lerp(
            w,
            lerp(
                v,
                lerp(u, g(0, 0, 0), g(1, 0, 0)),
                lerp(u, g(0, 1, 0), g(1, 1, 0)),
            ),
            lerp(
                v,
                lerp(u, g(0, 0, 1), g(1, 0, 1)),
                lerp(u, g(0, 1, 1), g(1, 1, 1)),
            ),
        )
    }
    /// Worley 1 − F1 with one feature point per cell, clamped at 0. The 27-cell search is
    /// exact for the clamped value: a feature outside it is at distance ≥ 1.
    fn worley(&self, q: Vec3) -> f32 {
        let c = floor3(q);
        let mut f1 = f32::INFINITY;
        for dz in -1..=1 {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let cell = c + Vec3::new(dx as f32, dy as f32, dz as f32);
                    let feature = cell + self.cell_point(cell);
                    f1 = f1.min(feature.distance(q));
                }
            }
        }
        (1.0 - f1).max(0.0)
    }
    /// A point in [0,1)³ hashed from integer cell coordinates and the seed.
    fn cell_point(&self, cell: Vec3) -> Vec3 {
        let key = (cell.x as i64 as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
            ^ (cell.y as i64 as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F)
            ^ (cell.z as i64 as u64).wrapping_mul(0x1656_67B1_9E37_79F9);
        // SplitMix64 finaliser (Steele et al. 2014): cheap, well-mixed 64 bits per cell.
        let mut h = key ^ self.seed.wrapping_mul(0xBF58_476D_1CE4_E5B9);
        h = (h ^ (h >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        h = (h ^ (h >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        h ^= h >> 31;
        let unit = |bits: u64| (bits & 0x1F_FFFF) as f32 / (1u32 << 21) as f32;
        Vec3::new(unit(h), unit(h >> 21), unit(h >> 42))
    }
}
