//! Spectra: sampled values, wavelength sampling, spectral distributions and colour.
//!
//! INTERFACE STUB: the spectral helper replaces the placeholder bodies marked `STUB`.

mod sampled;
mod wavelengths;

pub use sampled::{N_SPECTRUM_SAMPLES, SampledSpectrum};
pub use wavelengths::{SampledWavelengths, sample_visible_wavelengths, visible_wavelengths_pdf};

use glam::Vec3;

/// How an RGB triple is to be turned into a spectrum (Jakob & Hanika 2019, pbrt-v4's
/// `RGBAlbedoSpectrum` / `RGBUnboundedSpectrum` / `RGBIlluminantSpectrum`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RgbKind {
    /// A reflectance or albedo in [0, 1]: values are clamped to [0, 1].
    Albedo,
    /// Any non-negative quantity (σt, a scale): scaled into the table's range and back.
    Unbounded,
    /// An emitter's radiance: unbounded, multiplied by the normalised D65 illuminant.
    Illuminant,
}

/// A spectral distribution over wavelength (nm).
#[derive(Clone, Debug, PartialEq)]
pub enum Spectrum {
    /// The same value at every wavelength.
    Constant(f32),
    /// `scale · sigmoid(c0 λ² + c1 λ + c2)`, optionally times the normalised D65 illuminant.
    Rgb {
        /// Multiplier (1 for albedos).
        scale: f32,
        /// Polynomial coefficients of the sigmoid (λ in nm).
        coeffs: [f32; 3],
        /// Multiply by the normalised D65 illuminant (emitters given in RGB).
        illuminant: bool,
    },
    /// Piecewise-linear in λ, zero outside `[lambda[0], lambda[n-1]]` (Mitsuba `<spectrum>`
    /// lists).
    PiecewiseLinear {
        /// Sorted wavelengths (nm).
        lambda: Vec<f32>,
        /// Values at those wavelengths.
        value: Vec<f32>,
    },
    /// Planck's law at `temperature` K, times `scale`, normalised to peak 1 (pbrt-v4
    /// `BlackbodySpectrum`).
    Blackbody {
        /// Temperature in kelvin.
        temperature: f32,
        /// Multiplier.
        scale: f32,
    },
}

impl Spectrum {
    /// From linear Rec.709 RGB. STUB: spectral helper implements Jakob–Hanika.
    #[must_use]
    pub fn from_rgb(rgb: [f32; 3], kind: RgbKind) -> Self {
        let m = rgb.iter().sum::<f32>() / 3.0;
        let m = if kind == RgbKind::Albedo {
            m.clamp(0.0, 1.0)
        } else {
            m.max(0.0)
        };
        Self::Rgb {
            scale: m,
            coeffs: [0.0, 0.0, 1e3],
            illuminant: kind == RgbKind::Illuminant,
        }
    }
    /// Value at one wavelength. STUB.
    #[must_use]
    pub fn eval(&self, lambda: f32) -> f32 {
        match self {
            Self::Constant(v) => *v,
            Self::Rgb { scale, .. } => *scale,
            Self::PiecewiseLinear { lambda: l, value } => {
                if l.is_empty() || lambda < l[0] || lambda > l[l.len() - 1] {
                    return 0.0;
                }
                let i = l.partition_point(|&x| x <= lambda).clamp(1, l.len() - 1);
                let t = (lambda - l[i - 1]) / (l[i] - l[i - 1]);
                value[i - 1] * (1.0 - t) + value[i] * t
            }
            Self::Blackbody { scale, .. } => *scale,
        }
    }
    /// Values at the path's wavelengths.
    #[must_use]
    pub fn sample(&self, wl: &SampledWavelengths) -> SampledSpectrum {
        SampledSpectrum(wl.lambda.map(|l| self.eval(l)))
    }
    /// An upper bound of the spectrum over [360, 830] nm (used for majorants).
    #[must_use]
    pub fn max_value(&self) -> f32 {
        match self {
            Self::Constant(v) => *v,
            Self::Rgb { scale, .. } => *scale,
            Self::PiecewiseLinear { value, .. } => value.iter().copied().fold(0.0, f32::max),
            Self::Blackbody { scale, .. } => *scale,
        }
    }
}

/// CIE 1931 XYZ of the path's radiance estimate `l` at wavelengths `wl`: the Monte Carlo
/// estimate of ∫ L(λ) {x̄,ȳ,z̄}(λ) dλ / ∫ ȳ dλ. STUB.
#[must_use]
pub fn to_xyz(l: &SampledSpectrum, wl: &SampledWavelengths) -> Vec3 {
    let _ = wl;
    Vec3::splat(l.average())
}

/// Linear Rec.709/sRGB from XYZ (D65 white). STUB.
#[must_use]
pub fn xyz_to_linear_srgb(xyz: Vec3) -> Vec3 {
    xyz
}

/// XYZ from linear Rec.709/sRGB (D65 white). STUB.
#[must_use]
pub fn linear_srgb_to_xyz(rgb: Vec3) -> Vec3 {
    rgb
}
