//! Textures: spectral quantities that vary over a surface's (u, v), reproducing Mitsuba 3's
//! `checkerboard` and `bitmap` plugins; a plain spectrum is a constant texture.

mod bitmap;
mod checkerboard;

pub use bitmap::{Bitmap, WrapMode};
pub use checkerboard::Checkerboard;

use crate::conventions::{LAMBDA_MAX, LAMBDA_MIN};
use crate::math::Vec2;
use crate::spectrum::{SampledSpectrum, SampledWavelengths, Spectrum};

/// A spectral texture.
#[derive(Clone, Debug, PartialEq)]
pub enum Texture {
    /// The same spectrum everywhere.
    Constant(Spectrum),
    /// Mitsuba `checkerboard`.
    Checkerboard(Checkerboard),
    /// Mitsuba `bitmap`.
    Bitmap(Bitmap),
}

impl From<Spectrum> for Texture {
    fn from(s: Spectrum) -> Self {
        Self::Constant(s)
    }
}

impl From<f32> for Texture {
    fn from(v: f32) -> Self {
        Self::Constant(Spectrum::Constant(v))
    }
}

/// Number of wavelengths at which [`spectrum_mean`] averages.
const N_MEAN: usize = 48;

/// Mean of a spectrum over [`LAMBDA_MIN`, `LAMBDA_MAX`] (midpoint rule; Mitsuba's
/// `Texture::mean` plays the same part: steering lobe selection).
#[must_use]
pub fn spectrum_mean(s: &Spectrum) -> f32 {
    let h = (LAMBDA_MAX - LAMBDA_MIN) / N_MEAN as f32;
    (0..N_MEAN)
        .map(|i| s.eval(LAMBDA_MIN + (i as f32 + 0.5) * h))
        .sum::<f32>()
        / N_MEAN as f32
}

impl Texture {
    /// Value at surface coordinates `uv` for the path's wavelengths.
    #[must_use]
    pub fn eval(&self, uv: Vec2, wl: &SampledWavelengths) -> SampledSpectrum {
        match self {
            Self::Constant(s) => s.sample(wl),
            Self::Checkerboard(c) => c.eval(uv, wl),
            Self::Bitmap(b) => b.eval(uv, wl),
        }
    }

    /// An upper bound over the surface and [360, 830] nm.
    #[must_use]
    pub fn max_value(&self) -> f32 {
        match self {
            Self::Constant(s) => s.max_value(),
            Self::Checkerboard(c) => c.max_value(),
            Self::Bitmap(b) => b.max_value(),
        }
    }

    /// Mean over the surface's texels and over wavelength (used to weight lobe selection).
    #[must_use]
    pub fn mean(&self) -> f32 {
        match self {
            Self::Constant(s) => spectrum_mean(s),
            Self::Checkerboard(c) => c.mean(),
            Self::Bitmap(b) => b.mean(),
        }
    }

    /// Check that the texture is a valid reflectance-like input: every value finite and ≥ 0
    /// (checked on the spectra's samples and bounds). `what` names the parameter.
    pub fn validate_non_negative(&self, what: &str) -> Result<(), String> {
        let m = self.max_value();
        let lo = self.min_value();
        if !m.is_finite() || !lo.is_finite() || lo < 0.0 {
            return Err(format!(
                "{what}: expected finite values >= 0, got range [{lo}, {m}]"
            ));
        }
        Ok(())
    }

    /// A lower bound (the smallest tabulated value), for validation.
    #[must_use]
    pub fn min_value(&self) -> f32 {
        match self {
            Self::Constant(s) => spectrum_min(s),
            Self::Checkerboard(c) => spectrum_min(&c.color0).min(spectrum_min(&c.color1)),
            Self::Bitmap(b) => b.min_value(),
        }
    }
}

/// The smallest value a spectrum takes at its defining points.
pub(crate) fn spectrum_min(s: &Spectrum) -> f32 {
    match s {
        Spectrum::Constant(v) => *v,
        Spectrum::PiecewiseLinear { value, .. } => {
            value.iter().copied().fold(f32::INFINITY, f32::min)
        }
        Spectrum::Rgb { scale, .. } | Spectrum::Blackbody { scale, .. } => scale.min(0.0),
    }
}
