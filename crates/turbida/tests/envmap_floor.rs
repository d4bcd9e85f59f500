//! A diffuse floor under an environment map, direct light only: the image equals
//! ρ/π ∫ L(ω) cos θ dω over the upper hemisphere, computed here by quadrature over the map.
//! Its next-event estimation draws from the map's hemisphere distribution of the floor's
//! axis (`light/envmap.rs`), which must not change the mean; the map is brightest below the
//! horizon, where those samples would be wasted.

mod common;

use common::{constant_env_reference, load, render_seeds};
use std::f64::consts::PI;
use std::path::Path;
use turbida::io::image::Image;

/// Renders (seeds) per integrator.
const K: usize = 16;
/// Samples per pixel.
const SPP: u32 = 64;
/// Bound on |image mean − expected|, as a t bound as rare as this many σ.
const K_SIGMA: f64 = 3.0;
/// Floor albedo.
const RHO: f64 = 0.5;
/// Map size: 8 × 9 texels, each row one grey value; row 0 is the zenith, row 4 the horizon.
const WIDTH: usize = 8;
const ROWS: [f64; 9] = [1.0, 0.6, 0.3, 0.8, 2.0, 6.0, 9.0, 4.0, 3.0];
/// Quadrature steps over the polar angle for the expected value.
const QUADRATURE_STEPS: usize = 100_000;

/// The map's radiance at polar coordinate v ∈ [0, 1] (θ = πv): rows at v = j/(h − 1),
/// linearly interpolated (Mitsuba's bitmap lookup).
fn radiance(v: f64) -> f64 {
    let y = v * (ROWS.len() - 1) as f64;
    let j = (y.floor() as usize).min(ROWS.len() - 2);
    let f = y - j as f64;
    ROWS[j] * (1.0 - f) + ROWS[j + 1] * f
}

/// ∫ L cos θ dω over the upper hemisphere: dω = 2π² sin θ du dv with the map constant in u.
fn irradiance() -> f64 {
    let dv = 0.5 / QUADRATURE_STEPS as f64;
    (0..QUADRATURE_STEPS)
        .map(|i| {
            let v = (i as f64 + 0.5) * dv;
            radiance(v) * (PI * v).cos() * (PI * v).sin()
        })
        .sum::<f64>()
        * 2.0
        * PI
        * PI
        * dv
}

fn scene(integrator: &str, map: &Path) -> String {
    format!(
        r#"{{"type": "scene",
        "integrator": {{"type": "{integrator}", "max_depth": 2}},
        "sensor": {{"type": "orthographic",
            "to_world": [{{"lookat": {{"origin": [0, 0, 5], "target": [0, 0, 0], "up": [0, 1, 0]}}}}],
            "film": {{"type": "hdrfilm", "width": 8, "height": 8, "rfilter": {{"type": "box"}}}},
            "sampler": {{"type": "independent"}}}},
        "floor": {{"type": "rectangle", "to_world": [{{"scale": 10}}],
                  "bsdf": {{"type": "diffuse", "reflectance": {RHO}}}}},
        "sky": {{"type": "envmap", "filename": "{}",
                "to_world": [{{"rotate": {{"axis": [1, 0, 0], "angle": 90}}}}]}}}}"#,
        map.display()
    )
}

#[test]
fn diffuse_floor_under_an_envmap_matches_quadrature() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("envmap_floor");
    std::fs::create_dir_all(&dir).unwrap();
    let map = dir.join("rows.exr");
    let mut img = Image::new(WIDTH, ROWS.len());
    for (k, p) in img.data.iter_mut().enumerate() {
        *p = [ROWS[k / WIDTH] as f32; 3];
    }
    img.write(&map, 0.0).unwrap();
    // A grey texel of value c is c times the spectrum of a constant environment of 1.
    let reference = constant_env_reference([1.0; 3]);
    let l = RHO / PI * irradiance();
    for integrator in ["path", "volpath"] {
        let s = render_seeds(&load(&scene(integrator, &map)), SPP, K, 1);
        assert_eq!(s.nonfinite_samples, 0);
        println!(
            "{integrator}: image mean {:.5?} ± {:?}, expected {l:.5} × reference",
            s.image_mean, s.image_se
        );
        s.assert_image_mean(integrator, K_SIGMA, reference.map(|r| l * r));
    }
}
