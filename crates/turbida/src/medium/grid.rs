//! Dense voxel grids over the unit cube [0,1]³, looked up with clamp wrapping.
//!
//! **Sample positions** follow Mitsuba 3 (`gridvolume`, Dr.Jit textures) and pbrt-v4
//! (`SampledGrid`): voxel `i` holds the value at the cell centre `(i + ½)/res`, so a lookup at
//! `u ∈ [0,1]` interpolates the voxels around `u·res − ½`; indices outside `[0, res)` are
//! clamped (Mitsuba's default `wrap_mode = clamp`). Layout is x fastest:
//! `data[(z·res_y + y)·res_x + x]`, as in Mitsuba's `.vol` files.

use crate::math::{Bounds3, floor, floor3};
use crate::spectrum::{RgbKind, SampledSpectrum, SampledWavelengths, Spectrum};
use glam::Vec3;

/// How a grid is reconstructed between voxel centres.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Filter {
    /// Trilinear interpolation of the 8 surrounding voxels (Mitsuba's default).
    #[default]
    Trilinear,
    /// The voxel containing the point.
    Nearest,
}

/// The 8 voxel indices and trilinear weights for a lookup at `u`, or the nearest voxel with
/// weight 1 (the other 7 weights 0).
fn stencil(res: [usize; 3], u: Vec3, filter: Filter) -> ([usize; 8], [f32; 8]) {
    let r = Vec3::new(res[0] as f32, res[1] as f32, res[2] as f32);
    let clampi = |i: i64, n: usize| i.clamp(0, n as i64 - 1) as usize;
    let lin = |x: usize, y: usize, z: usize| (z * res[1] + y) * res[0] + x;
    match filter {
        Filter::Nearest => {
            let q = u * r;
            let (x, y, z) = (
                clampi(floor(q.x) as i64, res[0]),
                clampi(floor(q.y) as i64, res[1]),
                clampi(floor(q.z) as i64, res[2]),
            );
            let i = lin(x, y, z);
            ([i; 8], [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
        }
        Filter::Trilinear => {
            // Mitsuba 3: interpolate around u·res − ½ (values at voxel centres).
            let q = u * r - 0.5;
            let q0 = floor3(q);
            let f = q - q0;
            // NaN/∞ coordinates saturate in the cast and are clamped to the grid.
            let i0 = [q0.x as i64, q0.y as i64, q0.z as i64];
            let xs = [clampi(i0[0], res[0]), clampi(i0[0] + 1, res[0])];
            let ys = [clampi(i0[1], res[1]), clampi(i0[1] + 1, res[1])];
            let zs = [clampi(i0[2], res[2]), clampi(i0[2] + 1, res[2])];
            let wx = [1.0 - f.x, f.x];
            let wy = [1.0 - f.y, f.y];
            let wz = [1.0 - f.z, f.z];
            let mut idx = [0; 8];
            let mut w = [0.0; 8];
            for k in 0..8 {
                let (a, b, c) = (k & 1, (k >> 1) & 1, k >> 2);
                idx[k] = lin(xs[a], ys[b], zs[c]);
                w[k] = wx[a] * wy[b] * wz[c];
            }
            if !f.is_finite() {
                w = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
            }
            (idx, w)
        }
    }
}

/// Checks grid dimensions against the number of values; `what` names the grid.
fn check_dims(what: &str, res: [usize; 3], channels: usize, len: usize) -> Result<usize, String> {
    if res.contains(&0) {
        return Err(format!(
            "{what}: every grid dimension must be >= 1, got {res:?}"
        ));
    }
    let n = res
        .iter()
        .try_fold(channels, |a, &b| a.checked_mul(b))
        .ok_or_else(|| format!("{what}: grid dimensions {res:?} overflow"))?;
    if n != len {
        return Err(format!(
            "{what}: a {}x{}x{} grid with {channels} channel(s) needs {n} values, got {len}",
            res[0], res[1], res[2]
        ));
    }
    Ok(n / channels)
}

/// A scalar grid (density, temperature, grey albedo) of finite, non-negative values.
#[derive(Clone, Debug, PartialEq)]
pub struct VoxelGrid {
    res: [usize; 3],
    data: Vec<f32>,
}

impl VoxelGrid {
    /// From `res_x·res_y·res_z` values, x fastest; `what` names the grid in errors.
    pub fn new(what: &str, res: [usize; 3], data: Vec<f32>) -> Result<Self, String> {
        check_dims(what, res, 1, data.len())?;
        if let Some((i, v)) = data
            .iter()
            .enumerate()
            .find(|(_, v)| !(v.is_finite() && **v >= 0.0))
        {
            return Err(format!(
                "{what}: voxel {i} is {v}; expected a finite value >= 0"
            ));
        }
        Ok(Self { res, data })
    }
    /// From a function of the voxel centre `(i + ½)/res` (for analytic test densities).
    pub fn from_fn(what: &str, res: [usize; 3], f: impl Fn(Vec3) -> f32) -> Result<Self, String> {
        let n = res.iter().product::<usize>();
        let data = (0..n)
            .map(|i| {
                let (x, y, z) = (i % res[0], (i / res[0]) % res[1], i / (res[0] * res[1]));
                let c = Vec3::new(x as f32 + 0.5, y as f32 + 0.5, z as f32 + 0.5);
                f(c / Vec3::new(res[0] as f32, res[1] as f32, res[2] as f32))
            })
            .collect();
        Self::new(what, res, data)
    }
    /// Resolution (x, y, z).
    #[must_use]
    pub fn res(&self) -> [usize; 3] {
        self.res
    }
    /// The values, x fastest.
    #[must_use]
    pub fn data(&self) -> &[f32] {
        &self.data
    }
    /// Value of voxel (x, y, z), indices clamped to the grid.
    #[must_use]
    pub fn voxel(&self, x: usize, y: usize, z: usize) -> f32 {
        let (x, y, z) = (
            x.min(self.res[0] - 1),
            y.min(self.res[1] - 1),
            z.min(self.res[2] - 1),
        );
        self.data[(z * self.res[1] + y) * self.res[0] + x]
    }
    /// Reconstructed value at unit-cube point `u`.
    #[must_use]
    pub fn lookup(&self, u: Vec3, filter: Filter) -> f32 {
        let (idx, w) = stencil(self.res, u, filter);
        idx.iter().zip(w).map(|(&i, w)| w * self.data[i]).sum()
    }
    /// Largest value in the grid.
    #[must_use]
    pub fn max_value(&self) -> f32 {
        self.data.iter().copied().fold(0.0, f32::max)
    }
    /// Largest value any lookup ([`Filter::Trilinear`] or [`Filter::Nearest`]) can return
    /// inside the unit-cube box `b`: the max over voxels `floor(lo·res − ½) ..= floor(hi·res −
    /// ½) + 1` (clamped), every voxel whose value can reach `b`. Trilinear weights are convex,
    /// so no interpolated value exceeds it.
    #[must_use]
    pub fn max_over(&self, b: Bounds3) -> f32 {
        let range = |a: usize| {
            let n = self.res[a] as f32;
            let last = self.res[a] as i64 - 1;
            let lo = ((b.min[a] * n - 0.5).floor() as i64).clamp(0, last);
            let hi = ((b.max[a] * n - 0.5).floor() as i64 + 1).clamp(0, last);
            (lo as usize)..=(hi as usize)
        };
        let mut m = 0.0_f32;
        for z in range(2) {
            for y in range(1) {
                for x in range(0) {
                    m = m.max(self.voxel(x, y, z));
                }
            }
        }
        m
    }
    /// Heap bytes held.
    #[must_use]
    pub fn heap_bytes(&self) -> usize {
        self.data.capacity() * std::mem::size_of::<f32>()
    }
}

/// A grid of RGB values, each upsampled once, at construction, to a scaled sigmoid spectrum
/// `scale·S(λ)` (Jakob & Hanika 2019) of the given [`RgbKind`].
///
/// **Reconstruction follows Mitsuba 3's spectral `gridvolume`**: a lookup interpolates the
/// voxels' *scales* and their *unit spectra* `S_i(λ)` separately and returns the product,
/// `(Σ wᵢ·scaleᵢ)·(Σ wᵢ·Sᵢ(λ))` — not the interpolated spectra `Σ wᵢ·scaleᵢ·Sᵢ(λ)` of pbrt-v4's
/// `RGBGridMedium`, nor the upsampled interpolated RGB. Measured with Mitsuba 3.9.1
/// `scalar_spectral` on `albedo.vol` (see the unit tests). Stores 4 f32 per voxel (scale + 3
/// sigmoid coefficients), plus per-voxel grids of the scale and of `max_λ Sᵢ(λ)`, whose
/// region maxima multiply to a majorant.
#[derive(Clone, Debug, PartialEq)]
pub struct RgbGrid {
    res: [usize; 3],
    kind: RgbKind,
    /// `[scale, c0, c1, c2]` per voxel; `c0 = NaN` marks a constant spectrum of value `scale`
    /// (used if the upsampler returns `Spectrum::Constant`).
    coeffs: Vec<[f32; 4]>,
    /// Each voxel's scale.
    scale: VoxelGrid,
    /// Upper bound over λ of each voxel's unit spectrum `Sᵢ(λ)` (1 for constant voxels).
    unit_max: VoxelGrid,
}

impl RgbGrid {
    /// From interleaved RGB triples (`3·res_x·res_y·res_z` values), x fastest.
    pub fn from_rgb(
        what: &str,
        res: [usize; 3],
        rgb: &[f32],
        kind: RgbKind,
    ) -> Result<Self, String> {
        let n = check_dims(what, res, 3, rgb.len())?;
        if let Some((i, v)) = rgb
            .iter()
            .enumerate()
            .find(|(_, v)| !(v.is_finite() && **v >= 0.0))
        {
            return Err(format!(
                "{what}: voxel {} channel {} is {v}; expected a finite value >= 0",
                i / 3,
                i % 3
            ));
        }
        let mut coeffs = Vec::with_capacity(n);
        let mut scales = Vec::with_capacity(n);
        let mut unit_max = Vec::with_capacity(n);
        for c in rgb.chunks_exact(3) {
            let s = Spectrum::from_rgb([c[0], c[1], c[2]], kind);
            match s {
                Spectrum::Rgb {
                    scale, coeffs: k, ..
                } => {
                    coeffs.push([scale, k[0], k[1], k[2]]);
                    scales.push(scale);
                    let unit = Spectrum::Rgb {
                        scale: 1.0,
                        coeffs: k,
                        illuminant: kind == RgbKind::Illuminant,
                    };
                    unit_max.push(unit.max_value());
                }
                other => {
                    let v = other.max_value();
                    coeffs.push([v, f32::NAN, 0.0, 0.0]);
                    scales.push(v);
                    unit_max.push(1.0);
                }
            }
        }
        Ok(Self {
            res,
            kind,
            coeffs,
            scale: VoxelGrid::new(what, res, scales)?,
            unit_max: VoxelGrid::new(what, res, unit_max)?,
        })
    }
    /// Resolution (x, y, z).
    #[must_use]
    pub fn res(&self) -> [usize; 3] {
        self.res
    }
    /// Upper bound of any lookup inside the unit-cube box `b` (every wavelength, either
    /// filter): (max scale over the voxels reaching `b`)·(max unit spectrum over them), which
    /// bounds `(Σ wᵢ·scaleᵢ)·(Σ wᵢ·Sᵢ(λ))` because both factors are convex combinations.
    #[must_use]
    pub fn max_over(&self, b: Bounds3) -> f32 {
        self.scale.max_over(b) * self.unit_max.max_over(b)
    }
    /// Upper bound of any lookup anywhere.
    #[must_use]
    pub fn max_value(&self) -> f32 {
        self.scale.max_value() * self.unit_max.max_value()
    }
    /// The unit spectrum `Sᵢ(λ)` of voxel `i` at the path's wavelengths, and its scale.
    fn voxel_unit(&self, i: usize, wl: &SampledWavelengths) -> (f32, SampledSpectrum) {
        let [scale, c0, c1, c2] = self.coeffs[i];
        if c0.is_nan() {
            return (scale, SampledSpectrum::splat(1.0));
        }
        let s = Spectrum::Rgb {
            scale: 1.0,
            coeffs: [c0, c1, c2],
            illuminant: self.kind == RgbKind::Illuminant,
        };
        (scale, s.sample(wl))
    }
    /// Reconstructed spectrum at unit-cube point `u` (Mitsuba's spectral `gridvolume`:
    /// interpolated scale times interpolated unit spectrum).
    #[must_use]
    pub fn lookup(&self, u: Vec3, wl: &SampledWavelengths, filter: Filter) -> SampledSpectrum {
        let (idx, w) = stencil(self.res, u, filter);
        let mut unit = SampledSpectrum::ZERO;
        let mut scale = 0.0;
        for (&i, w) in idx.iter().zip(w) {
            if w != 0.0 {
                let (s, u) = self.voxel_unit(i, wl);
                scale += w * s;
                unit += w * u;
            }
        }
        scale * unit
    }
    /// Heap bytes held.
    #[must_use]
    pub fn heap_bytes(&self) -> usize {
        self.coeffs.capacity() * std::mem::size_of::<[f32; 4]>()
            + self.scale.heap_bytes()
            + self.unit_max.heap_bytes()
    }
}
