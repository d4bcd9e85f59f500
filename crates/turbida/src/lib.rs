//! Turbida: a physically based spectral renderer for participating media.
#![deny(missing_docs)]

pub mod accel;
pub mod bsdf;
pub mod camera;
pub mod conventions;
pub mod error;
pub mod film;
pub mod integrator;
pub mod io;
pub mod light;
pub mod material;
pub mod math;
pub mod medium;
pub mod mitsuba;
pub mod phase;
pub mod sampler;
pub mod sampling;
pub mod scene;
pub mod shape;
pub mod spectrum;
pub mod texture;
pub mod tracking;

pub use error::{Error, Result};

/// Mitsuba's participating-media test data for the tests: `$TURBIDA_PEER_DIR`, else
/// `shared/peer/mitsuba-media` beside the repository (where CI lays it).
#[cfg(test)]
pub(crate) fn peer_data_dir() -> std::path::PathBuf {
    std::env::var_os("TURBIDA_PEER_DIR").map_or_else(
        || Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/peer/mitsuba-media"),
        std::path::PathBuf::from,
    )
}

use std::path::Path;

/// Load and build a scene file: `.json` (native) or `.xml` (Mitsuba 3, with `defines`
/// overriding its `<default>` parameters; a `.json` scene with `defines` is an error).
pub fn load_file(path: &Path, defines: &[(String, String)]) -> Result<scene::Scene> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let base = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    match ext.as_deref() {
        Some("json") => {
            // Silently ignoring them would render something other than what was asked for.
            if !defines.is_empty() {
                let names: Vec<&str> = defines.iter().map(|(k, _)| k.as_str()).collect();
                return Err(Error::Options(format!(
                    "{}: parameters ({}) only apply to Mitsuba XML scenes, which declare them \
                     with <default>; a .json scene has none (set the values in the file)",
                    path.display(),
                    names.join(", ")
                )));
            }
            let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
                path: path.to_path_buf(),
                message: format!("cannot read the scene file: {e}"),
            })?;
            let desc = scene::SceneDesc::from_json_str(&text, Some(path))?;
            scene::build(&desc, Some(base), Some(path))
        }
        Some("xml") => {
            if !path.is_file() {
                return Err(Error::Io {
                    path: path.to_path_buf(),
                    message: "no such scene file".into(),
                });
            }
            let desc = mitsuba::load_mitsuba_xml(path, defines)?;
            scene::build(&desc, Some(base), Some(path))
        }
        _ => Err(Error::Io {
            path: path.to_path_buf(),
            message: "unknown scene format; expected a .json (turbida) or .xml (Mitsuba 3) file"
                .into(),
        }),
    }
}

/// The built-in default scene (`turbida render` with no scene file).
pub fn default_scene() -> Result<scene::Scene> {
    let desc = scene::SceneDesc::from_json_str(scene::DEFAULT_SCENE_JSON, None)?;
    scene::build(&desc, None, None)
}
