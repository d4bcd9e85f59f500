//! Point-sampled spectra: the values of a spectral quantity at the path's 4 wavelengths.

use std::ops::{
    Add, AddAssign, Div, DivAssign, Index, IndexMut, Mul, MulAssign, Neg, Sub, SubAssign,
};

/// Number of wavelengths carried by every camera path (hero wavelength + 3 rotations).
pub const N_SPECTRUM_SAMPLES: usize = 4;

/// Values of a spectral distribution at the path's wavelengths (see [`SampledWavelengths`](super::SampledWavelengths)).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct SampledSpectrum(pub [f32; N_SPECTRUM_SAMPLES]);

impl SampledSpectrum {
    /// All zero.
    pub const ZERO: Self = Self([0.0; N_SPECTRUM_SAMPLES]);
    /// All one.
    pub const ONE: Self = Self([1.0; N_SPECTRUM_SAMPLES]);

    /// Same value at every wavelength.
    #[must_use]
    pub const fn splat(v: f32) -> Self {
        Self([v; N_SPECTRUM_SAMPLES])
    }
    /// Apply `f` to every value.
    #[must_use]
    pub fn map(self, f: impl Fn(f32) -> f32) -> Self {
        Self(self.0.map(f))
    }
    /// Combine with another spectrum value by value.
    #[must_use]
    pub fn zip(self, o: Self, f: impl Fn(f32, f32) -> f32) -> Self {
        Self(std::array::from_fn(|i| f(self.0[i], o.0[i])))
    }
    /// Whether every value is zero.
    #[must_use]
    pub fn is_zero(&self) -> bool {
        self.0.iter().all(|&v| v == 0.0)
    }
    /// Whether every value is finite.
    #[must_use]
    pub fn is_finite(&self) -> bool {
        self.0.iter().all(|v| v.is_finite())
    }
    /// Largest value.
    #[must_use]
    pub fn max_component(&self) -> f32 {
        self.0.iter().copied().fold(f32::NEG_INFINITY, f32::max)
    }
    /// Smallest value.
    #[must_use]
    pub fn min_component(&self) -> f32 {
        self.0.iter().copied().fold(f32::INFINITY, f32::min)
    }
    /// Arithmetic mean of the values.
    #[must_use]
    pub fn average(&self) -> f32 {
        self.0.iter().sum::<f32>() / N_SPECTRUM_SAMPLES as f32
    }
    /// e^v per value.
    ///
    /// One `exp` when all values are equal: transmittances of grey media (σ the same at every
    /// wavelength, the common case) are the hottest `exp`s of the tracking loops, and the
    /// result is the same bit for bit.
    #[must_use]
    pub fn exp(self) -> Self {
        let [a, b, c, d] = self.0;
        if a == b && a == c && a == d {
            Self::splat(a.exp())
        } else {
            self.map(f32::exp)
        }
    }
    /// Division that yields 0 where the divisor is 0 (pbrt-v4 `SafeDiv`).
    #[must_use]
    pub fn safe_div(self, o: Self) -> Self {
        self.zip(o, |a, b| if b == 0.0 { 0.0 } else { a / b })
    }
    /// Replace NaN/∞ and negative values by 0.
    #[must_use]
    pub fn clamp_zero(self) -> Self {
        self.map(|v| if v.is_finite() && v > 0.0 { v } else { 0.0 })
    }
}

impl Index<usize> for SampledSpectrum {
    type Output = f32;
    fn index(&self, i: usize) -> &f32 {
        &self.0[i]
    }
}
impl IndexMut<usize> for SampledSpectrum {
    fn index_mut(&mut self, i: usize) -> &mut f32 {
        &mut self.0[i]
    }
}

macro_rules! binop {
    ($tr:ident, $f:ident, $atr:ident, $af:ident, $op:tt) => {
        impl $tr for SampledSpectrum {
            type Output = Self;
            fn $f(self, o: Self) -> Self {
                self.zip(o, |a, b| a $op b)
            }
        }
        impl $tr<f32> for SampledSpectrum {
            type Output = Self;
            fn $f(self, o: f32) -> Self {
                self.map(|a| a $op o)
            }
        }
        impl $atr for SampledSpectrum {
            fn $af(&mut self, o: Self) {
                *self = *self $op o;
            }
        }
        impl $atr<f32> for SampledSpectrum {
            fn $af(&mut self, o: f32) {
                *self = *self $op o;
            }
        }
    };
}
binop!(Add, add, AddAssign, add_assign, +);
binop!(Sub, sub, SubAssign, sub_assign, -);
binop!(Mul, mul, MulAssign, mul_assign, *);
binop!(Div, div, DivAssign, div_assign, /);

impl Mul<SampledSpectrum> for f32 {
    type Output = SampledSpectrum;
    fn mul(self, s: SampledSpectrum) -> SampledSpectrum {
        s * self
    }
}
impl Neg for SampledSpectrum {
    type Output = Self;
    fn neg(self) -> Self {
        self.map(|a| -a)
    }
}
