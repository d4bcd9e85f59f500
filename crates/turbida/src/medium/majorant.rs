//! Coarse majorant grid and its 3D-DDA traversal (pbrt-v4 `MajorantGrid`,
//! `DDAMajorantIterator`; Amanatides & Woo 1987).
//!
//! Each cell stores an upper bound of the (unscaled) density over the cell; a ray yields one
//! [`MajorantSegment`] per cell it crosses, with `σ_maj` = (per-medium multiplier) · cell value.

use super::MajorantSegment;
use super::grid::VoxelGrid;
use crate::math::{Bounds3, Ray};
use crate::spectrum::SampledSpectrum;
use glam::Vec3;

/// The grid space of a DDA.
const UNIT_CUBE: Bounds3 = Bounds3 {
    min: Vec3::ZERO,
    max: Vec3::ONE,
};

/// Default majorant resolution, as pbrt-v4 (`MajorantGrid` 16³).
pub const DEFAULT_MAJORANT_RES: [usize; 3] = [16, 16, 16];

/// Whether a box is non-empty, finite-or-not, with every side > 0 (NaN sides fail).
pub(crate) fn has_positive_extent(b: &Bounds3) -> bool {
    let e = b.diagonal().min_element();
    !b.is_empty() && e.partial_cmp(&0.0) == Some(std::cmp::Ordering::Greater)
}

/// Upper bounds of a density over the cells of a regular grid on `bounds` (medium space).
#[derive(Clone, Debug, PartialEq)]
pub struct MajorantGrid {
    res: [usize; 3],
    bounds: Bounds3,
    values: Vec<f32>,
    /// Per cell, the Chebyshev distance in cells to the nearest cell with a bound > 0 (0 for
    /// such a cell, capped at 255): every cell within `empty_dist − 1` of an empty cell is
    /// empty too, so the DDA can jump that far at once (empty-space skipping with a distance
    /// field, Cohen & Sheffer 1994, "Proximity clouds"). A sparse cloud spent 2/3 of its DDA
    /// steps in empty cells.
    empty_dist: Vec<u8>,
}

impl MajorantGrid {
    /// Cell bounds from a function giving a conservative maximum over a medium-space box.
    pub fn from_cell_bound(
        res: [usize; 3],
        bounds: Bounds3,
        cell_max: impl Fn(Bounds3) -> f32,
    ) -> Result<Self, String> {
        if res.contains(&0) {
            return Err(format!(
                "majorant grid: every dimension must be >= 1, got {res:?}"
            ));
        }
        if !has_positive_extent(&bounds) {
            return Err(format!(
                "majorant grid: bounds must have positive extent, got {bounds:?}"
            ));
        }
        let r = Vec3::new(res[0] as f32, res[1] as f32, res[2] as f32);
        let mut values = Vec::with_capacity(res.iter().product());
        for z in 0..res[2] {
            for y in 0..res[1] {
                for x in 0..res[0] {
                    let c = Vec3::new(x as f32, y as f32, z as f32);
                    let lo = bounds.min + bounds.diagonal() * c / r;
                    let hi = bounds.min + bounds.diagonal() * (c + 1.0) / r;
                    values.push(cell_max(Bounds3::new(lo, hi)).max(0.0));
                }
            }
        }
        let empty_dist = chebyshev_distance_to_nonzero(res, &values);
        Ok(Self {
            res,
            bounds,
            values,
            empty_dist,
        })
    }
    /// The majorant grid of a voxel grid on the unit cube as the trilinear (or nearest)
    /// lookup of [`VoxelGrid::lookup`] reconstructs it: each cell takes the max over every
    /// voxel whose value can reach the cell, i.e. voxels `floor(lo·res − ½) ..= floor(hi·res −
    /// ½) + 1` (clamped). That covers both filters, so the bound is exact up to the ±1 voxel
    /// ring, and trilinear weights are convex, so no interpolated value exceeds it.
    pub fn from_voxels(grid: &VoxelGrid, res: [usize; 3]) -> Result<Self, String> {
        let unit = Bounds3::new(Vec3::ZERO, Vec3::ONE);
        Self::from_cell_bound(res, unit, |b| grid.max_over(b))
    }
    /// Resolution.
    #[must_use]
    pub fn res(&self) -> [usize; 3] {
        self.res
    }
    /// The medium-space box the grid covers.
    #[must_use]
    pub fn bounds(&self) -> Bounds3 {
        self.bounds
    }
    /// Bound of cell (x, y, z).
    #[must_use]
    pub fn cell(&self, x: usize, y: usize, z: usize) -> f32 {
        self.values[(z * self.res[1] + y) * self.res[0] + x]
    }
    /// Bound of the cell containing medium-space `p` (clamped to the grid).
    #[must_use]
    pub fn lookup(&self, p: Vec3) -> f32 {
        let u = (p - self.bounds.min) / self.bounds.diagonal();
        let i = |a: usize| {
            ((u[a] * self.res[a] as f32).floor() as i64).clamp(0, self.res[a] as i64 - 1)
        };
        self.cell(i(0) as usize, i(1) as usize, i(2) as usize)
    }
    /// Largest cell bound.
    #[must_use]
    pub fn global_max(&self) -> f32 {
        self.values.iter().copied().fold(0.0, f32::max)
    }
    /// Heap bytes held.
    #[must_use]
    pub fn heap_bytes(&self) -> usize {
        self.values.capacity() * std::mem::size_of::<f32>() + self.empty_dist.capacity()
    }
    /// Chebyshev distance (cells) from cell (x, y, z) to the nearest non-empty cell, capped
    /// at 255; 0 for a non-empty cell.
    #[must_use]
    pub fn empty_distance(&self, x: usize, y: usize, z: usize) -> u8 {
        self.empty_dist[(z * self.res[1] + y) * self.res[0] + x]
    }
    /// A DDA through the grid for a medium-space `ray` over `[0, t_max]`, with segment
    /// majorants `sigma_t · cell`. Empty if the ray misses the bounds. Cells whose bound is 0
    /// are skipped (no segment: σt = 0 there), unless [`DdaIter::keep_empty_cells`].
    #[must_use]
    pub fn dda(&self, ray: &Ray, t_max: f32, sigma_t: SampledSpectrum) -> DdaIter<'_> {
        let diag = self.bounds.diagonal();
        let ray_g = Ray::new((ray.o - self.bounds.min) / diag, ray.d / diag);
        DdaIter::new(self, &ray_g, t_max, sigma_t)
    }
    /// [`MajorantGrid::dda`] for a ray already in grid space, where the grid's bounds are the
    /// unit cube (t is the same in both spaces): a medium that maps render space to its grid
    /// with one matrix saves the per-flight divisions of the mapping.
    #[must_use]
    pub fn dda_grid_space(&self, ray_g: &Ray, t_max: f32, sigma_t: SampledSpectrum) -> DdaIter<'_> {
        debug_assert_eq!(self.bounds, UNIT_CUBE, "a grid-space DDA needs unit bounds");
        DdaIter::new(self, ray_g, t_max, sigma_t)
    }
}

/// 3D-DDA over a [`MajorantGrid`], optionally preceded by one segment (`head`) and followed by
/// up to two (`tail`) for the parts of the ray outside the grid (clamped grids).
#[derive(Clone, Debug)]
pub struct DdaIter<'a> {
    grid: &'a MajorantGrid,
    sigma_t: SampledSpectrum,
    t_min: f32,
    t_max: f32,
    next_crossing: [f32; 3],
    delta_t: [f32; 3],
    step: [i32; 3],
    voxel_limit: [i32; 3],
    voxel: [i32; 3],
    head: Option<MajorantSegment>,
    tail: [Option<MajorantSegment>; 2],
    /// Jump over empty cells instead of yielding zero-majorant segments.
    skip_empty: bool,
}

impl<'a> DdaIter<'a> {
    /// Set up the traversal for a ray in grid space, [0, 1]³ (pbrt-v4
    /// `DDAMajorantIterator` constructor). Three divisions, for 1/d: the slab test, the
    /// first crossings and the per-cell steps all multiply by it (the setup was 10 % of a
    /// cloud render's time with its fifteen divisions).
    fn new(grid: &'a MajorantGrid, ray: &Ray, t_max: f32, sigma_t: SampledSpectrum) -> Self {
        let mut it = Self {
            grid,
            sigma_t,
            t_min: 0.0,
            t_max: 0.0,
            next_crossing: [0.0; 3],
            delta_t: [0.0; 3],
            step: [0; 3],
            voxel_limit: [0; 3],
            voxel: [0; 3],
            head: None,
            tail: [None, None],
            skip_empty: true,
        };
        let inv_d = ray.d.recip();
        let Some((t0, t1)) = UNIT_CUBE.intersect(ray.o, inv_d, t_max) else {
            return it;
        };
        // The slab test pads t1 by a few ulps for robustness; never pass the caller's t_max.
        let t1 = t1.min(t_max);
        it.t_min = t0;
        it.t_max = t1;
        let p = ray.o + ray.d * t0;
        for a in 0..3 {
            let n = grid.res[a] as i32;
            let nf = n as f32;
            // −0 would take the negative branch and divide into −∞.
            let da = if ray.d[a] == 0.0 { 0.0 } else { ray.d[a] };
            it.voxel[a] = ((p[a] * nf) as i32).clamp(0, n - 1);
            it.delta_t[a] = inv_d[a].abs() / nf;
            if da >= 0.0 {
                let next = (it.voxel[a] + 1) as f32 / nf;
                it.next_crossing[a] = if da == 0.0 {
                    f32::INFINITY
                } else {
                    t0 + (next - p[a]) * inv_d[a]
                };
                it.step[a] = 1;
                it.voxel_limit[a] = n;
            } else {
                let next = it.voxel[a] as f32 / nf;
                it.next_crossing[a] = t0 + (next - p[a]) * inv_d[a];
                it.step[a] = -1;
                it.voxel_limit[a] = -1;
            }
        }
        it
    }
    /// Adds segments before and after the DDA (their order must tile with the DDA's).
    #[must_use]
    pub(crate) fn with_outside(
        mut self,
        head: Option<MajorantSegment>,
        tail: [Option<MajorantSegment>; 2],
    ) -> Self {
        self.head = head;
        self.tail = tail;
        self
    }
    /// Yield every cell, empty ones as zero-majorant segments, so the segments tile the box:
    /// needed when a null density is added to every segment.
    #[must_use]
    pub fn keep_empty_cells(mut self) -> Self {
        self.skip_empty = false;
        self
    }
    /// Set [`DdaIter::keep_empty_cells`] in place.
    pub(crate) fn set_keep_empty_cells(&mut self) {
        self.skip_empty = false;
    }
    /// The parametric interval the DDA itself covers (`t0 >= t1` when it is empty).
    #[must_use]
    pub(crate) fn dda_range(&self) -> (f32, f32) {
        (self.t_min, self.t_max)
    }
    /// The next cell's segment, or `None` once the DDA has left the grid.
    fn next_cell(&mut self) -> Option<MajorantSegment> {
        // Which axis is crossed first: index a table with the three pairwise comparisons.
        const CMP_TO_AXIS: [usize; 8] = [2, 1, 2, 1, 2, 2, 0, 0];
        if self.skip_empty {
            self.skip_empty_cells()?;
        }
        if self.t_min >= self.t_max {
            return None;
        }
        let n = &self.next_crossing;
        let bits = (usize::from(n[0] < n[1]) << 2)
            + (usize::from(n[0] < n[2]) << 1)
            + usize::from(n[1] < n[2]);
        let axis = CMP_TO_AXIS[bits];
        let [x, y, z] = self.voxel.map(|v| v as usize);
        let sigma_maj = self.sigma_t * self.grid.cell(x, y, z);
        // The last cell runs to the box exit t_max itself: the crossing time of the far face
        // can round a few ulps short of it, which would leave a gap (pbrt-v4 has it too).
        let leaving = self.voxel[axis] + self.step[axis] == self.voxel_limit[axis];
        let last = n[axis] >= self.t_max || leaving;
        let t_exit = if last { self.t_max } else { n[axis] };
        let seg = MajorantSegment {
            t_min: self.t_min,
            t_max: t_exit,
            sigma_maj,
        };
        self.t_min = t_exit;
        self.voxel[axis] += self.step[axis];
        self.next_crossing[axis] += self.delta_t[axis];
        Some(seg)
    }

    /// Advance past empty cells to the next non-empty one; `None` once the ray leaves the
    /// grid or reaches `t_max` in empty space.
    ///
    /// In an empty cell at distance d from the nearest non-empty cell, the cube of cells
    /// within r = d − 1 is empty, and the ray leaves that cube at the first of its far-face
    /// crossings `next_crossing[a] + r·delta_t[a]`. Every axis then advances by the number of
    /// its crossings up to there (r + 1 for the axis that leaves first). With r = 0 this is
    /// one ordinary DDA step. A crossing count off by one from rounding (a ray within ulps of
    /// a cell edge) puts the next crossing within ulps too, as the plain DDA's rounding does.
    fn skip_empty_cells(&mut self) -> Option<()> {
        loop {
            if self.t_min >= self.t_max {
                return None;
            }
            let [x, y, z] = self.voxel.map(|v| v as usize);
            let d = self.grid.empty_distance(x, y, z);
            if d == 0 {
                return Some(());
            }
            let r = f32::from(d - 1);
            let mut t_skip = f32::INFINITY;
            let mut first = 0;
            for a in 0..3 {
                if self.next_crossing[a].is_finite() {
                    let t = self.next_crossing[a] + r * self.delta_t[a];
                    if t < t_skip {
                        t_skip = t;
                        first = a;
                    }
                }
            }
            if t_skip >= self.t_max {
                return None;
            }
            for a in 0..3 {
                let nc = self.next_crossing[a];
                let k = if a == first {
                    u32::from(d)
                } else if nc.is_finite() && nc <= t_skip {
                    // floor() of a finite, non-negative ratio, then capped at d.
                    (((t_skip - nc) / self.delta_t[a]) as u32 + 1).min(u32::from(d))
                } else {
                    0
                };
                if k > 0 {
                    self.voxel[a] += self.step[a] * k as i32;
                    self.next_crossing[a] = nc + k as f32 * self.delta_t[a];
                    if !(0..self.grid.res[a] as i32).contains(&self.voxel[a]) {
                        self.t_min = self.t_max;
                        return None;
                    }
                }
            }
            self.t_min = t_skip;
        }
    }
}

/// For each cell, the Chebyshev distance in cells to the nearest cell with a value > 0,
/// capped at 255 (0 for such a cell; 255 everywhere if there is none). The L∞ distance
/// transform is separable: a min over x of |Δx|, then of max(|Δy|, ·) over y, then over z.
fn chebyshev_distance_to_nonzero(res: [usize; 3], values: &[f32]) -> Vec<u8> {
    const FAR: u32 = 255;
    let [nx, ny, nz] = res;
    let idx = |x: usize, y: usize, z: usize| (z * ny + y) * nx + x;
    let mut d: Vec<u32> = values
        .iter()
        .map(|&v| if v > 0.0 { 0 } else { FAR })
        .collect();
    // One 1D pass along an axis: d'(i) = min_j max(|i − j|, d(j)).
    let mut line = Vec::new();
    let mut pass = |len: usize,
                    at: &dyn Fn(usize, usize, usize) -> usize,
                    d: &mut Vec<u32>,
                    o1: usize,
                    o2: usize| {
        for a in 0..o1 {
            for b in 0..o2 {
                line.clear();
                line.extend((0..len).map(|i| d[at(i, a, b)]));
                for i in 0..len {
                    let best = (0..len)
                        .map(|j| (i.abs_diff(j) as u32).max(line[j]))
                        .min()
                        .unwrap_or(FAR);
                    d[at(i, a, b)] = best.min(FAR);
                }
            }
        }
    };
    pass(nx, &|i, a, b| idx(i, a, b), &mut d, ny, nz);
    pass(ny, &|i, a, b| idx(a, i, b), &mut d, nx, nz);
    pass(nz, &|i, a, b| idx(a, b, i), &mut d, nx, ny);
    d.into_iter().map(|v| v as u8).collect()
}

impl Iterator for DdaIter<'_> {
    type Item = MajorantSegment;
    fn next(&mut self) -> Option<MajorantSegment> {
        if let Some(h) = self.head.take() {
            return Some(h);
        }
        if let Some(s) = self.next_cell() {
            return Some(s);
        }
        self.tail.iter_mut().find_map(Option::take)
    }
}
