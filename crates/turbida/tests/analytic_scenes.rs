//! Scenes with a closed-form radiance (STYLE.md, "Numerical testability" item 8; pbrt-v4
//! `cpu/integrators_test.cpp`).
//!
//! Each test renders `K` independent seeds at `SPP` samples per pixel and compares every
//! pixel-channel with its expected value by a Student-t test (K − 1 degrees of freedom) at
//! family-wise level `ALPHA`, Šidák-corrected over the pixel-channels (`common`); regions
//! and image averages are compared within `K_SIGMA` standard errors. Expected images are
//! computed here from the geometry (pixel footprints integrated on a sub-pixel grid).
//!
//! Emitters are given in RGB, which the renderer multiplies by D65 normalised so that RGB
//! (1, 1, 1) reads as pixel (1, 1, 1) (`conventions.rs`); the reading differs from 1 by the
//! RGB→spectrum upsampling error, pinned to 1 % by `area_light_seen_directly`. All other
//! expected values are (geometry) × [`constant_env_reference`] of the emitter's RGB, which is
//! exact up to that upsampling, and reflectances are plain numbers (constant spectra), so
//! they multiply exactly at every wavelength.

mod common;

use std::f64::consts::PI;

use common::{
    SeedStats, Tail, constant_env_reference, constant_env_reference_json, load, perspective,
    perspective_xy, pixel_averages, pixel_on_sphere, render_seeds, render_with, sci,
};

/// Independent renders per scene.
const K: usize = 16;
/// Samples per pixel of each render.
const SPP: u32 = 32;
/// First seed; render i uses `SEED + i`.
const SEED: u32 = 1;
/// Family-wise level of the per-pixel tests (Šidák over the pixel-channels tested).
const ALPHA: f64 = 0.01;
/// Bound on image and region averages, in standard errors.
const K_SIGMA: f64 = 3.0;
/// Sub-pixel grid (per axis) of the expected images.
const SUB: usize = 32;
/// The D65 normalisation: an RGB (1, 1, 1) emitter seen directly reads (1, 1, 1) to this
/// relative tolerance (`conventions.rs`).
const D65_TOL: f64 = 0.01;
/// Diffuse albedo of the lit planes.
const RHO: f64 = 0.5;

fn stats(json: &str) -> SeedStats {
    let s = render_seeds(&load(json), SPP, K, SEED);
    assert_eq!(s.nonfinite_samples, 0, "non-finite samples");
    s
}

/// `{"type": "scene", members…}`.
fn scene(members: &[&str]) -> String {
    format!(r#"{{"type": "scene", {}}}"#, members.join(",\n"))
}

fn integrator(max_depth: i32) -> String {
    format!(r#""integrator": {{"type": "path", "max_depth": {max_depth}}}"#)
}

/// Per-pixel t-test against `scale(x, y)` × `reference` (RGB), skipping pixels where `scale`
/// is `None`; a pixel-channel without spread (every sample equal, e.g. all zero) must match
/// exactly. Prints the largest |t|.
fn assert_scaled(
    name: &str,
    s: &SeedStats,
    reference: [f64; 3],
    scale: &dyn Fn(usize, usize) -> Option<f64>,
) {
    let r = s.assert_pixels(name, Tail::Both, ALPHA, 0.0, &|x, y| {
        scale(x, y).map(|k| reference.map(|r| k * r))
    });
    println!(
        "{name}: max |t| {:.2} ≤ {:.2} over {} pixel-channels (K {K}, spp {SPP})",
        r.max_abs_t, r.t_crit, r.n_tests
    );
}

// --- (a) An area light seen directly -------------------------------------------------------

/// A 20 × 20 emitting rectangle in z = 0 facing +z (`flip` turns it away), filling the view
/// of a camera on +z.
fn big_light(radiance: &str, flip: bool, max_depth: i32) -> String {
    scene(&[
        &perspective(
            [0.0, 0.0, 3.0],
            [0.0, 0.0, 0.0],
            40.0,
            16,
            16,
            "independent",
        ),
        &integrator(max_depth),
        &format!(
            r#""light": {{"type": "rectangle", "flip_normals": {flip}, "to_world": [{{"scale": 10}}],
                "emitter": {{"type": "area", "radiance": {radiance}}}}}"#
        ),
    ])
}

#[test]
fn area_light_seen_directly() {
    let reference = constant_env_reference([1.0; 3]);
    println!("RGB (1, 1, 1) emitter reads {reference:.6?}");
    for c in 0..3 {
        assert!(
            (reference[c] - 1.0).abs() <= D65_TOL,
            "RGB (1, 1, 1) reads {reference:?}, not 1 within {D65_TOL}"
        );
    }
    for max_depth in [-1, 1] {
        let name = format!("area light, max_depth {max_depth}");
        let s = stats(&big_light("[1, 1, 1]", false, max_depth));
        println!(
            "{name}: image mean {:.5?} ± {}",
            s.image_mean,
            sci(s.image_se)
        );
        for c in 0..3 {
            assert!(
                (s.image_mean[c] - 1.0).abs() <= D65_TOL,
                "{name}: {:?}",
                s.image_mean
            );
        }
        s.assert_image_mean(&name, K_SIGMA, reference);
        assert_scaled(&name, &s, reference, &|_, _| Some(1.0));
    }
    // Area lights are one-sided (Mitsuba): the back is black.
    let back = render_with(&load(&big_light("[1, 1, 1]", true, 1)), SPP, SEED, 2);
    assert!(
        back.image.data.iter().all(|p| *p == [0.0; 3]),
        "the back of an area light emits"
    );
}

#[test]
fn constant_spectrum_emitter_reads_equal_energy_white() {
    // A plain number is a constant spectrum: CIE XYZ (1, 1, 1) up to ∫x̄/∫ȳ and ∫z̄/∫ȳ,
    // i.e. Rec.709 (1.2048, 0.9483, 0.9089) — not (1, 1, 1).
    const EQUAL_ENERGY_SRGB: [f64; 3] = [1.2048, 0.9483, 0.9089];
    const TOL: f64 = 2e-3;
    let reference = constant_env_reference_json("1.0");
    println!("constant spectrum 1 reads {reference:.5?}");
    for c in 0..3 {
        assert!(
            (reference[c] - EQUAL_ENERGY_SRGB[c]).abs() <= TOL,
            "{reference:?}"
        );
    }
    let s = stats(&big_light("1.0", false, 1));
    s.assert_image_mean("constant-spectrum light", K_SIGMA, reference);
}

// --- (b) A diffuse plane under a directional light ---------------------------------------

/// Orthographic camera on +z looking down at a 20 × 20 diffuse plane z = 0 (albedo `RHO`)
/// lit by a directional light of irradiance E = π (RGB) propagating at `theta_deg` from −z.
fn directional_scene(theta_deg: f64) -> String {
    let t = theta_deg.to_radians();
    let e = PI as f32;
    scene(&[
        r#""sensor": {"type": "orthographic",
            "to_world": [{"lookat": {"origin": [0, 0, 5], "target": [0, 0, 0], "up": [0, 1, 0]}}],
            "film": {"type": "hdrfilm", "width": 8, "height": 8, "rfilter": {"type": "box"}},
            "sampler": {"type": "independent"}}"#,
        &integrator(-1),
        &format!(
            r#""plane": {{"type": "rectangle", "to_world": [{{"scale": 10}}],
                "bsdf": {{"type": "diffuse", "reflectance": {RHO}}}}}"#
        ),
        &format!(
            r#""sun": {{"type": "directional", "direction": [{}, 0, {}], "irradiance": [{e}, {e}, {e}]}}"#,
            t.sin(),
            -t.cos()
        ),
    ])
}

#[test]
fn directional_light_on_diffuse_plane() {
    // L = ρ E cos θ / π, with E = π: L = ρ cos θ.
    let reference = constant_env_reference([1.0; 3]);
    let mut means = Vec::new();
    for theta in [0.0f64, 60.0] {
        let name = format!("directional at {theta}°");
        let s = stats(&directional_scene(theta));
        let l = RHO * theta.to_radians().cos();
        println!(
            "{name}: image mean {:.5?} ± {} (expected {l} × reference)",
            s.image_mean,
            sci(s.image_se)
        );
        s.assert_image_mean(&name, K_SIGMA, reference.map(|r| l * r));
        assert_scaled(&name, &s, reference, &|_, _| Some(l));
        means.push(s.image_mean);
    }
    // Same seeds, same wavelengths (the first sample dimension), and a delta light: the
    // two renders differ only by the cosine factor, to float rounding.
    let ratio = [0, 1, 2].map(|c| means[1][c] / means[0][c]);
    println!("60° / 0° = {ratio:.7?} (cos 60° = 0.5)");
    for r in ratio {
        assert!(
            (r - 0.5).abs() <= SAME_SEED_TOL,
            "60° / 0° = {ratio:?}, not cos 60°"
        );
    }
}

/// Relative tolerance of comparisons between renders at the same seed that must agree up to
/// float rounding (same wavelengths and light samples, one factor different).
const SAME_SEED_TOL: f64 = 1e-5;

// --- (c) A point light above a diffuse plane ----------------------------------------------

/// Height of the point and spot lights above the plane.
const LIGHT_HEIGHT: f64 = 2.0;
/// Height of the camera looking straight down at the foot point.
const CAM_HEIGHT: f64 = 5.0;
/// Radiant intensity (RGB) of the point and spot lights: π d², so that L(foot) = ρ.
const INTENSITY: f64 = PI * LIGHT_HEIGHT * LIGHT_HEIGHT;

/// Radiance of the diffuse plane at distance `r` from the foot point of an isotropic
/// intensity `INTENSITY` at height d: ρ I cos θ / (π (d² + r²)) with cos θ = d/√(d² + r²).
fn point_lit_radiance(r: f64) -> f64 {
    let d = LIGHT_HEIGHT;
    RHO * INTENSITY * d / (PI * (d * d + r * r).powf(1.5))
}

/// A camera at height `CAM_HEIGHT` above the origin looking down (up +y) with horizontal
/// field of view `fov`, a 20 × 20 diffuse plane z = 0, and `light`.
fn plane_scene(fov: f64, res: u32, light: &str) -> String {
    scene(&[
        &perspective(
            [0.0, 0.0, CAM_HEIGHT as f32],
            [0.0, 0.0, 0.0],
            fov as f32,
            res,
            res,
            "independent",
        ),
        &integrator(-1),
        &format!(
            r#""plane": {{"type": "rectangle", "to_world": [{{"scale": 10}}],
                "bsdf": {{"type": "diffuse", "reflectance": {RHO}}}}}"#
        ),
        light,
    ])
}

/// Distance from the foot point of the plane point seen at film position (u, v).
fn plane_r(u: f64, v: f64, fov: f64) -> f64 {
    let (x, y) = perspective_xy(u, v, fov, 1.0);
    CAM_HEIGHT * (x * x + y * y).sqrt()
}

/// Field of view of the point-light test: the 8 × 8 image spans ±0.175 around the foot.
const POINT_FOV: f64 = 4.0;
/// Image side of the point-light test.
const POINT_RES: usize = 8;

#[test]
fn point_light_above_diffuse_plane() {
    let reference = constant_env_reference([1.0; 3]);
    let i = INTENSITY as f32;
    let s = stats(&plane_scene(
        POINT_FOV,
        POINT_RES as u32,
        &format!(
            r#""lamp": {{"type": "point", "position": [0, 0, {LIGHT_HEIGHT}], "intensity": [{i}, {i}, {i}]}}"#
        ),
    ));
    let n = POINT_RES;
    let expected = pixel_averages(n, n, SUB, |u, v| {
        point_lit_radiance(plane_r(u, v, POINT_FOV))
    });
    assert_scaled("point light", &s, reference, &|x, y| {
        Some(expected[y * n + x])
    });
    // The four centre pixels against the foot-point value ρ I / (π d²) = ρ, allowing for
    // the fall-off across their footprint (|r| ≤ 0.044: 0.07 %).
    let centre =
        |x: usize, y: usize| (n / 2 - 1..=n / 2).contains(&x) && (n / 2 - 1..=n / 2).contains(&y);
    let (m, se, _) = s.region_mean(centre);
    let footprint: f64 = [
        (n / 2 - 1, n / 2 - 1),
        (n / 2, n / 2 - 1),
        (n / 2 - 1, n / 2),
        (n / 2, n / 2),
    ]
    .iter()
    .map(|&(x, y)| expected[y * n + x])
    .sum::<f64>()
        / 4.0;
    let foot = point_lit_radiance(0.0);
    println!(
        "point light: centre {m:.5?} ± {}, foot ρI/(πd²) = {foot} × {reference:.5?}",
        sci(se)
    );
    for c in 0..3 {
        let bound = K_SIGMA * se[c] + (foot - footprint).abs() * reference[c];
        assert!(
            (m[c] - foot * reference[c]).abs() <= bound,
            "point light: centre channel {c} {} vs {} (bound {bound:.2e})",
            m[c],
            foot * reference[c]
        );
    }
}

// --- (d) A spot light -----------------------------------------------------------------------

/// Spot cut-off and full-intensity half-angles (degrees).
const SPOT_CUTOFF: f64 = 30.0;
const SPOT_BEAM: f64 = 15.0;
/// The 16 × 16 image spans ±1.5 around the foot point: the beam (r < 0.54), the fall-off
/// ring and the dark outside (r > 1.15).
const SPOT_FOV: f64 = 33.398_488_6;
const SPOT_RES: usize = 16;

#[test]
fn spot_light_above_diffuse_plane() {
    let reference = constant_env_reference([1.0; 3]);
    let i = INTENSITY as f32;
    let spot_light = format!(
        r#""spot": {{"type": "spot", "cutoff_angle": {SPOT_CUTOFF}, "beam_width": {SPOT_BEAM},
             "intensity": [{i}, {i}, {i}],
             "to_world": [{{"lookat": {{"origin": [0, 0, {LIGHT_HEIGHT}], "target": [0, 0, 0], "up": [0, 1, 0]}}}}]}}"#
    );
    let s = stats(&plane_scene(SPOT_FOV, SPOT_RES as u32, &spot_light));
    let n = SPOT_RES;
    let expected = pixel_averages(n, n, SUB, |u, v| {
        point_lit_radiance(plane_r(u, v, SPOT_FOV))
    });
    // Smallest and largest distance from the foot over a pixel's footprint (a square on the
    // plane, since the camera looks straight down).
    let r_range = |x: usize, y: usize| {
        let c = (n as f64 / 2.0).clamp(x as f64, x as f64 + 1.0);
        let d = (n as f64 / 2.0).clamp(y as f64, y as f64 + 1.0);
        let near = plane_r(c / n as f64, d / n as f64, SPOT_FOV);
        let far = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)]
            .iter()
            .map(|(a, b)| {
                plane_r(
                    (x as f64 + a) / n as f64,
                    (y as f64 + b) / n as f64,
                    SPOT_FOV,
                )
            })
            .fold(0.0, f64::max);
        (near, far)
    };
    let r_beam = LIGHT_HEIGHT * SPOT_BEAM.to_radians().tan();
    let r_cut = LIGHT_HEIGHT * SPOT_CUTOFF.to_radians().tan();
    let (mut n_in, mut n_out) = (0, 0);
    for y in 0..n {
        for x in 0..n {
            let (near, far) = r_range(x, y);
            n_in += usize::from(far < r_beam);
            n_out += usize::from(near > r_cut);
        }
    }
    assert!(
        n_in >= 4 && n_out >= 16,
        "{n_in} pixels in the beam, {n_out} outside the cone"
    );
    // Inside the beam a spot is a point light; outside the cut-off it is dark (exactly:
    // every sample must be zero). The fall-off ring is left to `light::spot`'s unit tests.
    assert_scaled("spot light", &s, reference, &|x, y| {
        let (near, far) = r_range(x, y);
        if far < r_beam {
            Some(expected[y * n + x])
        } else if near > r_cut {
            Some(0.0)
        } else {
            None
        }
    });
    println!("spot light: {n_in} pixels inside the beam, {n_out} outside the cut-off");
    // And exactly: at the same seed, the beam pixels equal those of a point light.
    let one = |light: &str| {
        render_with(
            &load(&plane_scene(SPOT_FOV, SPOT_RES as u32, light)),
            SPP,
            SEED,
            2,
        )
        .image
    };
    let spot = one(&spot_light);
    let point = one(&format!(
        r#""lamp": {{"type": "point", "position": [0, 0, {LIGHT_HEIGHT}], "intensity": [{i}, {i}, {i}]}}"#
    ));
    let mut worst = 0.0f64;
    for y in 0..n {
        for x in 0..n {
            if r_range(x, y).1 < r_beam {
                let (a, b) = (spot.get(x, y), point.get(x, y));
                for c in 0..3 {
                    worst = worst.max((f64::from(a[c]) / f64::from(b[c]) - 1.0).abs());
                }
            }
        }
    }
    println!("spot vs point light in the beam, same seed: max relative difference {worst:.1e}");
    assert!(
        worst <= SAME_SEED_TOL,
        "spot beam differs from a point light by {worst:.2e}"
    );
}

// --- (e) Panoramas: the whole sphere of directions ------------------------------------------

/// Equirectangular camera at the origin (identity transform: the image centre looks along
/// +z), `w`×`h`.
fn equirect(w: u32, h: u32) -> String {
    format!(
        r#""sensor": {{"type": "equirectangular",
            "film": {{"type": "hdrfilm", "width": {w}, "height": {h}, "rfilter": {{"type": "box"}}}},
            "sampler": {{"type": "independent"}}}}"#
    )
}

/// Direction seen at film position (u, v) of the equirectangular camera at identity
/// (`conventions.rs`: θ = πv from +y, φ = 2πu from −z towards +x).
fn equirect_dir(u: f64, v: f64) -> [f64; 3] {
    let (st, ct) = (PI * v).sin_cos();
    let (sp, cp) = (2.0 * PI * u).sin_cos();
    [st * sp, ct, -st * cp]
}

#[test]
fn equirect_camera_in_constant_environment() {
    let reference = constant_env_reference([1.0; 3]);
    let s = stats(&scene(&[
        &equirect(32, 16),
        &integrator(-1),
        r#""env": {"type": "constant", "radiance": [1, 1, 1]}"#,
    ]));
    s.assert_image_mean("equirect in constant env", K_SIGMA, reference);
    assert_scaled("equirect in constant env", &s, reference, &|_, _| Some(1.0));
}

/// Sphere light of the solid-angle test: radius and distance (angular radius 30°).
const BALL_R: f64 = 1.0;
const BALL_DIST: f64 = 2.0;
/// Panorama resolution of the solid-angle test.
const PANO_W: usize = 64;
const PANO_H: usize = 32;

#[test]
fn sphere_light_fills_its_solid_angle() {
    // A sphere of radius r at distance D subtends 2π(1 − cos α), sin α = r/D: a fraction
    // (1 − cos α)/2 of the sphere of directions. The panorama, weighted by each pixel's
    // solid angle, must integrate to that fraction times the emitted radiance.
    let reference = constant_env_reference([1.0; 3]);
    let s = stats(&scene(&[
        &equirect(PANO_W as u32, PANO_H as u32),
        &integrator(1),
        &format!(
            r#""ball": {{"type": "sphere", "center": [0, 0, {BALL_DIST}], "radius": {BALL_R},
                "emitter": {{"type": "area", "radiance": [1, 1, 1]}}}}"#
        ),
    ]));
    let cos_alpha = (1.0 - (BALL_R / BALL_DIST).powi(2)).sqrt();
    let sees_ball = |u: f64, v: f64| {
        let d = equirect_dir(u, v);
        f64::from(u8::from(d[2] > cos_alpha))
    };
    // Per pixel: the covered fraction of the pixel (pixels see the ball or black).
    let coverage = pixel_averages(PANO_W, PANO_H, 64, sees_ball);
    assert_scaled("sphere light panorama", &s, reference, &|x, y| {
        Some(coverage[y * PANO_W + x])
    });
    // Solid angle of a pixel in row j: (2π / W)(cos θ_j − cos θ_{j+1}).
    let omega = |y: usize| {
        let t0 = PI * y as f64 / PANO_H as f64;
        let t1 = PI * (y + 1) as f64 / PANO_H as f64;
        2.0 * PI / PANO_W as f64 * (t0.cos() - t1.cos())
    };
    let mut frac = [0.0; 3];
    let mut var = [0.0; 3];
    let mut frac_coverage = 0.0;
    for y in 0..PANO_H {
        for x in 0..PANO_W {
            let w = omega(y) / (4.0 * PI);
            let (m, se) = (s.mean_at(x, y), s.se_at(x, y));
            for c in 0..3 {
                frac[c] += w * m[c];
                var[c] += (w * se[c]).powi(2);
            }
            frac_coverage += w * coverage[y * PANO_W + x];
        }
    }
    let analytic = 0.5 * (1.0 - cos_alpha);
    // Weighting a pixel's mean by its solid angle ignores the variation of sin θ inside the
    // pixel. The same weighting of the exact coverage measures that error, which must be
    // small for the comparison of the render with the analytic fraction to mean anything.
    let discretisation = frac_coverage / analytic - 1.0;
    println!(
        "sphere light: solid-angle fraction {frac:.6?} ± {} (/ reference: {:.6?}), analytic {analytic:.6}, \
         pixel-weighted coverage {frac_coverage:.6} (relative discretisation error {discretisation:.1e})",
        sci(var.map(f64::sqrt)),
        [0, 1, 2].map(|c| frac[c] / reference[c])
    );
    assert!(
        discretisation.abs() <= SOLID_ANGLE_DISCRETISATION_TOL,
        "the panorama's pixel-weighted coverage {frac_coverage:.6} is not the analytic fraction {analytic:.6}"
    );
    for c in 0..3 {
        let bound = K_SIGMA * var[c].sqrt();
        assert!(
            (frac[c] - frac_coverage * reference[c]).abs() <= bound,
            "sphere light: channel {c} covers {:.6} of the sphere, expected {frac_coverage:.6} \
             (analytic {analytic:.6}; bound {bound:.2e})",
            frac[c] / reference[c],
        );
    }
}

/// Relative error allowed between the analytic solid-angle fraction and its pixel-weighted
/// discretisation on the `PANO_W` × `PANO_H` panorama (measured: 8.4·10⁻⁴).
const SOLID_ANGLE_DISCRETISATION_TOL: f64 = 2e-3;

// --- (f) max_depth semantics ------------------------------------------------------------------

/// Camera on +z looking at a diffuse unit sphere at the origin (albedo 0.8); to the right,
/// at x = 2, a 2 × 2 area light facing −x (towards the sphere, and obliquely the camera).
fn sphere_and_side_light(max_depth: i32) -> String {
    scene(&[
        &perspective(
            [0.0, 0.0, 4.0],
            [0.0, 0.0, 0.0],
            60.0,
            32,
            16,
            "independent",
        ),
        &integrator(max_depth),
        r#""ball": {"type": "sphere", "bsdf": {"type": "diffuse", "reflectance": 0.8}}"#,
        r#""light": {"type": "rectangle",
            "to_world": [{"rotate": {"axis": [0, 1, 0], "angle": -90}}, {"translate": [2, 0, 0]}],
            "emitter": {"type": "area", "radiance": [1, 1, 1]}}"#,
    ])
}

/// Whether the ray from (0, 0, 4) through film position (u, v) of `sphere_and_side_light`'s
/// camera first meets the light's emitting side.
fn sees_side_light(u: f64, v: f64) -> bool {
    // Mitsuba look_at towards −z with up +y: camera +x (image-left) is world −x.
    let (x, y) = perspective_xy(u, v, 60.0, 2.0);
    let (o, d) = ([0.0, 0.0, 4.0], [-x, y, -1.0]);
    // The light: x = 2, |y| ≤ 1, |z| ≤ 1, emitting towards −x (the camera is at x < 2).
    if d[0] <= 0.0 {
        return false;
    }
    let t = (2.0 - o[0]) / d[0];
    let (py, pz) = (o[1] + t * d[1], o[2] + t * d[2]);
    if py.abs() > 1.0 || pz.abs() > 1.0 {
        return false;
    }
    // Not hidden by the unit sphere (|o + s d| = 1 for some 0 < s < t).
    let dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    let b = o[0] * d[0] + o[1] * d[1] + o[2] * d[2];
    let c = o[0] * o[0] + o[1] * o[1] + o[2] * o[2] - 1.0;
    let disc = b * b - dd * c;
    disc < 0.0 || (-b - disc.sqrt()) / dd > t
}

#[test]
fn max_depth_one_shows_only_emitters() {
    let reference = constant_env_reference([1.0; 3]);
    let (w, h) = (32, 16);
    let coverage = pixel_averages(w, h, 64, |u, v| f64::from(u8::from(sees_side_light(u, v))));
    let n_light = coverage.iter().filter(|&&c| c == 1.0).count();
    assert!(n_light >= 4, "only {n_light} pixels see the light");
    let on_ball = |x, y| pixel_on_sphere(x, y, w, h, 60.0, 1.0, 4.0, true);

    // max_depth 1: the light where it is seen, exactly black elsewhere (the lit sphere too).
    let s1 = stats(&sphere_and_side_light(1));
    assert_scaled("max_depth 1", &s1, reference, &|x, y| {
        Some(coverage[y * w + x])
    });
    let (ball1, _, n_ball) = s1.region_mean(on_ball);
    assert_eq!(ball1, [0.0; 3], "max_depth 1: the sphere is lit");

    // max_depth 2 adds direct lighting: the sphere lights up; the light reads the same.
    let s2 = stats(&sphere_and_side_light(2));
    let (ball2, se2, _) = s2.region_mean(on_ball);
    println!(
        "max_depth 2: {n_ball} sphere pixels average {ball2:.5?} ± {}",
        sci(se2)
    );
    for c in 0..3 {
        assert!(
            ball2[c] > K_SIGMA * se2[c] && ball2[c] > 1e-3,
            "max_depth 2: the sphere stays black"
        );
    }
    assert_scaled("max_depth 2, light pixels", &s2, reference, &|x, y| {
        (coverage[y * w + x] == 1.0).then_some(1.0)
    });
}

/// A floor (the plane y = 0), a ceiling at height 3 (both diffuse 0.8, 10 × 10)
/// and between them, at height 2, a small area light facing the ceiling: the floor only
/// sees the light's dark back, so it is lit by the ceiling alone. The camera at height 1.5
/// looks straight down at the floor.
fn floor_lit_by_ceiling(max_depth: i32) -> String {
    scene(&[
        r#""sensor": {"type": "perspective", "fov": 40,
            "to_world": [{"lookat": {"origin": [0, 1.5, 0], "target": [0, 0, 0], "up": [0, 0, -1]}}],
            "film": {"type": "hdrfilm", "width": 8, "height": 8, "rfilter": {"type": "box"}},
            "sampler": {"type": "independent"}}"#,
        &integrator(max_depth),
        r#""floor": {"type": "rectangle", "bsdf": {"type": "diffuse", "reflectance": 0.8},
            "to_world": [{"scale": 5}, {"rotate": {"axis": [1, 0, 0], "angle": -90}}]}"#,
        r#""ceiling": {"type": "rectangle", "bsdf": {"type": "diffuse", "reflectance": 0.8},
            "to_world": [{"scale": 5}, {"rotate": {"axis": [1, 0, 0], "angle": 90}}, {"translate": [0, 3, 0]}]}"#,
        r#""light": {"type": "rectangle",
            "to_world": [{"scale": 0.5}, {"rotate": {"axis": [1, 0, 0], "angle": -90}}, {"translate": [0, 2, 0]}],
            "emitter": {"type": "area", "radiance": [10, 10, 10]}}"#,
    ])
}

#[test]
fn max_depth_two_is_direct_lighting_only() {
    for max_depth in [1, 2] {
        let s = stats(&floor_lit_by_ceiling(max_depth));
        assert!(
            s.mean.iter().all(|p| *p == [0.0; 3]),
            "max_depth {max_depth}: the floor, lit only via the ceiling, is not black: {:?}",
            s.image_mean
        );
    }
    let s = stats(&floor_lit_by_ceiling(3));
    println!(
        "max_depth 3: floor {:.5?} ± {}",
        s.image_mean,
        sci(s.image_se)
    );
    for c in 0..3 {
        assert!(
            s.image_mean[c] > K_SIGMA * s.image_se[c] && s.image_mean[c] > 1e-3,
            "max_depth 3: the floor is black"
        );
    }
    let (lo, _) = s.range(|_, _| true);
    assert!(lo > 0.0, "max_depth 3: some floor pixel is black");
}

#[test]
fn max_depth_zero_renders_nothing() {
    // Mitsuba 3 `path`: max_depth 0 returns zero radiance, even for emitters seen directly
    // (`if (m_max_depth == 0) return 0`), and the schema documents Mitsuba's convention
    // (`max_depth` = longest path in segments, so 0 allows none).
    let out = render_with(&load(&big_light("[1, 1, 1]", false, 0)), SPP, SEED, 2);
    let mean = common::image_average(&out.image);
    assert_eq!(mean, [0.0; 3], "max_depth 0 shows the light");
}

// --- (f) Light selection ---------------------------------------------------------------------

/// Irradiance of the sun in [`sun_and_sky_scene`], in units of π.
const SUN_E_OVER_PI: f64 = 3.0;

/// [`directional_scene`] at normal incidence (E = 3π) under a constant sky of radiance 1
/// (RGB), with `integrator` choosing lights by `light_sampler`.
fn sun_and_sky_scene(integrator: &str, light_sampler: &str) -> String {
    let e = (SUN_E_OVER_PI * PI) as f32;
    scene(&[
        r#""sensor": {"type": "orthographic",
            "to_world": [{"lookat": {"origin": [0, 0, 5], "target": [0, 0, 0], "up": [0, 1, 0]}}],
            "film": {"type": "hdrfilm", "width": 8, "height": 8, "rfilter": {"type": "box"}},
            "sampler": {"type": "independent"}}"#,
        &format!(
            r#""integrator": {{"type": "{integrator}", "max_depth": -1, "light_sampler": "{light_sampler}"}}"#
        ),
        &format!(
            r#""plane": {{"type": "rectangle", "to_world": [{{"scale": 10}}],
                "bsdf": {{"type": "diffuse", "reflectance": {RHO}}}}}"#
        ),
        &format!(
            r#""sun": {{"type": "directional", "direction": [0, 0, -1], "irradiance": [{e}, {e}, {e}]}}"#
        ),
        r#""sky": {"type": "constant", "radiance": [1, 1, 1]}"#,
    ])
}

#[test]
fn sun_and_sky_is_unbiased_for_every_light_sampler() {
    // The plane sees the sun (E = 3π) and the upper hemisphere of the sky (E = π · 1):
    // L = ρ (3π + π) / π = 4ρ. The sky seen past the plane's edge is outside the view.
    let reference = constant_env_reference([1.0; 3]);
    let l = (SUN_E_OVER_PI + 1.0) * RHO;
    // Power rule (light::sampler docs): Φ_sun = π r² E, Φ_sky = π r² · π L̄, same spectrum
    // shape, so Φ_sun / Φ_sky = 3; mixed with the uniform share.
    let f = f64::from(turbida::light::UNIFORM_FRACTION);
    let power_sun = (1.0 - f) * SUN_E_OVER_PI / (SUN_E_OVER_PI + 1.0) + f / 2.0;
    for integrator in ["path", "volpath"] {
        // Both lights are at infinity, so the spatial rule is the power rule everywhere.
        for (light_sampler, p_sun) in [
            ("uniform", 0.5),
            ("power", power_sun),
            ("spatial", power_sun),
        ] {
            let json = sun_and_sky_scene(integrator, light_sampler);
            let sc = load(&json);
            let p = turbida::math::Vec3::new(1.0, 2.0, 0.0);
            let pmf = [sc.light_sampler.pmf(p, 0), sc.light_sampler.pmf(p, 1)];
            assert!(
                (f64::from(pmf[0]) - p_sun).abs() < 1e-5
                    && (f64::from(pmf[1]) - (1.0 - p_sun)).abs() < 1e-5,
                "{light_sampler}: pmf {pmf:?}, expected sun {p_sun}"
            );
            let name = format!("{integrator}, {light_sampler} light selection");
            let s = stats(&json);
            println!(
                "{name}: pmf {pmf:?}, image mean {:.5?} ± {} (expected {l} × reference)",
                s.image_mean,
                sci(s.image_se)
            );
            s.assert_image_mean(&name, K_SIGMA, reference.map(|r| l * r));
            assert_scaled(&name, &s, reference, &|_, _| Some(l));
        }
    }
}

/// Field of view of [`lamp_and_sky_is_unbiased_for_every_light_sampler`]: the plane out to
/// r ≈ 5, where the lamp's share of the irradiance has fallen from 1/2 to 1/70.
const LAMP_SKY_FOV: f64 = 90.0;
/// Image side of that test.
const LAMP_SKY_RES: usize = 16;

#[test]
fn lamp_and_sky_is_unbiased_for_every_light_sampler() {
    // A point lamp (L = ρ at the foot) and a constant sky of radiance 1 (adds ρ · π / π = ρ
    // everywhere). Under the spatial rule the sky's selection probability varies across the
    // plane, and the MIS weight of a BSDF-sampled ray that escapes to the sky must use the
    // probability at the vertex it left.
    let reference = constant_env_reference([1.0; 3]);
    let i = INTENSITY as f32;
    let n = LAMP_SKY_RES;
    let expected = pixel_averages(n, n, SUB, |u, v| {
        point_lit_radiance(plane_r(u, v, LAMP_SKY_FOV)) + RHO
    });
    for integrator in ["path", "volpath"] {
        for light_sampler in ["uniform", "power", "spatial"] {
            let json = plane_scene(
                LAMP_SKY_FOV,
                n as u32,
                &format!(
                    r#""lamp": {{"type": "point", "position": [0, 0, {LIGHT_HEIGHT}], "intensity": [{i}, {i}, {i}]}},
                    "sky": {{"type": "constant", "radiance": [1, 1, 1]}}"#
                ),
            )
            .replace(
                r#""type": "path""#,
                &format!(r#""type": "{integrator}", "light_sampler": "{light_sampler}""#),
            );
            let name = format!("lamp and sky, {integrator}, {light_sampler}");
            let s = stats(&json);
            assert_scaled(&name, &s, reference, &|x, y| Some(expected[y * n + x]));
            let mean = expected.iter().sum::<f64>() / expected.len() as f64;
            println!(
                "{name}: image mean {:.5?} ± {} (expected {mean:.5} × reference)",
                s.image_mean,
                sci(s.image_se)
            );
            s.assert_image_mean(&name, K_SIGMA, reference.map(|r| mean * r));
        }
    }
}

#[test]
fn an_unknown_light_sampler_is_an_error_that_lists_the_choices() {
    let json = sun_and_sky_scene("volpath", "bogus");
    let err = turbida::scene::SceneDesc::from_json_str(&json, None)
        .err()
        .expect("an unknown light_sampler must not parse")
        .to_string();
    assert!(
        err.contains("bogus")
            && err.contains("uniform")
            && err.contains("power")
            && err.contains("spatial"),
        "{err}"
    );
}

/// The statistics the image-average checks rest on: normal tail probabilities (Abramowitz &
/// Stegun table 26.1) and Student's t critical values (their table 26.10), and the K = 16
/// bound equivalent to 3σ.
#[test]
fn normal_and_student_t_tails() {
    for (k, p) in [
        (1.0, 0.317_310_5),
        (2.0, 0.045_500_26),
        (3.0, 0.002_699_796),
    ] {
        let got = common::normal_two_sided_p(k);
        assert!(
            (got / p - 1.0).abs() < 1e-6,
            "P(|Z| > {k}) = {got}, want {p}"
        );
    }
    for (alpha, dof, t) in [(0.05, 15.0, 2.131), (0.01, 15.0, 2.947), (0.01, 5.0, 4.032)] {
        let got = common::student_t_critical(alpha, dof);
        assert!(
            (got - t).abs() < 1e-3,
            "t({dof}) at {alpha}: {got}, want {t}"
        );
    }
    let t = common::student_t_critical(common::normal_two_sided_p(K_SIGMA), K as f64 - 1.0);
    assert!((t - 3.586).abs() < 1e-3, "{K_SIGMA}σ with K = {K}: t = {t}");
}
