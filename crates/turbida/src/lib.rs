//! Turbida: a physically based spectral renderer for participating media.
#![deny(missing_docs)]

<<<<<<< HEAD
pub mod accel;
pub mod camera;
pub mod conventions;
pub mod error;
pub mod light;
=======
pub mod conventions;
>>>>>>> lights
pub mod math;
pub mod spectrum;
pub mod sampling;
pub mod scene;
pub mod shape;
<<<<<<< HEAD
pub mod spectrum;

pub use error::{Error, Result};
=======
pub mod light;
pub mod camera;
>>>>>>> lights
