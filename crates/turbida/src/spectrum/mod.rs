//! Spectra: sampled values, wavelength sampling, spectral distributions and colour.
//!
//! RGB inputs become spectra by Jakob & Hanika 2019 (see [`rgb2spec`]); spectra become colour
//! through the CIE 1931 observer ([`to_xyz`]) and the sRGB matrices.

mod blackbody;
pub mod cie;
mod colour;
pub mod rgb2spec;
pub mod rgb2spec_fit;
mod sampled;
#[cfg(test)]
mod tests;
mod wavelengths;

pub use blackbody::{blackbody_normalised, blackbody_normalised_max};
pub use colour::{
    SRGB_TO_XYZ, XYZ_TO_SRGB, cie_xyz_bar, d65_normalised, d65_normalised_max, linear_srgb_to_xyz,
    srgb_eotf, srgb_oetf, to_xyz, xyz_to_linear_srgb,
};
pub use rgb2spec::{
    RgbToSpectrumTable, sigmoid, sigmoid_polynomial, sigmoid_polynomial_max, sigmoid_polynomial4,
};
pub use sampled::{N_SPECTRUM_SAMPLES, SampledSpectrum};
pub use wavelengths::{SampledWavelengths, sample_visible_wavelengths, visible_wavelengths_pdf};

use crate::conventions::{LAMBDA_MAX, LAMBDA_MIN};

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
    /// A Mitsuba 3 medium's constant RGB `sigma_t` (`homogeneous`, or a `constvolume` inside
    /// `heterogeneous`): Mitsuba upsamples it as a *bounded reflectance* (`srgb`, scale 1,
    /// the sigmoid fit of the RGB itself), and rejects channels above 1. Here: as
    /// [`RgbKind::Albedo`] when every channel is ≤ 1, as [`RgbKind::Unbounded`] beyond (an
    /// extension). Only 3-channel *grids* use Mitsuba's unbounded 2·max scaling.
    Extinction,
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

/// A little slack on computed maxima, so that f32 rounding in `eval` cannot exceed them.
const MAX_SLACK: f32 = 1.0 + 8.0 * f32::EPSILON;

impl Spectrum {
    /// From linear Rec.709 RGB by Jakob–Hanika upsampling (pbrt-v4 `RGBAlbedoSpectrum`,
    /// `RGBUnboundedSpectrum`, `RGBIlluminantSpectrum`). Negative and NaN channels are taken
    /// as 0; use [`Spectrum::try_from_rgb`] to reject them instead.
    #[must_use]
    pub fn from_rgb(rgb: [f32; 3], kind: RgbKind) -> Self {
        let rgb = rgb.map(|v| if v > 0.0 { v } else { 0.0 });
        let table = RgbToSpectrumTable::srgb();
        let kind = match kind {
            RgbKind::Extinction if rgb.iter().all(|&v| v <= 1.0) => RgbKind::Albedo,
            RgbKind::Extinction => RgbKind::Unbounded,
            k => k,
        };
        match kind {
            RgbKind::Albedo => Self::Rgb {
                scale: 1.0,
                coeffs: table.lookup(rgb.map(|v| v.min(1.0))),
                illuminant: false,
            },
            RgbKind::Unbounded | RgbKind::Illuminant | RgbKind::Extinction => {
                // Fit rgb/(2m), whose largest channel is ½, the table's best-conditioned
                // brightness, and scale back by 2m (pbrt-v4 `RGBUnboundedSpectrum`).
                let m = rgb[0].max(rgb[1]).max(rgb[2]);
                let scale = 2.0 * m;
                let coeffs = if scale > 0.0 && scale.is_finite() {
                    table.lookup(rgb.map(|v| v / scale))
                } else {
                    table.lookup([0.0; 3])
                };
                Self::Rgb {
                    scale: if scale.is_finite() { scale } else { 0.0 },
                    coeffs,
                    illuminant: kind == RgbKind::Illuminant,
                }
            }
        }
    }

    /// As [`Spectrum::from_rgb`], but rejects negative or non-finite channels, and albedo
    /// channels above 1.
    pub fn try_from_rgb(rgb: [f32; 3], kind: RgbKind) -> Result<Self, String> {
        if let Some(v) = rgb.iter().find(|v| !v.is_finite() || **v < 0.0) {
            return Err(format!(
                "rgb: expected finite non-negative channels, got {v} in {rgb:?}"
            ));
        }
        if kind == RgbKind::Albedo && rgb.iter().any(|&v| v > 1.0) {
            return Err(format!("rgb: an albedo must lie in [0, 1], got {rgb:?}"));
        }
        Ok(Self::from_rgb(rgb, kind))
    }

    /// A blackbody at `temperature` K (> 0) times `scale` (≥ 0), peak-normalised.
    pub fn blackbody(temperature: f32, scale: f32) -> Result<Self, String> {
        if !(temperature.is_finite() && temperature > 0.0) {
            return Err(format!(
                "temperature: expected a positive kelvin value, got {temperature}"
            ));
        }
        if !(scale.is_finite() && scale >= 0.0) {
            return Err(format!(
                "scale: expected a finite non-negative value, got {scale}"
            ));
        }
        Ok(Self::Blackbody { temperature, scale })
    }

    /// A piecewise-linear spectrum: `lambda` strictly increasing and finite, `value` finite,
    /// the same non-zero length.
    pub fn piecewise_linear(lambda: Vec<f32>, value: Vec<f32>) -> Result<Self, String> {
        if lambda.is_empty() || lambda.len() != value.len() {
            return Err(format!(
                "lambda/value: expected two non-empty lists of equal length, got {} and {}",
                lambda.len(),
                value.len()
            ));
        }
        if lambda.iter().any(|l| !l.is_finite()) || lambda.windows(2).any(|w| w[0] >= w[1]) {
            return Err("lambda: expected strictly increasing finite wavelengths (nm)".into());
        }
        if value.iter().any(|v| !v.is_finite()) {
            return Err("value: expected finite values".into());
        }
        Ok(Self::PiecewiseLinear { lambda, value })
    }

    /// Value at one wavelength (nm).
    #[must_use]
    #[inline]
    pub fn eval(&self, lambda: f32) -> f32 {
        match self {
            Self::Constant(v) => *v,
            Self::Rgb {
                scale,
                coeffs,
                illuminant,
            } => {
                let s = scale * sigmoid_polynomial(*coeffs, lambda);
                if *illuminant {
                    s * d65_normalised(lambda)
                } else {
                    s
                }
            }
            Self::PiecewiseLinear { lambda: l, value } => {
                if l.is_empty() || lambda < l[0] || lambda > l[l.len() - 1] {
                    return 0.0;
                }
                if l.len() == 1 {
                    return value[0];
                }
                let i = l.partition_point(|&x| x <= lambda).clamp(1, l.len() - 1);
                let t = (lambda - l[i - 1]) / (l[i] - l[i - 1]);
                value[i - 1] * (1.0 - t) + value[i] * t
            }
            Self::Blackbody { temperature, scale } => {
                scale * blackbody_normalised(lambda, *temperature)
            }
        }
    }

    /// Values at the path's wavelengths.
    #[must_use]
    pub fn sample(&self, wl: &SampledWavelengths) -> SampledSpectrum {
        // The variant is matched once, not per wavelength, and the loop is written out:
        // textures and materials call this at every vertex.
        let mut v = [0.0; N_SPECTRUM_SAMPLES];
        match self {
            Self::Constant(c) => v = [*c; N_SPECTRUM_SAMPLES],
            // A grey RGB fits the constant sigmoid (c0 = c1 = 0: every grey of the table),
            // whose value is the same bits at every λ (0·λ + 0 = 0 and 0·λ + c = c exactly):
            // one sigmoid instead of four (a grey albedo is read at every collision).
            Self::Rgb {
                scale,
                coeffs: [c0, c1, c2],
                illuminant: false,
            } if *c0 == 0.0 && *c1 == 0.0 => {
                v = [scale * sigmoid_polynomial([0.0, 0.0, *c2], 0.0); N_SPECTRUM_SAMPLES];
            }
            Self::Rgb {
                scale,
                coeffs,
                illuminant: false,
            } => {
                for (v, s) in v.iter_mut().zip(sigmoid_polynomial4(*coeffs, wl.lambda)) {
                    *v = scale * s;
                }
            }
            // An emitter's RGB (lights are sampled at every vertex): the four sigmoids as one
            // vector loop, then the D65 factor, in `eval`'s order (the same bits).
            Self::Rgb {
                scale,
                coeffs,
                illuminant: true,
            } => {
                for (v, s) in v.iter_mut().zip(sigmoid_polynomial4(*coeffs, wl.lambda)) {
                    *v = scale * s;
                }
                for (v, d) in v.iter_mut().zip(wl.d65().0) {
                    *v *= d;
                }
            }
            _ => {
                for (v, &l) in v.iter_mut().zip(&wl.lambda) {
                    *v = self.eval(l);
                }
            }
        }
        SampledSpectrum(v)
    }

    /// Whether the spectrum has the same value (the same bits) at every wavelength: a
    /// constant, or an RGB grey that is not an illuminant (its sigmoid is constant).
    #[must_use]
    pub fn is_grey(&self) -> bool {
        match self {
            Self::Constant(_) => true,
            Self::Rgb {
                coeffs: [c0, c1, _],
                illuminant,
                ..
            } => !*illuminant && *c0 == 0.0 && *c1 == 0.0,
            _ => false,
        }
    }

    /// An upper bound of the spectrum over [360, 830] nm (used for majorants).
    #[must_use]
    pub fn max_value(&self) -> f32 {
        match self {
            Self::Constant(v) => *v,
            Self::Rgb {
                scale,
                coeffs,
                illuminant,
            } => {
                let s = scale * sigmoid_polynomial_max(*coeffs, LAMBDA_MIN, LAMBDA_MAX);
                let d = if *illuminant {
                    d65_normalised_max()
                } else {
                    1.0
                };
                s * d * MAX_SLACK
            }
            // Linear pieces peak at their nodes.
            Self::PiecewiseLinear { value, .. } => value.iter().copied().fold(0.0, f32::max),
            Self::Blackbody { temperature, scale } => {
                scale * blackbody_normalised_max(*temperature, LAMBDA_MIN, LAMBDA_MAX) * MAX_SLACK
            }
        }
    }
}
