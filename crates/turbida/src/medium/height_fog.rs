//! Exponential height fog: density(p) = a·e^(−b·h), h = p·up (medium space).
//!
//! Parameters: `a` (density at h = 0, ≥ 0), `b` (falloff per scene unit of height; b < 0
//! thickens upwards), `up` (height direction, normalised; default +y). The optical depth along
//! a ray has a closed form, so this density doubles as an analytic test case. Majorant: exact,
//! since e^(−b·h) is monotone in h and h is linear, its max over a box is at a corner.

use crate::math::Bounds3;
use glam::Vec3;

/// Exponential height fog.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeightFog {
    a: f32,
    b: f32,
    up: Vec3,
}

impl HeightFog {
    /// Validated fog: `a` finite ≥ 0, `b` finite, `up` finite and non-zero.
    pub fn new(a: f32, b: f32, up: Vec3) -> Result<Self, String> {
        super::validate_non_negative("height fog a (density at h = 0)", a)?;
        if !b.is_finite() {
            return Err(format!(
                "height fog b (falloff): expected a finite value, got {b}"
            ));
        }
        let up = up
            .try_normalize()
            .ok_or_else(|| format!("height fog up: expected a finite non-zero vector, got {up}"))?;
        Ok(Self { a, b, up })
    }
    /// Density at medium-space `p`.
    #[must_use]
    pub fn density(&self, p: Vec3) -> f32 {
        self.a * (-self.b * p.dot(self.up)).exp()
    }
    /// Exact maximum over a box, padded by a relative 1e-5 for rounding.
    #[must_use]
    pub fn max_over(&self, b: Bounds3) -> f32 {
        // The extreme height of a box along `up` is attained at the corner picked per axis.
        let pick = |lowest: bool| {
            let mut h = 0.0;
            for a in 0..3 {
                let (lo, hi) = (self.up[a] * b.min[a], self.up[a] * b.max[a]);
                h += if lowest { lo.min(hi) } else { lo.max(hi) };
            }
            h
        };
        let h = pick(self.b >= 0.0);
        self.a * (-self.b * h).exp() * (1.0 + 1e-5)
    }
}
