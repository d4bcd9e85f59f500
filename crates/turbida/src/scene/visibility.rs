//! Which media no light can be seen from: next-event estimation there always scores zero,
//! so the integrator skips its shadow rays.
//!
//! Why: a medium inside a refracting boundary (milk in a glass, a smooth or rough dielectric
//! sphere of smoke) is lit only through its boundary's BSDF. A shadow ray from inside meets
//! the boundary first, and a surface that is not `null` or `thindielectric` stops a shadow
//! ray (volpath's null transmission is 0 there), so every such shadow ray returns zero after
//! a full BVH query, a surface hit and the boundary's BSDF.

use super::ShapeInfo;
use crate::integrator::escape_guide::SphereProxy;
use crate::light::Light;
use crate::material::Material;
use crate::math::Bounds3;
use crate::shape::Shape;
use std::sync::Arc;

/// `blocked[m]` for each medium `m`: true when no shadow ray from a point in `m` can reach a
/// light. That holds when
/// - the camera is not in `m` (its medium may fill unbounded space),
/// - some shape has `m` inside, and no shape has it outside: then `m` is enclosed by the
///   shapes that have it inside (for closed shapes, as media boundaries must be),
/// - every such shape stops shadow rays ([`Material::transmits_shadow_rays`]), and
/// - no light lies within the bounds of those shapes: lights at infinity never do; a point
///   or spot light is tested by its position, an area light by its shape's bounds, both
///   conservatively (a light in the box but outside the shapes counts as inside).
#[must_use]
pub fn nee_blocked_media(
    n_media: usize,
    camera_medium: Option<u32>,
    shapes: &[Arc<Shape>],
    shape_info: &[ShapeInfo],
    materials: &[Material],
    lights: &[Light],
) -> Vec<bool> {
    (0..n_media as u32)
        .map(|m| {
            if camera_medium == Some(m) {
                return false;
            }
            let mut bounds = Bounds3::EMPTY;
            let mut enclosed = false;
            for (shape, info) in shapes.iter().zip(shape_info) {
                if info.exterior == Some(m) {
                    return false;
                }
                if info.interior == Some(m) {
                    if materials[info.material as usize].transmits_shadow_rays() {
                        return false;
                    }
                    enclosed = true;
                    bounds = bounds.union(shape.bounds());
                }
            }
            enclosed
                && lights
                    .iter()
                    .filter_map(Light::bounds)
                    .all(|b| !overlaps(&b, &bounds))
        })
        .collect()
}

/// `escapes[m]` for each medium `m`: true when some smooth dielectric
/// ([`Material::is_smooth_dielectric`]) has `m` on one side and vacuum on the other, and the
/// scene has an infinite light. A flight in `m` that reaches such a surface may refract out
/// and escape to the infinite lights: volpath's *Expected emission* scores that light before
/// the flight is drawn.
#[must_use]
pub fn escape_media(
    n_media: usize,
    shape_info: &[ShapeInfo],
    materials: &[Material],
    lights: &[Light],
) -> Vec<bool> {
    let has_infinite = lights.iter().any(Light::is_infinite);
    (0..n_media as u32)
        .map(|m| {
            has_infinite
                && shape_info.iter().any(|info| {
                    materials[info.material as usize].is_smooth_dielectric()
                        && matches!(
                            (info.interior, info.exterior),
                            (Some(i), None) | (None, Some(i)) if i == m
                        )
                })
        })
        .collect()
}

/// The sphere proxies of volpath's escape sampling (`integrator/escape_guide.rs`): for every
/// smooth-dielectric shape with medium `m` inside and vacuum outside, where `m` is an escape
/// medium ([`escape_media`]), the shape itself if it is a sphere, or the sphere its mesh fits
/// ([`SphereProxy::fit`]); shapes that fit no sphere get none.
pub fn escape_proxies(
    shapes: &[Arc<Shape>],
    shape_info: &[ShapeInfo],
    materials: &[Material],
    escape_media: &[bool],
) -> Vec<(u32, SphereProxy)> {
    shapes
        .iter()
        .zip(shape_info)
        .filter_map(|(shape, info)| {
            let m = info.interior.filter(|&m| escape_media[m as usize])?;
            if info.exterior.is_some() {
                return None;
            }
            let eta = materials[info.material as usize].smooth_dielectric_eta()?;
            let proxy = match shape.as_ref() {
                Shape::Sphere(s) => SphereProxy::new(s.center(), s.radius(), eta),
                Shape::Mesh(mesh) => SphereProxy::fit(mesh.positions(), eta),
                _ => None,
            }?;
            Some((m, proxy))
        })
        .collect()
}

/// Whether two closed boxes share a point.
fn overlaps(a: &Bounds3, b: &Bounds3) -> bool {
    a.min.cmple(b.max).all() && b.min.cmple(a.max).all()
}

#[cfg(test)]
mod tests {
    use crate::scene::{SceneDesc, build};

    /// A sphere of medium `m` (BSDF `bsdf`) under a constant environment, plus `extra`
    /// members; `camera` is extra sensor JSON.
    fn scene(bsdf: &str, extra: &str, camera: &str) -> String {
        format!(
            r#"{{"type": "scene",
            "integrator": {{"type": "volpath", "max_depth": 8}},
            "sensor": {{"type": "perspective", "fov": 40, {camera}
                "to_world": [{{"lookat": {{"origin": [0, 0, 4], "target": [0, 0, 0]}}}}],
                "film": {{"type": "hdrfilm", "width": 8, "height": 8, "rfilter": {{"type": "box"}}}},
                "sampler": {{"type": "independent", "sample_count": 4}}}},
            "env": {{"type": "constant", "radiance": [1, 1, 1]}},
            "m": {{"type": "homogeneous", "sigma_t": 2, "albedo": 0.8}},
            "ball": {{"type": "sphere", "radius": 1, "bsdf": {bsdf},
                      "interior": {{"type": "ref", "id": "m"}}}}
            {extra}}}"#
        )
    }

    fn blocked(json: &str) -> Vec<bool> {
        let desc = SceneDesc::from_json_str(json, None).expect("scene parses");
        build(&desc, None, None).expect("scene builds").nee_blocked
    }

    const GLASS: &str = r#"{"type": "dielectric", "int_ior": 1.5}"#;

    #[test]
    fn a_medium_behind_glass_sees_no_light() {
        assert_eq!(blocked(&scene(GLASS, "", "")), [true]);
        let rough = r#"{"type": "roughdielectric", "alpha": 0.2}"#;
        assert_eq!(blocked(&scene(rough, "", "")), [true]);
        let diffuse = r#"{"type": "diffuse"}"#;
        assert_eq!(blocked(&scene(diffuse, "", "")), [true]);
        // Lights outside the sphere's bounds.
        let outside = r#", "p": {"type": "point", "position": [0, 3, 0], "intensity": 5},
            "s": {"type": "spot", "to_world": [{"lookat": {"origin": [3, 0, 0], "target": [0, 0, 0]}}]},
            "lamp": {"type": "sphere", "radius": 0.2, "center": [0, 0, 2.5],
                     "emitter": {"type": "area", "radiance": 3}}"#;
        assert_eq!(blocked(&scene(GLASS, outside, "")), [true]);
    }

    #[test]
    fn a_medium_that_may_see_a_light_is_not_blocked() {
        // Boundaries that shadow rays cross.
        for bsdf in [
            r#"{"type": "null"}"#,
            r#"{"type": "thindielectric"}"#,
            r#"{"type": "twosided", "bsdf": {"type": "thindielectric"}}"#,
        ] {
            assert_eq!(blocked(&scene(bsdf, "", "")), [false], "{bsdf}");
        }
        // A light inside (or in the bounds of) the boundary.
        for light in [
            r#", "p": {"type": "point", "position": [0, 0.2, 0], "intensity": 5}"#,
            r#", "s": {"type": "spot", "to_world": [{"lookat": {"origin": [0.9, 0.9, 0], "target": [0, 0, 0]}}]}"#,
            r#", "lamp": {"type": "sphere", "radius": 0.2, "center": [0, 0, 0.5],
                "emitter": {"type": "area", "radiance": 3}}"#,
        ] {
            assert_eq!(blocked(&scene(GLASS, light, "")), [false], "{light}");
        }
        // The camera in the medium.
        let camera = r#""medium": {"type": "ref", "id": "m"},"#;
        assert_eq!(blocked(&scene(GLASS, "", camera)), [false]);
        // A shape with the medium outside: the medium then fills space beyond it.
        let outer = r#", "shell": {"type": "sphere", "radius": 0.1, "center": [5, 0, 0],
            "bsdf": {"type": "null"}, "exterior": {"type": "ref", "id": "m"}}"#;
        assert_eq!(blocked(&scene(GLASS, outer, "")), [false]);
    }

    fn escapes(json: &str) -> Vec<bool> {
        let desc = SceneDesc::from_json_str(json, None).expect("scene parses");
        build(&desc, None, None).expect("scene builds").escape_media
    }

    #[test]
    fn a_medium_in_glass_under_an_environment_may_escape() {
        assert_eq!(escapes(&scene(GLASS, "", "")), [true]);
        let twosided = r#"{"type": "twosided", "bsdf": {"type": "dielectric"}}"#;
        assert_eq!(escapes(&scene(twosided, "", "")), [true]);
        // Not through other boundaries.
        for bsdf in [
            r#"{"type": "null"}"#,
            r#"{"type": "thindielectric"}"#,
            r#"{"type": "roughdielectric", "alpha": 0.2}"#,
            r#"{"type": "diffuse"}"#,
        ] {
            assert_eq!(escapes(&scene(bsdf, "", "")), [false], "{bsdf}");
        }
        // Not into another medium.
        let outside = scene(
            GLASS,
            r#", "air": {"type": "homogeneous", "sigma_t": 0.1}"#,
            "",
        )
        .replace(
            r#""interior": {"type": "ref", "id": "m"}"#,
            r#""interior": {"type": "ref", "id": "m"}, "exterior": {"type": "ref", "id": "air"}"#,
        );
        assert_eq!(escapes(&outside), [false, false]);
        // Without an infinite light there is nothing to escape to.
        let no_env = scene(GLASS, "", "").replace(
            r#""env": {"type": "constant", "radiance": [1, 1, 1]},"#,
            r#""p": {"type": "point", "position": [0, 3, 0], "intensity": 5},"#,
        );
        assert_ne!(no_env, scene(GLASS, "", ""));
        assert_eq!(escapes(&no_env), [false]);
    }

    /// Skipping the shadow rays changes nothing but the work: the glass sphere of medium
    /// renders the same (within noise) as with a transport-neutral null sphere inside it
    /// (medium on both sides), which makes the medium count as not blocked so that every
    /// shadow ray is traced. Both consume the same sample dimensions, so the images differ
    /// only through the shadow rays' roulette.
    #[test]
    fn skipping_blocked_shadow_rays_keeps_the_image() {
        /// Renders (seeds) per variant.
        const K: u32 = 8;
        /// Samples per pixel.
        const SPP: u32 = 64;
        /// Bound on the difference of the image means, in standard errors.
        const K_SIGMA: f64 = 4.0;
        let neutral = r#", "neutral": {"type": "sphere", "radius": 0.05, "center": [0.3, 0.3, 0],
            "bsdf": {"type": "null"}, "interior": {"type": "ref", "id": "m"},
            "exterior": {"type": "ref", "id": "m"}}"#;
        let lights = r#", "p": {"type": "point", "position": [0, 3, 1], "intensity": 20}"#;
        let plain = scene(GLASS, lights, "");
        let traced = scene(GLASS, &format!("{lights}{neutral}"), "");
        assert_eq!(blocked(&plain), [true]);
        assert_eq!(blocked(&traced), [false]);
        let means = |json: &str| {
            let desc = SceneDesc::from_json_str(json, None).unwrap();
            let s = build(&desc, None, None).unwrap();
            (0..K)
                .map(|seed| {
                    let opts = crate::integrator::RenderOptions {
                        spp: Some(SPP),
                        seed: Some(seed),
                        threads: Some(1),
                        ..Default::default()
                    };
                    let out = crate::integrator::render(&s, &opts, &Default::default()).unwrap();
                    assert_eq!(out.nonfinite_samples, 0);
                    let n = out.image.data.len() as f64;
                    out.image.data.iter().fold([0.0f64; 3], |a, p| {
                        [0, 1, 2].map(|c| a[c] + f64::from(p[c]) / n)
                    })
                })
                .collect::<Vec<_>>()
        };
        let (a, b) = (means(&plain), means(&traced));
        for c in 0..3 {
            // Paired differences (same seeds, same sample dimensions).
            let d: Vec<f64> = a.iter().zip(&b).map(|(x, y)| x[c] - y[c]).collect();
            let mean = d.iter().sum::<f64>() / f64::from(K);
            let var = d.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / f64::from(K - 1);
            let se = (var / f64::from(K)).sqrt();
            let level = a.iter().map(|x| x[c]).sum::<f64>() / f64::from(K);
            assert!(level > 0.01, "channel {c}: the scene is dark ({level})");
            assert!(
                mean.abs() <= K_SIGMA * se + 1e-6 * level,
                "channel {c}: image means differ by {mean:.3e} (se {se:.3e}, level {level:.4})"
            );
        }
    }
}
