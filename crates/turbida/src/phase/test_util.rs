//! Shared statistical and quadrature checks for the phase-function tests. Seeds, sample counts
//! and tolerances are named constants; each check panics with the numbers when it fails.

use super::{PhaseFunction, direction_from_scattering};
use crate::math::Vec3;
use crate::sampling::chi2::{Chi2Test, SphericalDomain};
use crate::sampling::{Pcg32, sample_uniform_sphere};
use crate::spectrum::SampledWavelengths;

/// Fixed seed of every statistical test.
pub const SEED: u64 = 0x7075_7262_6964_61;
/// Significance level of each χ² test.
pub const ALPHA: f64 = 1e-3;
/// Samples per χ² test.
pub const CHI2_SAMPLES: usize = 300_000;
/// χ² resolution (cos θ × φ) for smooth lobes. Odd, as Mitsuba's, so that no feature sits
/// on a bin edge.
pub const RES_SMOOTH: (usize, usize) = (41, 11);
/// χ² resolution for peaked lobes (g ≈ 0.9, Mie): fine in cos θ so that the midpoint rule that
/// integrates the expected counts (8 sub-cells per bin) resolves the peak's ~0.005 width.
pub const RES_PEAKED: (usize, usize) = (301, 5);
/// Quadrature nodes in θ for normalisation and mean-cosine checks.
pub const N_QUAD: usize = 40_000;
/// Tolerance on ∫p dΩ = 1 and on ⟨cos Θ⟩ = g from the quadrature.
pub const QUAD_TOL: f64 = 2e-4;
/// Samples for the value == pdf, reciprocity and orientation checks.
pub const N_CHECK: usize = 20_000;

/// Wavelengths used by the tests: hero 550 nm.
pub fn wl() -> SampledWavelengths {
    SampledWavelengths::fixed([550.0, 450.0, 650.0, 500.0])
}

/// A tilted outgoing direction, so that no test relies on wo being a frame axis.
pub fn wo_tilted() -> Vec3 {
    Vec3::new(0.3, -0.5, 0.8).normalize()
}

/// (∫ p dΩ, ∫ cos Θ p dΩ) of `f` around `wo` at the hero wavelength, by the midpoint rule in
/// t with θ = π t²(3 − 2t) (nodes crowd both poles, where peaked lobes live) and azimuths on a
/// golden-ratio sequence, evaluating through `eval`.
pub fn integrate(f: &PhaseFunction, wo: Vec3) -> (f64, f64) {
    let wl = wl();
    let (mut norm, mut mean) = (0.0, 0.0);
    for k in 0..N_QUAD {
        let t = (k as f64 + 0.5) / N_QUAD as f64;
        let theta = std::f64::consts::PI * t * t * (3.0 - 2.0 * t);
        let d_theta = std::f64::consts::PI * 6.0 * t * (1.0 - t) / N_QUAD as f64;
        let phi = (k as f64 * 0.618_033_988_749_895).fract() as f32;
        let wi = direction_from_scattering(wo, theta.cos(), phi);
        let d_omega = 2.0 * std::f64::consts::PI * theta.sin() * d_theta;
        let p = f64::from(f.eval(wo, wi, &wl)[0]) * d_omega;
        norm += p;
        mean += theta.cos() * p;
    }
    (norm, mean)
}

/// Normalisation and, if given, mean cosine by quadrature, checked to [`QUAD_TOL`].
pub fn check_quadrature(f: &PhaseFunction, g: Option<f64>, name: &str) {
    for wo in [Vec3::Z, wo_tilted()] {
        let (norm, mean) = integrate(f, wo);
        assert!((norm - 1.0).abs() < QUAD_TOL, "{name}: ∫p dΩ = {norm}");
        if let Some(g) = g {
            assert!(
                (mean - g).abs() < QUAD_TOL,
                "{name}: ∫cosΘ p dΩ = {mean}, g = {g}"
            );
        }
    }
}

/// χ² of `sample` against `pdf` with `wo = +z` (the harness bins about z).
pub fn check_chi2(f: &PhaseFunction, res: (usize, usize), name: &str) {
    let wl = wl();
    let t = Chi2Test::new(SphericalDomain, res, CHI2_SAMPLES, SEED);
    let r = t.run(
        |u| f.sample(Vec3::Z, u, &wl).map(|s| s.wi),
        |w| f.pdf(Vec3::Z, w, &wl),
    );
    r.assert_pass(ALPHA, name);
    assert!(
        (r.pdf_integral - 1.0).abs() < 1e-2,
        "{name}: χ² grid ∫pdf = {}",
        r.pdf_integral
    );
}

/// Value == pdf (hero wavelength) for exactly sampled functions, and the sample's p and pdf
/// equal `eval`/`pdf` called on the returned direction.
pub fn check_value_equals_pdf(f: &PhaseFunction, name: &str) {
    let wl = wl();
    let mut rng = Pcg32::new(SEED, 1);
    let wo = wo_tilted();
    for _ in 0..N_CHECK {
        let s = f
            .sample(wo, rng.uniform2(), &wl)
            .unwrap_or_else(|| panic!("{name}: no sample"));
        assert!(
            (s.wi.length() - 1.0).abs() < 1e-4,
            "{name}: |wi| = {}",
            s.wi.length()
        );
        assert_eq!(s.pdf, f.pdf(wo, s.wi, &wl), "{name}");
        assert_eq!(s.p, f.eval(wo, s.wi, &wl), "{name}");
        let ratio = s.p[0] / s.pdf;
        assert!((ratio - 1.0).abs() < 1e-5, "{name}: value/pdf = {ratio}");
    }
}

/// p(wo, wi) = p(wi, wo) on random pairs.
pub fn check_reciprocity(f: &PhaseFunction, name: &str) {
    let wl = wl();
    let mut rng = Pcg32::new(SEED, 2);
    for _ in 0..N_CHECK {
        let wo = sample_uniform_sphere(rng.uniform2());
        let wi = sample_uniform_sphere(rng.uniform2());
        let (a, b) = (f.eval(wo, wi, &wl), f.eval(wi, wo, &wl));
        assert_eq!(a, b, "{name}: p(wo,wi) = {a:?} but p(wi,wo) = {b:?}");
        assert!(
            a.is_finite() && a.min_component() >= 0.0,
            "{name}: p = {a:?}"
        );
    }
}

/// Fraction of sampled `wi` with `wi.z < 0` for `wo = +z`: near 1 for forward scattering.
pub fn forward_fraction(f: &PhaseFunction) -> f64 {
    let wl = wl();
    let mut rng = Pcg32::new(SEED, 3);
    let n = (0..N_CHECK)
        .filter(|_| {
            f.sample(Vec3::Z, rng.uniform2(), &wl)
                .is_some_and(|s| s.wi.z < 0.0)
        })
        .count();
    n as f64 / N_CHECK as f64
}

/// Every sample and value stays finite and positive across the hemisphere (extreme g).
pub fn check_finite(f: &PhaseFunction, name: &str) {
    let wl = wl();
    let mut rng = Pcg32::new(SEED, 4);
    let wo = wo_tilted();
    for _ in 0..N_CHECK {
        let s = f
            .sample(wo, rng.uniform2(), &wl)
            .unwrap_or_else(|| panic!("{name}: no sample"));
        assert!(
            s.p.is_finite() && s.pdf.is_finite() && s.pdf > 0.0,
            "{name}: {s:?}"
        );
        let wi = sample_uniform_sphere(rng.uniform2());
        assert!(f.eval(wo, wi, &wl).is_finite(), "{name}");
        // The exact forward and backward directions too.
        for w in [-wo, wo] {
            let p = f.eval(wo, w, &wl);
            assert!(
                p.is_finite() && p.min_component() >= 0.0,
                "{name}: p = {p:?}"
            );
        }
    }
}
