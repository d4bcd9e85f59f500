//! Turbida: a physically based spectral renderer for participating media.
#![deny(missing_docs)]

pub mod accel;
pub mod bsdf;
pub mod camera;
pub mod conventions;
pub mod error;
pub mod film;
pub mod io;
pub mod light;
pub mod material;
pub mod math;
pub mod sampler;
pub mod sampling;
pub mod scene;
pub mod shape;
pub mod spectrum;
pub mod texture;

pub use error::{Error, Result};
