//! Snapshot tests of the `turbida` command line: help texts, `info` output, error messages for
//! bad input, and a tiny successful render.
//!
//! Every command runs in a fresh temporary folder with relative paths, so no snapshot holds a
//! path of the machine it ran on. Error cases also check the contract of the CLI: exit status 2,
//! one paragraph on stderr starting with `error:`, no panic or backtrace, nothing on stdout and
//! no file written.
//!
//! Review changed snapshots with `cargo insta review` (or run with `INSTA_UPDATE=always` and
//! read the diff).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use insta_cmd::{assert_cmd_snapshot, get_cargo_bin};
use tempfile::TempDir;

/// A small valid scene: 8×8 pixels, 2 samples per pixel, a sphere under a constant sky.
const SCENE: &str = r#"{
  "type": "scene",
  "integrator": {"type": "path", "max_depth": 4},
  "sensor": {
    "type": "perspective",
    "fov": 45,
    "to_world": [{"lookat": {"origin": [0, 0, 5], "target": [0, 0, 0]}}],
    "film": {"type": "hdrfilm", "width": 8, "height": 8, "rfilter": {"type": "box"}},
    "sampler": {"type": "independent", "sample_count": 2}
  },
  "ball": {"type": "sphere", "bsdf": {"type": "diffuse", "reflectance": 0.5}},
  "sky": {"type": "constant", "radiance": 1}
}
"#;

/// A temporary working folder for one command.
struct Workdir(TempDir);

impl Workdir {
    fn new() -> Self {
        Self(tempfile::tempdir().expect("a temporary folder"))
    }

    fn path(&self) -> &Path {
        self.0.path()
    }

    /// Write `text` to `name` (relative to the folder).
    fn file(&self, name: &str, text: &str) -> &Self {
        let p = self.path().join(name);
        if let Some(dir) = p.parent() {
            std::fs::create_dir_all(dir).expect("create folder");
        }
        std::fs::write(p, text).expect("write file");
        self
    }

    /// Write [`SCENE`] with `from` replaced by `to` (exactly once) to `name`.
    fn scene_with(&self, name: &str, from: &str, to: &str) -> &Self {
        assert_eq!(SCENE.matches(from).count(), 1, "{from:?} must occur once");
        self.file(name, &SCENE.replace(from, to))
    }

    /// `turbida ARGS…` run in this folder. `RUST_BACKTRACE=1` so that a panic that escaped the
    /// CLI's hook would show.
    fn turbida(&self, args: &[&str]) -> Command {
        let mut cmd = Command::new(get_cargo_bin("turbida"));
        cmd.args(args)
            .current_dir(self.path())
            .env("RUST_BACKTRACE", "1");
        cmd
    }

    /// The files below the folder, relative, sorted.
    fn listing(&self) -> BTreeSet<PathBuf> {
        fn walk(dir: &Path, root: &Path, out: &mut BTreeSet<PathBuf>) {
            for entry in std::fs::read_dir(dir).expect("read folder") {
                let p = entry.expect("folder entry").path();
                if p.is_dir() {
                    walk(&p, root, out);
                } else {
                    out.insert(p.strip_prefix(root).expect("below root").to_path_buf());
                }
            }
        }
        let mut out = BTreeSet::new();
        walk(self.path(), self.path(), &mut out);
        out
    }
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// Run `args` in `wd` and check the error contract; then snapshot the output as `name`.
fn assert_error(name: &str, wd: &Workdir, args: &[&str]) {
    let before = wd.listing();
    let out: Output = wd.turbida(args).output().expect("turbida runs");
    let stderr = text(&out.stderr);
    let what = format!("turbida {}\nstderr:\n{stderr}", args.join(" "));
    assert_eq!(out.status.code(), Some(2), "exit status of {what}");
    assert!(
        stderr.starts_with("error: "),
        "stderr must start with \"error: \": {what}"
    );
    assert!(
        !stderr.trim_end().contains("\n\n"),
        "stderr must be one paragraph: {what}"
    );
    for bad in ["panicked", "RUST_BACKTRACE", "internal error"] {
        assert!(!stderr.contains(bad), "stderr mentions {bad:?}: {what}");
    }
    assert!(out.stdout.is_empty(), "stdout must be empty: {what}");
    assert_eq!(wd.listing(), before, "no file may be written: {what}");
    assert_cmd_snapshot!(name, wd.turbida(args));
}

// --- help ------------------------------------------------------------------------------------

#[test]
fn help() {
    let wd = Workdir::new();
    assert_cmd_snapshot!("help", wd.turbida(&["--help"]));
    assert_cmd_snapshot!("render_help", wd.turbida(&["render", "--help"]));
    assert_cmd_snapshot!("info_help", wd.turbida(&["info", "--help"]));
}

/// Every option of `render` and `info` is described in `docs/cli.md`.
#[test]
fn every_option_is_documented() {
    let doc_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/cli.md");
    let doc = std::fs::read_to_string(&doc_path).expect("docs/cli.md exists");
    let wd = Workdir::new();
    let mut missing = Vec::new();
    for command in ["render", "info"] {
        let out = wd
            .turbida(&[command, "--help"])
            .output()
            .expect("turbida runs");
        assert!(out.status.success());
        for word in text(&out.stdout).split([' ', ',', '\n', '[', ']', '=']) {
            let is_option = (word.starts_with("--") && word.len() > 2)
                || (word.len() == 2 && word.starts_with('-') && word != "--");
            let is_help = matches!(word, "-h" | "--help");
            if is_option && !is_help && !doc.contains(&format!("`{word}")) {
                missing.push(format!("{command} {word}"));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "options not described in docs/cli.md: {}",
        missing.join(", ")
    );
}

// --- success ---------------------------------------------------------------------------------

#[test]
fn render_tiny_scene() {
    let wd = Workdir::new();
    wd.file("scene.json", SCENE);
    std::fs::create_dir(wd.path().join("out")).expect("create out/");
    let out = wd
        .turbida(&[
            "render",
            "scene.json",
            "-o",
            "out/tiny.exr",
            "--threads",
            "1",
        ])
        .output()
        .expect("turbida runs");
    let stderr = text(&out.stderr);
    assert!(out.status.success(), "render failed: {stderr}");
    assert!(
        stderr.starts_with("rendered 8x8 at 2 spp in "),
        "summary line: {stderr}"
    );
    let exr = wd.path().join("out/tiny.exr");
    let size = std::fs::metadata(&exr).map_or(0, |m| m.len());
    assert!(size > 0, "out/tiny.exr was not written");
    assert_eq!(
        wd.listing(),
        BTreeSet::from([PathBuf::from("out/tiny.exr"), PathBuf::from("scene.json")]),
        "only the image is written (no temporary files left)"
    );
}

#[test]
fn render_default_outputs() {
    let wd = Workdir::new();
    wd.file("scene.json", SCENE);
    let out = wd
        .turbida(&["render", "scene.json", "--spp", "1", "--threads", "1"])
        .output()
        .expect("turbida runs");
    assert!(out.status.success(), "render failed: {}", text(&out.stderr));
    assert_eq!(
        wd.listing(),
        BTreeSet::from([
            PathBuf::from("scene.json"),
            PathBuf::from("turbida.exr"),
            PathBuf::from("turbida.png"),
        ])
    );
}

#[test]
fn info_json() {
    let wd = Workdir::new();
    wd.file("scene.json", SCENE);
    assert_cmd_snapshot!("info_json", wd.turbida(&["info", "scene.json"]));
}

#[test]
fn info_mitsuba_xml_with_define() {
    let wd = Workdir::new();
    wd.file(
        "scene.xml",
        r#"<scene version="3.0.0">
    <default name="res" value="16"/>
    <integrator type="volpathmis"><integer name="max_depth" value="12"/></integrator>
    <medium type="homogeneous" id="fog"><float name="sigma_t" value="0.5"/></medium>
    <sensor type="perspective">
        <float name="fov" value="30"/>
        <transform name="to_world"><lookat origin="0, 0, 4" target="0, 0, 0"/></transform>
        <film type="hdrfilm">
            <integer name="width" value="$res"/><integer name="height" value="$res"/>
        </film>
        <sampler type="multijitter"><integer name="sample_count" value="8"/></sampler>
    </sensor>
    <shape type="cube"><bsdf type="null"/><ref name="interior" id="fog"/></shape>
    <shape type="rectangle">
        <transform name="to_world"><translate z="-2"/></transform>
        <emitter type="area"><rgb name="radiance" value="1"/></emitter>
    </shape>
</scene>
"#,
    );
    assert_cmd_snapshot!(
        "info_xml",
        wd.turbida(&["info", "scene.xml", "-D", "res=32"])
    );
}

// --- errors ----------------------------------------------------------------------------------

#[test]
fn error_missing_scene_file() {
    let wd = Workdir::new();
    assert_error(
        "error_missing_scene_file",
        &wd,
        &["render", "missing.json", "-o", "out.exr"],
    );
    assert_error(
        "error_info_missing_scene_file",
        &wd,
        &["info", "missing.xml"],
    );
}

#[test]
fn error_unknown_extension() {
    let wd = Workdir::new();
    wd.file("scene.txt", SCENE);
    assert_error(
        "error_unknown_extension",
        &wd,
        &["render", "scene.txt", "-o", "out.exr"],
    );
}

#[test]
fn error_json_syntax() {
    let wd = Workdir::new();
    wd.scene_with("scene.json", r#""fov": 45,"#, r#""fov": 45,,"#);
    assert_error(
        "error_json_syntax",
        &wd,
        &["render", "scene.json", "-o", "out.exr"],
    );
}

#[test]
fn error_unknown_key_did_you_mean() {
    let wd = Workdir::new();
    wd.scene_with(
        "scene.json",
        r#""reflectance": 0.5"#,
        r#""reflectnce": 0.5"#,
    );
    assert_error(
        "error_unknown_key",
        &wd,
        &["render", "scene.json", "-o", "out.exr"],
    );
}

#[test]
fn error_unknown_plugin_type() {
    let wd = Workdir::new();
    wd.scene_with("scene.json", r#""type": "sphere""#, r#""type": "spehre""#);
    assert_error(
        "error_unknown_plugin_type",
        &wd,
        &["render", "scene.json", "-o", "out.exr"],
    );
}

#[test]
fn error_negative_reflectance() {
    let wd = Workdir::new();
    wd.scene_with(
        "scene.json",
        r#""reflectance": 0.5"#,
        r#""reflectance": -0.5"#,
    );
    assert_error(
        "error_negative_reflectance",
        &wd,
        &["render", "scene.json", "-o", "out.exr"],
    );
}

#[test]
fn error_rgb_reflectance_above_one() {
    let wd = Workdir::new();
    wd.scene_with(
        "scene.json",
        r#""reflectance": 0.5"#,
        r#""reflectance": [1.5, 0.5, 0.5]"#,
    );
    assert_error(
        "error_rgb_reflectance_above_one",
        &wd,
        &["render", "scene.json", "-o", "out.exr"],
    );
}

/// JSON cannot hold NaN or infinity; a number too large for a double is a syntax error.
#[test]
fn error_huge_exponent() {
    let wd = Workdir::new();
    wd.scene_with(
        "scene.json",
        r#""reflectance": 0.5"#,
        r#""reflectance": 1e999"#,
    );
    assert_error(
        "error_huge_exponent",
        &wd,
        &["render", "scene.json", "-o", "out.exr"],
    );
}

/// A number that fits a double but not a float becomes infinite, and is refused.
#[test]
fn error_float_overflow() {
    let wd = Workdir::new();
    wd.scene_with("scene.json", r#""radiance": 1"#, r#""radiance": 1e39"#);
    assert_error(
        "error_float_overflow",
        &wd,
        &["render", "scene.json", "-o", "out.exr"],
    );
}

#[test]
fn error_absurd_resolution() {
    let wd = Workdir::new();
    wd.scene_with(
        "scene.json",
        r#""width": 8, "height": 8"#,
        r#""width": 100000, "height": 100000"#,
    );
    assert_error(
        "error_absurd_resolution",
        &wd,
        &["render", "scene.json", "-o", "out.exr"],
    );
}

#[test]
fn error_missing_mesh_file() {
    let wd = Workdir::new();
    wd.scene_with(
        "scene.json",
        r#""type": "sphere""#,
        r#""type": "obj", "filename": "meshes/missing.obj""#,
    );
    assert_error(
        "error_missing_mesh_file",
        &wd,
        &["render", "scene.json", "-o", "out.exr"],
    );
}

#[test]
fn error_spp_zero() {
    let wd = Workdir::new();
    wd.file("scene.json", SCENE);
    assert_error(
        "error_spp_zero",
        &wd,
        &["render", "scene.json", "--spp", "0", "-o", "out.exr"],
    );
}

#[test]
fn error_threads_zero() {
    let wd = Workdir::new();
    wd.file("scene.json", SCENE);
    assert_error(
        "error_threads_zero",
        &wd,
        &["render", "scene.json", "--threads", "0", "-o", "out.exr"],
    );
}

#[test]
fn error_bad_define() {
    let wd = Workdir::new();
    wd.file("scene.json", SCENE);
    assert_error(
        "error_bad_define",
        &wd,
        &["render", "scene.json", "-D", "spp", "-o", "out.exr"],
    );
}

#[test]
fn error_define_for_a_json_scene() {
    let wd = Workdir::new();
    wd.file("scene.json", SCENE);
    assert_error(
        "error_define_for_a_json_scene",
        &wd,
        &["render", "scene.json", "-D", "spp=4", "-o", "out.exr"],
    );
}

#[test]
fn error_unsupported_output_extension() {
    let wd = Workdir::new();
    wd.file("scene.json", SCENE);
    assert_error(
        "error_unsupported_output_extension",
        &wd,
        &["render", "scene.json", "-o", "out.jpg"],
    );
}

#[test]
fn error_missing_output_folder() {
    let wd = Workdir::new();
    wd.file("scene.json", SCENE);
    assert_error(
        "error_missing_output_folder",
        &wd,
        &["render", "scene.json", "-o", "nowhere/out.exr"],
    );
}

#[test]
fn error_time_limit_zero() {
    let wd = Workdir::new();
    wd.file("scene.json", SCENE);
    assert_error(
        "error_time_limit_zero",
        &wd,
        &["render", "scene.json", "--time-limit", "0", "-o", "out.exr"],
    );
}

/// Known problem: a reflectance given as a plain number above 1 is accepted (an RGB triple
/// above 1 is refused, see `error_rgb_reflectance_above_one`). Un-ignore when fixed.
#[test]
fn error_numeric_reflectance_above_one() {
    let wd = Workdir::new();
    wd.scene_with(
        "scene.json",
        r#""reflectance": 0.5"#,
        r#""reflectance": 2.0"#,
    );
    assert_error(
        "error_numeric_reflectance_above_one",
        &wd,
        &["render", "scene.json", "-o", "out.exr"],
    );
}
