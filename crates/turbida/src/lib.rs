//! Turbida: a physically based spectral renderer for participating media.
#![deny(missing_docs)]

pub mod bsdf;
pub mod conventions;
pub mod material;
pub mod math;
pub mod sampling;
pub mod shape;
pub mod spectrum;
pub mod texture;
