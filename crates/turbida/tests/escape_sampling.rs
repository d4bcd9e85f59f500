//! Escape sampling (`escape_sampling`, see `integrator/volpath.rs`, *Escape sampling*): at a
//! vertex in a medium inside a glass sphere, or a mesh that fits one, with vacuum outside,
//! the environment is sampled through the refraction (on the sphere that stands in for the
//! shape) and combined with the phase-sampled escape by MIS.
//!
//! * A chromatic, scattering medium in a water sphere under a map with a bright window: the
//!   same image as without it, over the whole image and over each quarter of it, with less
//!   noise; for the analytic sphere and for a tessellated one (an OBJ written here), whose
//!   vertices fit a sphere, so the real ray refracts at the mesh and the sphere only gives the
//!   density.
//! * Under a constant sky, where the environment's distribution is uniform: the same image.
//! * Which shapes get a sphere: a sphere and a mesh of one, not a cube.

mod common;

use common::{SeedStats, assert_same_image_less_noise, load, render_seeds};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Renders (seeds) per variant.
const K: usize = 16;
/// Samples per pixel of each render.
const SPP: u32 = 16;
/// Bound on the difference of image (or quarter) means, in standard errors of the
/// difference.
const K_SIGMA: f64 = 4.0;
/// Largest accepted variance ratio (escape sampling / without) under the window map.
/// Measured 0.099 (analytic sphere) and 0.100 (mesh) with seed bases 1 and 1001. (Mutations: dropping the MIS weight of the phase-sampled escape
/// fails the image mean by 28 se here and by 116 se under the constant sky; dropping it only
/// from the escapes scored by the coin, by 116 se under the constant sky (not here, where
/// the coins are kept for the dim directions that escape sampling rarely draws); leaving the
/// Jacobian out of the density, by 12 se; the transmittance to the glass, by 21 se.)
const MAX_RATIO_WINDOW: f64 = 0.2;
/// Largest accepted variance ratio under the constant sky, where the phase function is the
/// better strategy for most directions and MIS can only keep the noise about where it was.
/// Measured 0.964.
const MAX_RATIO_SKY: f64 = 1.25;
/// Rings and segments of the tessellated sphere.
const RINGS: usize = 24;
const SEGMENTS: usize = 48;

fn dir() -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("escape_sampling");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The window map ([`common::window_map`]).
fn window_map() -> PathBuf {
    common::window_map("escape_sampling")
}

/// A unit UV sphere with smooth vertex normals, as an OBJ file.
fn sphere_obj() -> PathBuf {
    let path = dir().join("sphere.obj");
    let mut s = String::new();
    let vertex = |i: usize, j: usize| {
        let theta = std::f64::consts::PI * i as f64 / RINGS as f64;
        let phi = 2.0 * std::f64::consts::PI * j as f64 / SEGMENTS as f64;
        [
            theta.sin() * phi.cos(),
            theta.cos(),
            theta.sin() * phi.sin(),
        ]
    };
    for i in 0..=RINGS {
        for j in 0..SEGMENTS {
            let v = vertex(i, j);
            writeln!(
                s,
                "v {} {} {}\nvn {} {} {}",
                v[0], v[1], v[2], v[0], v[1], v[2]
            )
            .unwrap();
        }
    }
    let id = |i: usize, j: usize| i * SEGMENTS + j % SEGMENTS + 1;
    for i in 0..RINGS {
        for j in 0..SEGMENTS {
            let (a, b, c, d) = (id(i, j), id(i, j + 1), id(i + 1, j + 1), id(i + 1, j));
            // Outward winding (counter-clockwise seen from outside).
            if i > 0 {
                writeln!(s, "f {a}//{a} {b}//{b} {c}//{c}").unwrap();
            }
            if i + 1 < RINGS {
                writeln!(s, "f {a}//{a} {c}//{c} {d}//{d}").unwrap();
            }
        }
    }
    std::fs::write(&path, s).unwrap();
    path
}

/// A sphere (`shape` JSON, the analytic one or the OBJ) of chromatic, scattering medium in
/// water under the environment `env`.
fn scene(sampling: bool, env: &str, shape: &str) -> String {
    format!(
        r#"{{"type": "scene",
        "integrator": {{"type": "volpath", "max_depth": 12, "escape_sampling": {sampling}}},
        "sensor": {{"type": "perspective", "fov": 35,
            "to_world": [{{"lookat": {{"origin": [0, 0.5, 4], "target": [0, 0, 0]}}}}],
            "film": {{"type": "hdrfilm", "width": 24, "height": 24, "rfilter": {{"type": "box"}}}},
            "sampler": {{"type": "independent", "sample_count": {SPP}}}}},
        "env": {env},
        "milk": {{"type": "homogeneous", "sigma_t": [0.6, 0.9, 0.7], "albedo": [0.95, 0.7, 0.9]}},
        "ball": {{{shape},
                  "bsdf": {{"type": "dielectric", "int_ior": 1.33}},
                  "interior": {{"type": "ref", "id": "milk"}}}}
        }}"#
    )
}

fn map_env() -> String {
    format!(
        r#"{{"type": "envmap", "filename": "{}"}}"#,
        window_map().display()
    )
}

const ANALYTIC: &str = r#""type": "sphere", "radius": 1.0"#;

fn mesh_shape() -> String {
    format!(r#""type": "obj", "filename": "{}""#, sphere_obj().display())
}

fn stats(json: &str, first_seed: u32) -> SeedStats {
    let s = render_seeds(&load(json), SPP, K, first_seed);
    assert_eq!(s.nonfinite_samples, 0, "non-finite samples");
    s
}

/// The image means of the quarters of the image agree too, within [`K_SIGMA`].
fn assert_same_quarters(new: &SeedStats, plain: &SeedStats, what: &str) {
    let (w, h) = (new.width, new.height);
    for (qx, qy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
        let mask = |x: usize, y: usize| (2 * x / w, 2 * y / h) == (qx, qy);
        let (a, sa, _) = new.region_mean(mask);
        let (b, sb, _) = plain.region_mean(mask);
        for c in 0..3 {
            let se = sa[c].hypot(sb[c]);
            assert!(
                (a[c] - b[c]).abs() <= K_SIGMA * se,
                "{what}, quarter ({qx}, {qy}), channel {c}: {:.5} vs {:.5} (se {se:.2e})",
                a[c],
                b[c]
            );
        }
    }
}

#[test]
fn escape_sampling_keeps_the_image_and_lowers_the_noise() {
    let env = map_env();
    for (name, shape) in [
        ("analytic sphere", ANALYTIC.to_string()),
        ("mesh", mesh_shape()),
    ] {
        let on = load(&scene(true, &env, &shape));
        assert_eq!(on.escape_media, [true]);
        let new = stats(&scene(true, &env, &shape), 1);
        let plain = stats(&scene(false, &env, &shape), 1001);
        let what = format!("escape sampling in the {name} under the window");
        assert_same_image_less_noise(&new, &plain, K_SIGMA, 0.02, MAX_RATIO_WINDOW, &what);
        assert_same_quarters(&new, &plain, &what);
    }
}

#[test]
fn escape_sampling_under_a_constant_sky_keeps_the_image() {
    let env = r#"{"type": "constant", "radiance": [1, 1, 1]}"#;
    let new = stats(&scene(true, env, ANALYTIC), 1);
    let plain = stats(&scene(false, env, ANALYTIC), 1001);
    let what = "escape sampling under a constant sky";
    assert_same_image_less_noise(&new, &plain, K_SIGMA, 0.02, MAX_RATIO_SKY, what);
    assert_same_quarters(&new, &plain, what);
}

#[test]
fn spheres_and_meshes_of_spheres_get_a_proxy() {
    let env = map_env();
    let proxies = |shape: &str| load(&scene(true, &env, shape)).escape_proxy_count();
    assert_eq!(proxies(ANALYTIC), 1);
    assert_eq!(proxies(&mesh_shape()), 1);
    assert_eq!(proxies(r#""type": "cube""#), 0);
}
