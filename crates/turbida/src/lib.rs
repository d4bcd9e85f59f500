//! Turbida: a physically based spectral renderer for participating media.
#![deny(missing_docs)]

pub mod conventions;
pub mod error;
pub mod math;
pub mod mitsuba;
pub mod sampling;
pub mod scene;
pub mod shape;
pub mod spectrum;

pub use error::{Error, Result};
