//! The film: reconstruction filters and the accumulation of XYZ per pixel.
//!
//! Filters are applied by *filter importance sampling* (Ernst et al. 2006; pbrt-v4's
//! `FilterSampler`): each camera sample's position is drawn from the filter around its own
//! pixel centre and the sample contributes to that pixel only. For the positive filters we
//! support this has the same expectation as splatting to neighbours, and it keeps every
//! pixel's sum inside one task — so renders are deterministic whatever the thread count.

use crate::math::Vec2;
use crate::sampling::PiecewiseConstant1D;

/// Reconstruction filter.
#[derive(Clone, Debug)]
pub enum Filter {
    /// Box of radius ½ pixel.
    Box,
    /// Tent of radius 1 pixel.
    Tent,
    /// Gaussian with standard deviation `stddev` (pixels), truncated at 4σ as Mitsuba.
    Gaussian {
        /// σ in pixels.
        stddev: f32,
        /// Tabulated 1D marginal used for sampling (separable filter).
        table: PiecewiseConstant1D,
    },
}

/// Resolution of the tabulated Gaussian.
const GAUSSIAN_TABLE_SIZE: usize = 256;

impl Filter {
    /// A Gaussian filter of standard deviation `stddev` pixels.
    pub fn gaussian(stddev: f32) -> Result<Self, String> {
        if !(stddev.is_finite() && stddev > 0.0) {
            return Err(format!(
                "gaussian stddev must be a positive number, got {stddev}"
            ));
        }
        let r = 4.0 * stddev;
        // Mitsuba subtracts the value at the radius so the filter reaches 0 there.
        let g = |x: f32| {
            ((-x * x / (2.0 * stddev * stddev)).exp() - (-r * r / (2.0 * stddev * stddev)).exp())
                .max(0.0)
        };
        let f: Vec<f32> = (0..GAUSSIAN_TABLE_SIZE)
            .map(|i| g(-r + 2.0 * r * (i as f32 + 0.5) / GAUSSIAN_TABLE_SIZE as f32))
            .collect();
        Ok(Self::Gaussian {
            stddev,
            table: PiecewiseConstant1D::new(&f),
        })
    }

    /// Radius in pixels.
    #[must_use]
    pub fn radius(&self) -> f32 {
        match self {
            Self::Box => 0.5,
            Self::Tent => 1.0,
            Self::Gaussian { stddev, .. } => 4.0 * stddev,
        }
    }

    /// Offset from the pixel centre for uniform `u`, distributed like the filter.
    #[must_use]
    pub fn sample(&self, u: Vec2) -> Vec2 {
        match self {
            Self::Box => u - Vec2::splat(0.5),
            Self::Tent => Vec2::new(sample_tent(u.x), sample_tent(u.y)),
            Self::Gaussian { table, .. } => {
                let r = self.radius();
                let x = table.sample_continuous(u.x).0;
                let y = table.sample_continuous(u.y).0;
                Vec2::new(-r + 2.0 * r * x, -r + 2.0 * r * y)
            }
        }
    }
}

/// Inverse CDF of the unit tent on [−1, 1].
fn sample_tent(u: f32) -> f32 {
    if u < 0.5 {
        -1.0 + (2.0 * u).sqrt()
    } else {
        1.0 - (2.0 - 2.0 * u).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Pcg32;

    /// Samples for the moment checks.
    const N: usize = 200_000;

    #[test]
    fn filter_offsets_have_the_filters_variance() {
        // Box: var 1/12; tent: 1/6; Gaussian: ≈ σ² (truncation at 4σ changes it by < 0.1%).
        let mut rng = Pcg32::new(5, 0);
        for (f, var) in [
            (Filter::Box, 1.0 / 12.0),
            (Filter::Tent, 1.0 / 6.0),
            (Filter::gaussian(0.5).unwrap(), 0.25),
        ] {
            let mut m2 = 0.0f64;
            let mut m1 = 0.0f64;
            for _ in 0..N {
                let o = f.sample(rng.uniform2());
                assert!(o.x.abs() <= f.radius() + 1e-5);
                m1 += f64::from(o.x);
                m2 += f64::from(o.x * o.x);
            }
            let mean = m1 / N as f64;
            let v = m2 / N as f64 - mean * mean;
            assert!(mean.abs() < 5e-3, "{f:?} mean {mean}");
            assert!((v - var).abs() < 0.02 * var, "{f:?}: var {v} vs {var}");
        }
    }
}
