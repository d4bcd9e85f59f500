//! Owen-scrambled Sobol points (Burley 2020, "Practical Hash-based Owen Scrambling", via the
//! `sobol_burley` crate). Each pixel gets its own scramble seed, so pixels are decorrelated
//! while each pixel's sequence stays stratified. Dimensions beyond the crate's table are
//! padded with independent PCG32 numbers.

use super::mix64;
use crate::sampling::Pcg32;

/// Sobol sampler.
#[derive(Clone, Debug)]
pub struct SobolSampler {
    seed: u32,
    pixel_seed: u32,
    index: u32,
    dim: u32,
    pad: Pcg32,
}

impl SobolSampler {
    /// With a scene seed.
    #[must_use]
    pub fn new(seed: u32) -> Self {
        Self {
            seed,
            pixel_seed: 0,
            index: 0,
            dim: 0,
            pad: Pcg32::new(0, 0),
        }
    }
    /// Prepare one pixel sample.
    pub fn start_pixel_sample(&mut self, x: u32, y: u32, index: u32) {
        let h = mix64(u64::from(x) | u64::from(y) << 32 ^ mix64(u64::from(self.seed)));
        self.pixel_seed = h as u32;
        self.index = index;
        self.dim = 0;
        self.pad = Pcg32::new(h, u64::from(index));
    }
    /// Next uniform.
    pub fn get_1d(&mut self) -> f32 {
        let d = self.dim;
        self.dim += 1;
        // `sobol_burley` holds 2¹⁶ points per dimension; beyond them (or its dimensions) the
        // sampler continues with independent numbers rather than failing.
        if d < sobol_burley::NUM_DIMENSIONS && self.index < (1 << 16) {
            // Re-seeding per dimension decorrelates dimensions (Burley 2020 §4).
            sobol_burley::sample(self.index, d, self.pixel_seed ^ d.wrapping_mul(0x9e37_79b9))
                .min(1.0 - f32::EPSILON / 2.0)
        } else {
            self.pad.uniform()
        }
    }
}
