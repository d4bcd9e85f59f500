//! `gridvolume` inputs through the scene builder (issue #3): a Mitsuba `.vol` file, a
//! headerless float32 file with `resolution`, inline nested lists and in-memory arrays (what
//! `turbida.load_dict` passes for numpy arrays) must give the same medium, voxel for voxel,
//! and every malformed input must be refused with a message naming the file and the element.

use std::path::{Path, PathBuf};

use serde_json::{Value, json};
use turbida::integrator::{Progress, RenderOptions, render};
use turbida::math::{Bounds3, Vec3};
use turbida::medium::{VolData, encode_vol};
use turbida::scene::{GridArray, Scene, SceneDesc, build_with_arrays};
use turbida::spectrum::SampledWavelengths;

/// Grid resolution (x, y, z): every axis different, so a swapped axis cannot go unnoticed.
const RES: [usize; 3] = [4, 3, 2];
/// The one voxel with density: (x, y, z).
const HOT: [usize; 3] = [3, 1, 0];
/// Its value.
const HOT_VALUE: f32 = 2.5;
/// Density elsewhere (not zero: the medium must be visible everywhere in the box).
const BASE: f32 = 0.25;

/// The grid, x fastest (`.vol` order).
fn grid_values() -> Vec<f32> {
    let [rx, ry, rz] = RES;
    let mut v = vec![BASE; rx * ry * rz];
    v[(HOT[2] * ry + HOT[1]) * rx + HOT[0]] = HOT_VALUE;
    v
}

/// The same grid as numpy would hold it: `array[z][y][x]`.
fn nested_values() -> Value {
    let v = grid_values();
    let [rx, ry, rz] = RES;
    json!(
        (0..rz)
            .map(|z| (0..ry)
                .map(|y| (0..rx)
                    .map(|x| v[(z * ry + y) * rx + x])
                    .collect::<Vec<_>>())
                .collect::<Vec<_>>())
            .collect::<Vec<_>>()
    )
}

/// A scratch folder of its own per test.
fn scratch(test: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("grid_input_{test}"));
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

fn write_vol(dir: &Path, name: &str, res: [usize; 3], channels: usize, data: Vec<f32>) {
    let v = VolData {
        res,
        channels,
        bbox: Bounds3::new(Vec3::ZERO, Vec3::ONE),
        data,
    };
    std::fs::write(dir.join(name), encode_vol(&v)).expect("write .vol");
}

fn write_raw(dir: &Path, name: &str, data: &[f32]) {
    let bytes: Vec<u8> = data.iter().flat_map(|x| x.to_le_bytes()).collect();
    std::fs::write(dir.join(name), bytes).expect("write raw file");
}

/// A cube of the heterogeneous medium whose `sigma_t` is `grid` (keys of a `gridvolume`),
/// over [−0.5, 0.5]³, lit by a constant environment.
fn scene_json(grid: &Value) -> Value {
    let mut g = json!({"type": "gridvolume", "filter_type": "nearest",
                       "to_world": [{"translate": [-0.5, -0.5, -0.5]}]});
    for (k, v) in grid.as_object().expect("grid keys") {
        g[k] = v.clone();
    }
    json!({
        "type": "scene",
        "integrator": {"type": "volpath", "max_depth": 8},
        "sensor": {"type": "perspective", "fov": 35,
                   "to_world": [{"lookat": {"origin": [0.4, 0.7, 3], "target": [0, 0, 0]}}],
                   "film": {"type": "hdrfilm", "width": 16, "height": 12}},
        "smoke": {"type": "heterogeneous", "scale": 4, "albedo": 0.8, "sigma_t": g},
        "box": {"type": "cube", "bsdf": {"type": "null"},
                "to_world": [{"scale": 0.5}],
                "interior": {"type": "ref", "id": "smoke"}},
        "sky": {"type": "constant", "radiance": 1}
    })
}

fn try_build(grid: &Value, dir: &Path, arrays: &[GridArray]) -> turbida::Result<Scene> {
    let desc = SceneDesc::from_json_value(scene_json(grid), None)?;
    build_with_arrays(&desc, Some(dir), None, arrays)
}

fn build_ok(grid: &Value, dir: &Path, arrays: &[GridArray]) -> Scene {
    try_build(grid, dir, arrays)
        .unwrap_or_else(|e| panic!("scene with gridvolume {grid} does not build: {e}"))
}

fn build_err(grid: &Value, dir: &Path, arrays: &[GridArray]) -> String {
    match try_build(grid, dir, arrays) {
        Ok(_) => panic!("gridvolume {grid} should be refused"),
        Err(e) => e.to_string(),
    }
}

fn sigma_t_at(scene: &Scene, p: Vec3) -> f32 {
    let wl = SampledWavelengths::fixed([450.0, 500.0, 550.0, 600.0]);
    scene.media[0].medium.sample_point(p, &wl).sigma_t()[0]
}

/// The world position of the centre of voxel (x, y, z).
fn voxel_centre(v: [usize; 3]) -> Vec3 {
    Vec3::new(
        (v[0] as f32 + 0.5) / RES[0] as f32 - 0.5,
        (v[1] as f32 + 0.5) / RES[1] as f32 - 0.5,
        (v[2] as f32 + 0.5) / RES[2] as f32 - 0.5,
    )
}

fn image(scene: &Scene) -> Vec<[f32; 3]> {
    let opts = RenderOptions {
        spp: Some(4),
        seed: Some(7),
        threads: Some(2),
        time_limit: None,
    };
    render(scene, &opts, &Progress::default())
        .expect("renders")
        .image
        .data
}

/// The σt of every voxel centre is the grid's value × `scale`, with the one dense voxel at
/// (x 3, y 1, z 0) — i.e. at the high-x, middle-y, low-z corner of the box.
fn assert_is_the_grid(scene: &Scene, what: &str) {
    let v = grid_values();
    for z in 0..RES[2] {
        for y in 0..RES[1] {
            for x in 0..RES[0] {
                let got = sigma_t_at(scene, voxel_centre([x, y, z]));
                let want = 4.0 * v[(z * RES[1] + y) * RES[0] + x];
                assert!(
                    (got - want).abs() < 1e-5,
                    "{what}: σt at voxel ({x}, {y}, {z}) is {got}, expected {want}"
                );
            }
        }
    }
    assert!(sigma_t_at(scene, Vec3::new(0.4, 0.0, -0.4)) > 4.0 * BASE * 2.0);
}

#[test]
fn every_source_gives_the_same_medium() {
    let dir = scratch("same");
    write_vol(&dir, "g.vol", RES, 1, grid_values());
    write_raw(&dir, "g.raw", &grid_values());
    let array = GridArray {
        shape: vec![RES[2], RES[1], RES[0]],
        data: grid_values(),
    };
    let vol = build_ok(&json!({"filename": "g.vol"}), &dir, &[]);
    let sources = [
        (
            "raw file",
            build_ok(
                &json!({"filename": "g.raw", "resolution": RES, "channels": 1}),
                &dir,
                &[],
            ),
        ),
        (
            "raw file without channels",
            build_ok(&json!({"filename": "g.raw", "resolution": RES}), &dir, &[]),
        ),
        (
            "nested lists",
            build_ok(&json!({"data": nested_values()}), &dir, &[]),
        ),
        (
            "array",
            build_ok(
                &json!({"data": {"array": 0}}),
                &dir,
                std::slice::from_ref(&array),
            ),
        ),
        (
            "array with resolution",
            build_ok(
                &json!({"data": {"array": 0}, "resolution": RES}),
                &dir,
                std::slice::from_ref(&array),
            ),
        ),
    ];
    assert_is_the_grid(&vol, ".vol file");
    let want = image(&vol);
    for (what, scene) in &sources {
        assert_is_the_grid(scene, what);
        assert!(
            image(scene) == want,
            "{what}: the render differs from the .vol one"
        );
    }
}

#[test]
fn rgb_albedo_from_a_raw_file_matches_the_vol_file() {
    let dir = scratch("rgb");
    let n = RES.iter().product::<usize>();
    let rgb: Vec<f32> = (0..3 * n)
        .map(|i| 0.2 + 0.7 * ((i * 7) % 11) as f32 / 10.0)
        .collect();
    write_vol(&dir, "a.vol", RES, 3, rgb.clone());
    write_raw(&dir, "a.raw", &rgb);
    write_vol(&dir, "g.vol", RES, 1, grid_values());
    let with_albedo = |albedo: Value, arrays: &[GridArray]| {
        let mut s = scene_json(&json!({"filename": "g.vol"}));
        let mut a = json!({"type": "gridvolume", "filter_type": "nearest",
                           "to_world": [{"translate": [-0.5, -0.5, -0.5]}]});
        for (k, v) in albedo.as_object().expect("keys") {
            a[k] = v.clone();
        }
        s["smoke"]["albedo"] = a;
        let desc = SceneDesc::from_json_value(s, None).expect("parses");
        build_with_arrays(&desc, Some(&dir), None, arrays).expect("builds")
    };
    let want = image(&with_albedo(json!({"filename": "a.vol"}), &[]));
    let raw = with_albedo(
        json!({"filename": "a.raw", "resolution": RES, "channels": 3}),
        &[],
    );
    assert!(image(&raw) == want, "3-channel raw albedo differs");
    let array = GridArray {
        shape: vec![RES[2], RES[1], RES[0], 3],
        data: rgb,
    };
    let arr = with_albedo(json!({"data": {"array": 0}}), &[array]);
    assert!(image(&arr) == want, "(z, y, x, 3) array albedo differs");
}

/// Asserts that `msg` contains every one of `parts`.
fn has(msg: &str, parts: &[&str]) {
    for p in parts {
        assert!(msg.contains(p), "expected {p:?} in the message:\n{msg}");
    }
}

#[test]
fn raw_file_errors_name_the_file_and_the_element() {
    let dir = scratch("raw_errors");
    write_raw(&dir, "g.raw", &grid_values());
    // Wrong size: 24 values, 2·24 asked.
    let e = build_err(
        &json!({"filename": "g.raw", "resolution": [4, 3, 4]}),
        &dir,
        &[],
    );
    has(
        &e,
        &[
            "g.raw",
            "smoke",
            "sigma_t",
            "needs 192 bytes, the file has 96",
        ],
    );
    // Its size fits 3 channels: say so.
    let e = build_err(
        &json!({"filename": "g.raw", "resolution": [2, 2, 2]}),
        &dir,
        &[],
    );
    has(&e, &["needs 32 bytes", "fits 3 channel(s)"]);
    // No resolution: then it must be a .vol file.
    let e = build_err(&json!({"filename": "g.raw"}), &dir, &[]);
    has(
        &e,
        &["g.raw", "sigma_t", "not a .vol file", "\"resolution\""],
    );
    // A .vol file given a resolution.
    write_vol(&dir, "g.vol", RES, 1, grid_values());
    let e = build_err(&json!({"filename": "g.vol", "resolution": RES}), &dir, &[]);
    has(&e, &["g.vol", "leave out \"resolution\""]);
    // Zero and absurd resolutions.
    let e = build_err(
        &json!({"filename": "g.raw", "resolution": [4, 0, 2]}),
        &dir,
        &[],
    );
    has(&e, &["sigma_t.resolution", ">= 1"]);
    let e = build_err(
        &json!({"filename": "g.raw", "resolution": [100_000, 100_000, 100_000]}),
        &dir,
        &[],
    );
    has(&e, &["sigma_t.resolution", "limit"]);
    // Channels.
    let e = build_err(
        &json!({"filename": "g.raw", "resolution": RES, "channels": 2}),
        &dir,
        &[],
    );
    has(&e, &["sigma_t.channels", "1, 3 or 6", "got 2"]);
    let e = build_err(&json!({"filename": "g.vol", "channels": 3}), &dir, &[]);
    has(
        &e,
        &["sigma_t.channels", "3 does not match g.vol, which has 1"],
    );
    // NaN and negative voxels, located.
    let mut bad = grid_values();
    bad[(RES[1] + 2) * RES[0] + 1] /* (x 1, y 2, z 1) */ = f32::NAN;
    write_raw(&dir, "nan.raw", &bad);
    let e = build_err(
        &json!({"filename": "nan.raw", "resolution": RES}),
        &dir,
        &[],
    );
    has(
        &e,
        &["nan.raw", "voxel (x 1, y 2, z 1) is NaN", "finite and >= 0"],
    );
    bad[(RES[1] + 2) * RES[0] + 1] /* (x 1, y 2, z 1) */ = -1.0;
    write_raw(&dir, "neg.raw", &bad);
    let e = build_err(
        &json!({"filename": "neg.raw", "resolution": RES}),
        &dir,
        &[],
    );
    has(&e, &["neg.raw", "voxel (x 1, y 2, z 1) is -1"]);
    // A headerless file stores no box.
    let e = build_err(
        &json!({"filename": "g.raw", "resolution": RES, "use_grid_bbox": true}),
        &dir,
        &[],
    );
    has(
        &e,
        &[
            "sigma_t.use_grid_bbox",
            "only a .vol file stores a bounding box",
        ],
    );
    // Missing file.
    let e = build_err(
        &json!({"filename": "nope.raw", "resolution": RES}),
        &dir,
        &[],
    );
    has(&e, &["sigma_t.filename", "file not found: nope.raw"]);
}

#[test]
fn data_errors_are_clear() {
    let dir = scratch("data_errors");
    let arr = |shape: &[usize]| GridArray {
        shape: shape.to_vec(),
        data: vec![1.0; shape.iter().product()],
    };
    let data = json!({"data": {"array": 0}});
    let e = build_err(&data, &dir, &[arr(&[4, 4])]);
    has(
        &e,
        &[
            "sigma_t.data",
            "expected an array of shape (z, y, x) or (z, y, x, 3), got shape (4, 4) (2-D)",
        ],
    );
    let e = build_err(&data, &dir, &[arr(&[2, 3, 4, 2])]);
    has(&e, &["sigma_t.data", "(2, 3, 4, 2)", "expected 1 or 3"]);
    let e = build_err(&data, &dir, &[arr(&[2, 0, 4])]);
    has(&e, &["at least 1 long", "(2, 0, 4)"]);
    let e = build_err(&data, &dir, &[]);
    has(&e, &["sigma_t.data", "none were given"]);
    let e = build_err(&json!({"data": {"array": 1}}), &dir, &[arr(&[1, 1, 1])]);
    has(&e, &["only 1 were given"]);
    // Shape and resolution disagree: the message says which order numpy uses.
    let e = build_err(
        &json!({"data": {"array": 0}, "resolution": [2, 3, 4]}),
        &dir,
        &[arr(&[2, 3, 4])],
    );
    has(
        &e,
        &[
            "sigma_t.resolution",
            "[x, y, z] = [4, 3, 2]",
            "array[z, y, x]",
        ],
    );
    let e = build_err(
        &json!({"data": {"array": 0}, "channels": 3}),
        &dir,
        &[arr(&[2, 3, 4])],
    );
    has(
        &e,
        &["sigma_t.channels", "does not match array 0, which has 1"],
    );
    let e = build_err(
        &json!({"data": {"array": 0}, "use_grid_bbox": true}),
        &dir,
        &[arr(&[2, 3, 4])],
    );
    has(&e, &["sigma_t.use_grid_bbox"]);
    // A bad value, located by voxel and by numpy index.
    let mut a = arr(&[2, 3, 4]);
    a.data[(3 + 2) * 4 + 1] = f32::INFINITY; // (x 1, y 2, z 1)
    let e = build_err(&data, &dir, &[a]);
    has(
        &e,
        &["array 0: voxel (x 1, y 2, z 1) (array index [1, 2, 1]) is inf"],
    );
    // Both or neither of filename and data.
    let e = build_err(
        &json!({"data": {"array": 0}, "filename": "g.vol"}),
        &dir,
        &[arr(&[1, 1, 1])],
    );
    has(&e, &["sigma_t", "not both"]);
    let e = build_err(&json!({}), &dir, &[]);
    has(&e, &["sigma_t", "needs \"filename\"", "or \"data\""]);
    // Nested lists: ragged, too shallow, not numbers.
    let e = build_err(
        &json!({"data": [[[1, 2], [3, 4]], [[5, 6], [7]]]}),
        &dir,
        &[],
    );
    has(
        &e,
        &["sigma_t.data", "data[1][1] has 1 entries; expected 2"],
    );
    let e = build_err(&json!({"data": [[1, 2], [3, 4]]}), &dir, &[]);
    has(&e, &["got shape (2, 2) (2-D)"]);
    let e = build_err(&json!({"data": [[[1, "x"]]]}), &dir, &[]);
    has(&e, &["data[0][0][1] is \"x\"; expected a number"]);
    let e = build_err(&json!({"data": {"arrray": 0}}), &dir, &[]);
    has(&e, &["\"data\" must be nested lists"]);
}

/// Inline data survive the description's JSON round trip (`Scene.to_json()` in Python).
#[test]
fn data_round_trips_through_json() {
    for grid in [
        json!({"data": {"array": 3}}),
        json!({"data": nested_values(), "resolution": RES, "channels": 1}),
        json!({"filename": "g.raw", "resolution": RES, "channels": 3}),
    ] {
        let desc = SceneDesc::from_json_value(scene_json(&grid), None).expect("parses");
        let back = SceneDesc::from_json_value(desc.to_json_value(), None).expect("re-parses");
        assert_eq!(desc, back, "{grid}");
        let v = desc.to_json_value();
        for (k, want) in grid.as_object().expect("keys") {
            assert_eq!(&v["smoke"]["sigma_t"][k], want, "{k}");
        }
    }
}
