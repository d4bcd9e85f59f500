//! Mitsuba `checkerboard`: two colours alternating on the unit squares of (u, v) after the
//! `to_uv` transform; `color0` where both fractional parts are on the same side of ½.

use super::spectrum_mean;
use crate::math::{Transform, Vec2, Vec3};
use crate::spectrum::{SampledSpectrum, SampledWavelengths, Spectrum};

/// Checkerboard texture.
#[derive(Clone, Debug, PartialEq)]
pub struct Checkerboard {
    /// Colour of the cells where frac(u) and frac(v) are both < ½ or both > ½ (default 0.4).
    pub color0: Spectrum,
    /// Colour of the other cells (default 0.2).
    pub color1: Spectrum,
    /// Transform applied to (u, v, 0) before the lookup (Mitsuba `to_uv`).
    pub to_uv: Transform,
}

impl Default for Checkerboard {
    fn default() -> Self {
        Self {
            color0: Spectrum::Constant(0.4),
            color1: Spectrum::Constant(0.2),
            to_uv: Transform::IDENTITY,
        }
    }
}

impl Checkerboard {
    /// Whether `uv` (before `to_uv`) falls on a `color0` cell (Mitsuba's rule).
    #[must_use]
    pub fn is_color0(&self, uv: Vec2) -> bool {
        let p = self.to_uv.point(Vec3::new(uv.x, uv.y, 0.0));
        let mx = p.x - p.x.floor() > 0.5;
        let my = p.y - p.y.floor() > 0.5;
        mx == my
    }

    /// Value at `uv`.
    #[must_use]
    pub fn eval(&self, uv: Vec2, wl: &SampledWavelengths) -> SampledSpectrum {
        if self.is_color0(uv) {
            self.color0.sample(wl)
        } else {
            self.color1.sample(wl)
        }
    }

    /// Upper bound.
    #[must_use]
    pub fn max_value(&self) -> f32 {
        self.color0.max_value().max(self.color1.max_value())
    }

    /// Area-weighted mean (half of each colour).
    #[must_use]
    pub fn mean(&self) -> f32 {
        0.5 * (spectrum_mean(&self.color0) + spectrum_mean(&self.color1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pattern_matches_mitsuba() {
        // Mitsuba 3.9.1 scalar_spectral `checkerboard` defaults, evaluated at these uv:
        // (0.1,0.1)→0.4, (0.6,0.1)→0.2, (0.1,0.6)→0.2, (0.6,0.6)→0.4, (1.1,0.1)→0.4,
        // (-0.1,0.1)→0.2.
        let c = Checkerboard::default();
        let wl = SampledWavelengths::fixed([450.0, 500.0, 550.0, 600.0]);
        let cases = [
            ((0.1, 0.1), 0.4),
            ((0.6, 0.1), 0.2),
            ((0.1, 0.6), 0.2),
            ((0.6, 0.6), 0.4),
            ((1.1, 0.1), 0.4),
            ((-0.1, 0.1), 0.2),
        ];
        for ((u, v), expect) in cases {
            let got = c.eval(Vec2::new(u, v), &wl);
            assert_eq!(got, SampledSpectrum::splat(expect), "uv=({u},{v})");
        }
        // to_uv scales the pattern: ×2 makes (0.3, 0.1) land in the (0.6, 0.2) cell.
        let c2 = Checkerboard {
            to_uv: Transform::scale(Vec3::new(2.0, 2.0, 1.0)),
            ..c
        };
        assert!(!c2.is_color0(Vec2::new(0.3, 0.1)));
        assert!((c2.mean() - 0.3).abs() < 1e-6);
    }
}
