//! The one tracking routine, [`sample_t_maj`] (pbrt-v4 `SampleT_maj`), and the estimators
//! built on it: ratio tracking (Cramer 1978; Novák et al. 2014), residual ratio tracking
//! (Novák et al. 2014, §5) and delta tracking (Woodcock et al. 1965).
//!
//! Distances are sampled with the majorant of the *hero* wavelength (index 0), as pbrt-v4;
//! the other wavelengths are carried with weights T_maj(λ)/T_maj(λ₀)-style ratios, so every
//! estimator here is unbiased at all four wavelengths as long as `σ_maj(λ₀)` > 0 wherever some
//! `σ_maj(λ)` > 0 (true for grey majorants; a spectral majorant that vanishes at λ₀ alone gives
//! the majorant transmittance `exp(−∫σ_maj)` for the others, as in pbrt-v4).

use crate::math::{Ray, Vec3};
use crate::medium::{MajorantIter, Medium, MediumProperties};
use crate::sampling::{Pcg32, sample_exponential};
use crate::spectrum::{SampledSpectrum, SampledWavelengths};
use std::ops::ControlFlow;

/// Samples tentative collisions along `ray` up to `t_max` against the medium's majorants and
/// calls `callback(p, properties, sigma_maj, T_maj, rng)` at each; `T_maj` is the majorant
/// transmittance since the previous collision (or the ray start) **relative to the hero
/// wavelength**, `T_maj(λ)/T_maj(λ₀)`, so `T_maj[0]` = 1. Returns that ratio from the last
/// collision to `t_max`, or 1 if the callback returned `Break` (pbrt-v4 `SampleT_maj`).
///
/// Why relative: every estimator divides `T_maj(λ)` by the hero's free-flight pdf factor
/// `T_maj(λ₀)`, so only the ratio matters, and for a grey majorant (the common case) it is
/// exactly 1 and costs no `exp` — 11 % of the render time of a grey cloud before. Callers may
/// keep writing `t_maj[0]` in their pdfs; it is 1.
///
/// `u` drives the first distance; later ones come from `rng`. `ray.d` need not be unit
/// length: the ray is normalised first, so σ and T are per scene unit.
pub fn sample_t_maj<F>(
    ray: &Ray,
    t_max: f32,
    u: f32,
    rng: &mut Pcg32,
    wl: &SampledWavelengths,
    medium: &Medium,
    callback: F,
) -> SampledSpectrum
where
    F: FnMut(
        Vec3,
        &MediumProperties,
        SampledSpectrum,
        SampledSpectrum,
        &mut Pcg32,
    ) -> ControlFlow<()>,
{
    sample_t_maj_with(
        ray,
        t_max,
        u,
        rng,
        wl,
        medium,
        |p| medium.sample_point(p, wl),
        callback,
    )
}

/// [`sample_t_maj`] with what the callback reads at each tentative collision chosen by
/// `probe(p)`: transmittance estimators need σt alone ([`Medium::sigma_t_point`]), which
/// skips the albedo and emission lookups that most tentative collisions never use.
#[allow(clippy::too_many_arguments)]
pub fn sample_t_maj_with<P, G, F>(
    ray: &Ray,
    t_max: f32,
    u: f32,
    rng: &mut Pcg32,
    wl: &SampledWavelengths,
    medium: &Medium,
    probe: G,
    callback: F,
) -> SampledSpectrum
where
    G: FnMut(Vec3) -> P,
    F: FnMut(Vec3, &P, SampledSpectrum, SampledSpectrum, &mut Pcg32) -> ControlFlow<()>,
{
    sample_t_maj_to_surface(ray, t_max, u, rng, wl, medium, |_| None, probe, callback)
}

/// [`sample_t_maj_with`] for a flight that ends at the first surface along the ray, which
/// is found only as far as the flight needs it: `surface_before(t)` returns the distance
/// (in `ray`'s parameter, as `t`) of a surface hit before `t`, if there is one; it is asked
/// with non-decreasing `t`. The walk stops there, with `T_maj` up to the surface, the same
/// result as passing that distance as `t_max`: tentative collisions are drawn in order, and
/// the first one past the surface only says that the flight reached it.
///
/// Why: a flight in a dense medium usually scatters long before the next surface, and a
/// scene query bounded by the first tentative collision visits only the BVH nodes near the
/// ray's origin (a ray inside a closed mesh otherwise traverses to its far side). For a
/// majorant that is not grey, `T_maj` depends on where the flight ends, so the surface is
/// asked for at each segment end as well.
#[allow(clippy::too_many_arguments)]
pub fn sample_t_maj_to_surface<P, S, G, F>(
    ray: &Ray,
    t_max: f32,
    u: f32,
    rng: &mut Pcg32,
    wl: &SampledWavelengths,
    medium: &Medium,
    surface_before: S,
    probe: G,
    callback: F,
) -> SampledSpectrum
where
    S: FnMut(f32) -> Option<f32>,
    G: FnMut(Vec3) -> P,
    F: FnMut(Vec3, &P, SampledSpectrum, SampledSpectrum, &mut Pcg32) -> ControlFlow<()>,
{
    sample_flight_to_surface(
        ray,
        t_max,
        u,
        rng,
        |ray, t_max| medium.majorants(ray, t_max, wl),
        surface_before,
        probe,
        callback,
    )
}

/// [`sample_t_maj_to_surface`] against the segments `majorants(unit_ray, t_max)` gives
/// instead of a medium's own: a flight may be tracked against a coefficient other than the
/// medium's σ_maj (for a homogeneous medium, σs alone, with absorption carried as a weight by
/// the caller; see `volpath`'s *Absorption as a weight*).
#[allow(clippy::too_many_arguments)]
pub fn sample_flight_to_surface<'m, M, P, S, G, F>(
    ray: &Ray,
    t_max: f32,
    u: f32,
    rng: &mut Pcg32,
    majorants: M,
    mut surface_before: S,
    mut probe: G,
    mut callback: F,
) -> SampledSpectrum
where
    M: FnOnce(&Ray, f32) -> MajorantIter<'m>,
    S: FnMut(f32) -> Option<f32>,
    G: FnMut(Vec3) -> P,
    F: FnMut(Vec3, &P, SampledSpectrum, SampledSpectrum, &mut Pcg32) -> ControlFlow<()>,
{
    // Work with distances: t_max scales by |d| (pbrt-v4 does the same).
    let len = ray.d.length();
    if !(len.is_finite() && len > 0.0) || t_max.is_nan() {
        return SampledSpectrum::ONE;
    }
    let t_max = t_max * len;
    let ray = Ray::new(ray.o, ray.d / len);
    // The surface before distance `t` along the unit ray.
    let mut surface_before = |t: f32| surface_before(t / len).map(|ts| ts * len);
    // Optical depth (at the hero wavelength) left to the next tentative collision, Exp(1):
    // one draw per collision, not one per majorant segment. The exponential is memoryless,
    // so the depth a flight has not used up in one segment carries over to the next with the
    // same distribution as a fresh draw (pbrt-v4 draws afresh per segment; on the 16³
    // majorant grid of a cloud that was a logarithm and a random number per cell crossed).
    let mut tau = sample_exponential(u, 1.0);
    let mut t_maj = SampledSpectrum::ONE;
    for seg in majorants(&ray, t_max) {
        // An infinite segment of zero majorant contributes exp(0) = 1, not exp(NaN).
        let span = |t0: f32| {
            let dt = seg.t_max - t0;
            if dt.is_finite() { dt } else { f32::MAX }
        };
        // exp(−(σ_maj(λ) − σ_maj(λ₀))·dt): 1 for a grey majorant, without an exp.
        let sigma_rel = seg.sigma_maj - SampledSpectrum::splat(seg.sigma_maj[0]);
        let grey = sigma_rel.is_zero();
        let rel = |dt: f32| {
            if grey {
                SampledSpectrum::ONE
            } else {
                // Capped: a hero majorant above another λ's grows the ratio with distance;
                // e^80 keeps it finite (such a flight has probability < e^-80 anyway).
                (-(sigma_rel * dt))
                    .zip(SampledSpectrum::splat(80.0), f32::min)
                    .exp()
            }
        };
        // Where a non-grey T_maj must stop: a surface inside this segment.
        let surface_in_segment = |surface_before: &mut dyn FnMut(f32) -> Option<f32>| {
            if grey {
                None
            } else {
                surface_before(seg.t_max)
            }
        };
        if seg.sigma_maj[0] == 0.0 {
            // No tentative collisions at the hero wavelength; carry the others' T_maj.
            if let Some(ts) = surface_in_segment(&mut surface_before) {
                return t_maj * rel((ts - seg.t_min).max(0.0));
            }
            t_maj *= rel(span(seg.t_min));
            continue;
        }
        let sigma_0 = seg.sigma_maj[0];
        let mut t_min = seg.t_min;
        loop {
            let t = t_min + tau / sigma_0;
            if t < seg.t_max {
                if let Some(ts) = surface_before(t) {
                    // The flight reaches the surface first.
                    return t_maj * rel((ts - t_min).max(0.0));
                }
                t_maj *= rel(t - t_min);
                let p = ray.at(t);
                let mp = probe(p);
                if callback(p, &mp, seg.sigma_maj, t_maj, rng).is_break() {
                    return SampledSpectrum::ONE;
                }
                t_maj = SampledSpectrum::ONE;
                t_min = t;
                tau = sample_exponential(rng.uniform(), 1.0);
            } else {
                if let Some(ts) = surface_in_segment(&mut surface_before) {
                    return t_maj * rel((ts - t_min).max(0.0));
                }
                // The segment used σ_maj·Δt of the depth (never below 0 from rounding).
                let dt = span(t_min);
                tau = (tau - sigma_0 * dt).max(0.0);
                t_maj *= rel(dt);
                break;
            }
        }
    }
    t_maj
}

/// What a flight of [`sample_flight_to_surface`] against `majorants` does between the ray
/// start and `t_s` (in `ray`'s parameter) when it draws no tentative collision there:
/// `(P, T_maj)`, the probability exp(−∫σ_maj(λ₀)) of drawing none and the ratio
/// exp(−∫(σ_maj(λ) − σ_maj(λ₀))) that the flight then returns (capped as there).
///
/// Where every tentative collision ends the flight (a medium without null collisions), `P`
/// is the probability that the flight reaches a surface at `t_s`, so a term the flight would
/// score there can be scored with weight `P` instead (see `volpath`'s *Expected emission*).
pub fn free_flight<'m, M>(ray: &Ray, t_s: f32, majorants: M) -> (f32, SampledSpectrum)
where
    M: FnOnce(&Ray, f32) -> MajorantIter<'m>,
{
    let len = ray.d.length();
    if !(len.is_finite() && len > 0.0) || t_s.is_nan() {
        return (1.0, SampledSpectrum::ONE);
    }
    let ray = Ray::new(ray.o, ray.d / len);
    let mut tau_0 = 0.0f32;
    let mut tau_rel = SampledSpectrum::ZERO;
    for seg in majorants(&ray, t_s * len) {
        let dt = seg.t_max - seg.t_min;
        if seg.sigma_maj.is_zero() || !(dt > 0.0) {
            continue;
        }
        tau_0 += seg.sigma_maj[0] * dt;
        tau_rel += (seg.sigma_maj - SampledSpectrum::splat(seg.sigma_maj[0])) * dt;
    }
    let ratio = if tau_rel.is_zero() {
        SampledSpectrum::ONE
    } else {
        (-tau_rel).zip(SampledSpectrum::splat(80.0), f32::min).exp()
    };
    ((-tau_0).exp(), ratio)
}

/// Control variate for [`transmittance_ratio_tracking`].
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum ControlVariate {
    /// Plain ratio tracking against `σ_maj`.
    #[default]
    None,
    /// Residual ratio tracking (Novák et al. 2014, §5) with control `σ_c` = `f·σ_maj` per
    /// majorant segment, f in [0, 1]: `exp(−σ_c·Δt)` is analytic, and the residual σt − `σ_c` ∈
    /// [−`σ_c`, `σ_maj` − `σ_c`] is tracked against μ = `max(σ_c`, `σ_maj` − `σ_c`), so f = ½ halves the
    /// density lookups. Weights 1 − (σt − `σ_c)/μ` lie in [0, 2]: unbiased, never negative.
    MajorantFraction(f32),
}

/// Unbiased transmittance estimate along `ray` over `[0, t_max]` by ratio tracking, at all
/// four wavelengths (pbrt-v4 `TraceTransmittance` without its MIS bookkeeping):
/// T̂ = `Π_i` `T_maj,i(λ)·σ_n(x_i`, `λ)/(T_maj,i(λ₀)·σ_maj(λ₀)`) · `T_maj,end(λ)/T_maj,end(λ₀)`.
pub fn transmittance_ratio_tracking(
    ray: &Ray,
    t_max: f32,
    rng: &mut Pcg32,
    wl: &SampledWavelengths,
    medium: &Medium,
    control: ControlVariate,
) -> SampledSpectrum {
    match control {
        ControlVariate::None => {
            let mut t_ray = SampledSpectrum::ONE;
            let u = rng.uniform();
            let t_maj = sample_t_maj_with(
                ray,
                t_max,
                u,
                rng,
                wl,
                medium,
                |p| medium.sigma_t_point(p, wl),
                |_, sigma_t, sigma_maj, t_maj, _| {
                    let sigma_n = (sigma_maj - *sigma_t).clamp_zero();
                    let pdf = t_maj[0] * sigma_maj[0];
                    t_ray *= (t_maj * sigma_n).safe_div(SampledSpectrum::splat(pdf));
                    if t_ray.is_zero() {
                        ControlFlow::Break(())
                    } else {
                        ControlFlow::Continue(())
                    }
                },
            );
            t_ray * t_maj.safe_div(SampledSpectrum::splat(t_maj[0]))
        }
        ControlVariate::MajorantFraction(f) => {
            residual_ratio_tracking(ray, t_max, rng, wl, medium, f)
        }
    }
}

/// Residual ratio tracking (see [`ControlVariate::MajorantFraction`]). Its own loop, since the
/// tentative collisions follow μ rather than `σ_maj`.
fn residual_ratio_tracking(
    ray: &Ray,
    t_max: f32,
    rng: &mut Pcg32,
    wl: &SampledWavelengths,
    medium: &Medium,
    f: f32,
) -> SampledSpectrum {
    let f = if f.is_finite() {
        f.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let len = ray.d.length();
    if !(len.is_finite() && len > 0.0) || t_max.is_nan() {
        return SampledSpectrum::ONE;
    }
    let t_max = t_max * len;
    let ray = Ray::new(ray.o, ray.d / len);
    let mut t_ray = SampledSpectrum::ONE;
    for seg in medium.majorants(&ray, t_max, wl) {
        let sigma_c = f * seg.sigma_maj;
        let mu = sigma_c.zip(seg.sigma_maj - sigma_c, f32::max);
        let span = |t0: f32| {
            let dt = seg.t_max - t0;
            if dt.is_finite() { dt } else { f32::MAX }
        };
        // Control variate: its transmittance is exact.
        t_ray *= (-(sigma_c * span(seg.t_min))).exp();
        if mu[0] == 0.0 {
            // No collisions at λ₀: the others get the majorant transmittance (as pbrt-v4).
            t_ray *= (-((seg.sigma_maj - sigma_c) * span(seg.t_min))).exp();
            continue;
        }
        let mut t_min = seg.t_min;
        loop {
            let t = t_min + sample_exponential(rng.uniform(), mu[0]);
            if t >= seg.t_max {
                let t_mu = (-(mu * span(t_min))).exp();
                t_ray *= t_mu.safe_div(SampledSpectrum::splat(t_mu[0]));
                break;
            }
            let t_mu = (-(mu * (t - t_min))).exp();
            let sigma_t = medium.sigma_t_point(ray.at(t), wl);
            // Novák et al. 2014, eq. 12: weight 1 − (σt − σ_c)/μ per collision.
            let sigma_n = (mu - (sigma_t - sigma_c)).clamp_zero();
            t_ray *= (t_mu * sigma_n).safe_div(SampledSpectrum::splat(t_mu[0] * mu[0]));
            if t_ray.is_zero() {
                return t_ray;
            }
            t_min = t;
        }
    }
    t_ray
}

/// Delta-tracking (track-length) transmittance estimate: 0 if a real collision happens at the
/// hero wavelength, else the spectral weights that make the other wavelengths unbiased too
/// (1 at λ₀). Null collisions happen with probability `σ_n(λ₀)/σ_maj(λ₀)`.
pub fn transmittance_delta_tracking(
    ray: &Ray,
    t_max: f32,
    rng: &mut Pcg32,
    wl: &SampledWavelengths,
    medium: &Medium,
) -> SampledSpectrum {
    let mut weight = SampledSpectrum::ONE;
    let mut absorbed = false;
    let u = rng.uniform();
    let t_maj = sample_t_maj_with(
        ray,
        t_max,
        u,
        rng,
        wl,
        medium,
        |p| medium.sigma_t_point(p, wl),
        |_, sigma_t, sigma_maj, t_maj, rng| {
            let sigma_n = (sigma_maj - *sigma_t).clamp_zero();
            if rng.uniform() >= sigma_n[0] / sigma_maj[0] {
                absorbed = true;
                return ControlFlow::Break(());
            }
            // Null event: pdf T_maj(λ₀)·σ_n(λ₀); contribution T_maj(λ)·σ_n(λ).
            weight *= (t_maj * sigma_n).safe_div(SampledSpectrum::splat(t_maj[0] * sigma_n[0]));
            ControlFlow::Continue(())
        },
    );
    if absorbed {
        return SampledSpectrum::ZERO;
    }
    weight * t_maj.safe_div(SampledSpectrum::splat(t_maj[0]))
}

/// Result of [`delta_tracking`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FreeFlight {
    /// A real collision at ray parameter `t` (of the ray as given), point `p`.
    Collision {
        /// Ray parameter of the collision.
        t: f32,
        /// Render-space point.
        p: Vec3,
        /// The coefficients there.
        properties: MediumProperties,
    },
    /// No real collision before `t_max`.
    Escaped,
}

/// Analogue free-flight sampling at the hero wavelength (delta tracking): the first real
/// collision, distributed as σt(λ₀)(t)·T(λ₀)(t), or escape with probability T(λ₀).
pub fn delta_tracking(
    ray: &Ray,
    t_max: f32,
    rng: &mut Pcg32,
    wl: &SampledWavelengths,
    medium: &Medium,
) -> FreeFlight {
    let mut out = FreeFlight::Escaped;
    let len = ray.d.length();
    let u = rng.uniform();
    sample_t_maj(
        ray,
        t_max,
        u,
        rng,
        wl,
        medium,
        |p, mp, sigma_maj, _, rng| {
            if rng.uniform() < mp.sigma_t()[0] / sigma_maj[0] {
                let t = (p - ray.o).length() / len;
                out = FreeFlight::Collision {
                    t,
                    p,
                    properties: *mp,
                };
                return ControlFlow::Break(());
            }
            ControlFlow::Continue(())
        },
    );
    out
}

#[cfg(test)]
mod tests {
    //! Estimator unbiasedness (STYLE.md test catalogue, row 6): the mean of each
    //! transmittance estimator along several rays must lie within `K_SIGMA` standard errors of
    //! exp(−∫σt dt) computed in closed form.
    use super::*;
    use crate::math::{Bounds3, Transform};
    use crate::medium::{
        DEFAULT_MAJORANT_RES, Density, GridAlbedo, GridMedium, GridMediumDesc, GridSigmaT,
        HeightFog, HomogeneousMedium, OutsideBounds, ProceduralMedium, VoxelGrid,
    };
    use crate::spectrum::Spectrum;

    /// Estimates per ray and estimator.
    const N: usize = 20_000;
    /// Acceptance band in standard errors (false-alarm rate 0.27 % per comparison).
    const K_SIGMA: f64 = 3.0;
    /// Absolute slack for zero-variance cases (f32 rounding of the estimate).
    const ABS_TOL: f64 = 1e-5;
    /// Fixed seed of every test.
    const SEED: u64 = 0x7475_7262;
    /// Largest allowed gap between the grid's reconstructed optical depth and the closed form
    /// of the continuous Gaussian it samples (trilinear discretisation, res 96).
    const GAUSS_DISCRETISATION_TOL: f64 = 2e-3;

    fn wl() -> SampledWavelengths {
        SampledWavelengths::fixed([420.0, 510.0, 600.0, 690.0])
    }

    /// An estimator under test: (ray, `t_max`, rng, medium) → T̂.
    type Estimator = fn(&Ray, f32, &mut Pcg32, &Medium) -> SampledSpectrum;

    /// The three estimators under test.
    fn estimators() -> [(&'static str, Estimator); 3] {
        [
            ("ratio", |r, t, g, m| {
                transmittance_ratio_tracking(r, t, g, &wl(), m, ControlVariate::None)
            }),
            ("residual", |r, t, g, m| {
                transmittance_ratio_tracking(
                    r,
                    t,
                    g,
                    &wl(),
                    m,
                    ControlVariate::MajorantFraction(0.5),
                )
            }),
            ("delta", |r, t, g, m| {
                transmittance_delta_tracking(r, t, g, &wl(), m)
            }),
        ]
    }

    /// Checks every estimator on every (ray, `t_max`, exact T per wavelength); `check_all`
    /// tests all 4 wavelengths, else only the hero one.
    fn check(name: &str, medium: &Medium, cases: &[(Ray, f32, [f64; 4])], check_all: bool) {
        for (est_name, est) in estimators() {
            let mut rng = Pcg32::new(SEED, 7);
            for (k, (ray, t_max, exact)) in cases.iter().enumerate() {
                let (mut s, mut s2) = ([0.0_f64; 4], [0.0_f64; 4]);
                for _ in 0..N {
                    let t = est(ray, *t_max, &mut rng, medium);
                    for i in 0..4 {
                        s[i] += f64::from(t[i]);
                        s2[i] += f64::from(t[i]) * f64::from(t[i]);
                    }
                }
                let n = N as f64;
                for i in 0..if check_all { 4 } else { 1 } {
                    let mean = s[i] / n;
                    let se = ((s2[i] / n - mean * mean).max(0.0) / (n - 1.0)).sqrt();
                    let z = (mean - exact[i]).abs();
                    println!(
                        "{name} {est_name} ray {k} λ{i}: mean {mean:.5} exact {:.5} se {se:.2e}",
                        exact[i]
                    );
                    assert!(
                        z <= K_SIGMA * se + ABS_TOL,
                        "{name}/{est_name} ray {k} λ{i}: mean {mean} vs exact {} (se {se})",
                        exact[i]
                    );
                }
            }
        }
    }

    fn ray(o: [f32; 3], d: [f32; 3]) -> Ray {
        Ray::new(Vec3::from(o), Vec3::from(d).normalize())
    }

    /// σt rising linearly from 0.3 at 360 nm to 1.8 at 830 nm (a chromatic majorant).
    fn chromatic_sigma_t() -> Spectrum {
        Spectrum::PiecewiseLinear {
            lambda: vec![360.0, 830.0],
            value: vec![0.3, 1.8],
        }
    }

    /// A homogeneous medium of σt [`chromatic_sigma_t`] and albedo 0.6.
    fn chromatic_homogeneous() -> Medium {
        Medium::Homogeneous(
            HomogeneousMedium::from_sigma_t_albedo(
                chromatic_sigma_t(),
                Spectrum::Constant(0.6),
                1.0,
            )
            .unwrap(),
        )
    }

    /// A 32 × 8 × 8 grid of density u.x (at voxel centres) times `sigma_t`, vacuum outside.
    fn ramp_grid(sigma_t: Spectrum) -> Medium {
        let density = VoxelGrid::from_fn("ramp", [32, 8, 8], |u| u.x).unwrap();
        let mut desc = GridMediumDesc::new(
            GridSigmaT::Density { density, sigma_t },
            GridAlbedo::Constant(Spectrum::Constant(0.5)),
        );
        desc.outside = OutsideBounds::Vacuum;
        Medium::Grid(GridMedium::new(desc).unwrap())
    }

    #[test]
    fn homogeneous_chromatic_beer_lambert() {
        // σt varies with λ, so the hero-wavelength weights of the other three are exercised.
        let sigma_t = chromatic_sigma_t();
        let m = chromatic_homogeneous();
        let cases: Vec<_> = [0.3_f32, 1.0, 2.5]
            .iter()
            .map(|&l| {
                let ex = wl()
                    .lambda
                    .map(|lam| (-f64::from(sigma_t.eval(lam)) * f64::from(l)).exp());
                // A non-unit direction: t_max is in the ray's own parameter.
                (Ray::new(Vec3::ZERO, Vec3::new(0.0, 2.0, 0.0)), l / 2.0, ex)
            })
            .collect();
        check("homogeneous", &m, &cases, true);
    }

    /// Every event of one walk: the callback's (p, σ_maj, T_maj), then the returned T_maj.
    type Trace = Vec<[f32; 12]>;

    /// The walk of [`sample_t_maj_to_surface`] with a surface at `d` (found by queries that
    /// record their bounds) against [`sample_t_maj_with`] with `t_max` = `d`: the same
    /// collisions, weights and result, bit for bit, and queries asked in non-decreasing order.
    fn lazy_walk_matches(name: &str, medium: &Medium, ray: &Ray, d: f32) {
        const N_WALKS: usize = 2000;
        let record = |trace: &mut Trace, p: Vec3, sm: SampledSpectrum, tm: SampledSpectrum| {
            trace.push([
                p.x, p.y, p.z, sm[0], sm[1], sm[2], sm[3], tm[0], tm[1], tm[2], tm[3], 0.0,
            ]);
        };
        // A walk stops at its second real-or-null decision half the time, to exercise Break.
        let decide = |rng: &mut Pcg32| {
            if rng.uniform() < 0.3 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        };
        let (mut rng_a, mut rng_b) = (Pcg32::new(SEED, 3), Pcg32::new(SEED, 3));
        let (mut queries, mut reached) = (0, 0);
        for _ in 0..N_WALKS {
            let u = rng_a.uniform();
            assert_eq!(u.to_bits(), rng_b.uniform().to_bits());
            let (mut ta, mut tb) = (Trace::new(), Trace::new());
            let mut asked: Vec<f32> = Vec::new();
            let end_a = sample_t_maj_to_surface(
                ray,
                f32::INFINITY,
                u,
                &mut rng_a,
                &wl(),
                medium,
                |t| {
                    asked.push(t);
                    (d < t).then_some(d)
                },
                |p| medium.sigma_t_point(p, &wl()),
                |p, _, sm, tm, rng| {
                    record(&mut ta, p, sm, tm);
                    decide(rng)
                },
            );
            let end_b = sample_t_maj_with(
                ray,
                d,
                u,
                &mut rng_b,
                &wl(),
                medium,
                |p| medium.sigma_t_point(p, &wl()),
                |p, _, sm, tm, rng| {
                    record(&mut tb, p, sm, tm);
                    decide(rng)
                },
            );
            record(&mut ta, Vec3::ZERO, end_a, end_a);
            record(&mut tb, Vec3::ZERO, end_b, end_b);
            let bits = |t: &Trace| t.iter().flatten().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&ta), bits(&tb), "{name}: walks differ");
            assert!(
                asked.windows(2).all(|w| w[0] <= w[1]),
                "{name}: queries {asked:?}"
            );
            queries += asked.len();
            reached += usize::from(asked.iter().any(|&t| d < t));
        }
        // Both outcomes occur: flights that end in the medium and flights that reach d.
        assert!(
            queries > 0 && reached > N_WALKS / 20 && reached < N_WALKS,
            "{name}: {reached}"
        );
    }

    #[test]
    fn lazy_surface_walk_equals_the_walk_to_that_surface() {
        let up = ray([0.0; 3], [0.0, 1.0, 0.0]);
        lazy_walk_matches("homogeneous", &chromatic_homogeneous(), &up, 1.3);
        for (name, sigma_t) in [
            ("grey grid", Spectrum::Constant(4.0)),
            ("chromatic grid", chromatic_sigma_t()),
        ] {
            let r = ray([0.05, 0.2, 0.3], [1.0, 0.3, 0.2]);
            lazy_walk_matches(name, &ramp_grid(sigma_t), &r, 0.6);
        }
    }

    #[test]
    fn linear_ramp_grid() {
        // density = u.x at voxel centres; trilinear reproduces it exactly on
        // [½/res, 1 − ½/res], where every test ray stays.
        const SIGMA: f32 = 4.0;
        let m = ramp_grid(Spectrum::Constant(SIGMA));
        let cases: Vec<_> = [
            ([0.05, 0.2, 0.3], [1.0, 0.3, 0.2], 0.8),
            ([0.9, 0.5, 0.5], [-1.0, 0.1, -0.2], 0.7),
            ([0.3, 0.1, 0.9], [0.2, 0.9, -0.8], 1.0),
        ]
        .iter()
        .map(|&(o, d, l)| {
            let r = ray(o, d);
            let tau = f64::from(SIGMA)
                * (f64::from(r.o.x) * f64::from(l) + 0.5 * f64::from(r.d.x) * f64::from(l * l));
            (r, l, [(-tau).exp(); 4])
        })
        .collect();
        check("ramp", &m, &cases, true);
    }

    #[test]
    fn exponential_height_fog() {
        const A: f32 = 3.0;
        const B: f32 = 2.0;
        let fog = HeightFog::new(A, B, Vec3::Y).unwrap();
        let bounds = Bounds3::new(Vec3::ZERO, Vec3::ONE);
        let sigma = Spectrum::Constant(0.5);
        let m = ProceduralMedium::new(
            Density::HeightFog(fog),
            sigma.clone(),
            sigma,
            1.0,
            bounds,
            Transform::IDENTITY,
            DEFAULT_MAJORANT_RES,
        )
        .unwrap();
        let m = Medium::Procedural(m);
        let cases: Vec<_> = [
            ([0.1, 0.05, 0.5], [1.0, 1.0, 0.0]),
            ([0.5, 0.9, 0.2], [0.1, -1.0, 0.6]),
            ([0.2, 0.3, 0.1], [1.0, 0.0, 0.8]),
        ]
        .iter()
        .map(|&(o, d)| {
            let r = ray(o, d);
            // Exit distance from the unit cube.
            let (_, l) = bounds.intersect(r.o, r.d.recip(), f32::INFINITY).unwrap();
            let l = l.min(2.0) * 0.999;
            let (a, b, y0, dy, l64) = (
                f64::from(A),
                f64::from(B),
                f64::from(r.o.y),
                f64::from(r.d.y),
                f64::from(l),
            );
            let tau = if dy.abs() < 1e-9 {
                a * (-b * y0).exp() * l64
            } else {
                a * (-b * y0).exp() * (1.0 - (-b * dy * l64).exp()) / (b * dy)
            };
            (r, l, [(-tau).exp(); 4])
        })
        .collect();
        check("height fog", &m, &cases, true);
    }

    /// erf(x), Abramowitz & Stegun 7.1.26 (|error| ≤ 1.5e-7).
    fn erf(x: f64) -> f64 {
        let t = 1.0 / (1.0 + 0.327_591_1 * x.abs());
        let y = 1.0
            - (((((1.061_405_429 * t - 1.453_152_027) * t) + 1.421_413_741) * t - 0.284_496_736)
                * t
                + 0.254_829_592)
                * t
                * (-x * x).exp();
        y.copysign(x)
    }

    #[test]
    fn gaussian_blob_grid() {
        const PEAK: f64 = 6.0;
        const S: f64 = 0.15;
        let c = Vec3::splat(0.5);
        let g =
            |p: Vec3| (PEAK * (-f64::from((p - c).length_squared()) / (2.0 * S * S)).exp()) as f32;
        let density = VoxelGrid::from_fn("gaussian", [96; 3], g).unwrap();
        let mut desc = GridMediumDesc::new(
            GridSigmaT::Density {
                density,
                sigma_t: Spectrum::Constant(1.0),
            },
            GridAlbedo::Constant(Spectrum::Constant(0.9)),
        );
        desc.outside = OutsideBounds::Vacuum;
        let grid = GridMedium::new(desc).unwrap();
        let m = Medium::Grid(grid);
        let cases: Vec<_> = [
            ([0.0, 0.5, 0.5], [1.0, 0.0, 0.0], 1.0),
            ([0.05, 0.1, 0.3], [1.0, 0.9, 0.3], 1.2),
            ([0.8, 0.3, 0.9], [-0.5, 0.4, -0.9], 0.9),
        ]
        .iter()
        .map(|&(o, d, l)| {
            let r = ray(o, d);
            let oc = (r.o - c).as_dvec3();
            let beta = r.d.as_dvec3().dot(oc);
            let rho2 = oc.length_squared() - beta * beta;
            let k = S * std::f64::consts::SQRT_2;
            let l64 = f64::from(l);
            let tau = PEAK
                * (-rho2 / (2.0 * S * S)).exp()
                * S
                * (std::f64::consts::PI / 2.0).sqrt()
                * (erf((l64 + beta) / k) - erf(beta / k));
            // The grid reconstructs a sampled Gaussian: bound that bias by quadrature.
            let steps = 4000;
            let h = l64 / f64::from(steps);
            let quad: f64 = (0..steps)
                .map(|i| {
                    let t = (f64::from(i) + 0.5) * h;
                    f64::from(m.sample_point(r.at(t as f32), &wl()).sigma_t()[0]) * h
                })
                .sum();
            println!("gaussian: τ closed form {tau:.5}, grid quadrature {quad:.5}");
            assert!(
                (quad - tau).abs() < GAUSS_DISCRETISATION_TOL * tau.max(1.0),
                "grid bias {quad} vs {tau}"
            );
            (r, l, [(-tau).exp(); 4])
        })
        .collect();
        check("gaussian", &m, &cases, false);
    }

    #[test]
    fn delta_tracking_escape_rate_matches_transmittance() {
        const SIGMA_T: f32 = 1.3;
        const L: f32 = 0.8;
        let m = Medium::Homogeneous(
            HomogeneousMedium::from_sigma_a_s(
                Spectrum::Constant(0.3),
                Spectrum::Constant(1.0),
                1.0,
            )
            .unwrap(),
        );
        let mut rng = Pcg32::new(SEED, 3);
        let r = ray([0.0; 3], [0.0, 0.0, 1.0]);
        let (mut escaped, mut t_sum, mut hits) = (0usize, 0.0_f64, 0usize);
        for _ in 0..N {
            match delta_tracking(&r, L, &mut rng, &wl(), &m) {
                FreeFlight::Escaped => escaped += 1,
                FreeFlight::Collision { t, .. } => {
                    assert!((0.0..L).contains(&t));
                    t_sum += f64::from(t);
                    hits += 1;
                }
            }
        }
        let p = (-f64::from(SIGMA_T * L)).exp();
        let phat = escaped as f64 / N as f64;
        let se = (p * (1.0 - p) / N as f64).sqrt();
        assert!((phat - p).abs() <= K_SIGMA * se, "escape {phat} vs {p}");
        // Mean collision distance of the truncated exponential.
        let (s, l) = (f64::from(SIGMA_T), f64::from(L));
        let mean_t = 1.0 / s - l * (-s * l).exp() / (1.0 - (-s * l).exp());
        // Popoviciu: any distribution on [0, L] has sd ≤ L/2.
        let sd = l / 2.0;
        assert!(
            (t_sum / hits as f64 - mean_t).abs() <= K_SIGMA * sd / (hits as f64).sqrt(),
            "mean t"
        );
    }

    #[test]
    fn callback_break_returns_one_and_stops() {
        let m = Medium::Homogeneous(
            HomogeneousMedium::from_sigma_a_s(
                Spectrum::Constant(5.0),
                Spectrum::Constant(0.0),
                1.0,
            )
            .unwrap(),
        );
        let mut rng = Pcg32::new(SEED, 1);
        let mut calls = 0;
        let t = sample_t_maj(
            &ray([0.0; 3], [1.0, 0.0, 0.0]),
            100.0,
            0.5,
            &mut rng,
            &wl(),
            &m,
            |_, _, _, _, _| {
                calls += 1;
                ControlFlow::Break(())
            },
        );
        assert_eq!((calls, t), (1, SampledSpectrum::ONE));
    }

    /// [`free_flight`] against the flights it describes: in a chromatic homogeneous medium
    /// (no null collisions, so every tentative collision ends the flight), the share of `N`
    /// flights of [`sample_t_maj_to_surface`] that reach a surface at distance d is `P`
    /// within `K_SIGMA` binomial standard errors, and each returns `T_maj` = the ratio.
    /// The ray direction is not unit length, as in the other tests.
    #[test]
    fn free_flight_is_the_pass_probability_of_a_flight() {
        let m = chromatic_homogeneous();
        assert!(!m.has_null_collisions());
        let sigma_t = chromatic_sigma_t();
        let mut rng = Pcg32::new(SEED, 11);
        for d in [0.2_f32, 0.9, 2.0] {
            let ray = Ray::new(Vec3::ZERO, Vec3::new(0.0, 0.0, 2.0));
            let t_s = d / 2.0;
            let (p, ratio) = free_flight(&ray, t_s, |r, tm| m.majorants(r, tm, &wl()));
            let lam = wl().lambda;
            let exact_p = (-f64::from(sigma_t.eval(lam[0])) * f64::from(d)).exp();
            assert!(
                (f64::from(p) - exact_p).abs() < 1e-5,
                "d {d}: P {p} vs {exact_p}"
            );
            for i in 0..4 {
                let exact = (-(f64::from(sigma_t.eval(lam[i])) - f64::from(sigma_t.eval(lam[0])))
                    * f64::from(d))
                .exp();
                assert!(
                    (f64::from(ratio[i]) - exact).abs() < 1e-5 * exact.max(1.0),
                    "d {d} λ{i}: ratio {} vs {exact}",
                    ratio[i]
                );
            }
            let mut passed = 0usize;
            for _ in 0..N {
                let mut collided = false;
                let u = rng.uniform();
                let t_maj = sample_t_maj_to_surface(
                    &ray,
                    f32::INFINITY,
                    u,
                    &mut rng,
                    &wl(),
                    &m,
                    |t| (t_s < t).then_some(t_s),
                    |_| (),
                    |_, (), _, _, _| {
                        collided = true;
                        ControlFlow::Break(())
                    },
                );
                if !collided {
                    passed += 1;
                    for i in 0..4 {
                        assert!((t_maj[i] - ratio[i]).abs() <= 1e-5 * ratio[i].max(1.0));
                    }
                }
            }
            let n = N as f64;
            let share = passed as f64 / n;
            let se = (exact_p * (1.0 - exact_p) / n).sqrt();
            assert!(
                (share - exact_p).abs() <= K_SIGMA * se,
                "d {d}: {passed} of {N} flights passed, share {share:.4} vs P {exact_p:.4} (se {se:.1e})"
            );
        }
    }
}
