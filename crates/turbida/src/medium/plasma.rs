//! Plasma fractal: 3D diamond–square (midpoint displacement; Fournier, Fussell & Carpenter
//! 1982) on a (2ⁿ+1)³ lattice covering the unit cube [0,1]³ of medium space, normalised to
//! [0, 1] and reconstructed like a voxel grid (trilinear, clamped).
//!
//! Parameters: `levels` n in 1..=7 (lattice 3³ … 129³), `roughness` in (0, 1] (displacement
//! amplitude ratio between levels; ½ is the classic fractal, closer to 1 is rougher), `seed`.
//! Each level fills, in order, the edge midpoints (mean of 2 ends), face centres (mean of the
//! 4 edge midpoints around them) and cube centres (mean of the 6 face centres), each plus a
//! uniform displacement of the level's amplitude: the 3D analogue of the square and diamond
//! steps. Majorant: exact (the max of the lattice voxels reaching a box, as for grids).

use super::grid::{Filter, VoxelGrid};
use crate::math::Bounds3;
use crate::sampling::Pcg32;
use glam::Vec3;

/// A plasma-fractal density on the unit cube.
#[derive(Clone, Debug, PartialEq)]
pub struct Plasma {
    lattice: VoxelGrid,
}

impl Plasma {
    /// Generates the lattice (see module docs for the parameters).
    pub fn new(levels: u32, roughness: f32, seed: u64) -> Result<Self, String> {
        if !(1..=7).contains(&levels) {
            return Err(format!("plasma levels: expected 1..=7, got {levels}"));
        }
        if !(roughness > 0.0 && roughness <= 1.0) {
            return Err(format!(
                "plasma roughness: expected a value in (0, 1], got {roughness}"
            ));
        }
        let n = (1usize << levels) + 1;
        let idx = |x: usize, y: usize, z: usize| (z * n + y) * n + x;
        let mut v = vec![0.0_f32; n * n * n];
        let mut rng = Pcg32::new(seed, 0x706c_6173_6d61);
        for z in [0, n - 1] {
            for y in [0, n - 1] {
                for x in [0, n - 1] {
                    v[idx(x, y, z)] = rng.uniform();
                }
            }
        }
        let (mut step, mut amp) = (n - 1, 1.0_f32);
        while step > 1 {
            let half = step / 2;
            // Pass k fills the points whose coordinates are odd multiples of `half` on exactly
            // k axes; their axis neighbours at ±half have k − 1 odd axes, filled before.
            for k in 1..=3 {
                for z in (0..n).step_by(half) {
                    for y in (0..n).step_by(half) {
                        for x in (0..n).step_by(half) {
                            let c = [x, y, z];
                            let odd = c.map(|i| (i / half) % 2 == 1);
                            if odd.iter().filter(|&&o| o).count() != k {
                                continue;
                            }
                            let (mut sum, mut cnt) = (0.0, 0.0);
                            for a in (0..3).filter(|&a| odd[a]) {
                                for s in [c[a] - half, c[a] + half] {
                                    let mut q = c;
                                    q[a] = s;
                                    sum += v[idx(q[0], q[1], q[2])];
                                    cnt += 1.0;
                                }
                            }
                            v[idx(x, y, z)] = sum / cnt + amp * (rng.uniform() - 0.5);
                        }
                    }
                }
            }
            step = half;
            amp *= roughness;
        }
        let (lo, hi) = v
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        let span = (hi - lo).max(f32::MIN_POSITIVE);
        for x in &mut v {
            *x = (*x - lo) / span;
        }
        Ok(Self {
            lattice: VoxelGrid::new("plasma lattice", [n; 3], v)?,
        })
    }
    /// Density at medium-space `p` (the lattice covers \[0,1\]³, clamped outside).
    #[must_use]
    pub fn density(&self, p: Vec3) -> f32 {
        self.lattice.lookup(p, Filter::Trilinear)
    }
    /// Exact maximum of the reconstruction over a box.
    #[must_use]
    pub fn max_over(&self, b: Bounds3) -> f32 {
        self.lattice.max_over(b)
    }
    /// The generated lattice.
    #[must_use]
    pub fn lattice(&self) -> &VoxelGrid {
        &self.lattice
    }
}
