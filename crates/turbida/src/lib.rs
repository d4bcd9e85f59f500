//! Turbida: a physically based spectral renderer for participating media.
#![deny(missing_docs)]

pub mod conventions;
pub mod math;
pub mod medium;
pub mod sampling;
pub mod shape;
pub mod spectrum;
pub mod tracking;
