//! Turbida: a physically based spectral renderer for participating media.
#![deny(missing_docs)]

pub mod camera;
pub mod conventions;
pub mod light;
pub mod math;
pub mod sampling;
pub mod shape;
pub mod spectrum;
