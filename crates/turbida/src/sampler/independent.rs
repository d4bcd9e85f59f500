//! Independent uniform samples from a PCG32 stream seeded per pixel sample.

use super::mix64;
use crate::sampling::Pcg32;

/// Independent sampler.
#[derive(Clone, Debug)]
pub struct IndependentSampler {
    seed: u32,
    rng: Pcg32,
}

impl IndependentSampler {
    /// With a scene seed.
    #[must_use]
    pub fn new(seed: u32) -> Self {
        Self {
            seed,
            rng: Pcg32::new(0, 0),
        }
    }
    /// Already started on the stream `state` (see [`super::Sampler::fork`]).
    #[must_use]
    pub fn from_stream(state: u64) -> Self {
        Self {
            seed: 0,
            rng: Pcg32::new(mix64(state), 0xb4a9c),
        }
    }
    /// Reseed for one pixel sample.
    pub fn start_pixel_sample(&mut self, x: u32, y: u32, index: u32) {
        let h = mix64(u64::from(x) | u64::from(y) << 32);
        self.rng = Pcg32::new(mix64(h ^ u64::from(self.seed)), u64::from(index));
    }
    /// Next uniform.
    pub fn get_1d(&mut self) -> f32 {
        self.rng.uniform()
    }
}
