//! Colorimetry: the CIE 1931 observer, the D65 illuminant, XYZ ↔ linear sRGB and the sRGB
//! transfer curves.

use super::cie::{
    CIE_D65, CIE_D65_Y_INTEGRAL, CIE_LAMBDA_MAX, CIE_LAMBDA_MIN, CIE_X, CIE_Y, CIE_Y_INTEGRAL,
    CIE_Z, N_CIE,
};
use super::{N_SPECTRUM_SAMPLES, SampledSpectrum, SampledWavelengths};
use glam::{Mat3, Vec3};

/// Where `lambda` falls in the 1 nm tables starting at 360 nm: the lower node and the weight
/// of the upper one; `None` outside [360, 830] nm.
#[inline]
fn table_position(lambda: f32) -> Option<(usize, f32)> {
    // `!(a..=b).contains` also rejects NaN.
    if !(CIE_LAMBDA_MIN..=CIE_LAMBDA_MAX).contains(&lambda) {
        return None;
    }
    let x = lambda - CIE_LAMBDA_MIN;
    let i = (x as usize).min(N_CIE - 2);
    Some((i, x - i as f32))
}

/// Linear interpolation in a 1 nm table starting at 360 nm; zero outside [360, 830] nm.
#[inline]
fn lerp_table(table: &[f32; N_CIE], lambda: f32) -> f32 {
    table_position(lambda).map_or(0.0, |(i, t)| table[i] * (1.0 - t) + table[i + 1] * t)
}

/// The CIE 1931 2° colour matching functions (x̄, ȳ, z̄) at `lambda` nm (zero outside
/// 360–830 nm).
#[must_use]
#[inline]
pub fn cie_xyz_bar(lambda: f32) -> Vec3 {
    // One range test, one index and two 12-byte loads for the three curves (the same
    // arithmetic per component as three `lerp_table`s, so the same bits).
    let Some((i, t)) = table_position(lambda) else {
        return Vec3::ZERO;
    };
    let (a, b) = (CIE_XYZ[i], CIE_XYZ[i + 1]);
    Vec3::new(
        a[0] * (1.0 - t) + b[0] * t,
        a[1] * (1.0 - t) + b[1] * t,
        a[2] * (1.0 - t) + b[2] * t,
    )
}

/// (x̄, ȳ, z̄) per nm, interleaved from the three CIE tables.
static CIE_XYZ: [[f32; 3]; N_CIE] = {
    let mut t = [[0.0; 3]; N_CIE];
    let mut i = 0;
    while i < N_CIE {
        t[i] = [CIE_X[i], CIE_Y[i], CIE_Z[i]];
        i += 1;
    }
    t
};

/// Scale that gives D65 luminance 1: ∫ȳ / ∫D65·ȳ.
const D65_NORM: f32 = CIE_Y_INTEGRAL / CIE_D65_Y_INTEGRAL;

/// The CIE D65 illuminant normalised so that ∫ D65·ȳ dλ / ∫ ȳ dλ = 1 (pbrt-v4's
/// `stdillum-D65` with `normalize`), so that an RGB emitter (1, 1, 1) has luminance 1.
#[must_use]
#[inline]
pub fn d65_normalised(lambda: f32) -> f32 {
    lerp_table(&CIE_D65, lambda) * D65_NORM
}

/// Maximum of [`d65_normalised`] over 360–830 nm (for majorants): the table is piecewise
/// linear, so its largest node is the maximum.
#[must_use]
pub fn d65_normalised_max() -> f32 {
    CIE_D65.iter().copied().fold(0.0, f32::max) * D65_NORM
}

/// CIE 1931 XYZ of the path's radiance estimate `l` at wavelengths `wl`: the Monte Carlo
/// estimate Σᵢ L(λᵢ) {x̄,ȳ,z̄}(λᵢ) / pdf(λᵢ) / N / ∫ȳ dλ (pbrt-v4 `SampledSpectrum::ToXYZ`),
/// so that a constant spectrum 1 has Y = 1 in expectation. Wavelengths with pdf 0 were
/// terminated (see [`SampledWavelengths::terminate_secondary`]) and are skipped; the hero's
/// pdf was divided by N then, which keeps the estimate unbiased.
#[must_use]
pub fn to_xyz(l: &SampledSpectrum, wl: &SampledWavelengths) -> Vec3 {
    let mut xyz = Vec3::ZERO;
    for i in 0..N_SPECTRUM_SAMPLES {
        if wl.pdf[i] > 0.0 {
            xyz += cie_xyz_bar(wl.lambda[i]) * (l[i] / wl.pdf[i]);
        }
    }
    xyz / (N_SPECTRUM_SAMPLES as f32 * CIE_Y_INTEGRAL)
}

/// Linear sRGB → XYZ, derived from the Rec.709 primaries and the D65 white point
/// (x, y) = (0.3127, 0.3290) of IEC 61966-2-1 (columns are the primaries' XYZ).
pub const SRGB_TO_XYZ: [[f32; 3]; 3] = [
    [0.412390799266, 0.357584339384, 0.180480788402],
    [0.212639005872, 0.715168678768, 0.072192315361],
    [0.019330818716, 0.119194779795, 0.950532152250],
];

/// XYZ → linear sRGB: the inverse of [`SRGB_TO_XYZ`] (computed in double precision).
pub const XYZ_TO_SRGB: [[f32; 3]; 3] = [
    [3.240969941905, -1.537383177570, -0.498610760293],
    [-0.969243636281, 1.875967501508, 0.041555057407],
    [0.055630079697, -0.203976958889, 1.056971514243],
];

/// A row-major 3×3 table as a glam matrix (glam is column-major).
fn mat3(m: &[[f32; 3]; 3]) -> Mat3 {
    Mat3::from_cols_array_2d(m).transpose()
}

/// Linear Rec.709/sRGB from XYZ (D65 white).
#[must_use]
pub fn xyz_to_linear_srgb(xyz: Vec3) -> Vec3 {
    mat3(&XYZ_TO_SRGB) * xyz
}

/// XYZ from linear Rec.709/sRGB (D65 white).
#[must_use]
pub fn linear_srgb_to_xyz(rgb: Vec3) -> Vec3 {
    mat3(&SRGB_TO_XYZ) * rgb
}

/// The sRGB opto-electronic transfer function (IEC 61966-2-1): linear [0, 1] → encoded.
#[must_use]
pub fn srgb_oetf(v: f32) -> f32 {
    if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

/// The inverse of [`srgb_oetf`]: encoded [0, 1] → linear.
#[must_use]
pub fn srgb_eotf(v: f32) -> f32 {
    if v <= 0.040_45 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The interleaved lookup gives the bits of the three tables' own interpolation, inside
    /// the range, at its ends and outside it.
    #[test]
    fn interleaved_cie_lookup_equals_the_three_tables() {
        /// Wavelength steps over 350–840 nm.
        const N_STEPS: usize = 49_000;
        for k in 0..=N_STEPS {
            let l = 350.0 + 490.0 * k as f32 / N_STEPS as f32;
            let want = Vec3::new(
                lerp_table(&CIE_X, l),
                lerp_table(&CIE_Y, l),
                lerp_table(&CIE_Z, l),
            );
            assert_eq!(cie_xyz_bar(l), want, "λ = {l}");
        }
        for l in [CIE_LAMBDA_MIN, CIE_LAMBDA_MAX, f32::NAN, f32::INFINITY] {
            let want = Vec3::new(
                lerp_table(&CIE_X, l),
                lerp_table(&CIE_Y, l),
                lerp_table(&CIE_Z, l),
            );
            assert_eq!(cie_xyz_bar(l), want, "λ = {l}");
        }
    }
}
