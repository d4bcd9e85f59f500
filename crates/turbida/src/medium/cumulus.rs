//! A procedural cumulus cloud: a union of soft spherical puffs (a large dome flanked by
//! smaller turrets, placed from a seed) whose surface is displaced by billowy Worley fBm, with
//! the flat base cumulus clouds have at their condensation level. The shape follows the
//! common recipe of real-time cloud rendering (a coarse envelope eroded by cellular noise;
//! Schneider & Vos 2015, "The Real-time Volumetric Cloudscapes of Horizon Zero Dawn"), here
//! evaluated exactly per point for a path-traced reference.
//!
//! Density, in medium space (the cloud spans roughly [−1, 1] × [0, 1.2] × [−1, 1]):
//! `ρ(p) = clamp(k·(s(p) + a·(n(p) − ½)), 0, 1) · b(p)`, with envelope
//! `s(p) = maxᵢ (1 − |p − cᵢ|/rᵢ)`, Worley fBm `n`, edge sharpness `k`, displacement amplitude
//! `a`, and base fade `b(p) = smoothstep(base, base + fade, p.y)`.

use glam::Vec3;

use super::noise::{FbmNoise, NoiseBasis};
use crate::math::Bounds3;
use crate::sampling::Pcg32;

/// Cumulus density source.
#[derive(Clone, Debug, PartialEq)]
pub struct Cumulus {
    puffs: Vec<(Vec3, f32)>,
    noise: FbmNoise,
    amplitude: f32,
    sharpness: f32,
    base: f32,
    fade: f32,
}

impl Cumulus {
    /// A cloud from `seed` with `puffs` turrets (1..=32) around the central dome; `amplitude`
    /// (≥ 0, default 0.6) scales the noise displacement, `sharpness` (> 0, default 4) how
    /// abruptly density rises at the edge, `frequency` (> 0, default 2.5) the noise scale.
    pub fn new(
        seed: u64,
        puffs: u32,
        amplitude: f32,
        sharpness: f32,
        frequency: f32,
    ) -> Result<Self, String> {
        if !(1..=32).contains(&puffs) {
            return Err(format!("cumulus puffs: expected 1..=32, got {puffs}"));
        }
        if !(amplitude.is_finite() && amplitude >= 0.0) {
            return Err(format!(
                "cumulus amplitude: expected a finite value >= 0, got {amplitude}"
            ));
        }
        if !(sharpness.is_finite() && sharpness > 0.0) {
            return Err(format!(
                "cumulus sharpness: expected a finite value > 0, got {sharpness}"
            ));
        }
        let noise = FbmNoise::new(NoiseBasis::Worley, frequency, 4, 2.0, 0.5, 0.0, seed)?;
        let mut rng = Pcg32::new(seed, 0xc1_0d);
        // The dome, then turrets on a ring that rise towards the middle.
        let mut list = vec![(Vec3::new(0.0, 0.35, 0.0), 0.62)];
        for i in 0..puffs {
            let a = (i as f32 + 0.35 * rng.uniform()) / puffs as f32 * std::f32::consts::TAU;
            let ring = 0.35 + 0.3 * rng.uniform();
            let r = 0.22 + 0.2 * rng.uniform();
            let y = 0.2 + 0.45 * (1.0 - ring) + 0.15 * rng.uniform();
            list.push((Vec3::new(ring * a.cos(), y, 0.7 * ring * a.sin()), r));
        }
        Ok(Self {
            puffs: list,
            noise,
            amplitude,
            sharpness,
            base: 0.0,
            fade: 0.12,
        })
    }

    /// The envelope s(p) ≤ 1.
    fn envelope(&self, p: Vec3) -> f32 {
        self.puffs
            .iter()
            .map(|&(c, r)| 1.0 - (p - c).length() / r)
            .fold(f32::NEG_INFINITY, f32::max)
    }

    fn base_fade(&self, y: f32) -> f32 {
        let t = ((y - self.base) / self.fade).clamp(0.0, 1.0);
        t * t * (3.0 - 2.0 * t)
    }

    /// Sum of the fBm octave amplitudes: the largest value `n` can take.
    fn noise_cap(&self) -> f32 {
        (0..4).map(|i| 0.5f32.powi(i)).sum()
    }

    /// Density at medium-space `p`, in [0, 1].
    #[must_use]
    pub fn density(&self, p: Vec3) -> f32 {
        let s = self.envelope(p);
        // Far outside every puff no displacement can reach the surface: skip the noise.
        if s + self.amplitude * 0.5 * self.noise_cap() <= 0.0 {
            return 0.0;
        }
        let n = self.noise.density(p) / self.noise_cap();
        (self.sharpness * (s + self.amplitude * (n - 0.5))).clamp(0.0, 1.0) * self.base_fade(p.y)
    }

    /// Conservative maximum over a box: the envelope's exact maximum (distance from each
    /// puff centre to the box), the noise's conservative bound, and the base fade at the
    /// box's top (it increases with height).
    #[must_use]
    pub fn max_over(&self, b: Bounds3) -> f32 {
        let s_max = self
            .puffs
            .iter()
            .map(|&(c, r)| 1.0 - (c.clamp(b.min, b.max) - c).length() / r)
            .fold(f32::NEG_INFINITY, f32::max);
        let n_max = (self.noise.max_over(b) / self.noise_cap()).min(1.0);
        let d = (self.sharpness * (s_max + self.amplitude * (n_max - 0.5))).clamp(0.0, 1.0);
        d * self.base_fade(b.max.y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Random points per box of the majorant property test.
    const N_POINTS: usize = 64;

    #[test]
    fn max_over_bounds_density() {
        let c = Cumulus::new(7, 8, 0.6, 4.0, 2.5).unwrap();
        let mut rng = Pcg32::new(3, 0);
        for _ in 0..200 {
            let lo = Vec3::new(
                rng.uniform() * 2.4 - 1.2,
                rng.uniform() * 1.4 - 0.1,
                rng.uniform() * 2.4 - 1.2,
            );
            let b = Bounds3::new(lo, lo + Vec3::splat(0.15));
            let m = c.max_over(b);
            for _ in 0..N_POINTS {
                let p =
                    b.min + b.diagonal() * Vec3::new(rng.uniform(), rng.uniform(), rng.uniform());
                assert!(c.density(p) <= m + 1e-6, "{} > {m} at {p}", c.density(p));
            }
        }
    }

    #[test]
    fn has_a_body_and_a_flat_base() {
        let c = Cumulus::new(7, 8, 0.6, 4.0, 2.5).unwrap();
        assert!(
            c.density(Vec3::new(0.0, 0.4, 0.0)) > 0.9,
            "the core is dense"
        );
        assert_eq!(
            c.density(Vec3::new(0.0, -0.05, 0.0)),
            0.0,
            "nothing below the base"
        );
        assert_eq!(
            c.density(Vec3::new(0.0, 2.0, 0.0)),
            0.0,
            "nothing far above"
        );
    }

    #[test]
    fn rejects_bad_parameters() {
        assert!(Cumulus::new(1, 0, 0.6, 4.0, 2.5).is_err());
        assert!(Cumulus::new(1, 4, -1.0, 4.0, 2.5).is_err());
        assert!(Cumulus::new(1, 4, 0.6, 0.0, 2.5).is_err());
        assert!(Cumulus::new(1, 4, 0.6, 4.0, 0.0).is_err());
    }
}
