//! Light selection for next-event estimation: which one light a shading point samples, and
//! with which probability (pbrt-v4 `LightSampler`; Mitsuba 3 samples emitters uniformly
//! unless their `sampling_weight` says otherwise).
//!
//! * [`LightSamplerKind::Uniform`]: every light 1/n (Mitsuba's default, pbrt's `uniform`).
//! * [`LightSamplerKind::Power`]: proportional to an estimate of each light's luminous power
//!   Φ (pbrt-v4 `PowerLightSampler`).
//! * [`LightSamplerKind::Spatial`] (the default): proportional to an estimate of each
//!   light's irradiance *at the shading point* (pbrt-v4's `ExhaustiveLightSampler`, whose
//!   importance its default `BVHLightSampler` also uses, without the receiver's normal):
//!   I_max · (orientation factor) / max(d², r²) for a light in a sphere (centre, radius r) at
//!   distance d, with I_max = I for point and spot lights, L·A for a flat one-sided area light
//!   (factor cos of the angle between its normal and p, less the angle its bounding sphere
//!   subtends; 0 behind it), L·A/4 for any other shape (its mean projected area, Cauchy), and
//!   a spot's factor 1 inside its (so widened) cone and 0 outside; lights at infinity have
//!   their irradiance E. It costs O(n) per choice and per MIS weight, so above
//!   [`MAX_SPATIAL_LIGHTS`] it falls back to `Power`.
//!
//! Both non-uniform rules mix in a [`UNIFORM_FRACTION`] of uniform selection so that no
//! light is ever starved (a dim lamp whose estimate says 0 still gets one sample in 10·n).
//!
//! Φ of a light at infinity is π r² times its irradiance on a disk of the scene's radius r
//! facing it: E for a directional light, π·L̄ for an environment (the irradiance of a
//! hemisphere of mean radiance L̄). pbrt-v4 counts the whole sphere for environments,
//! 4π·π r²·L̄, four times more. We count one side because an environment is smooth and
//! large, so phase and BSDF sampling find it too (its NEE is MIS-weighted down), while a delta
//! light is found by NEE alone. The spatial rule likewise gives an environment E = π·L̄.
//!
//! Measured at equal samples (64², 256 spp, 8 seeds; MSE against the 16384-spp Mitsuba
//! references of `tests/refs/media` and `tests/refs`), uniform → power → spatial:
//! hetero_cloud (sun + sky, p_sun 0.874 under both) 1.000e-3 → 0.687e-3 → 0.687e-3;
//! hg_sphere_sun (p_sun 0.882) 6.56e-4 → 3.63e-4 → 3.63e-4; homogeneous_box (area light +
//! sky; power p_area 0.657) 8.48e-5 → 5.95e-5 → 5.30e-5; the surface scene `mesh` (a point
//! lamp far off, an area light near the torus; power p_lamp 0.81) at 64 spp, 4 seeds:
//! 1.24e-4 → worse (its Mitsuba comparison failed: RMSE 0.0048 against a bound of 0.0042)
//! → 0.95e-4. pbrt's 4π environment rule gave p_area 0.37 in homogeneous_box and *raised*
//! the MSE to 1.1e-4.
//!
//! Selection is unbiased for any probabilities > 0; only the variance changes. Emitters hit
//! by a path use [`LightSampler::pmf`] of that light *at the vertex the path left* in their
//! MIS weight (`tests/analytic_scenes.rs` checks both).

use super::Light;
use crate::math::Vec3;
use crate::spectrum::{Spectrum, cie_xyz_bar};

/// Range of the luminance integral (the CIE tables' range).
const LAMBDA_MIN: f32 = 360.0;
const LAMBDA_MAX: f32 = 830.0;

/// Share of uniform selection mixed into [`LightSamplerKind::Power`].
pub const UNIFORM_FRACTION: f32 = 0.1;

/// How lights are chosen for next-event estimation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LightSamplerKind {
    /// Each light with probability 1/n.
    Uniform,
    /// Proportional to estimated power, mixed with [`UNIFORM_FRACTION`] uniform (module docs).
    Power,
    /// Proportional to each light's estimated irradiance at the shading point, mixed with
    /// [`UNIFORM_FRACTION`] uniform (module docs).
    #[default]
    Spatial,
}

/// Above this many lights [`LightSamplerKind::Spatial`] falls back to the power rule (its
/// per-point cost is linear in the number of lights; a light BVH is the cure).
pub const MAX_SPATIAL_LIGHTS: usize = 64;

/// How a light's intensity varies with direction, for the spatial rule.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Emission {
    /// The same in every direction.
    Isotropic,
    /// A one-sided flat Lambertian emitter: ∝ cos θ about `normal`, zero behind.
    Cosine { normal: Vec3 },
    /// A spot: inside the cone about `axis` of half-angle cosine `cos_cutoff`, zero outside.
    Cone { axis: Vec3, cos_cutoff: f32 },
}

/// What the spatial rule knows of one light: enough to estimate its irradiance at a point.
#[derive(Clone, Copy, Debug, PartialEq)]
enum LightBound {
    /// At infinity: the irradiance on a surface facing it, the same everywhere.
    Infinite { e: f32 },
    /// Inside the sphere (`center`, `radius`), with intensity luminance `i_max` in its
    /// brightest direction.
    Bounded {
        center: Vec3,
        radius: f32,
        i_max: f32,
        emission: Emission,
    },
}

impl LightBound {
    fn of(light: &Light) -> Self {
        let pi = std::f32::consts::PI;
        match light {
            Light::Point(l) => Self::Bounded {
                center: l.position,
                radius: 0.0,
                i_max: luminance(&l.intensity),
                emission: Emission::Isotropic,
            },
            Light::Spot(l) => {
                let (center, axis, cos_cutoff, i_max) = l.cone();
                Self::Bounded {
                    center,
                    radius: 0.0,
                    i_max,
                    emission: Emission::Cone { axis, cos_cutoff },
                }
            }
            Light::Area(l) => {
                let b = l.shape.bounds();
                let (center, radius) = if b.is_empty() {
                    (Vec3::ZERO, 0.0)
                } else {
                    (0.5 * (b.min + b.max), 0.5 * b.diagonal().length())
                };
                let la = luminance(&l.radiance) * l.shape.area();
                match l.shape.planar_normal() {
                    // A flat emitter of area A seen along its normal: I = L·A.
                    Some(normal) => Self::Bounded {
                        center,
                        radius,
                        i_max: la,
                        emission: Emission::Cosine { normal },
                    },
                    // Any other shape: its mean projected area is A/4 (Cauchy), exact for a
                    // sphere, so I ≈ L·A/4 in every direction.
                    None => Self::Bounded {
                        center,
                        radius,
                        i_max: 0.25 * la,
                        emission: Emission::Isotropic,
                    },
                }
            }
            Light::Directional(l) => Self::Infinite {
                e: l.irradiance_luminance(),
            },
            Light::Constant(l) => Self::Infinite {
                e: pi * luminance(&l.radiance),
            },
            Light::EnvMap(l) => Self::Infinite {
                e: pi * l.mean_luminance(),
            },
        }
    }

    /// Estimated irradiance luminance at `p` on a surface facing the light.
    fn importance(&self, p: Vec3) -> f32 {
        match *self {
            Self::Infinite { e } => e,
            Self::Bounded {
                center,
                radius,
                i_max,
                emission,
            } => {
                let to_p = p - center;
                let d2 = to_p.length_squared();
                // Inside the bounding sphere the distance is unknown: clamp it to the radius
                // (pbrt-v4 `LightBounds::Importance` does the same).
                let d2_eff = d2.max(radius * radius).max(1e-12);
                let factor = match emission {
                    Emission::Isotropic => 1.0,
                    Emission::Cosine { normal } | Emission::Cone { axis: normal, .. } => {
                        let d = d2.sqrt();
                        let cos_w = if d > 0.0 { normal.dot(to_p) / d } else { 1.0 };
                        // Widen by the angle the bounding sphere subtends from p: some point
                        // of the emitter may face p better than its centre does.
                        let cos_b = if d > radius {
                            (1.0 - (radius / d).powi(2)).max(0.0).sqrt()
                        } else {
                            -1.0
                        };
                        let cos_min = cos_sub_clamped(cos_w, cos_b);
                        match emission {
                            Emission::Cone { cos_cutoff, .. } => {
                                if cos_min >= cos_cutoff {
                                    1.0
                                } else {
                                    0.0
                                }
                            }
                            _ => cos_min.max(0.0),
                        }
                    }
                };
                i_max * factor / d2_eff
            }
        }
    }
}

/// cos(max(θ_w − θ_b, 0)) from cos θ_w and cos θ_b (θ_b = π when `cos_b` = −1).
fn cos_sub_clamped(cos_w: f32, cos_b: f32) -> f32 {
    let cos_w = cos_w.clamp(-1.0, 1.0);
    if cos_b <= -1.0 || cos_w >= cos_b {
        return 1.0;
    }
    let sin_w = (1.0 - cos_w * cos_w).max(0.0).sqrt();
    let sin_b = (1.0 - cos_b * cos_b).max(0.0).sqrt();
    cos_w * cos_b + sin_w * sin_b
}

/// Discrete distribution over the scene's lights.
#[derive(Clone, Debug, PartialEq)]
pub struct LightSampler {
    /// The rule in force (`Spatial` only with at most [`MAX_SPATIAL_LIGHTS`] lights).
    kind: LightSamplerKind,
    /// Selection probability of each light (sums to 1) under the `Uniform` or `Power` rule;
    /// for `Spatial`, the power rule's (kept for reporting).
    pmf: Vec<f32>,
    /// Running sums of `pmf`; the last is exactly 1.
    cdf: Vec<f32>,
    /// Per light, what the spatial rule needs (empty unless `Spatial` with some light not
    /// at infinity).
    bounds: Vec<LightBound>,
}

/// A chosen light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampledLight {
    /// Index into the scene's lights.
    pub index: usize,
    /// Probability that it was chosen.
    pub pmf: f32,
}

impl LightSampler {
    /// The distribution of `kind` over `lights` (preprocessed, so that lights at infinity
    /// know `scene_radius`).
    #[must_use]
    pub fn new(kind: LightSamplerKind, lights: &[Light], scene_radius: f32) -> Self {
        let n = lights.len();
        let kind = if kind == LightSamplerKind::Spatial && n > MAX_SPATIAL_LIGHTS {
            LightSamplerKind::Power
        } else {
            kind
        };
        let phi: Vec<f32> = match kind {
            LightSamplerKind::Uniform => vec![1.0; n],
            LightSamplerKind::Power | LightSamplerKind::Spatial => lights
                .iter()
                .map(|l| finite_non_negative(l.power(scene_radius)))
                .collect(),
        };
        let pmf = mix_with_uniform(&phi, kind == LightSamplerKind::Uniform);
        let mut cdf = Vec::with_capacity(n);
        let mut acc = 0.0;
        for p in &pmf {
            acc += p;
            cdf.push(acc);
        }
        if let Some(last) = cdf.last_mut() {
            *last = 1.0;
        }
        // With lights at infinity only, the spatial rule is the power rule everywhere (both
        // weigh them by E): keep no bounds, and `sample`/`pmf` read the constant table.
        let mut bounds: Vec<LightBound> = if kind == LightSamplerKind::Spatial {
            lights.iter().map(LightBound::of).collect()
        } else {
            Vec::new()
        };
        if bounds
            .iter()
            .all(|b| matches!(b, LightBound::Infinite { .. }))
        {
            bounds.clear();
        }
        Self {
            kind,
            pmf,
            cdf,
            bounds,
        }
    }

    /// The rule in force (a `Spatial` request over more than `MAX_SPATIAL_LIGHTS` lights
    /// reads `Power`).
    #[must_use]
    pub fn kind(&self) -> LightSamplerKind {
        self.kind
    }

    /// Chooses a light for a shading point `p` with `u` in [0, 1); `None` without lights.
    #[must_use]
    pub fn sample(&self, p: Vec3, u: f32) -> Option<SampledLight> {
        if self.cdf.is_empty() {
            return None;
        }
        if !self.bounds.is_empty() {
            // Two passes over the lights (the importances are recomputed, bit for bit the
            // same, rather than stored): the total, then the first light whose running sum
            // of probabilities exceeds u; the last takes what rounding leaves.
            let (k, c) = self.spatial_mixture(p);
            let mut acc = 0.0;
            let last = self.bounds.len() - 1;
            for (index, b) in self.bounds.iter().enumerate() {
                let pmf = k * finite_non_negative(b.importance(p)) + c;
                acc += pmf;
                if u < acc || index == last {
                    return Some(SampledLight { index, pmf });
                }
            }
            unreachable!("the loop returns at the last light");
        }
        // First light whose running sum exceeds u.
        let index = self
            .cdf
            .partition_point(|&c| c <= u)
            .min(self.cdf.len() - 1);
        Some(SampledLight {
            index,
            pmf: self.pmf[index],
        })
    }

    /// Probability that [`Self::sample`] at `p` chooses light `index`.
    #[must_use]
    pub fn pmf(&self, p: Vec3, index: usize) -> f32 {
        if index >= self.len() {
            return 0.0;
        }
        if !self.bounds.is_empty() {
            let (k, c) = self.spatial_mixture(p);
            return k * finite_non_negative(self.bounds[index].importance(p)) + c;
        }
        self.pmf[index]
    }

    /// The power rule's probability of light `index`, whatever the rule in force (for
    /// reports such as `turbida info`).
    #[must_use]
    pub fn power_pmf(&self, index: usize) -> f32 {
        self.pmf.get(index).copied().unwrap_or(0.0)
    }

    /// (k, c) such that light i's spatial probability at `p` is k·w_i + c, w_i its
    /// importance there: k = (1 − f)/Σw, c = f/n, or (0, 1/n) when Σw is 0.
    fn spatial_mixture(&self, p: Vec3) -> (f32, f32) {
        let total: f32 = self
            .bounds
            .iter()
            .map(|b| finite_non_negative(b.importance(p)))
            .sum();
        let uniform = 1.0 / self.bounds.len() as f32;
        if total > 0.0 && total.is_finite() {
            ((1.0 - UNIFORM_FRACTION) / total, UNIFORM_FRACTION * uniform)
        } else {
            (0.0, uniform)
        }
    }

    /// Number of lights.
    #[must_use]
    pub fn len(&self) -> usize {
        self.pmf.len()
    }

    /// Whether there are no lights.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.pmf.is_empty()
    }
}

fn finite_non_negative(x: f32) -> f32 {
    if x.is_finite() { x.max(0.0) } else { 0.0 }
}

/// `(1 − f)·w_i/Σw + f/n` (f = [`UNIFORM_FRACTION`]); uniform when asked or when Σw is 0.
fn mix_with_uniform(w: &[f32], uniform_only: bool) -> Vec<f32> {
    let n = w.len();
    let uniform = 1.0 / n.max(1) as f32;
    let total: f32 = w.iter().sum();
    if uniform_only || !(total > 0.0 && total.is_finite()) {
        vec![uniform; n]
    } else {
        w.iter()
            .map(|p| (1.0 - UNIFORM_FRACTION) * p / total + UNIFORM_FRACTION * uniform)
            .collect()
    }
}

/// Luminance of a spectrum: ∫ S ȳ dλ / ∫ ȳ dλ over 360–830 nm (1 nm steps), so that a
/// constant spectrum 1 has luminance 1.
#[must_use]
pub fn luminance(s: &Spectrum) -> f32 {
    if let Spectrum::Constant(v) = s {
        return *v;
    }
    let (mut num, mut den) = (0.0f64, 0.0f64);
    let mut lambda = LAMBDA_MIN;
    while lambda <= LAMBDA_MAX {
        let y = f64::from(cie_xyz_bar(lambda).y);
        num += f64::from(s.eval(lambda)) * y;
        den += y;
        lambda += 1.0;
    }
    (num / den) as f32
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::light::{AreaLight, ConstantLight, DirectionalLight, PointLight, SpotLight};
    use crate::math::{Transform, Vec3};
    use crate::sampling::Pcg32;
    use crate::sampling::chi2::{chi2_upper_tail, pooled_chi2};
    use crate::shape::{Rectangle, Shape, Sphere};
    use std::f32::consts::PI;
    use std::sync::Arc;

    /// Fixed seed and sample count of the frequency tests.
    const SEED: u64 = 0x6c69_6768_74;
    const N_SAMPLES: usize = 200_000;
    /// Significance level of the χ² tests.
    const ALPHA: f64 = 0.01;
    /// Random shading points at which the spatial pmf is checked.
    const N_POINTS: usize = 200;

    fn preprocess(mut v: Vec<Light>) -> Vec<Light> {
        let b = crate::math::Bounds3::new(Vec3::splat(-1.0), Vec3::splat(1.0));
        for l in &mut v {
            l.preprocess(&b);
        }
        v
    }

    fn lights() -> Vec<Light> {
        preprocess(vec![
            Light::Directional(
                DirectionalLight::new(Vec3::new(0.0, -1.0, 0.0), Spectrum::Constant(6.0), 0.0)
                    .unwrap(),
            ),
            Light::Constant(ConstantLight::new(Spectrum::Constant(0.2))),
            Light::Point(PointLight::new(Vec3::ZERO, Spectrum::Constant(1.0)).unwrap()),
            // A light of zero power is still chosen, with the uniform share only.
            Light::Point(PointLight::new(Vec3::ONE, Spectrum::Constant(0.0)).unwrap()),
        ])
    }

    /// One light of every kind the spatial rule distinguishes.
    fn mixed_lights() -> Vec<Light> {
        // A 2 × 2 rectangle at z = 3 facing −z (rotated by the flip), radiance 2.
        let rect = Rectangle::new(Transform::translate(Vec3::new(0.0, 0.0, 3.0)), true).unwrap();
        let ball = Sphere::new(Vec3::new(-4.0, 0.0, 0.0), 0.5, Transform::IDENTITY, false).unwrap();
        // Spot at (5, 0, 0) pointing along its +z (render +z), cut-off 20°.
        let spot = SpotLight::new(
            Transform::translate(Vec3::new(5.0, 0.0, 0.0)),
            Spectrum::Constant(50.0),
            20.0,
            None,
        )
        .unwrap();
        preprocess(vec![
            Light::Area(AreaLight::new(
                Arc::new(Shape::Rectangle(rect)),
                Spectrum::Constant(2.0),
            )),
            Light::Area(AreaLight::new(
                Arc::new(Shape::Sphere(ball)),
                Spectrum::Constant(3.0),
            )),
            Light::Spot(spot),
            Light::Point(
                PointLight::new(Vec3::new(0.0, 4.0, 0.0), Spectrum::Constant(8.0)).unwrap(),
            ),
            Light::Constant(ConstantLight::new(Spectrum::Constant(0.1))),
        ])
    }

    #[test]
    fn power_pmf_follows_the_documented_rule_and_sums_to_one() {
        let r = 3f32.sqrt();
        let s = LightSampler::new(LightSamplerKind::Power, &lights(), r);
        let phi = [PI * r * r * 6.0, PI * r * r * PI * 0.2, 4.0 * PI, 0.0];
        let total: f32 = phi.iter().sum();
        let p = Vec3::new(0.3, -0.2, 0.9);
        for (i, phi_i) in phi.iter().enumerate() {
            let want = 0.9 * phi_i / total + 0.1 / 4.0;
            assert!(
                (s.pmf(p, i) - want).abs() < 1e-5,
                "light {i}: {} vs {want}",
                s.pmf(p, i)
            );
        }
        let sum: f32 = (0..4).map(|i| s.pmf(p, i)).sum();
        assert!((sum - 1.0).abs() < 1e-6);
        assert!(s.pmf(p, 3) > 0.0);
        let u = LightSampler::new(LightSamplerKind::Uniform, &lights(), r);
        assert!((0..4).all(|i| u.pmf(p, i) == 0.25));
    }

    /// χ² of `N_SAMPLES` choices at `p` against the pmf there; every returned probability
    /// must be the pmf of the light returned.
    fn assert_frequencies_match(s: &LightSampler, p: Vec3, stream: u64) {
        let mut rng = Pcg32::new(SEED, stream);
        let mut observed = vec![0.0f64; s.len()];
        for _ in 0..N_SAMPLES {
            let l = s.sample(p, rng.uniform()).unwrap();
            assert_eq!(l.pmf, s.pmf(p, l.index));
            observed[l.index] += 1.0;
        }
        let expected: Vec<f64> = (0..s.len())
            .map(|i| f64::from(s.pmf(p, i)) * N_SAMPLES as f64)
            .collect();
        let (chi2, dof) = pooled_chi2(&observed, &expected);
        let pv = chi2_upper_tail(chi2, dof);
        assert!(
            pv > ALPHA,
            "at {p}: χ² {chi2} with {dof} dof, p = {pv}: {observed:?} vs {expected:?}"
        );
    }

    #[test]
    fn sampled_frequencies_match_the_pmf_chi2() {
        let s = LightSampler::new(LightSamplerKind::Power, &lights(), 1.7);
        assert_frequencies_match(&s, Vec3::ZERO, 1);
        let s = LightSampler::new(LightSamplerKind::Spatial, &mixed_lights(), 10.0);
        assert_eq!(s.kind(), LightSamplerKind::Spatial);
        for (k, p) in [
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(5.0, 0.0, 4.0),
            Vec3::new(-2.0, 1.0, 0.0),
        ]
        .into_iter()
        .enumerate()
        {
            assert_frequencies_match(&s, p, 2 + k as u64);
        }
    }

    #[test]
    fn spatial_pmf_sums_to_one_and_never_starves_a_light() {
        let s = LightSampler::new(LightSamplerKind::Spatial, &mixed_lights(), 10.0);
        let n = s.len();
        let floor = UNIFORM_FRACTION / n as f32;
        let mut rng = Pcg32::new(SEED, 9);
        for _ in 0..N_POINTS {
            let p = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 20.0 - 10.0;
            let pmf: Vec<f32> = (0..n).map(|i| s.pmf(p, i)).collect();
            let sum: f32 = pmf.iter().sum();
            assert!((sum - 1.0).abs() < 1e-5, "at {p}: {pmf:?}");
            assert!(
                pmf.iter().all(|&q| q >= floor * (1.0 - 1e-5)),
                "at {p}: {pmf:?}"
            );
            // The last light takes what rounding leaves: u just below 1 chooses it.
            assert_eq!(s.sample(p, 1.0 - f32::EPSILON).unwrap().index, n - 1);
        }
    }

    #[test]
    fn spatial_importance_follows_the_documented_rule() {
        let lights = mixed_lights();
        let s = LightSampler::new(LightSamplerKind::Spatial, &lights, 10.0);
        let imp = |p: Vec3| -> Vec<f32> { s.bounds.iter().map(|b| b.importance(p)).collect() };
        // Straight below the rectangle's centre, 2 units away: I = L·A = 2·4 along the
        // normal, widened cone fully facing, d² = 4 → 2; the 0.5-radius sphere of radiance
        // 3 at d² = 17: L·A/4 / d² = 3·π·0.25/17; the spot (axis +z, at (5,0,0)) sees
        // p = (0,0,1) at 79° off axis → 0; the point lamp 8 / 17; the sky π·0.1.
        let p = Vec3::new(0.0, 0.0, 1.0);
        let w = imp(p);
        let want = [2.0, 3.0 * PI * 0.25 / 17.0, 0.0, 8.0 / 17.0, PI * 0.1];
        for (i, (a, b)) in w.iter().zip(want).enumerate() {
            assert!((a - b).abs() < 1e-5 * b.max(1.0), "light {i}: {a} vs {b}");
        }
        // Behind the one-sided rectangle (z > 3 + its bounding radius) it gets nothing.
        assert_eq!(imp(Vec3::new(0.0, 0.0, 10.0))[0], 0.0);
        // Inside the spot's cone, 3 units up its axis: I / d² = 50 / 9.
        assert!((imp(Vec3::new(5.0, 0.0, 3.0))[2] - 50.0 / 9.0).abs() < 1e-4);
        // The mixture: (1 − f) w_i / Σw + f / n.
        let total: f32 = w.iter().sum();
        for (i, wi) in w.iter().enumerate() {
            let want = (1.0 - UNIFORM_FRACTION) * wi / total + UNIFORM_FRACTION / 5.0;
            assert!((s.pmf(p, i) - want).abs() < 1e-6);
        }
    }

    #[test]
    fn spatial_falls_back_to_power_above_the_light_limit() {
        let many: Vec<Light> = (0..=MAX_SPATIAL_LIGHTS)
            .map(|i| {
                Light::Point(
                    PointLight::new(Vec3::new(i as f32, 0.0, 0.0), Spectrum::Constant(1.0))
                        .unwrap(),
                )
            })
            .collect();
        let s = LightSampler::new(LightSamplerKind::Spatial, &many, 100.0);
        assert_eq!(s.kind(), LightSamplerKind::Power);
        let s = LightSampler::new(LightSamplerKind::Spatial, &many[1..], 100.0);
        assert_eq!(s.kind(), LightSamplerKind::Spatial);
    }

    #[test]
    fn spatial_with_lights_at_infinity_only_is_the_power_rule() {
        let sky = lights()[..2].to_vec();
        let power = LightSampler::new(LightSamplerKind::Power, &sky, 1.7);
        let spatial = LightSampler::new(LightSamplerKind::Spatial, &sky, 1.7);
        assert_eq!(spatial.kind(), LightSamplerKind::Spatial);
        for p in [Vec3::ZERO, Vec3::new(3.0, -8.0, 1.0)] {
            for i in 0..2 {
                assert_eq!(spatial.pmf(p, i), power.pmf(p, i));
            }
        }
    }

    #[test]
    fn no_lights_and_unit_interval_edges() {
        for kind in [LightSamplerKind::Power, LightSamplerKind::Spatial] {
            let s = LightSampler::new(kind, &[], 1.0);
            assert!(s.sample(Vec3::ZERO, 0.5).is_none() && s.is_empty());
            assert_eq!(s.pmf(Vec3::ZERO, 0), 0.0);
        }
        let s = LightSampler::new(LightSamplerKind::Power, &lights(), 1.7);
        assert_eq!(s.sample(Vec3::ZERO, 0.0).unwrap().index, 0);
        assert_eq!(s.sample(Vec3::ZERO, 1.0 - f32::EPSILON).unwrap().index, 3);
    }

    #[test]
    fn cos_sub_clamped_is_the_cosine_of_the_clamped_difference() {
        for (w, b) in [(1.2f32, 0.3f32), (0.2, 0.5), (2.5, 1.0), (3.0, 0.1)] {
            let want = (w - b).max(0.0).cos();
            assert!(
                (cos_sub_clamped(w.cos(), b.cos()) - want).abs() < 1e-5,
                "{w} {b}"
            );
        }
        assert_eq!(cos_sub_clamped(-1.0, -1.0), 1.0);
    }

    #[test]
    fn luminance_of_a_constant_and_of_white_rgb() {
        assert_eq!(luminance(&Spectrum::Constant(2.5)), 2.5);
        let white = Spectrum::from_rgb([1.0, 1.0, 1.0], crate::spectrum::RgbKind::Illuminant);
        // A D65-shaped illuminant of RGB white has luminance 1 (to the sigmoid fit).
        assert!(
            (luminance(&white) - 1.0).abs() < 0.02,
            "{}",
            luminance(&white)
        );
    }
}
