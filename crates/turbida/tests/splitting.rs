//! Splitting at the first smooth dielectric (`split_specular`, see `integrator/volpath.rs`,
//! *Splitting*): the image is the one the Fresnel coin gives, and its noise is lower where
//! the reflection shows something bright.
//!
//! The scene: a dim constant environment, a bright rectangular lamp above that the camera
//! sees only in the reflections of a glass sphere, a thin-dielectric sphere of absorbing
//! medium and a plastic sphere. (A small lamp, a diffuse floor or a scattering medium add caustic
//! fireflies that no splitting touches, and the variance of K renders then swings with
//! them: the ratio below ranged 0.5–0.95 with them.)

mod common;

use common::{SeedStats, assert_same_image_less_noise, load, render_seeds};

/// Renders (seeds) per variant.
const K: usize = 16;
/// Samples per pixel of each render.
const SPP: u32 = 64;
/// Bound on the difference of the two image means, in standard errors of the difference.
const K_SIGMA: f64 = 4.0;
/// Largest accepted ratio of the split render's summed per-pixel variance to the coin's.
/// Measured over five seed bases: 0.39–0.48 (volpath) and 0.49–0.51 (path).
const MAX_VARIANCE_RATIO: f64 = 0.75;

fn scene(integrator: &str, split: bool) -> String {
    format!(
        r#"{{"type": "scene",
        "integrator": {{"type": "{integrator}", "max_depth": 8, "split_specular": {split}}},
        "sensor": {{"type": "perspective", "fov": 60,
            "to_world": [{{"lookat": {{"origin": [0, 0.6, 4], "target": [0, 0, 0]}}}}],
            "film": {{"type": "hdrfilm", "width": 32, "height": 16, "rfilter": {{"type": "box"}}}},
            "sampler": {{"type": "independent", "sample_count": {SPP}}}}},
        "env": {{"type": "constant", "radiance": 0.2}},
        "lamp": {{"type": "rectangle", "emitter": {{"type": "area", "radiance": 8}},
                 "to_world": [{{"scale": [1.5, 1, 1]}}, {{"rotate": {{"axis": [1, 0, 0], "angle": 90}}}},
                              {{"translate": [0, 2.5, 1.5]}}]}},
        "glass": {{"type": "sphere", "center": [-1.3, 0, 0], "radius": 0.6,
                  "bsdf": {{"type": "dielectric", "int_ior": 1.5}}}},
        "fog": {{"type": "homogeneous", "sigma_t": [0.5, 1, 2], "albedo": 0}},
        "bubble": {{"type": "sphere", "center": [0, 0, 0], "radius": 0.6,
                   "bsdf": {{"type": "thindielectric", "int_ior": 1.33}},
                   "interior": {{"type": "ref", "id": "fog"}}}},
        "shiny": {{"type": "sphere", "center": [1.3, 0, 0], "radius": 0.6,
                  "bsdf": {{"type": "plastic", "diffuse_reflectance": [0.1, 0.3, 0.5]}}}}}}"#
    )
}

fn stats(integrator: &str, split: bool, first_seed: u32) -> SeedStats {
    let s = render_seeds(&load(&scene(integrator, split)), SPP, K, first_seed);
    assert_eq!(
        s.nonfinite_samples, 0,
        "{integrator}, split {split}: non-finite samples"
    );
    s
}

fn check(integrator: &str) {
    let split = stats(integrator, true, 1);
    let coin = stats(integrator, false, 1001);
    assert_same_image_less_noise(
        &split,
        &coin,
        K_SIGMA,
        0.05,
        MAX_VARIANCE_RATIO,
        &format!("{integrator}: split vs coin"),
    );
}

#[test]
fn volpath_split_keeps_the_image_and_lowers_the_noise() {
    check("volpath");
}

#[test]
fn path_split_keeps_the_image_and_lowers_the_noise() {
    check("path");
}
