//! Participating media through the whole scene path: white furnace (albedo 1, null boundary,
//! constant environment 1 ⇒ every pixel 1), energy conservation for albedo < 1, and
//! Beer–Lambert attenuation of an emitter seen through a slab (L = Le·e^(−σt·d)).
//!
//! Colour: the environment is RGB (1,1,1), i.e. ×D65 normalised to white, so pixels read
//! (1,1,1) in linear sRGB; each channel is tested.

use turbida::integrator::{Progress, RenderOptions, render};
use turbida::scene::{SceneDesc, build};

/// Samples per pixel of each furnace render.
const SPP: u32 = 96;
/// Independent seeds used to estimate the noise of the image mean.
const K_SEEDS: u32 = 8;
/// Tolerance on the image mean, in estimated standard errors. With the standard error itself
/// estimated from 8 seeds, the statistic is Student-t with 7 dof: |t| > 4 has p ≈ 0.5%.
const N_SIGMA: f64 = 4.0;
/// Systematic allowance: the RGB→spectrum round trip of white is exact to ~1e-3.
const SYSTEMATIC: f64 = 2e-3;

fn render_json(json: &str, seed: u32) -> Vec<[f32; 3]> {
    let desc = SceneDesc::from_json_str(json, None).expect("valid scene");
    let scene = build(&desc, None, None).expect("builds");
    let opts = RenderOptions {
        spp: Some(SPP),
        seed: Some(seed),
        threads: None,
        time_limit: None,
    };
    let out = render(&scene, &opts, &Progress::default()).expect("renders");
    assert_eq!(out.nonfinite_samples, 0);
    out.image.data
}

/// Image means per channel over `K_SEEDS` seeds: (mean, standard error of the mean).
fn mean_and_se(json: &str) -> ([f64; 3], [f64; 3], f32) {
    let mut means = Vec::new();
    let mut max_px = 0.0f32;
    for seed in 0..K_SEEDS {
        let img = render_json(json, seed);
        let mut m = [0.0f64; 3];
        for px in &img {
            for c in 0..3 {
                m[c] += f64::from(px[c]) / img.len() as f64;
                max_px = max_px.max(px[c]);
            }
        }
        means.push(m);
    }
    let k = f64::from(K_SEEDS);
    let mut mean = [0.0; 3];
    let mut se = [0.0; 3];
    for c in 0..3 {
        mean[c] = means.iter().map(|m| m[c]).sum::<f64>() / k;
        let var = means.iter().map(|m| (m[c] - mean[c]).powi(2)).sum::<f64>() / (k - 1.0);
        se[c] = (var / k).sqrt();
    }
    (mean, se, max_px)
}

fn furnace_scene(medium: &str, phase: &str, albedo: f32) -> String {
    format!(
        r#"{{"type": "scene",
        "integrator": {{"type": "volpath", "max_depth": -1, "rr_depth": 1000}},
        "sensor": {{"type": "perspective", "fov": 30,
            "to_world": [{{"lookat": {{"origin": [0, 0, 5], "target": [0, 0, 0]}}}}],
            "film": {{"type": "hdrfilm", "width": 12, "height": 12, "rfilter": {{"type": "box"}}}},
            "sampler": {{"type": "independent"}}}},
        "env": {{"type": "constant", "radiance": [1, 1, 1]}},
        "m": {medium},
        "ball": {{"type": "sphere", "radius": 1.2, "bsdf": {{"type": "null"}},
                  "interior": {{"type": "ref", "id": "m"}}}}
        }}"#
    )
    .replace("PHASE", phase)
    .replace("ALBEDO", &albedo.to_string())
}

fn check_furnace(name: &str, json: &str) {
    let (mean, se, _) = mean_and_se(json);
    for c in 0..3 {
        let tol = N_SIGMA * se[c] + SYSTEMATIC;
        assert!(
            (mean[c] - 1.0).abs() < tol,
            "{name}: channel {c} mean {:.5} ± {:.5}, expected 1 (tol {tol:.5})",
            mean[c],
            se[c]
        );
    }
    eprintln!("{name}: mean {mean:.5?} se {se:.5?}");
}

#[test]
fn white_furnace_homogeneous_any_sigma_t_and_g() {
    for (sigma_t, phase) in [
        (0.5, r#"{"type": "isotropic"}"#),
        (4.0, r#"{"type": "isotropic"}"#),
        (2.0, r#"{"type": "hg", "g": 0.8}"#),
        (2.0, r#"{"type": "hg", "g": -0.6}"#),
        (2.0, r#"{"type": "rayleigh"}"#),
    ] {
        let medium = format!(
            r#"{{"type": "homogeneous", "sigma_t": {sigma_t}, "albedo": ALBEDO, "phase": PHASE}}"#
        );
        check_furnace(
            &format!("homogeneous σt={sigma_t} {phase}"),
            &furnace_scene(&medium, phase, 1.0),
        );
    }
}

#[test]
fn white_furnace_chromatic_sigma_t() {
    // Spectrally varying σt with albedo 1: spectral MIS must still give exactly 1.
    let medium = r#"{"type": "homogeneous", "sigma_t": [0.5, 2.0, 6.0], "albedo": 1.0}"#;
    check_furnace("chromatic σt", &furnace_scene(medium, "", 1.0));
}

#[test]
fn white_furnace_procedural_density() {
    let medium = r#"{"type": "procedural", "density": {"type": "fbm", "basis": "perlin", "frequency": 3, "offset": 0.6, "seed": 3},
        "sigma_t": 3.0, "albedo": 1.0, "bounds": [[-1.3, -1.3, -1.3], [1.3, 1.3, 1.3]], "phase": {"type": "hg", "g": 0.5}}"#;
    check_furnace("procedural fbm", &furnace_scene(medium, "", 1.0));
}

#[test]
fn albedo_below_one_never_exceeds_one() {
    let medium = r#"{"type": "homogeneous", "sigma_t": 3.0, "albedo": 0.7, "phase": {"type": "hg", "g": 0.3}}"#;
    let (mean, se, _) = mean_and_se(&furnace_scene(medium, "", 0.7));
    for c in 0..3 {
        assert!(
            mean[c] + N_SIGMA * se[c] < 1.0,
            "channel {c}: mean {} must be below 1",
            mean[c]
        );
    }
}

#[test]
fn beer_lambert_through_an_absorbing_slab() {
    // An emitter of radiance 1 seen through an absorbing cube of thickness 1: L = e^(−σt).
    for sigma_t in [0.25f32, 1.0, 3.0] {
        let json = format!(
            r#"{{"type": "scene",
            "integrator": {{"type": "volpath", "max_depth": -1}},
            "sensor": {{"type": "perspective", "fov": 10,
                "to_world": [{{"lookat": {{"origin": [0, 0, 6], "target": [0, 0, 0]}}}}],
                "film": {{"type": "hdrfilm", "width": 8, "height": 8, "rfilter": {{"type": "box"}}}}}},
            "m": {{"type": "homogeneous", "sigma_t": {sigma_t}, "albedo": 0.0}},
            "slab": {{"type": "cube", "to_world": [{{"scale": [3, 3, 0.5]}}], "bsdf": {{"type": "null"}},
                      "interior": {{"type": "ref", "id": "m"}}}},
            "light": {{"type": "rectangle", "to_world": [{{"scale": 5}}, {{"translate": [0, 0, -3]}}],
                       "emitter": {{"type": "area", "radiance": [1, 1, 1]}}}}
            }}"#
        );
        let (mean, se, _) = mean_and_se(&json);
        let expect = f64::from((-sigma_t).exp());
        for c in 0..3 {
            let tol = N_SIGMA * se[c] + SYSTEMATIC * expect.max(0.1) * 5.0;
            assert!(
                (mean[c] - expect).abs() < tol,
                "σt={sigma_t} channel {c}: {} vs e^-σt = {expect}",
                mean[c]
            );
        }
    }
}

/// Emission of a pure absorber of thickness d seen head-on, in closed form: with source term
/// j = σa·Le (`"absorption"`, pbrt-v4) L = Le·(1 − e^(−σt·d)); with j = Le (`"source"`,
/// Mitsuba PR 678) L = Le·(1 − e^(−σt·d))/σt, and L = Le·d for σt = 0, which needs the null
/// density `sigma_n` for any tentative collision to estimate it.
#[test]
fn emission_of_an_absorbing_slab_matches_the_closed_form() {
    const D: f32 = 1.0; // slab thickness (cube scaled by 0.5 in z)
    let cases: [(&str, f32, f32, f64); 4] = [
        ("absorption", 0.5, 0.0, 1.0 - (-0.5f64).exp()),
        ("source", 0.5, 0.0, (1.0 - (-0.5f64).exp()) / 0.5),
        ("source", 2.0, 3.0, (1.0 - (-2.0f64).exp()) / 2.0),
        ("source", 0.0, 1.0, f64::from(D)),
    ];
    for (model, sigma_t, sigma_n, expect) in cases {
        let json = format!(
            r#"{{"type": "scene",
            "integrator": {{"type": "volpath", "max_depth": -1}},
            "sensor": {{"type": "orthographic",
                "to_world": [{{"lookat": {{"origin": [0, 0, 6], "target": [0, 0, 0]}}}}],
                "film": {{"type": "hdrfilm", "width": 8, "height": 8, "rfilter": {{"type": "box"}}}}}},
            "m": {{"type": "homogeneous", "sigma_t": {sigma_t}, "albedo": 0.0, "sigma_n": {sigma_n},
                   "radiance": [1, 1, 1], "emission_model": "{model}"}},
            "slab": {{"type": "cube", "to_world": [{{"scale": [3, 3, 0.5]}}], "bsdf": {{"type": "null"}},
                      "interior": {{"type": "ref", "id": "m"}}}}
            }}"#
        );
        let (mean, se, _) = mean_and_se(&json);
        for c in 0..3 {
            let tol = N_SIGMA * se[c] + SYSTEMATIC * expect * 5.0;
            assert!(
                (mean[c] - expect).abs() < tol,
                "{model} σt={sigma_t} σn={sigma_n} channel {c}: {} ± {} vs closed form {expect}",
                mean[c],
                se[c]
            );
        }
    }
    // Without a null density a σt = 0 medium has no tentative collisions, hence no emission:
    // the reason `sigma_n` exists (documented, not an error).
}

#[test]
fn white_furnace_with_the_camera_inside_the_medium() {
    // The sensor's `medium` names the medium it sits in; the path starts inside it.
    let json = r#"{"type": "scene",
        "integrator": {"type": "volpath", "max_depth": -1, "rr_depth": 1000},
        "m": {"type": "homogeneous", "sigma_t": 1.5, "albedo": 1.0, "phase": {"type": "hg", "g": 0.4}},
        "sensor": {"type": "perspective", "fov": 60, "medium": {"type": "ref", "id": "m"},
            "to_world": [{"lookat": {"origin": [0, 0, 0.5], "target": [0, 0, -1]}}],
            "film": {"type": "hdrfilm", "width": 12, "height": 12, "rfilter": {"type": "box"}}},
        "env": {"type": "constant", "radiance": [1, 1, 1]},
        "ball": {"type": "sphere", "radius": 2.0, "bsdf": {"type": "null"}, "interior": {"type": "ref", "id": "m"}}
    }"#;
    check_furnace("camera inside", json);
}

#[test]
fn nested_media_white_furnace() {
    // A sphere of one medium inside a sphere of another (each boundary names both sides).
    let json = r#"{"type": "scene",
        "integrator": {"type": "volpath", "max_depth": -1, "rr_depth": 1000},
        "sensor": {"type": "perspective", "fov": 30,
            "to_world": [{"lookat": {"origin": [0, 0, 5], "target": [0, 0, 0]}}],
            "film": {"type": "hdrfilm", "width": 12, "height": 12, "rfilter": {"type": "box"}}},
        "env": {"type": "constant", "radiance": [1, 1, 1]},
        "outer_m": {"type": "homogeneous", "sigma_t": 1.0, "albedo": 1.0},
        "inner_m": {"type": "homogeneous", "sigma_t": [4, 2, 1], "albedo": 1.0, "phase": {"type": "hg", "g": 0.7}},
        "outer": {"type": "sphere", "radius": 1.3, "bsdf": {"type": "null"}, "interior": {"type": "ref", "id": "outer_m"}},
        "inner": {"type": "sphere", "radius": 0.6, "bsdf": {"type": "null"},
                  "interior": {"type": "ref", "id": "inner_m"}, "exterior": {"type": "ref", "id": "outer_m"}}
    }"#;
    check_furnace("nested media", json);
}
