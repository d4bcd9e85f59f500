//! Scenes: the serde description ([`desc`]), its JSON reading/writing, and the runtime
//! [`Scene`] built from it ([`build`]).

mod build;
mod convert;
pub mod desc;
mod materials;
mod media;
mod runtime;
mod visibility;

use std::path::Path;

pub use build::{MAX_PIXELS, MAX_RESOLUTION, build, build_with_arrays};
pub use desc::{PluginDesc, SceneDesc};
pub use media::{GridArray, MAX_GRID_VOXELS};
pub use runtime::{
    ESCAPE_CONTRAST, FilmSettings, MediumInstance, SamplerKind, SamplerSettings, Scene, ShapeInfo,
};

/// The built-in default scene, as JSON.
pub const DEFAULT_SCENE_JSON: &str = include_str!("default_scene.json");

/// A human-readable summary of a loaded scene (`turbida info`).
#[must_use]
pub fn describe(scene: &Scene) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let tris: usize = scene.shapes.iter().map(|sh| sh.primitive_count()).sum();
    let _ = writeln!(
        s,
        "integrator: {:?} (max_depth {}, rr_depth {})",
        scene.integrator.kind,
        if scene.integrator.max_depth == u32::MAX {
            "unbounded".to_string()
        } else {
            scene.integrator.max_depth.to_string()
        },
        scene.integrator.rr_depth
    );
    let _ = writeln!(
        s,
        "camera: {}",
        match &scene.camera {
            crate::camera::Camera::Perspective(_) => "perspective",
            crate::camera::Camera::Orthographic(_) => "orthographic",
            crate::camera::Camera::Fisheye(_) => "fisheye",
            crate::camera::Camera::Equirectangular(_) => "equirectangular",
        }
    );
    let _ = writeln!(
        s,
        "film: {}x{}, filter {:?}",
        scene.film.width,
        scene.film.height,
        match scene.film.filter {
            crate::film::Filter::Box => "box",
            crate::film::Filter::Tent => "tent",
            crate::film::Filter::Gaussian { .. } => "gaussian",
        }
    );
    let _ = writeln!(
        s,
        "sampler: {:?}, {} spp, seed {}",
        scene.sampler.kind, scene.sampler.spp, scene.sampler.seed
    );
    let _ = writeln!(s, "shapes: {} ({} primitives)", scene.shapes.len(), tris);
    let _ = writeln!(s, "materials: {}", scene.materials.len());
    let _ = writeln!(
        s,
        "lights: {} ({} infinite)",
        scene.lights.len(),
        scene.infinite_lights.len()
    );
    if !scene.lights.is_empty() {
        // How next-event estimation picks a light, with the power rule's probabilities
        // (the first 8 lights).
        let ls = &scene.light_sampler;
        let shown: Vec<String> = (0..ls.len().min(8))
            .map(|i| format!("{:.3}", ls.power_pmf(i)))
            .collect();
        let more = if ls.len() > 8 { " ..." } else { "" };
        let _ = match ls.kind() {
            crate::light::LightSamplerKind::Uniform => writeln!(s, "light selection: uniform"),
            crate::light::LightSamplerKind::Power => {
                writeln!(s, "light selection: power {}{more}", shown.join(" "))
            }
            crate::light::LightSamplerKind::Spatial => writeln!(
                s,
                "light selection: spatial (the power rule gives {}{more})",
                shown.join(" ")
            ),
        };
    }
    if !scene.media.is_empty() {
        // Per medium (the first 8): how volpath estimates the light in it.
        let _ = writeln!(s, "media: {}", scene.media.len());
        let wl = crate::spectrum::SampledWavelengths::fixed([550.0; 4]);
        for (i, inst) in scene.media.iter().enumerate().take(8) {
            let kind = match &inst.medium {
                crate::medium::Medium::Homogeneous(_) => "homogeneous",
                crate::medium::Medium::Grid(_) => "grid",
                crate::medium::Medium::Procedural(_) => "procedural",
            };
            let light = if !scene.nee_blocked(Some(i as u32)) {
                "next-event estimation at every collision"
            } else if scene.integrator.absorption_as_weight
                && inst.medium.absorption_as_weight(&wl).is_some()
            {
                "lit only through its boundary (no shadow rays); flights tracked against \
                 sigma_s, absorption as a weight"
            } else {
                "lit only through its boundary (no shadow rays)"
            };
            let _ = writeln!(s, "  medium {i}: {kind}, {light}");
        }
    }
    let b = scene.aggregate.bounds();
    if !b.is_empty() {
        let _ = writeln!(
            s,
            "bounds: [{:.3}, {:.3}, {:.3}] - [{:.3}, {:.3}, {:.3}]",
            b.min.x, b.min.y, b.min.z, b.max.x, b.max.y, b.max.z
        );
    }
    s
}

use crate::error::{Error, closest};

impl SceneDesc {
    /// Parse a native JSON scene. `file` is used in error messages and to resolve relative
    /// paths later.
    pub fn from_json_str(text: &str, file: Option<&Path>) -> Result<Self, Error> {
        let value: serde_json::Value = serde_json::from_str(text).map_err(|e| {
            Error::scene(
                file,
                format!("line {}, column {}", e.line(), e.column()),
                format!("invalid JSON: {e}"),
            )
        })?;
        Self::from_json_value(value, file)
    }

    /// From an already-parsed JSON value (the Python dict arrives this way).
    pub fn from_json_value(value: serde_json::Value, file: Option<&Path>) -> Result<Self, Error> {
        let serde_json::Value::Object(map) = value else {
            return Err(Error::scene(
                file,
                "",
                "a scene must be an object {\"type\": \"scene\", ...}",
            ));
        };
        match map.get("type").and_then(|t| t.as_str()) {
            Some("scene") => {}
            Some(t) => {
                return Err(Error::scene(
                    file,
                    "type",
                    format!("the top level must have \"type\": \"scene\", found \"{t}\""),
                ));
            }
            None => {
                return Err(Error::scene(
                    file,
                    "",
                    "the top level must have \"type\": \"scene\"",
                ));
            }
        }
        let mut objects = indexmap::IndexMap::new();
        for (key, v) in map {
            if key == "type" {
                continue;
            }
            let plugin = parse_plugin(v, file, &key)?;
            objects.insert(key, plugin);
        }
        Ok(Self { objects })
    }

    /// Serialise back to a JSON value (round-trips through [`SceneDesc::from_json_value`]).
    #[must_use]
    pub fn to_json_value(&self) -> serde_json::Value {
        let mut m = serde_json::Map::new();
        m.insert("type".into(), "scene".into());
        for (k, v) in &self.objects {
            m.insert(
                k.clone(),
                serde_json::to_value(v).expect("scene descriptions always serialise"),
            );
        }
        serde_json::Value::Object(m)
    }

    /// Pretty JSON text.
    #[must_use]
    pub fn to_json_string(&self) -> String {
        serde_json::to_string_pretty(&self.to_json_value()).expect("JSON values always print")
    }
}

/// Deserialise one plugin, turning serde's message into one that names the element and
/// suggests the nearest valid key or type.
fn parse_plugin(v: serde_json::Value, file: Option<&Path>, key: &str) -> Result<PluginDesc, Error> {
    serde_path_to_error::deserialize::<_, PluginDesc>(v).map_err(|e| {
        let path = e.path().to_string();
        let element = if path == "." || path.is_empty() {
            format!("\"{key}\"")
        } else {
            format!("\"{key}\".{path}")
        };
        Error::scene(file, element, improve_serde_message(&e.inner().to_string()))
    })
}

/// serde says "unknown field `reflectnce`, expected one of `reflectance`, …" — add a
/// "did you mean" with the closest candidate. Same for unknown variants (plugin types).
#[must_use]
pub fn improve_serde_message(msg: &str) -> String {
    // Untagged enums say only "data did not match any variant": say what is accepted.
    if msg.contains("untagged enum SpectrumValue") {
        return "expected a number, an [r, g, b] triple, or an object with a \"type\" (rgb, spectrum, \
                blackbody, checkerboard, bitmap, ref, gridvolume, constvolume) with valid keys"
            .into();
    }
    if msg.contains("untagged enum TransformDesc") {
        return "expected a row-major 4x4 matrix (16 numbers) or a list of steps such as \
                {\"translate\": [x, y, z]}, {\"scale\": s or [x, y, z]}, \
                {\"rotate\": {\"axis\": [x, y, z], \"angle\": degrees}}, \
                {\"lookat\": {\"origin\": [..], \"target\": [..], \"up\": [..]}}, {\"matrix\": [16 numbers]}"
            .into();
    }
    if msg.contains("untagged enum IorValue") {
        return "expected an index of refraction: a number or a material name such as \"bk7\" or \"water\"".into();
    }
    if msg.contains("untagged enum") {
        return format!(
            "{msg}: the value has the wrong shape for this key (see docs/scene-format.md)"
        );
    }
    let (what, rest) = if let Some(r) = msg.strip_prefix("unknown field `") {
        ("key", r)
    } else if let Some(r) = msg.strip_prefix("unknown variant `") {
        ("type", r)
    } else {
        return msg.to_string();
    };
    let Some(end) = rest.find('`') else {
        return msg.to_string();
    };
    let word = &rest[..end];
    let candidates: Vec<&str> = rest[end..].split('`').skip(2).step_by(2).collect();
    match closest(word, candidates.iter().copied()) {
        Some(c) => format!(
            "unknown {what} \"{word}\" (did you mean \"{c}\"?); {}",
            &msg[msg.find("expected").unwrap_or(0)..]
        ),
        None => format!(
            "unknown {what} \"{word}\"; {}",
            &msg[msg.find("expected").unwrap_or(0)..]
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CORNELL: &str = r#"{
        "type": "scene",
        "integrator": {"type": "path", "max_depth": 8},
        "sensor": {"type": "perspective", "fov": 40,
                   "to_world": [{"lookat": {"origin": [0, 1, 4], "target": [0, 1, 0]}}],
                   "film": {"type": "hdrfilm", "width": 64, "height": 48, "rfilter": {"type": "box"}},
                   "sampler": {"type": "independent", "sample_count": 16}},
        "red": {"type": "diffuse", "reflectance": [0.6, 0.05, 0.05]},
        "floor": {"type": "rectangle", "bsdf": {"type": "ref", "id": "red"},
                  "to_world": [{"rotate": {"axis": [1, 0, 0], "angle": -90}}, {"scale": 2}]},
        "light": {"type": "sphere", "radius": 0.2, "center": [0, 1.8, 0],
                  "emitter": {"type": "area", "radiance": {"type": "rgb", "value": [10, 10, 10]}}}
    }"#;

    #[test]
    fn parses_and_round_trips() {
        let s = SceneDesc::from_json_str(CORNELL, None).unwrap();
        assert_eq!(s.objects.len(), 5);
        let back = SceneDesc::from_json_value(s.to_json_value(), None).unwrap();
        assert_eq!(s, back);
    }

    #[test]
    fn unknown_key_suggests_nearest() {
        let text = r#"{"type": "scene", "m": {"type": "diffuse", "reflectnce": 0.5}}"#;
        let e = SceneDesc::from_json_str(text, Some(Path::new("x.json")))
            .unwrap_err()
            .to_string();
        assert!(e.contains("did you mean \"reflectance\""), "{e}");
        assert!(e.contains("x.json") && e.contains("\"m\""), "{e}");
    }

    #[test]
    fn unknown_type_suggests_nearest() {
        let text = r#"{"type": "scene", "m": {"type": "difuse"}}"#;
        let e = SceneDesc::from_json_str(text, None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("did you mean \"diffuse\""), "{e}");
    }

    #[test]
    fn syntax_error_has_line() {
        let e = SceneDesc::from_json_str("{\"type\": \"scene\",\n  \"a\": }", None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 2"), "{e}");
    }
}
