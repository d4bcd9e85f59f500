//! The fitter of the Jakob & Hanika 2019 coefficient table (paper §4; dev-time only: run by
//! `cargo run -p turbida --example gen_rgb2spec --profile test`, which writes
//! `data/rgb2spec_srgb.bin`).
//!
//! For each target colour, Gauss–Newton minimises the CIELAB distance (CIE 1976 ΔE) between
//! the target and the sigmoid-polynomial reflectance seen under D65, over the coefficients of
//! the polynomial in normalised wavelength t = (λ − 360)/470 ∈ [0, 1] (better conditioned
//! than nm). Cells are visited along z from a mid brightness outwards, each warm-started from
//! its neighbour, as in the paper.

use super::cie::{CIE_D65, CIE_D65_Y_INTEGRAL, CIE_X, CIE_Y, CIE_Y_INTEGRAL, CIE_Z, N_CIE};
use super::colour::{SRGB_TO_XYZ, XYZ_TO_SRGB};
use super::rgb2spec::RgbToSpectrumTable;
use rayon::prelude::*;

/// Gauss–Newton iterations per cell (the paper's implementation uses 15).
const MAX_ITERATIONS: usize = 15;
/// Stop when the CIELAB residual's norm falls below this.
const RESIDUAL_TOLERANCE: f64 = 1e-6;
/// Step halvings tried before a Gauss–Newton iteration gives up.
const MAX_HALVINGS: usize = 12;
/// Coefficients are kept below this in magnitude (normalised λ), as in the paper's code, so
/// that saturated colours do not run off to infinity.
const MAX_COEFF: f64 = 1000.0;

/// Precomputed integration weights: linear sRGB of the reflectance at each 1 nm sample, under
/// D65 normalised to Y = 1, so that a reflectance of 1 gives RGB ≈ (1, 1, 1).
pub struct FitContext {
    /// Normalised wavelength t ∈ [0, 1] of each sample.
    t: Vec<f64>,
    /// Per-sample weight of the reflectance in each linear sRGB channel.
    rgb_weight: Vec<[f64; 3]>,
    /// XYZ of the white (reflectance 1) under the illuminant.
    white: [f64; 3],
}

/// The CIELAB nonlinearity f(t) and its derivative (CIE 15:2004 eq. 8.x).
fn lab_f(t: f64) -> (f64, f64) {
    const DELTA: f64 = 6.0 / 29.0;
    if t > DELTA * DELTA * DELTA {
        let c = t.cbrt();
        (c, 1.0 / (3.0 * c * c))
    } else {
        (
            t / (3.0 * DELTA * DELTA) + 4.0 / 29.0,
            1.0 / (3.0 * DELTA * DELTA),
        )
    }
}

fn mat_vec(m: &[[f32; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|r| (0..3).map(|c| f64::from(m[r][c]) * v[c]).sum())
}

/// Solve the 3×3 system `a x = b` by Gaussian elimination with partial pivoting.
#[allow(clippy::needless_range_loop)] // Index arithmetic mirrors the textbook algorithm.
fn solve3(mut a: [[f64; 3]; 3], mut b: [f64; 3]) -> Option<[f64; 3]> {
    for col in 0..3 {
        let p = (col..3).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[p][col].abs() < 1e-15 {
            return None;
        }
        a.swap(col, p);
        b.swap(col, p);
        for r in col + 1..3 {
            let f = a[r][col] / a[col][col];
            for c in col..3 {
                a[r][c] -= f * a[col][c];
            }
            b[r] -= f * b[col];
        }
    }
    let mut x = [0.0; 3];
    for r in (0..3).rev() {
        let s: f64 = (r + 1..3).map(|c| a[r][c] * x[c]).sum();
        x[r] = (b[r] - s) / a[r][r];
    }
    Some(x)
}

impl FitContext {
    /// Weights for linear sRGB under D65, from the 1 nm CIE tables.
    #[must_use]
    pub fn srgb() -> Self {
        let d65_norm = f64::from(CIE_Y_INTEGRAL) / f64::from(CIE_D65_Y_INTEGRAL);
        let mut t = Vec::with_capacity(N_CIE);
        let mut rgb_weight = Vec::with_capacity(N_CIE);
        let mut white = [0.0; 3];
        for i in 0..N_CIE {
            let illum = f64::from(CIE_D65[i]) * d65_norm / f64::from(CIE_Y_INTEGRAL);
            let xyz = [CIE_X[i], CIE_Y[i], CIE_Z[i]].map(|v| f64::from(v) * illum);
            for c in 0..3 {
                white[c] += xyz[c];
            }
            t.push(i as f64 / (N_CIE - 1) as f64);
            rgb_weight.push(mat_vec(&XYZ_TO_SRGB, xyz));
        }
        Self {
            t,
            rgb_weight,
            white,
        }
    }

    /// CIELAB of linear sRGB `rgb`, relative to the white of this context.
    #[must_use]
    pub fn lab(&self, rgb: [f64; 3]) -> [f64; 3] {
        self.lab_jacobian(rgb).0
    }

    /// CIELAB of linear sRGB `rgb` and its 3×3 Jacobian d Lab / d rgb.
    fn lab_jacobian(&self, rgb: [f64; 3]) -> ([f64; 3], [[f64; 3]; 3]) {
        let xyz = mat_vec(&SRGB_TO_XYZ, rgb);
        let [(fx, dfx), (fy, dfy), (fz, dfz)] = [0, 1, 2].map(|c| lab_f(xyz[c] / self.white[c]));
        let lab = [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)];
        let (gx, gy, gz) = (
            dfx / self.white[0],
            dfy / self.white[1],
            dfz / self.white[2],
        );
        // d Lab / d XYZ, then chain through the constant d XYZ / d rgb.
        let d_lab_xyz = [
            [0.0, 116.0 * gy, 0.0],
            [500.0 * gx, -500.0 * gy, 0.0],
            [0.0, 200.0 * gy, -200.0 * gz],
        ];
        let mut j = [[0.0; 3]; 3];
        for (r, row) in j.iter_mut().enumerate() {
            for (c, v) in row.iter_mut().enumerate() {
                *v = (0..3)
                    .map(|k| d_lab_xyz[r][k] * f64::from(SRGB_TO_XYZ[k][c]))
                    .sum();
            }
        }
        (lab, j)
    }

    /// Linear sRGB of the reflectance `sigmoid(c0 t² + c1 t + c2)` and its Jacobian
    /// d rgb / d c (analytic: S'(x) = ½ (1 + x²)^(−3/2)).
    fn rgb(&self, c: [f64; 3]) -> ([f64; 3], [[f64; 3]; 3]) {
        let mut rgb = [0.0; 3];
        let mut j = [[0.0; 3]; 3];
        for (&t, w) in self.t.iter().zip(&self.rgb_weight) {
            let x = (c[0] * t + c[1]) * t + c[2];
            let q = 1.0 / (1.0 + x * x).sqrt();
            let s = 0.5 + 0.5 * x * q;
            let ds = 0.5 * q * q * q;
            let dx = [t * t, t, 1.0];
            for r in 0..3 {
                rgb[r] += w[r] * s;
                for k in 0..3 {
                    j[r][k] += w[r] * ds * dx[k];
                }
            }
        }
        (rgb, j)
    }

    /// CIELAB residual target − fit and its Jacobian d fit / d c.
    fn residual(&self, c: [f64; 3], target_lab: [f64; 3]) -> ([f64; 3], [[f64; 3]; 3]) {
        let (rgb, j_rgb) = self.rgb(c);
        let (lab, j_lab) = self.lab_jacobian(rgb);
        let mut j = [[0.0; 3]; 3];
        for (r, row) in j.iter_mut().enumerate() {
            for (k, v) in row.iter_mut().enumerate() {
                *v = (0..3).map(|m| j_lab[r][m] * j_rgb[m][k]).sum();
            }
        }
        ([0, 1, 2].map(|i| target_lab[i] - lab[i]), j)
    }

    /// Gauss–Newton fit of normalised-λ coefficients to linear sRGB `rgb`, from `c`.
    ///
    /// Unlike the paper's code, a step is only taken if it lowers the residual (halving it
    /// up to `MAX_HALVINGS` times): near black the undamped iteration overshoots into the
    /// mirrored solution (sigmoid → 1 instead of 0), and warm starts then propagate it.
    #[must_use]
    pub fn fit(&self, rgb: [f64; 3], mut c: [f64; 3]) -> [f64; 3] {
        let target_lab = self.lab(rgb);
        let norm = |r: [f64; 3]| r.iter().map(|v| v * v).sum::<f64>().sqrt();
        let (mut r, mut j) = self.residual(c, target_lab);
        for _ in 0..MAX_ITERATIONS {
            if norm(r) < RESIDUAL_TOLERANCE {
                break;
            }
            let Some(step) = solve3(j, r) else { break };
            let mut alpha = 1.0;
            let mut accepted = false;
            for _ in 0..=MAX_HALVINGS {
                let mut trial = [0, 1, 2].map(|k| c[k] + alpha * step[k]);
                let m = trial.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
                if m > MAX_COEFF {
                    trial = trial.map(|v| v * MAX_COEFF / m);
                }
                let (r_trial, j_trial) = self.residual(trial, target_lab);
                if norm(r_trial) < norm(r) {
                    (c, r, j) = (trial, r_trial, j_trial);
                    accepted = true;
                    break;
                }
                alpha *= 0.5;
            }
            if !accepted {
                break;
            }
        }
        c
    }

    /// The CIELAB ΔE (CIE 1976) between `rgb` and the reflectance of normalised-λ
    /// coefficients `c`.
    #[must_use]
    pub fn delta_e(&self, rgb: [f64; 3], c: [f64; 3]) -> f64 {
        let target_lab = self.lab(rgb);
        let (r, _) = self.residual(c, target_lab);
        r.iter().map(|v| v * v).sum::<f64>().sqrt()
    }
}

/// The nonlinear brightness node k of a res-node axis (paper §4): smoothstep applied twice,
/// which crowds nodes near black and white where the coefficients change fastest.
#[must_use]
pub fn z_node(k: usize, res: usize) -> f64 {
    let smoothstep = |x: f64| x * x * (3.0 - 2.0 * x);
    smoothstep(smoothstep(k as f64 / (res - 1) as f64))
}

/// Normalised-λ coefficients (t = (λ − 360)/470) → coefficients in λ nm.
#[must_use]
pub fn to_nm_coefficients(c: [f64; 3]) -> [f32; 3] {
    let (c0, c1) = (360.0, 1.0 / 470.0);
    let [a, b, cc] = c;
    [
        (a * c1 * c1) as f32,
        (b * c1 - 2.0 * a * c0 * c1 * c1) as f32,
        (cc - b * c0 * c1 + a * (c0 * c1) * (c0 * c1)) as f32,
    ]
}

/// The linear sRGB colour of table cell (l, k, j, i).
#[must_use]
pub fn cell_rgb(l: usize, k: usize, j: usize, i: usize, res: usize) -> [f64; 3] {
    let z = z_node(k, res);
    let x = i as f64 / (res - 1) as f64;
    let y = j as f64 / (res - 1) as f64;
    let mut rgb = [0.0; 3];
    rgb[l] = z;
    rgb[(l + 1) % 3] = x * z;
    rgb[(l + 2) % 3] = y * z;
    rgb
}

/// Fit one column (l, j, i) of the table along z: from node res/5 up to white, then back
/// down to black, each fit warm-started from the previous node (paper §4). Returns the nm
/// coefficients indexed by k.
#[must_use]
#[allow(clippy::needless_range_loop)] // k is the table's z index.
pub fn fit_column(ctx: &FitContext, l: usize, j: usize, i: usize, res: usize) -> Vec<[f32; 3]> {
    let mut column = vec![[0.0_f32; 3]; res];
    let start = res / 5;
    let mut c = [0.0; 3];
    for k in start..res {
        c = ctx.fit(cell_rgb(l, k, j, i, res), c);
        column[k] = to_nm_coefficients(c);
    }
    c = [0.0; 3];
    for k in (0..=start).rev() {
        c = ctx.fit(cell_rgb(l, k, j, i, res), c);
        column[k] = to_nm_coefficients(c);
    }
    column
}

/// Fit the whole sRGB table at resolution `res` (≥ 2), in parallel over (l, j) rows.
#[must_use]
pub fn fit_srgb_table(res: usize) -> RgbToSpectrumTable {
    let ctx = FitContext::srgb();
    let rows: Vec<Vec<Vec<[f32; 3]>>> = (0..3 * res)
        .into_par_iter()
        .map(|lj| {
            (0..res)
                .map(|i| fit_column(&ctx, lj / res, lj % res, i, res))
                .collect()
        })
        .collect();
    let mut coeffs = vec![[0.0_f32; 3]; 3 * res * res * res];
    for (lj, row) in rows.iter().enumerate() {
        let (l, j) = (lj / res, lj % res);
        for (i, column) in row.iter().enumerate() {
            for (k, c) in column.iter().enumerate() {
                coeffs[((l * res + k) * res + j) * res + i] = *c;
            }
        }
    }
    let z_nodes = (0..res).map(|k| z_node(k, res) as f32).collect();
    RgbToSpectrumTable {
        res,
        z_nodes,
        coeffs,
    }
}
