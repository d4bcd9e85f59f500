//! Determinism and value stability (STYLE.md, "Numerical testability" item 11;
//! `rand_distr/tests/value_stability.rs`), and finiteness in scenes that trap naive
//! renderers into NaN or infinity.
//!
//! Every pixel sample is seeded from (pixel, sample index, seed) alone and each pixel's
//! samples are summed in order, so an image depends on the seed and nothing else: not on the
//! number of threads, nor on how rows are scheduled.

mod common;

use turbida::integrator::{Progress, RenderOptions, RenderOutput, render};
use turbida::scene::Scene;

use common::{image_average, load, render_with};

/// Samples per pixel of the determinism renders: not a multiple of the render loop's pass
/// size (16), so the last pass is a partial one.
const SPP: u32 = 40;
/// Seed of the determinism renders.
const SEED: u32 = 3;
/// Thread counts compared.
const THREADS: [usize; 3] = [1, 2, 3];
/// Samplers compared (scene ids).
const SAMPLERS: [&str; 2] = ["independent", "sobol"];

/// A small scene with every kind of vertex: a diffuse floor, a glass sphere, a rough metal
/// sphere, an area light, a point light and a constant environment, 16 × 12 pixels.
fn busy_scene(sampler: &str, width: u32, height: u32) -> String {
    format!(
        r#"{{"type": "scene",
        "integrator": {{"type": "path", "max_depth": -1, "rr_depth": 3}},
        "sensor": {{"type": "perspective", "fov": 45,
            "to_world": [{{"lookat": {{"origin": [0, 1, 4], "target": [0, 0.3, 0]}}}}],
            "film": {{"type": "hdrfilm", "width": {width}, "height": {height}, "rfilter": {{"type": "gaussian"}}}},
            "sampler": {{"type": "{sampler}", "sample_count": 8}}}},
        "floor": {{"type": "rectangle", "bsdf": {{"type": "diffuse", "reflectance": [0.7, 0.5, 0.3]}},
            "to_world": [{{"scale": 3}}, {{"rotate": {{"axis": [1, 0, 0], "angle": -90}}}}]}},
        "glass": {{"type": "sphere", "center": [-0.6, 0.5, 0], "radius": 0.5,
            "bsdf": {{"type": "dielectric", "int_ior": 1.5}}}},
        "metal": {{"type": "sphere", "center": [0.6, 0.5, -0.3], "radius": 0.5,
            "bsdf": {{"type": "roughconductor", "material": "Au", "distribution": "ggx", "alpha": 0.2}}}},
        "lamp": {{"type": "rectangle",
            "to_world": [{{"scale": 0.4}}, {{"rotate": {{"axis": [1, 0, 0], "angle": 90}}}}, {{"translate": [0, 2, 0]}}],
            "emitter": {{"type": "area", "radiance": [8, 7, 6]}}}},
        "bulb": {{"type": "point", "position": [1, 1.2, 1], "intensity": [2, 2, 2]}},
        "sky": {{"type": "constant", "radiance": [0.2, 0.25, 0.3]}}}}"#
    )
}

fn bits(out: &RenderOutput) -> Vec<[u32; 3]> {
    out.image.data.iter().map(|p| p.map(f32::to_bits)).collect()
}

#[test]
fn same_seed_is_bit_identical_for_any_thread_count() {
    for sampler in SAMPLERS {
        let scene = load(&busy_scene(sampler, 16, 12));
        let reference = render_with(&scene, SPP, SEED, THREADS[0]);
        assert_eq!(reference.spp, SPP);
        for threads in &THREADS[1..] {
            let out = render_with(&scene, SPP, SEED, *threads);
            assert!(
                bits(&out) == bits(&reference),
                "{sampler}: {threads} threads give a different image from 1 thread"
            );
            assert_eq!(out.nonfinite_samples, reference.nonfinite_samples);
        }
        // And rendering twice on the same thread count repeats itself.
        let again = render_with(&scene, SPP, SEED, THREADS[0]);
        assert!(
            bits(&again) == bits(&reference),
            "{sampler}: a second render differs"
        );
    }
}

#[test]
fn a_different_seed_changes_the_image() {
    for sampler in SAMPLERS {
        let scene = load(&busy_scene(sampler, 16, 12));
        let a = render_with(&scene, SPP, SEED, 2);
        let b = render_with(&scene, SPP, SEED + 1, 2);
        let differing = bits(&a)
            .iter()
            .zip(bits(&b))
            .filter(|(x, y)| **x != *y)
            .count();
        // Every pixel of this scene is noisy, so (nearly) every pixel must change.
        assert!(
            differing * 10 >= 9 * a.image.data.len(),
            "{sampler}: only {differing} of {} pixels change with the seed",
            a.image.data.len()
        );
    }
}

#[test]
fn the_seed_in_the_scene_file_is_used() {
    // `RenderOptions::seed` = None falls back to the sampler's `seed`.
    let with_seed = |seed: u32| {
        busy_scene("independent", 8, 8).replace(
            r#""sample_count": 8}"#,
            &format!(r#""sample_count": 8, "seed": {seed}}}"#),
        )
    };
    let render_default = |scene: &Scene| {
        render(
            scene,
            &RenderOptions {
                threads: Some(2),
                ..RenderOptions::default()
            },
            &Progress::default(),
        )
        .unwrap()
    };
    let from_file = render_default(&load(&with_seed(SEED)));
    let explicit = render_with(&load(&with_seed(0)), 8, SEED, 2);
    assert!(
        bits(&from_file) == bits(&explicit),
        "the scene's seed is not the render seed"
    );
    assert_eq!(from_file.spp, 8, "the scene's sample_count is not used");
}

// --- Finiteness -----------------------------------------------------------------------------

/// Samples per pixel of the NaN-trap renders.
const TRAP_SPP: u32 = 64;

/// A camera on +z, `max_depth` unbounded, a 6 × 6 diffuse floor at y = 0, and `extra`.
fn trap_scene(sampler: &str, extra: &str) -> String {
    format!(
        r#"{{"type": "scene",
        "integrator": {{"type": "path", "max_depth": -1}},
        "sensor": {{"type": "perspective", "fov": 50,
            "to_world": [{{"lookat": {{"origin": [0, 1.5, 4], "target": [0, 0.5, 0]}}}}],
            "film": {{"type": "hdrfilm", "width": 16, "height": 16, "rfilter": {{"type": "box"}}}},
            "sampler": {{"type": "{sampler}"}}}},
        "floor": {{"type": "rectangle", "bsdf": {{"type": "diffuse", "reflectance": 0.8}},
            "to_world": [{{"scale": 3}}, {{"rotate": {{"axis": [1, 0, 0], "angle": -90}}}}]}},
        {extra}}}"#
    )
}

/// The NaN traps: (name, scene members).
const TRAPS: [(&str, &str); 9] = [
    (
        "point light at the centre of a glass sphere",
        r#""glass": {"type": "sphere", "center": [0, 0.8, 0], "radius": 0.6, "bsdf": {"type": "dielectric"}},
           "bulb": {"type": "point", "position": [0, 0.8, 0], "intensity": [5, 5, 5]}"#,
    ),
    (
        "point light just inside a glass sphere's surface",
        r#""glass": {"type": "sphere", "center": [0, 0.8, 0], "radius": 0.6, "bsdf": {"type": "roughdielectric", "alpha": 0.05}},
           "bulb": {"type": "point", "position": [0, 1.39999, 0], "intensity": [5, 5, 5]},
           "sky": {"type": "constant", "radiance": [0.1, 0.1, 0.1]}"#,
    ),
    (
        "point light exactly on the floor",
        r#""bulb": {"type": "point", "position": [0, 0, 0], "intensity": [5, 5, 5]}"#,
    ),
    (
        "spot light lying on the floor, shining along it",
        r#""spot": {"type": "spot", "cutoff_angle": 60, "intensity": [5, 5, 5],
             "to_world": [{"lookat": {"origin": [0, 0, -1], "target": [0, 0, 1], "up": [0, 1, 0]}}]}"#,
    ),
    (
        "area light coplanar with the floor",
        r#""tile": {"type": "rectangle", "emitter": {"type": "area", "radiance": [3, 3, 3]},
             "to_world": [{"scale": 0.5}, {"rotate": {"axis": [1, 0, 0], "angle": -90}}]}"#,
    ),
    (
        "sphere light touching the floor",
        r#""ball": {"type": "sphere", "center": [0, 0.3, 0], "radius": 0.3,
             "emitter": {"type": "area", "radiance": [4, 4, 4]}}"#,
    ),
    (
        "tiny sphere light resting on the floor",
        r#""ball": {"type": "sphere", "center": [0, 0.0001, 0], "radius": 0.0001,
             "emitter": {"type": "area", "radiance": [1e6, 1e6, 1e6]}}"#,
    ),
    (
        "sphere light cut in half by the floor",
        r#""ball": {"type": "sphere", "center": [0, 0, 0], "radius": 0.4,
             "emitter": {"type": "area", "radiance": [4, 4, 4]}}"#,
    ),
    (
        "camera inside a glass sphere with a light inside",
        r#""glass": {"type": "sphere", "center": [0, 1.5, 4], "radius": 0.5, "bsdf": {"type": "dielectric"}},
           "ball": {"type": "sphere", "center": [0.1, 1.4, 3.8], "radius": 0.05,
             "emitter": {"type": "area", "radiance": [4, 4, 4]}},
           "sky": {"type": "constant", "radiance": [0.5, 0.5, 0.5]}"#,
    ),
];

#[test]
fn nan_traps_render_finite_images() {
    for sampler in SAMPLERS {
        for (name, extra) in TRAPS {
            let out = render_with(&load(&trap_scene(sampler, extra)), TRAP_SPP, SEED, 2);
            let bad_pixels = out
                .image
                .data
                .iter()
                .filter(|p| !p.iter().all(|v| v.is_finite()))
                .count();
            let mean = image_average(&out.image);
            println!(
                "{sampler}, {name}: mean {mean:.4?}, {} non-finite samples",
                out.nonfinite_samples
            );
            assert_eq!(
                out.nonfinite_samples, 0,
                "{sampler}, {name}: non-finite samples"
            );
            assert_eq!(bad_pixels, 0, "{sampler}, {name}: non-finite pixels");
        }
    }
}

#[test]
fn sobol_beyond_two_to_the_sixteen_samples_does_not_panic() {
    // `sobol_burley::sample` asserts `sample_index < 2^16`; a user asking for more samples
    // must get an error or a render, never a panic (STYLE.md, guideline 9).
    let scene = load(
        r#"{"type": "scene",
        "sensor": {"type": "perspective", "fov": 30,
            "film": {"type": "hdrfilm", "width": 1, "height": 1},
            "sampler": {"type": "sobol", "sample_count": 65537}},
        "sky": {"type": "constant", "radiance": 1.0}}"#,
    );
    let result = std::panic::catch_unwind(|| {
        render(
            &scene,
            &RenderOptions {
                threads: Some(1),
                ..RenderOptions::default()
            },
            &Progress::default(),
        )
    });
    assert!(result.is_ok(), "render panicked");
}

// --- Value stability --------------------------------------------------------------------------

/// Seed of the value-stability snapshot.
const STABILITY_SEED: u32 = 7;
/// Samples per pixel of the value-stability snapshot.
const STABILITY_SPP: u32 = 16;
/// Image average (R, G, B) of the 8 × 8 `busy_scene` at `STABILITY_SPP` and
/// `STABILITY_SEED`, per sampler, to 6 significant digits (compared as `{:.5e}` text): a
/// deliberate snapshot of the renderer's exact output.
///
/// It changes whenever anything changes the random numbers a pixel sample consumes or the
/// arithmetic done with them (a new sample dimension, a reordered computation, a different
/// warp), even when the result stays statistically correct; it may also change with the
/// platform's libm. When a change is intended: check that the statistical tests
/// (`furnace.rs`, `analytic_scenes.rs`) still pass, then run
/// `cargo test -p turbida --test determinism value_stability -- --nocapture`, which prints
/// the new values in this form, and paste them here in the same commit as the change.
const STABILITY_SNAPSHOT: [(&str, [&str; 3]); 2] = [
    ("independent", ["2.97410e-1", "2.67848e-1", "2.27473e-1"]),
    ("sobol", ["3.10840e-1", "2.73216e-1", "2.34261e-1"]),
];

#[test]
fn value_stability() {
    let mut now = Vec::new();
    for (sampler, pinned) in STABILITY_SNAPSHOT {
        let out = render_with(
            &load(&busy_scene(sampler, 8, 8)),
            STABILITY_SPP,
            STABILITY_SEED,
            2,
        );
        assert_eq!(out.nonfinite_samples, 0);
        let mean = image_average(&out.image).map(|m| format!("{m:.5e}"));
        now.push((sampler, mean, pinned));
    }
    println!("const STABILITY_SNAPSHOT: [(&str, [&str; 3]); 2] = [");
    for (sampler, m, _) in &now {
        println!(
            "    (\"{sampler}\", [\"{}\", \"{}\", \"{}\"]),",
            m[0], m[1], m[2]
        );
    }
    println!("];");
    for (sampler, m, pinned) in now {
        assert!(
            m == pinned,
            "{sampler}: the image mean is {m:?}, the snapshot says {pinned:?} \
             (see STABILITY_SNAPSHOT for how to update it)"
        );
    }
}
