//! Turbida: a physically based spectral renderer for participating media.
#![deny(missing_docs)]

pub mod conventions;
pub mod math;
pub mod phase;
pub mod spectrum;
pub mod sampling;
pub mod shape;
