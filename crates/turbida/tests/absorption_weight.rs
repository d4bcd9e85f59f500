//! Absorption as a weight (`absorption_as_weight`, see `integrator/volpath.rs`, *Absorption
//! as a weight*): in a homogeneous medium lit only through a refracting boundary, flights
//! tracked against σs with exp(−σa·t) as a weight give the image that tracking against σt
//! gives, with less noise; where light can be sampled from the medium, nothing changes.
//!
//! The scene: a constant environment around two spheres of a chromatic, mostly absorbing
//! medium (σt = (0.5, 2, 1), albedo (0.1, 0.3, 0.2)), one behind a rough dielectric and one
//! behind a smooth one. Their light is mostly what crosses the medium from the far side,
//! which tracking against σt estimates with a coin per collision.

mod common;

use common::{SeedStats, assert_same_image_less_noise, load, render_seeds};

/// Renders (seeds) per variant.
const K: usize = 16;
/// Samples per pixel of each render.
const SPP: u32 = 32;
/// Bound on the difference of the two image means, in standard errors of the difference.
const K_SIGMA: f64 = 4.0;
/// Largest accepted ratio of the weighted render's summed per-pixel variance to the
/// σt-tracked one's. Measured over five seed bases: 0.27–0.29. (With a spot light behind
/// the spheres, its caustics through the glass made the ratio swing 0.48–1.09.)
const MAX_VARIANCE_RATIO: f64 = 0.5;

/// The scene; `boundary` is the BSDF of the second sphere (the first is rough glass).
fn scene(weight: bool, boundary: &str) -> String {
    format!(
        r#"{{"type": "scene",
        "integrator": {{"type": "volpath", "max_depth": 16, "absorption_as_weight": {weight}}},
        "sensor": {{"type": "perspective", "fov": 50,
            "to_world": [{{"lookat": {{"origin": [0, 0.3, 4], "target": [0, 0, 0]}}}}],
            "film": {{"type": "hdrfilm", "width": 32, "height": 16, "rfilter": {{"type": "box"}}}},
            "sampler": {{"type": "independent", "sample_count": {SPP}}}}},
        "env": {{"type": "constant", "radiance": 1}},
        "ink": {{"type": "homogeneous", "sigma_t": [0.5, 2, 1], "albedo": [0.1, 0.3, 0.2]}},
        "rough": {{"type": "sphere", "center": [-0.9, 0, 0], "radius": 0.8,
                  "bsdf": {{"type": "roughdielectric", "alpha": 0.2, "int_ior": 1.33}},
                  "interior": {{"type": "ref", "id": "ink"}}}},
        "other": {{"type": "sphere", "center": [0.9, 0, 0], "radius": 0.8,
                  "bsdf": {boundary}, "interior": {{"type": "ref", "id": "ink"}}}}}}"#
    )
}

const GLASS: &str = r#"{"type": "dielectric", "int_ior": 1.33}"#;

fn stats(weight: bool, boundary: &str, first_seed: u32) -> SeedStats {
    let s = render_seeds(&load(&scene(weight, boundary)), SPP, K, first_seed);
    assert_eq!(
        s.nonfinite_samples, 0,
        "weight {weight}: non-finite samples"
    );
    s
}

#[test]
fn absorption_as_weight_keeps_the_image_and_lowers_the_noise() {
    let scene_json = scene(true, GLASS);
    assert_eq!(
        load(&scene_json).nee_blocked,
        [true],
        "the medium must be one no light is seen from, or the test exercises nothing"
    );
    let info = turbida::scene::describe(&load(&scene_json));
    assert!(
        info.contains("medium 0: homogeneous, lit only through its boundary (no shadow rays); flights tracked against sigma_s, absorption as a weight"),
        "`turbida info` does not say how the medium is estimated:\n{info}"
    );
    let weighted = stats(true, GLASS, 1);
    let tracked = stats(false, GLASS, 1001);
    assert_same_image_less_noise(
        &weighted,
        &tracked,
        K_SIGMA,
        0.02,
        MAX_VARIANCE_RATIO,
        "absorption as a weight vs sigma_t tracking",
    );
}

/// Where a light can be sampled from inside the medium (a `null` boundary), every collision
/// is a next-event estimate and flights stay tracked against σt: the setting changes no bit.
#[test]
fn media_seen_by_lights_keep_sigma_t_tracking() {
    let null = r#"{"type": "null"}"#;
    let on = load(&scene(true, null));
    assert_eq!(on.nee_blocked, [false]);
    assert!(turbida::scene::describe(&on).contains("next-event estimation at every collision"));
    let a = common::render_with(&on, 4, 7, 1);
    let b = common::render_with(&load(&scene(false, null)), 4, 7, 1);
    assert_eq!(a.image.data, b.image.data);
}
