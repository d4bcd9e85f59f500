//! Pixel samplers. Every pixel sample is seeded from (pixel, sample index, seed) alone, so an
//! image is the same bit for bit whatever the thread count or tile order.

mod independent;
mod sobol;

pub use independent::IndependentSampler;
pub use sobol::SobolSampler;

use crate::math::Vec2;

/// The sampler family.
#[derive(Clone, Debug)]
pub enum Sampler {
    /// Independent uniform random numbers (PCG32).
    Independent(IndependentSampler),
    /// Owen-scrambled Sobol (Burley 2020), padded with PCG32 beyond its dimensions.
    Sobol(SobolSampler),
}

impl Sampler {
    /// Prepare the `index`-th sample of pixel `(x, y)`.
    pub fn start_pixel_sample(&mut self, x: u32, y: u32, index: u32) {
        match self {
            Self::Independent(s) => s.start_pixel_sample(x, y, index),
            Self::Sobol(s) => s.start_pixel_sample(x, y, index),
        }
    }
    /// Next uniform number in [0, 1).
    pub fn get_1d(&mut self) -> f32 {
        match self {
            Self::Independent(s) => s.get_1d(),
            Self::Sobol(s) => s.get_1d(),
        }
    }
    /// Next two uniform numbers.
    pub fn get_2d(&mut self) -> Vec2 {
        Vec2::new(self.get_1d(), self.get_1d())
    }
    /// A fresh PCG32 stream for this pixel sample (for estimators that need an unbounded
    /// number of uniforms, such as delta tracking).
    pub fn rng(&mut self) -> crate::sampling::Pcg32 {
        let a = self.get_1d().to_bits();
        let b = self.get_1d().to_bits();
        crate::sampling::Pcg32::new(u64::from(a) << 32 | u64::from(b), 0x5eed)
    }
}

impl Sampler {
    /// An independent sampler on a fresh stream drawn from this one (two of its
    /// dimensions), for a branch of a path: the branch may take any number of samples while
    /// this sampler keeps its dimension layout.
    pub fn fork(&mut self) -> Sampler {
        let a = self.get_1d().to_bits();
        let b = self.get_1d().to_bits();
        Sampler::Independent(IndependentSampler::from_stream(
            u64::from(a) << 32 | u64::from(b),
        ))
    }
}

/// 64-bit mix (splitmix64 finaliser), used to derive per-pixel seeds.
#[must_use]
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn draw(s: &mut Sampler, x: u32, y: u32, i: u32) -> Vec<f32> {
        s.start_pixel_sample(x, y, i);
        (0..8).map(|_| s.get_1d()).collect()
    }

    #[test]
    fn samples_depend_only_on_pixel_index_seed() {
        for mut s in [
            Sampler::Independent(IndependentSampler::new(7)),
            Sampler::Sobol(SobolSampler::new(7)),
        ] {
            let a = draw(&mut s, 3, 4, 5);
            let _ = draw(&mut s, 9, 9, 1);
            let b = draw(&mut s, 3, 4, 5);
            assert_eq!(a, b);
            assert_ne!(a, draw(&mut s, 4, 3, 5));
            assert!(a.iter().all(|v| (0.0..1.0).contains(v)));
        }
    }

    /// Samples per pixel of the uniformity check.
    const N: u32 = 4096;

    #[test]
    fn sobol_is_stratified_in_first_dimensions() {
        // Each of the first two dimensions of N Sobol points fills N equal bins exactly once.
        let mut s = SobolSampler::new(1);
        let mut bins = vec![0u32; N as usize];
        let mut bins2 = vec![0u32; N as usize];
        for i in 0..N {
            s.start_pixel_sample(2, 5, i);
            bins[(s.get_1d() * N as f32) as usize] += 1;
            bins2[(s.get_1d() * N as f32) as usize] += 1;
        }
        assert!(bins.iter().all(|&c| c == 1));
        assert!(bins2.iter().all(|&c| c == 1));
    }

    #[test]
    fn independent_mean_is_half() {
        let mut s = IndependentSampler::new(3);
        let mut sum = 0.0f64;
        for i in 0..N {
            s.start_pixel_sample(0, 0, i);
            sum += f64::from(s.get_1d());
        }
        // σ of the mean of N uniforms = 1/sqrt(12 N); allow 4σ.
        let sigma = 1.0 / (12.0 * f64::from(N)).sqrt();
        assert!((sum / f64::from(N) - 0.5).abs() < 4.0 * sigma);
    }
}
