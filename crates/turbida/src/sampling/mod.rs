//! Sampling: warps from [0,1)ⁿ to domains, as `sample_x` / `x_pdf` (/ `invert_x`) triples
//! (pbrt-v4 `util/sampling.h`), tabulated distributions, and the χ² test harness.

pub mod chi2;
pub mod distribution;
mod rng;
mod warps;

pub use distribution::{PiecewiseConstant1D, PiecewiseConstant2D};
pub use rng::Pcg32;

pub use warps::*;
