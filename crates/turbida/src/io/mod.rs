//! File input and output that the core needs: images (environment maps, textures, renders).

pub mod image;

pub use image::Image;
