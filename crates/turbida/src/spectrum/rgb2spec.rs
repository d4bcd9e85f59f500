//! RGB → spectrum by Jakob & Hanika 2019, "A Low-Dimensional Function Space for Efficient
//! Spectral Upsampling": a reflectance is `sigmoid(c0 λ² + c1 λ + c2)`, and the coefficients
//! of every in-gamut sRGB colour come from a precomputed 3 × res³ table (fitted by our own
//! [`super::rgb2spec_fit`], committed as `data/rgb2spec_srgb.bin`).

use std::sync::OnceLock;

/// Magic bytes at the start of a table file.
const MAGIC: &[u8; 4] = b"TJH1";

/// The committed sRGB table (little-endian; layout in [`RgbToSpectrumTable::from_bytes`]).
static SRGB_TABLE_BYTES: &[u8] = include_bytes!("../../data/rgb2spec_srgb.bin");

/// The sigmoid of Jakob & Hanika 2019 eq. (3): S(x) = ½ + x / (2√(1 + x²)), a smooth map of
/// ℝ onto (0, 1) with no `exp`. Arguments beyond ±1e18 (including ±∞ from the grey fit of
/// pure black or white) are clamped so that x² cannot overflow.
#[must_use]
#[inline]
pub fn sigmoid(x: f32) -> f32 {
    let x = x.clamp(-1e18, 1e18);
    0.5 + x / (2.0 * (1.0 + x * x).sqrt())
}

/// `sigmoid(c0 λ² + c1 λ + c2)` at `lambda` nm (Horner form, the last step fused).
#[must_use]
#[inline]
pub fn sigmoid_polynomial(coeffs: [f32; 3], lambda: f32) -> f32 {
    sigmoid(fused_mul_add(
        coeffs[0] * lambda + coeffs[1],
        lambda,
        coeffs[2],
    ))
}

/// [`sigmoid_polynomial`] at four wavelengths at once, with the same bits in every lane: the
/// same f32 and f64 operations, as SSE vectors (`sqrt` and division are correctly rounded
/// either way). Four scalar square roots and divisions per spectrum were most of the
/// environment map's lookup, which blends four texel spectra per direction.
#[must_use]
#[inline]
pub fn sigmoid_polynomial4(coeffs: [f32; 3], lambda: [f32; 4]) -> [f32; 4] {
    use glam::{DVec4, Vec4};
    let l = Vec4::from_array(lambda);
    let a = Vec4::splat(coeffs[0]) * l + Vec4::splat(coeffs[1]);
    let x = (a.as_dvec4() * l.as_dvec4() + DVec4::splat(f64::from(coeffs[2]))).as_vec4();
    // `f32::clamp` keeps a NaN; so do these (NaN compares false, and `max`/`min` here
    // return their first operand then, unlike SSE's minps/maxps).
    let x = Vec4::select(x.cmplt(Vec4::splat(-1e18)), Vec4::splat(-1e18), x);
    let x = Vec4::select(x.cmpgt(Vec4::splat(1e18)), Vec4::splat(1e18), x);
    (Vec4::splat(0.5) + x / (Vec4::splat(2.0) * (Vec4::ONE + x * x).sqrt())).to_array()
}

/// `a·b + c` rounded once to f32, as `f32::mul_add`, but inline: without the `fma` target
/// feature (not in the default x86-64 target) `mul_add` is a call into a software or
/// run-time-dispatched `fmaf`, which showed as ~2 % of a Cornell-box profile. The f64
/// product of two f32 is exact and the f64 sum is rounded once more to f32; that double
/// rounding differs from a true fma only when the f64 sum lies exactly halfway between two
/// f32 (musl's `fmaf` makes the same computation and corrects that case), by one ulp.
#[must_use]
#[inline]
pub fn fused_mul_add(a: f32, b: f32, c: f32) -> f32 {
    (f64::from(a) * f64::from(b) + f64::from(c)) as f32
}

/// An upper bound of `sigmoid_polynomial(coeffs, ·)` over [`lo`, `hi`] nm (`lo` ≥ 0). The
/// sigmoid is monotone, so this is the sigmoid of the polynomial's maximum (at an end, or at
/// the vertex −c1/(2c0) when the parabola opens downwards inside the interval), found in f64
/// and raised by a bound on the f32 rounding error of the Horner evaluation, since the terms
/// of the polynomial cancel (|c0 λ²| reaches several hundred for saturated colours).
#[must_use]
pub fn sigmoid_polynomial_max(coeffs: [f32; 3], lo: f32, hi: f32) -> f32 {
    if !coeffs.iter().all(|v| v.is_finite()) {
        // Only the exact grey fits of black and white are infinite, and they are constant.
        return sigmoid_polynomial(coeffs, lo).max(sigmoid_polynomial(coeffs, hi));
    }
    let c = coeffs.map(f64::from);
    let poly = |l: f64| (c[0] * l + c[1]) * l + c[2];
    let (lo, hi) = (f64::from(lo), f64::from(hi));
    let mut x = poly(lo).max(poly(hi));
    if c[0] < 0.0 {
        let vertex = -c[1] / (2.0 * c[0]);
        if (lo..=hi).contains(&vertex) {
            x = x.max(poly(vertex));
        }
    }
    let rounding =
        8.0 * f64::from(f32::EPSILON) * (c[0].abs() * hi * hi + c[1].abs() * hi + c[2].abs());
    sigmoid((x + rounding) as f32)
}

/// A Jakob–Hanika coefficient table: for each brightest channel `l`, a res³ grid over
/// (z, y, x) holding polynomial coefficients (λ in nm) of the colour whose channel `l` is
/// `z = z_nodes[k]` and whose next two channels (cyclically) are `x·z` and `y·z`.
#[derive(Clone, Debug, PartialEq)]
pub struct RgbToSpectrumTable {
    /// Grid resolution per axis.
    pub res: usize,
    /// The nonlinear brightness nodes (paper §4: smoothstep(smoothstep(k/(res−1)))).
    pub z_nodes: Vec<f32>,
    /// `3 · res³` coefficient triples, index `((l·res + k)·res + j)·res + i`.
    pub coeffs: Vec<[f32; 3]>,
}

impl RgbToSpectrumTable {
    /// The embedded sRGB table, decoded once.
    #[must_use]
    pub fn srgb() -> &'static Self {
        static TABLE: OnceLock<RgbToSpectrumTable> = OnceLock::new();
        TABLE.get_or_init(|| {
            Self::from_bytes(SRGB_TABLE_BYTES).expect("embedded rgb2spec_srgb.bin is valid")
        })
    }

    /// Decode a table file: `b"TJH1"`, `res` as u32, `res` f32 z nodes, then `3·res³·3` f32
    /// coefficients, all little-endian.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, String> {
        if bytes.len() < 8 || &bytes[..4] != MAGIC {
            return Err("rgb2spec table: missing TJH1 header".into());
        }
        let res = u32::from_le_bytes([bytes[4], bytes[5], bytes[6], bytes[7]]) as usize;
        if !(2..=256).contains(&res) {
            return Err(format!("rgb2spec table: resolution {res} outside 2..=256"));
        }
        let n_floats = res + 3 * res * res * res * 3;
        if bytes.len() != 8 + 4 * n_floats {
            return Err(format!(
                "rgb2spec table: {} bytes, expected {} for res {res}",
                bytes.len(),
                8 + 4 * n_floats
            ));
        }
        let floats: Vec<f32> = bytes[8..]
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect();
        let z_nodes = floats[..res].to_vec();
        let coeffs = floats[res..]
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect();
        Ok(Self {
            res,
            z_nodes,
            coeffs,
        })
    }

    /// Encode as [`from_bytes`](Self::from_bytes) reads it.
    #[must_use]
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(8 + 4 * (self.res + 3 * self.coeffs.len()));
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&(self.res as u32).to_le_bytes());
        for v in self.z_nodes.iter().chain(self.coeffs.iter().flatten()) {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out
    }

    /// Sigmoid-polynomial coefficients (λ in nm) of the reflectance with linear sRGB `rgb`,
    /// each channel in [0, 1] (pbrt-v4 `RGBToSpectrumTable::operator()`): trilinear
    /// interpolation in the table of the brightest channel.
    #[must_use]
    pub fn lookup(&self, rgb: [f32; 3]) -> [f32; 3] {
        let rgb = rgb.map(|v| if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) });
        if rgb[0] == rgb[1] && rgb[1] == rgb[2] {
            // Greys are exact: a constant sigmoid S(c2) = r (paper §4 and pbrt-v4).
            let r = rgb[0];
            return [0.0, 0.0, (r - 0.5) / (r * (1.0 - r)).sqrt()];
        }
        let l = if rgb[0] > rgb[1] {
            if rgb[0] > rgb[2] { 0 } else { 2 }
        } else if rgb[1] > rgb[2] {
            1
        } else {
            2
        };
        let res = self.res;
        let z = rgb[l];
        // z > 0 here: the largest of three non-equal non-negative values.
        let scale = (res - 1) as f32 / z;
        let x = rgb[(l + 1) % 3] * scale;
        let y = rgb[(l + 2) % 3] * scale;
        let xi = (x as usize).min(res - 2);
        let yi = (y as usize).min(res - 2);
        let zi = self
            .z_nodes
            .partition_point(|&n| n <= z)
            .saturating_sub(1)
            .min(res - 2);
        let dx = x - xi as f32;
        let dy = y - yi as f32;
        let dz = (z - self.z_nodes[zi]) / (self.z_nodes[zi + 1] - self.z_nodes[zi]);
        let at = |i: usize, j: usize, k: usize| self.coeffs[((l * res + k) * res + j) * res + i];
        let lerp3 = |a: [f32; 3], b: [f32; 3], t: f32| [0, 1, 2].map(|c| a[c] + (b[c] - a[c]) * t);
        let c00 = lerp3(at(xi, yi, zi), at(xi + 1, yi, zi), dx);
        let c10 = lerp3(at(xi, yi + 1, zi), at(xi + 1, yi + 1, zi), dx);
        let c01 = lerp3(at(xi, yi, zi + 1), at(xi + 1, yi, zi + 1), dx);
        let c11 = lerp3(at(xi, yi + 1, zi + 1), at(xi + 1, yi + 1, zi + 1), dx);
        lerp3(lerp3(c00, c10, dy), lerp3(c01, c11, dy), dz)
    }
}
