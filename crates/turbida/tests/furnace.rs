//! White-furnace tests (STYLE.md, "Numerical testability" item 7).
//!
//! An object whose surfaces neither absorb nor emit, placed in a constant environment of
//! radiance L, is invisible: the rendering equation is solved by L everywhere, so every
//! pixel must read L whatever the geometry, BSDF, path depth or sampling. With albedo < 1
//! nothing may exceed L (energy conservation); for a *convex* object of albedo ρ every
//! camera path scatters once and escapes, so the pixel is exactly ρ·L.
//!
//! Every test renders `K` independent seeds at `SPP` samples per pixel with the path tracer
//! at unbounded depth (`max_depth` −1) and Russian roulette from the first bounce
//! (`rr_depth` 1, so that roulette weights are exercised in every scene), and compares
//!
//! * the image average, per channel, within `K_SIGMA` standard errors estimated from the
//!   spread of the `K` image averages, and
//! * every pixel-channel with a Student-t test (K − 1 degrees of freedom) at family-wise
//!   level `ALPHA`, Šidák-corrected over the pixel-channels (see `common`).
//!
//! L is the environment RGB (1, 1, 1) as the renderer reads it directly
//! ([`common::constant_env_reference`], within 3·10⁻⁴ of 1).

mod common;

use common::{SeedStats, Tail, constant_env_reference, load, pixel_on_sphere, render_seeds};

/// Independent renders per scene.
const K: usize = 16;
/// Samples per pixel of each render.
const SPP: u32 = 64;
/// First seed; render i uses `SEED + i`.
const SEED: u32 = 1;
/// Bound on the image average, in standard errors (two-sided P ≈ 0.009 for t with 15 dof).
const K_SIGMA: f64 = 3.0;
/// Family-wise level of the per-pixel tests (Šidák over all pixel-channels).
const ALPHA: f64 = 0.01;
/// Image side in pixels.
const RES: u32 = 16;
/// Horizontal field of view (degrees); the unit sphere at distance `CAM_DIST` covers the
/// centre of the image and leaves the corners to the environment.
const FOV: f64 = 50.0;
/// Distance from the camera to the sphere's centre.
const CAM_DIST: f64 = 3.0;
/// Environment radiance (RGB, D65-normalised: reads as pixel (1, 1, 1)).
const ENV_RGB: [f32; 3] = [1.0, 1.0, 1.0];

/// A furnace scene: the camera on +z looking at the origin, the environment, and `shapes`
/// (JSON members, comma-separated; may be empty).
fn furnace_scene(shapes: &str) -> String {
    furnace_scene_rr(shapes, 1)
}

/// [`furnace_scene`] with Russian roulette from depth `rr_depth`.
fn furnace_scene_rr(shapes: &str, rr_depth: u32) -> String {
    let sep = if shapes.is_empty() { "" } else { "," };
    format!(
        r#"{{"type": "scene",
            {sensor},
            "integrator": {{"type": "path", "max_depth": -1, "rr_depth": {rr_depth}}},
            "env": {{"type": "constant", "radiance": {ENV_RGB:?}}}{sep}
            {shapes}}}"#,
        sensor = common::perspective(
            [0.0, 0.0, CAM_DIST as f32],
            [0.0, 0.0, 0.0],
            FOV as f32,
            RES,
            RES,
            "independent"
        ),
    )
}

/// A unit sphere at the origin with `bsdf` (JSON object).
fn sphere(bsdf: &str) -> String {
    format!(r#""ball": {{"type": "sphere", "radius": 1.0, "bsdf": {bsdf}}}"#)
}

fn stats(shapes: &str) -> SeedStats {
    let s = render_seeds(&load(&furnace_scene(shapes)), SPP, K, SEED);
    assert_eq!(s.nonfinite_samples, 0, "non-finite samples in a furnace");
    s
}

/// Print what a test measured (visible with `--nocapture`).
fn report(name: &str, s: &SeedStats, env: [f64; 3]) {
    println!(
        "{name}: image mean {:.5?} (env {:.5?}), its standard error {}, per-pixel standard \
         error mean {:.2e} max {:.2e}, K {K}, spp {SPP}",
        s.image_mean,
        env,
        common::sci(s.image_se),
        s.mean_se(),
        s.max_se()
    );
}

/// The white furnace proper: every pixel equals the environment, image average and
/// pixel by pixel.
fn assert_white_furnace(name: &str, shapes: &str) -> SeedStats {
    let env = constant_env_reference(ENV_RGB);
    let s = stats(shapes);
    report(name, &s, env);
    s.assert_image_mean(name, K_SIGMA, env);
    let r = s.assert_pixels(name, Tail::Both, ALPHA, 0.0, &|_, _| Some(env));
    println!(
        "{name}: max |t| {:.2} ≤ {:.2} over {} pixel-channels",
        r.max_abs_t, r.t_crit, r.n_tests
    );
    s
}

#[test]
fn diffuse_sphere_albedo_one() {
    assert_white_furnace(
        "diffuse",
        &sphere(r#"{"type": "diffuse", "reflectance": 1.0}"#),
    );
}

#[test]
fn diffuse_interreflection_sphere_on_plane() {
    // Non-convex: the sphere rests on a two-sided albedo-1 plane, so paths bounce between
    // the two near the contact point and Russian roulette decides most of them.
    let shapes = format!(
        r#"{},
        "floor": {{"type": "rectangle",
                  "to_world": [{{"scale": 2.5}}, {{"rotate": {{"axis": [1, 0, 0], "angle": -90}}}},
                               {{"translate": [0, -1, 0]}}],
                  "bsdf": {{"type": "twosided", "bsdf": {{"type": "diffuse", "reflectance": 1.0}}}}}}"#,
        sphere(r#"{"type": "diffuse", "reflectance": 1.0}"#)
    );
    assert_white_furnace("diffuse interreflection", &shapes);
}

#[test]
fn smooth_mirror_sphere_is_exact() {
    // Mitsuba's "none" conductor (η = 0, k = 1) reflects everything: the furnace holds
    // statistically...
    let mirror = sphere(r#"{"type": "conductor", "material": "none"}"#);
    assert_white_furnace("mirror", &mirror);
    // ...and exactly: the wavelengths are the first sample dimension, so at the same seed a
    // pixel that sees the environment through the mirror gets the same spectral sample as
    // the pixel that sees it directly. Without Russian roulette (which kills 5 % of the
    // mirror paths and reweights the rest) the images agree to float rounding.
    let with = common::render_with(&load(&furnace_scene_rr(&mirror, NO_RR)), SPP, SEED, 1).image;
    let without = common::render_with(&load(&furnace_scene_rr("", NO_RR)), SPP, SEED, 1).image;
    let mut worst = 0.0f32;
    for (a, b) in with.data.iter().zip(&without.data) {
        for c in 0..3 {
            worst = worst.max((a[c] - b[c]).abs() / b[c].abs());
        }
    }
    println!("mirror vs empty furnace at the same seed: max relative difference {worst:.2e}");
    assert!(
        worst <= MIRROR_EXACT_TOL,
        "mirror furnace differs from the empty one by {worst:.3e} (relative)"
    );
    // "none" is η = 0, k = 1: giving those explicitly renders the same image, bit for bit.
    let explicit = sphere(r#"{"type": "conductor", "eta": 0.0, "k": 1.0}"#);
    let explicit = common::render_with(&load(&furnace_scene(&explicit)), SPP, SEED, 1).image;
    let named = common::render_with(&load(&furnace_scene(&mirror)), SPP, SEED, 1).image;
    assert!(
        explicit.data == named.data,
        "conductor η = 0, k = 1 differs from \"none\""
    );
}

/// An `rr_depth` no path of these scenes reaches.
const NO_RR: u32 = 1000;

/// Relative tolerance of the same-seed mirror comparison: float rounding of one Fresnel
/// evaluation and one reflection (a few ulp of f32).
const MIRROR_EXACT_TOL: f32 = 1e-5;

#[test]
fn smooth_dielectric_sphere() {
    // R + T = 1 at every interface, and the radiance scaling of refraction (1/η² in,
    // η² out) cancels on the way out.
    assert_white_furnace(
        "dielectric",
        &sphere(r#"{"type": "dielectric", "int_ior": 1.5, "ext_ior": 1.0}"#),
    );
}

#[test]
fn twosided_diffuse_rectangle_from_behind() {
    // A rectangle (normal +z before the transform) turned 150° about y, so the camera on +z
    // sees its back, tilted by 30°, and the rectangle fills part of the image.
    let rect = |bsdf: &str| {
        format!(
            r#""panel": {{"type": "rectangle",
                 "to_world": [{{"scale": 0.9}}, {{"rotate": {{"axis": [0, 1, 0], "angle": 150}}}}],
                 "bsdf": {bsdf}}}"#
        )
    };
    assert_white_furnace(
        "twosided diffuse",
        &rect(r#"{"type": "twosided", "bsdf": {"type": "diffuse", "reflectance": 1.0}}"#),
    );
    // Control: without `twosided` the back of a diffuse surface is black (Mitsuba), so the
    // test above does exercise the two-sided wrapper. The centre pixel sees the panel.
    let one_sided = common::render_with(
        &load(&furnace_scene(&rect(
            r#"{"type": "diffuse", "reflectance": 1.0}"#,
        ))),
        SPP,
        SEED,
        1,
    )
    .image;
    let c = one_sided.get(RES as usize / 2, RES as usize / 2);
    assert!(c == [0.0; 3], "back of a one-sided diffuse panel: {c:?}");
}

/// GGX roughness of the rough-BSDF furnace tests.
const ROUGH_ALPHA: f64 = 0.1;

/// Directional albedo E(μ) of a GGX conductor with F = 1 (Mitsuba's "none", η = 0, k = 1)
/// and Smith's separable masking-shadowing G1(wo)·G1(wi) (as Mitsuba's `roughconductor`),
/// at cos θo = `mu`: E = ∫ D(h) G1(wo) G1(wi) (wo·h)/μ `dω_h` over half-vectors whose
/// mirrored direction wi lies above the surface. Midpoint quadrature in (ψ, φ) with
/// θh = atan(α tan ψ), which follows GGX's heavy tail; 400 × 200 nodes agree with 800 × 200
/// to 3·10⁻⁵.
fn ggx_mirror_albedo(alpha: f64, mu: f64) -> f64 {
    use std::f64::consts::{FRAC_PI_2, PI};
    const N_PSI: usize = 400;
    const N_PHI: usize = 200;
    let a2 = alpha * alpha;
    let g1 = |cos_v: f64| {
        let tan2 = (1.0 - cos_v * cos_v) / (cos_v * cos_v);
        2.0 / (1.0 + (1.0 + a2 * tan2).sqrt())
    };
    let o = [(1.0 - mu * mu).sqrt(), 0.0, mu];
    let mut sum = 0.0;
    for i in 0..N_PSI {
        let psi = (i as f64 + 0.5) / N_PSI as f64 * FRAC_PI_2;
        let tan_h = alpha * psi.tan();
        let theta_h = tan_h.atan();
        let dtheta =
            alpha / (psi.cos().powi(2) * (1.0 + tan_h * tan_h)) * (FRAC_PI_2 / N_PSI as f64);
        let (sin_h, cos_h) = theta_h.sin_cos();
        let d = 1.0 / (PI * a2 * cos_h.powi(4) * (1.0 + tan_h * tan_h / a2).powi(2));
        // φ over [0, π], doubled: the integrand is symmetric about the plane of wo.
        for j in 0..N_PHI {
            let phi = (j as f64 + 0.5) / N_PHI as f64 * PI;
            let h = [sin_h * phi.cos(), sin_h * phi.sin(), cos_h];
            let oh = o[0] * h[0] + o[2] * h[2];
            let wi_z = 2.0 * oh * h[2] - o[2];
            if oh <= 0.0 || wi_z <= 0.0 {
                continue;
            }
            sum += d * g1(mu) * g1(wi_z) * oh / mu * sin_h * dtheta * (2.0 * PI / N_PHI as f64);
        }
    }
    sum
}

/// Sub-pixel grid (per axis) of the expected furnace image of the rough mirror sphere.
const SUBPIXELS: usize = 32;
/// Nodes of the E(μ) table, uniform in μ ∈ (0, 1], linearly interpolated.
const ALBEDO_TABLE: usize = 128;

#[test]
fn rough_conductor_mirror_sphere_matches_directional_albedo() {
    // A single-scattering microfacet model loses the light that would leave after several
    // bounces between microfacets; for GGX that includes ~1.2 % even at normal incidence
    // (its heavy tail mirrors part of the light below the horizon). The sphere is convex,
    // so a camera path scatters once and escapes: each pixel reads the environment times
    // E(μ) averaged over the pixel, μ the cosine between the view ray and the normal.
    let env = constant_env_reference(ENV_RGB);
    let s = stats(&sphere(&format!(
        r#"{{"type": "roughconductor", "material": "none", "distribution": "ggx", "alpha": {ROUGH_ALPHA}}}"#
    )));
    report("roughconductor", &s, env);
    s.assert_image_mean_at_most("roughconductor ≤ env", K_SIGMA, env);
    s.assert_pixels(
        "roughconductor ≤ env",
        Tail::Upper,
        ALPHA,
        0.0,
        &|_, _| Some(env),
    );

    let table: Vec<f64> = (0..=ALBEDO_TABLE)
        .map(|i| ggx_mirror_albedo(ROUGH_ALPHA, (i as f64 / ALBEDO_TABLE as f64).max(1e-3)))
        .collect();
    let albedo = |mu: f64| {
        let x = mu.clamp(0.0, 1.0) * ALBEDO_TABLE as f64;
        let i = (x as usize).min(ALBEDO_TABLE - 1);
        let f = x - i as f64;
        table[i] * (1.0 - f) + table[i + 1] * f
    };
    let n = RES as usize;
    let tan_half = (0.5 * FOV.to_radians()).tan();
    let mut expected = vec![0.0f64; n * n];
    for (k, e) in expected.iter_mut().enumerate() {
        let (px, py) = (k % n, k / n);
        let mut sum = 0.0;
        for a in 0..SUBPIXELS {
            for b in 0..SUBPIXELS {
                let u = (px as f64 + (a as f64 + 0.5) / SUBPIXELS as f64) / n as f64;
                let v = (py as f64 + (b as f64 + 0.5) / SUBPIXELS as f64) / n as f64;
                let (x, y) = ((1.0 - 2.0 * u) * tan_half, (1.0 - 2.0 * v) * tan_half);
                // Impact parameter of the ray on the unit sphere: CAM_DIST · sin θ.
                let b2 = CAM_DIST * CAM_DIST * (x * x + y * y) / (1.0 + x * x + y * y);
                sum += if b2 < 1.0 {
                    albedo((1.0 - b2).sqrt())
                } else {
                    1.0
                };
            }
        }
        *e = sum / (SUBPIXELS * SUBPIXELS) as f64;
    }
    let image_expected = expected.iter().sum::<f64>() / expected.len() as f64;
    println!(
        "roughconductor: E(1) = {:.5}, E(0.5) = {:.5}, E(0.1) = {:.5}; expected image mean {:.5} \
         (loss {:.3} %), measured {:.5?}",
        albedo(1.0),
        albedo(0.5),
        albedo(0.1),
        image_expected,
        100.0 * (1.0 - image_expected),
        [0, 1, 2].map(|c| s.image_mean[c] / env[c]),
    );
    s.assert_image_mean(
        "roughconductor = E(μ)",
        K_SIGMA,
        env.map(|e| e * image_expected),
    );
    let r = s.assert_pixels("roughconductor = E(μ)", Tail::Both, ALPHA, 0.0, &|x, y| {
        Some(env.map(|e| e * expected[y * n + x]))
    });
    println!(
        "roughconductor: max |t| {:.2} ≤ {:.2}",
        r.max_abs_t, r.t_crit
    );
}

/// Largest accepted energy loss of the rough dielectric at `ROUGH_ALPHA`, as a fraction of
/// the environment, for the image average. Measured at K = 16, spp = 64, seed 1: 2.78 % …
/// 2.93 % over R, G, B. The sphere covers 45 % of the image, so that is ~6.4 % of the light
/// that meets it: light crosses at least two rough interfaces, and the rough mirror above
/// loses ~3 % averaged over the disk at one. The bound leaves room for changes to the
/// sampling, not for a lost lobe.
const ROUGH_DIELECTRIC_MAX_LOSS: f64 = 0.04;

#[test]
fn rough_dielectric_sphere() {
    // Rough dielectrics lose a little energy: never above the environment, pixel by pixel
    // and on average, and on average within ROUGH_DIELECTRIC_MAX_LOSS of it.
    let name = "roughdielectric";
    let env = constant_env_reference(ENV_RGB);
    let s = stats(&sphere(&format!(
        r#"{{"type": "roughdielectric", "distribution": "ggx", "alpha": {ROUGH_ALPHA},
             "int_ior": 1.5, "ext_ior": 1.0}}"#
    )));
    report(name, &s, env);
    s.assert_image_mean_at_most(name, K_SIGMA, env);
    s.assert_pixels(name, Tail::Upper, ALPHA, 0.0, &|_, _| Some(env));
    let loss = [0, 1, 2].map(|c| 1.0 - s.image_mean[c] / env[c]);
    println!("{name}: energy loss {:.3?} %", loss.map(|l| 100.0 * l));
    for (c, l) in loss.iter().enumerate() {
        assert!(
            *l <= ROUGH_DIELECTRIC_MAX_LOSS,
            "{name}: channel {c} loses {:.2} % > {:.2} %",
            100.0 * l,
            100.0 * ROUGH_DIELECTRIC_MAX_LOSS
        );
    }
}

/// Albedo of the grey furnace test.
const GREY_ALBEDO: f64 = 0.5;

#[test]
fn grey_diffuse_sphere_conserves_energy() {
    let env = constant_env_reference(ENV_RGB);
    let s = stats(&sphere(&format!(
        r#"{{"type": "diffuse", "reflectance": {GREY_ALBEDO}}}"#
    )));
    report("grey diffuse", &s, env);
    let (w, h) = (RES as usize, RES as usize);
    // Nothing exceeds the environment, anywhere.
    s.assert_image_mean_at_most("grey diffuse", K_SIGMA, env);
    s.assert_pixels("grey diffuse ≤ env", Tail::Upper, ALPHA, 0.0, &|_, _| {
        Some(env)
    });
    // A convex albedo-ρ object in a furnace reads exactly ρ·L where it covers the pixel
    // (one bounce, then the environment), and L where it does not (mixed pixels on the
    // silhouette are skipped).
    let on = |x, y| pixel_on_sphere(x, y, w, h, FOV, 1.0, CAM_DIST, true);
    let off = |x, y| pixel_on_sphere(x, y, w, h, FOV, 1.0, CAM_DIST, false);
    s.assert_pixels("grey diffuse = ρL", Tail::Both, ALPHA, 0.0, &|x, y| {
        if on(x, y) {
            Some(env.map(|e| GREY_ALBEDO * e))
        } else if off(x, y) {
            Some(env)
        } else {
            None
        }
    });
    // Averaged, the covered pixels are clearly darker than L and equal ρL to ~0.5 % (the
    // per-pixel test above resolves only ~5 % per pixel).
    let (m, se, n) = s.region_mean(on);
    println!(
        "grey diffuse: {n} covered pixels average {m:.5?} ± {}",
        common::sci(se)
    );
    for c in 0..3 {
        assert!(
            m[c] + K_SIGMA * se[c] < env[c],
            "covered pixels are not darker than the environment"
        );
        assert!(
            (m[c] - GREY_ALBEDO * env[c]).abs() <= K_SIGMA * se[c],
            "grey diffuse: covered pixels average {:.5} in channel {c}, expected ρL = {:.5}",
            m[c],
            GREY_ALBEDO * env[c]
        );
    }
}
