//! Turbida: a physically based spectral renderer for participating media.
#![deny(missing_docs)]

pub mod accel;
pub mod conventions;
pub mod math;
pub mod sampling;
pub mod shape;
pub mod spectrum;
