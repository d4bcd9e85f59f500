//! Expected emission (`expected_emission`, see `integrator/volpath.rs`, *Expected emission*):
//! in a medium without null collisions, the emitter a flight would reach unscattered is
//! scored with the probability of reaching it, instead of when a flight happens to reach it.
//!
//! * Closed form: a lamp of radiance 1 inside a pure absorber, seen head-on through depth d,
//!   reads e^(−σt·d); every camera sample now scores exactly that, so the noise of the coin
//!   "collision or not" is gone.
//! * A scattering, chromatic medium around an emitting sphere: the same image as the coin,
//!   with less noise.
//! * Through glass: a chromatic scattering medium inside a smooth dielectric sphere under an
//!   environment map with a bright patch; the light a flight would bring by refracting out
//!   and escaping is scored before the flight is drawn. The same image as the coin (flight
//!   and lobe choice), with less noise.
//! * Under a constant environment the light through glass is no brighter than the
//!   environment's mean, where the expectation would add noise (`ESCAPE_CONTRAST`): the same
//!   bits with the setting on and off.
//! * A scene without area lights or glass renders the same bits with the setting on and off.

mod common;

use common::{SeedStats, assert_same_image_less_noise, load, render_seeds, render_with};
use std::path::{Path, PathBuf};

/// Renders (seeds) per variant.
const K: usize = 16;
/// Renders per variant of the clear glass, whose variance is carried by rarer paths (a
/// window seen after internal reflections): its estimate needs more of them.
const K_CLEAR: usize = 64;
/// Samples per pixel of each render.
const SPP: u32 = 16;
/// Bound on the difference of an image mean from the closed form or from the plain
/// estimator's, in standard errors (of the difference).
const K_SIGMA: f64 = 4.0;
/// Relative allowance for the RGB → spectrum round trip of white (about 3·10⁻⁴).
const SYSTEMATIC: f64 = 2e-3;
/// Largest accepted variance ratio (expected emission / coin) for the pure absorber, where
/// only the colour noise of wavelength sampling is left. Measured over 3 seed bases: 0.033–0.036
/// (σt 0.5), 0.005 (σt 2).
const MAX_RATIO_ABSORBER: f64 = 0.1;
/// Largest accepted variance ratio for the scattering medium. Measured 0.41–0.45 over 3 seed
/// bases. (Mutations: dropping the spectral ratio of the score fails the image mean by 5.7 se,
/// scoring the emitter again when the flight reaches it by 34 se.)
const MAX_RATIO_SCATTERING: f64 = 0.6;
/// Largest accepted variance ratio for the medium behind glass. Measured 0.53–0.57 over 3
/// seed bases. (Mutations: scoring the escape again when the path gets there fails the image
/// mean by 13 se; the weight f·|cos θ|/(1 − F) of the chosen lobe instead of its
/// expectation f·|cos θ| by 4.2 se; scoring it under a constant sky, without
/// `ESCAPE_CONTRAST`, changes the bits of `glass_under_a_constant_sky_keeps_the_coins`.)
const MAX_RATIO_GLASS: f64 = 0.75;
/// The same for clear glass (vacuum inside: only the lobe choice's coin is removed).
/// Measured 0.60–0.76 over 3 seed bases (without the vacuum case 1.04).
const MAX_RATIO_CLEAR_GLASS: f64 = 0.95;

/// A lamp (a rectangle of radiance 1 facing the camera) at depth `depth` inside a cube of
/// absorbing medium (σt, albedo 0) seen head-on; the view shows only the lamp.
fn absorber(sigma_t: f32, depth: f32, expected: bool) -> String {
    format!(
        r#"{{"type": "scene",
        "integrator": {{"type": "volpath", "max_depth": -1, "expected_emission": {expected}}},
        "sensor": {{"type": "perspective", "fov": 10,
            "to_world": [{{"lookat": {{"origin": [0, 0, 6], "target": [0, 0, 0]}}}}],
            "film": {{"type": "hdrfilm", "width": 8, "height": 8, "rfilter": {{"type": "box"}}}},
            "sampler": {{"type": "independent", "sample_count": {SPP}}}}},
        "m": {{"type": "homogeneous", "sigma_t": {sigma_t}, "albedo": 0.0}},
        "slab": {{"type": "cube", "to_world": [{{"scale": [3, 3, 1]}}], "bsdf": {{"type": "null"}},
                  "interior": {{"type": "ref", "id": "m"}}}},
        "lamp": {{"type": "rectangle", "to_world": [{{"scale": 5}}, {{"translate": [0, 0, {z}]}}],
                  "emitter": {{"type": "area", "radiance": [1, 1, 1]}}}}
        }}"#,
        z = 1.0 - depth
    )
}

/// An emitting sphere (if `lamp`) inside a sphere of chromatic, scattering medium (null
/// boundary) under a dim constant environment.
fn scattering(expected: bool, lamp: bool) -> String {
    let lamp = if lamp {
        r#", "lamp": {"type": "sphere", "center": [0.3, 0.2, 0.4], "radius": 0.3,
                  "bsdf": {"type": "diffuse", "reflectance": 0},
                  "emitter": {"type": "area", "radiance": [4, 3, 2]}}"#
    } else {
        ""
    };
    format!(
        r#"{{"type": "scene",
        "integrator": {{"type": "volpath", "max_depth": 8, "expected_emission": {expected}}},
        "sensor": {{"type": "perspective", "fov": 40,
            "to_world": [{{"lookat": {{"origin": [0, 0.5, 4], "target": [0, 0, 0]}}}}],
            "film": {{"type": "hdrfilm", "width": 24, "height": 24, "rfilter": {{"type": "box"}}}},
            "sampler": {{"type": "independent", "sample_count": {SPP}}}}},
        "env": {{"type": "constant", "radiance": 0.1}},
        "fog": {{"type": "homogeneous", "sigma_t": [1.5, 3, 2], "albedo": [0.9, 0.8, 0.95],
                 "phase": {{"type": "hg", "g": 0.3}}}},
        "ball": {{"type": "sphere", "radius": 1.2, "bsdf": {{"type": "null"}},
                  "interior": {{"type": "ref", "id": "fog"}}}}{lamp}
        }}"#
    )
}

/// The map of [`glass`] ([`common::window_map`]).
fn window_map() -> PathBuf {
    common::window_map("expected_emission")
}

/// A sphere of chromatic, scattering medium (if `milk`, else vacuum) behind a smooth
/// dielectric (no light can be sampled from inside it) under the window map.
fn glass(expected: bool, map: &Path, milk: bool) -> String {
    glass_under(
        expected,
        &format!(r#"{{"type": "envmap", "filename": "{}"}}"#, map.display()),
        milk,
    )
}

/// The same sphere under the environment `env` (JSON).
fn glass_under(expected: bool, env: &str, milk: bool) -> String {
    let interior = if milk {
        r#", "interior": {"type": "ref", "id": "milk"}"#
    } else {
        ""
    };
    format!(
        r#"{{"type": "scene",
        "integrator": {{"type": "volpath", "max_depth": 12, "expected_emission": {expected}}},
        "sensor": {{"type": "perspective", "fov": 35,
            "to_world": [{{"lookat": {{"origin": [0, 0.5, 4], "target": [0, 0, 0]}}}}],
            "film": {{"type": "hdrfilm", "width": 24, "height": 24, "rfilter": {{"type": "box"}}}},
            "sampler": {{"type": "independent", "sample_count": {SPP}}}}},
        "env": {env},
        "milk": {{"type": "homogeneous", "sigma_t": [0.6, 0.9, 0.7], "albedo": [0.95, 0.7, 0.9]}},
        "ball": {{"type": "sphere", "radius": 1.0,
                  "bsdf": {{"type": "dielectric", "int_ior": 2.0}}{interior}}}
        }}"#
    )
}

fn stats(json: &str, first_seed: u32) -> SeedStats {
    stats_k(json, K, first_seed)
}

fn stats_k(json: &str, k: usize, first_seed: u32) -> SeedStats {
    let s = render_seeds(&load(json), SPP, k, first_seed);
    assert_eq!(s.nonfinite_samples, 0, "non-finite samples");
    s
}

#[test]
fn a_lamp_inside_an_absorber_reads_beer_lambert_in_every_sample() {
    let depth = 0.6f32;
    for sigma_t in [0.5f32, 2.0] {
        let expected = stats(&absorber(sigma_t, depth, true), 1);
        let coin = stats(&absorber(sigma_t, depth, false), 1001);
        let t = f64::from((-sigma_t * depth).exp());
        for (name, s) in [("expected emission", &expected), ("coin", &coin)] {
            for c in 0..3 {
                let d = (s.image_mean[c] - t).abs();
                assert!(
                    d <= K_SIGMA * s.image_se[c] + SYSTEMATIC * t,
                    "σt {sigma_t}, {name}, channel {c}: {:.5} vs e^(-σt d) = {t:.5}",
                    s.image_mean[c]
                );
            }
        }
        assert_same_image_less_noise(
            &expected,
            &coin,
            K_SIGMA,
            0.01,
            MAX_RATIO_ABSORBER,
            &format!("σt {sigma_t}: expected emission vs the coin"),
        );
    }
}

#[test]
fn expected_emission_keeps_the_image_and_lowers_the_noise() {
    let expected = stats(&scattering(true, true), 1);
    let coin = stats(&scattering(false, true), 1001);
    assert_same_image_less_noise(
        &expected,
        &coin,
        K_SIGMA,
        0.02,
        MAX_RATIO_SCATTERING,
        "expected emission vs the coin, scattering medium",
    );
}

#[test]
fn light_escaping_through_glass_keeps_the_image_and_lowers_the_noise() {
    let map = window_map();
    let on = load(&glass(true, &map, true));
    assert_eq!(on.escape_media, [true]);
    for (milk, k, max_ratio, what) in [
        (true, K, MAX_RATIO_GLASS, "milk"),
        (false, K_CLEAR, MAX_RATIO_CLEAR_GLASS, "clear"),
    ] {
        let expected = stats_k(&glass(true, &map, milk), k, 1);
        let coin = stats_k(&glass(false, &map, milk), k, 1001);
        assert_same_image_less_noise(
            &expected,
            &coin,
            K_SIGMA,
            0.02,
            max_ratio,
            &format!("expected escape through {what} glass vs the coin"),
        );
    }
}

/// Under a constant sky (and a forward-scattering milk, whose scattered light is nearly the
/// sky's) the expectation would raise the variance: the coins are kept, bit for bit.
#[test]
fn glass_under_a_constant_sky_keeps_the_coins() {
    let env = r#"{"type": "constant", "radiance": [1, 1, 1]}"#;
    let on = load(&glass_under(true, env, true));
    assert_eq!(on.escape_media, [true]);
    assert!(on.escape_min_radiance > 1.9, "{}", on.escape_min_radiance);
    let a = render_with(&on, 4, 7, 1);
    let b = render_with(&load(&glass_under(false, env, true)), 4, 7, 1);
    assert_eq!(a.image.data, b.image.data);
}

/// Without area lights or glass there is nothing to score: the same bits.
#[test]
fn scenes_without_area_lights_or_glass_are_unchanged() {
    let on = load(&scattering(true, false));
    assert!(on.emitter_bounds.is_empty());
    assert_eq!(on.escape_media, [false]);
    let a = render_with(&on, 4, 7, 1);
    let b = render_with(&load(&scattering(false, false)), 4, 7, 1);
    assert_eq!(a.image.data, b.image.data);
}
