//! Importer tests: inline XML for the semantics and error messages, and the 12 Mitsuba
//! participating-media conformance scenes when the peer data folder is present.

use std::path::{Path, PathBuf};

use serde_json::{Value, json};

use super::*;

fn defs(pairs: &[(&str, &str)]) -> Vec<(String, String)> {
    pairs
        .iter()
        .map(|(a, b)| ((*a).to_string(), (*b).to_string()))
        .collect()
}

fn parse(xml: &str, d: &[(&str, &str)]) -> Result<SceneDesc> {
    parse_mitsuba_xml_str(
        xml,
        Some(Path::new("inline.xml")),
        &std::env::temp_dir(),
        &defs(d),
    )
}

fn json_of(xml: &str, d: &[(&str, &str)]) -> Value {
    parse(xml, d).unwrap().to_json_value()
}

/// The error and its line.
fn error_of(xml: &str, d: &[(&str, &str)]) -> (String, Option<u32>) {
    match parse(xml, d).unwrap_err() {
        e @ Error::Scene { .. } => {
            let Error::Scene { location, .. } = &e else {
                unreachable!()
            };
            (e.to_string(), location.line)
        }
        e => panic!("expected a scene error, got {e}"),
    }
}

/// A scratch directory with the given files, removed on drop.
struct Scratch(PathBuf);

impl Scratch {
    fn new(tag: &str, files: &[(&str, &str)]) -> Self {
        let dir =
            std::env::temp_dir().join(format!("turbida-mitsuba-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        for (name, text) in files {
            let p = dir.join(name);
            std::fs::create_dir_all(p.parent().unwrap()).unwrap();
            std::fs::write(p, text).unwrap();
        }
        Self(dir)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

#[test]
fn substitution_and_define_override() {
    let xml = r#"<scene version="3.0.0">
        <default name="spp" value="16"/>
        <sensor type="perspective">
            <float name="fov" value="$fov"/>
            <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
        </sensor>
    </scene>"#;
    let v = json_of(xml, &[("fov", "45")]);
    assert_eq!(v["sensor"]["fov"], json!(45.0));
    assert_eq!(v["sensor"]["sampler"]["sample_count"], json!(16));
    let v = json_of(xml, &[("fov", "45"), ("spp", "868")]);
    assert_eq!(
        v["sensor"]["sampler"]["sample_count"],
        json!(868),
        "-D overrides <default>"
    );
}

#[test]
fn default_does_not_override_define_or_earlier_default() {
    let xml = r#"<scene version="2.0.0">
        <default name="it" value="path"/>
        <default name="it" value="volpathmis"/>
        <integrator type="$it"/>
    </scene>"#;
    assert_eq!(json_of(xml, &[])["integrator"]["type"], "path");
    assert_eq!(
        json_of(xml, &[("it", "volpath")])["integrator"]["type"],
        "volpath"
    );
}

#[test]
fn transform_ops_keep_document_order() {
    let xml = r#"<scene version="3.0.0">
        <shape type="sphere">
            <transform name="to_world">
                <scale x="1.5" y="2" z="1.5"/>
                <translate value="-0.5, -0.5 -0.5"/>
                <rotate y="1" angle="90"/>
                <scale value="3"/>
                <scale value="8,8,8"/>
                <matrix value="1 0 0 1  0 1 0 2  0 0 1 3  0 0 0 1"/>
                <lookat origin="0, 0, 4" target="0 0 0"/>
            </transform>
        </shape>
    </scene>"#;
    let v = json_of(xml, &[]);
    assert_eq!(
        v["shape_0"]["to_world"],
        json!([
            {"scale": [1.5, 2.0, 1.5]},
            {"translate": [-0.5, -0.5, -0.5]},
            {"rotate": {"axis": [0.0, 1.0, 0.0], "angle": 90.0}},
            {"scale": 3.0},
            {"scale": [8.0, 8.0, 8.0]},
            {"matrix": [1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 2.0, 0.0, 0.0, 1.0, 3.0, 0.0, 0.0, 0.0, 1.0]},
            {"lookat": {"origin": [0.0, 0.0, 4.0], "target": [0.0, 0.0, 0.0], "up": [0.0, 1.0, 0.0]}}
        ])
    );
}

#[test]
fn nesting_refs_media_and_generated_keys() {
    let xml = r#"<scene version="3.0.0">
        <integrator type="moment"><integrator type="volpathmis"><integer name="max_depth" value="6"/></integrator></integrator>
        <medium id="fog" type="homogeneous">
            <rgb name="sigma_t" value="1, 0.2, 1"/><rgb name="albedo" value="0.5"/>
            <phase type="hg"><float name="g" value="0.3"/></phase>
        </medium>
        <bsdf type="diffuse" id="mat"><texture type="checkerboard" name="reflectance">
            <rgb name="color0" value="0.2"/></texture></bsdf>
        <sensor type="perspective"><ref id="fog"/></sensor>
        <shape type="cube"><ref id="mat"/><ref id="fog" name="interior"/>
            <medium type="homogeneous" name="exterior"><float name="scale" value="2"/></medium>
        </shape>
        <shape type="sphere"><emitter type="area"><spectrum name="radiance" value="3"/></emitter>
            <boolean name="flip_normals" value="true"/></shape>
        <emitter type="constant"/>
    </scene>"#;
    let v = json_of(xml, &[]);
    assert_eq!(v["integrator"]["integrator"]["type"], "volpathmis");
    assert_eq!(v["fog"]["albedo"], json!([0.5, 0.5, 0.5]));
    assert_eq!(v["fog"]["phase"]["g"], json!(0.3f32));
    assert_eq!(v["mat"]["reflectance"]["type"], "checkerboard");
    assert_eq!(v["sensor"]["medium"], json!({"type": "ref", "id": "fog"}));
    assert_eq!(v["shape_0"]["bsdf"], json!({"type": "ref", "id": "mat"}));
    assert_eq!(
        v["shape_0"]["interior"],
        json!({"type": "ref", "id": "fog"})
    );
    assert_eq!(v["shape_0"]["exterior"]["scale"], json!(2.0));
    assert_eq!(v["shape_1"]["emitter"]["radiance"], json!(3.0));
    assert_eq!(v["shape_1"]["flip_normals"], json!(true));
    assert_eq!(v["emitter_2"]["type"], "constant");
}

#[test]
fn ior_float_or_name() {
    let xml = r#"<scene version="3.0.0">
        <bsdf type="dielectric" id="a"><string name="int_ior" value="water"/><float name="ext_ior" value="1.0"/></bsdf>
    </scene>"#;
    let v = json_of(xml, &[]);
    assert_eq!(v["a"]["int_ior"], "water");
    assert_eq!(v["a"]["ext_ior"], json!(1.0));
}

#[test]
fn error_unknown_tag() {
    let xml = "<scene version=\"3.0.0\">\n  <shape type=\"sphere\">\n    <flaot name=\"radius\" value=\"1\"/>\n  </shape>\n</scene>";
    let (e, line) = error_of(xml, &[]);
    assert_eq!(line, Some(3), "{e}");
    assert!(
        e.contains("<flaot>") && e.contains("did you mean <float>"),
        "{e}"
    );
    assert!(e.contains("inline.xml:3"), "{e}");
}

#[test]
fn error_unknown_plugin_type() {
    let xml = "<scene version=\"3.0.0\">\n\n  <bsdf type=\"difuse\" id=\"m\"/>\n</scene>";
    let (e, line) = error_of(xml, &[]);
    assert_eq!(line, Some(3), "{e}");
    assert!(e.contains("did you mean \"diffuse\""), "{e}");
}

#[test]
fn error_unknown_property_did_you_mean() {
    let xml = "<scene version=\"3.0.0\">\n  <bsdf type=\"diffuse\" id=\"m\">\n\n    <rgb name=\"reflectnce\" value=\"0.5\"/>\n  </bsdf>\n</scene>";
    let (e, line) = error_of(xml, &[]);
    assert_eq!(line, Some(4), "{e}");
    assert!(e.contains("did you mean \"reflectance\""), "{e}");
    assert!(e.contains("reflectnce"), "{e}");
}

#[test]
fn error_bad_value_names_the_property() {
    let xml = "<scene version=\"3.0.0\">\n  <shape type=\"sphere\">\n    <string name=\"radius\" value=\"big\"/>\n  </shape>\n</scene>";
    let (e, line) = error_of(xml, &[]);
    assert_eq!(line, Some(3), "{e}");
    assert!(e.contains("\"radius\""), "{e}");
}

#[test]
fn error_bad_float() {
    let xml = "<scene version=\"3.0.0\">\n  <shape type=\"sphere\">\n    <float name=\"radius\" value=\"1.2.3\"/>\n  </shape>\n</scene>";
    let (e, line) = error_of(xml, &[]);
    assert_eq!(line, Some(3), "{e}");
    assert!(e.contains("\"1.2.3\""), "{e}");
}

#[test]
fn error_undefined_parameter() {
    let xml = "<scene version=\"3.0.0\">\n  <default name=\"spp\" value=\"4\"/>\n  <sensor type=\"perspective\">\n    <float name=\"fov\" value=\"$fvo\"/>\n  </sensor>\n</scene>";
    let (e, line) = error_of(xml, &[("fov", "30")]);
    assert_eq!(line, Some(4), "{e}");
    assert!(
        e.contains("$fvo") && e.contains("did you mean \"$fov\""),
        "{e}"
    );
}

#[test]
fn error_missing_include_and_obj() {
    let xml = "<scene version=\"3.0.0\">\n  <include filename=\"nope/base.xml\"/>\n</scene>";
    let (e, line) = error_of(xml, &[]);
    assert_eq!(line, Some(2), "{e}");
    assert!(e.contains("nope/base.xml") && e.contains("searched"), "{e}");

    let xml = "<scene version=\"3.0.0\">\n  <shape type=\"obj\">\n    <string name=\"filename\" value=\"missing_mesh.obj\"/>\n  </shape>\n</scene>";
    let (e, line) = error_of(xml, &[]);
    assert_eq!(line, Some(3), "{e}");
    assert!(
        e.contains("missing_mesh.obj") && e.contains("searched"),
        "{e}"
    );
    let tmp = std::env::temp_dir();
    assert!(
        e.contains(&tmp.display().to_string()),
        "names the searched directory: {e}"
    );
}

#[test]
fn error_unknown_ref_and_wrong_kind() {
    let xml = "<scene version=\"3.0.0\">\n  <bsdf type=\"null\" id=\"b\"/>\n  <shape type=\"cube\">\n    <ref id=\"b\" name=\"interior\"/>\n  </shape>\n</scene>";
    let (e, line) = error_of(xml, &[]);
    assert_eq!(line, Some(4), "{e}");
    assert!(e.contains("<medium>"), "{e}");
    let xml = "<scene version=\"3.0.0\">\n  <shape type=\"cube\">\n    <ref id=\"fog\" name=\"interior\"/>\n  </shape>\n  <medium id=\"fog\" type=\"homogeneous\"/>\n</scene>";
    assert!(parse(xml, &[]).is_ok(), "forward references are allowed");
    let (e, line) = error_of(&xml.replace("id=\"fog\" name", "id=\"fgo\" name"), &[]);
    assert_eq!(line, Some(3), "{e}");
    assert!(e.contains("did you mean \"fog\""), "{e}");
}

#[test]
fn pr17_volumelight_makes_the_interior_medium_emit() {
    // mitsuba3 PR #678: a volumelight in a shape sets its interior medium's radiance, with the
    // source-term model (Le without σa); sigma_n and medium_sampling_mode are medium keys.
    let xml = "<scene version=\"2.0.0\">\n  <medium id=\"m\" type=\"heterogeneous\">\n    <float name=\"sigma_n\" value=\"2\"/>\n    <string name=\"medium_sampling_mode\" value=\"analogue\"/>\n  </medium>\n  <shape type=\"sphere\">\n    <bsdf type=\"null\"/>\n    <ref id=\"m\" name=\"interior\"/>\n    <emitter type=\"volumelight\">\n      <rgb name=\"radiance\" value=\"2, 0, 5\"/>\n    </emitter>\n  </shape>\n</scene>";
    let desc = parse(xml, &[]).expect("PR 17 scene parses");
    let json = desc.to_json_value();
    let m = &json["m"];
    assert_eq!(m["emission_model"], "source", "{m}");
    assert_eq!(m["radiance"], serde_json::json!([2.0, 0.0, 5.0]), "{m}");
    assert_eq!(m["sigma_n"], 2.0, "{m}");
    assert_eq!(m["medium_sampling_mode"], "analogue", "{m}");
    let shape = json
        .as_object()
        .unwrap()
        .values()
        .find(|v| v["type"] == "sphere")
        .unwrap();
    assert!(shape.get("emitter").is_none(), "{shape}");
}

#[test]
fn error_volumelight_placement_is_named() {
    let xml = "<scene version=\"2.0.0\">\n  <shape type=\"sphere\">\n    <emitter type=\"volumelight\">\n      <rgb name=\"radiance\" value=\"1\"/>\n    </emitter>\n  </shape>\n</scene>";
    let (e, line) = error_of(xml, &[]);
    assert_eq!(line, Some(3), "{e}");
    assert!(
        e.contains("volumelight") && e.contains("interior medium"),
        "{e}"
    );
    let xml = "<scene version=\"2.0.0\">\n  <emitter type=\"volumelight\"/>\n</scene>";
    let (e, line) = error_of(xml, &[]);
    assert_eq!(line, Some(2), "{e}");
    assert!(e.contains("must be nested in a <shape>"), "{e}");
    let xml = "<scene version=\"2.0.0\">\n  <medium id=\"m\" type=\"homogeneous\"/>\n  <shape type=\"sphere\">\n    <ref id=\"m\" name=\"interior\"/>\n    <emitter type=\"volumelight\">\n      <rgb name=\"radiance\" value=\"1\"/>\n      <transform name=\"to_world\"><scale value=\"2\"/></transform>\n    </emitter>\n  </shape>\n</scene>";
    let (e, line) = error_of(xml, &[]);
    assert_eq!(line, Some(7), "{e}");
    assert!(e.contains("to_world"), "{e}");
    let xml = "<scene version=\"2.0.0\">\n  <medium id=\"m\" type=\"homogeneous\">\n    <string name=\"medium_sampling_mode\" value=\"analog\"/>\n  </medium>\n</scene>";
    let (e, line) = error_of(xml, &[]);
    assert_eq!(line, Some(3), "{e}");
    assert!(e.contains("analogue"), "{e}");
}

#[test]
fn include_and_path_follow_mitsuba_search_rules() {
    let s = Scratch::new(
        "incl",
        &[
            (
                "scenes/a/main.xml",
                r#"<scene version="3.0.0">
                <path value="../../common"/>
                <include filename="include/base.xml"/>
                <emitter type="envmap"><string name="filename" value="textures/env.exr"/></emitter>
            </scene>"#,
            ),
            // `include/pre.xml` is found through the scene's directory, not include/include/.
            (
                "scenes/a/include/base.xml",
                r#"<scene version="3.0.0">
                <include filename="include/pre.xml"/>
                <shape type="obj"><string name="filename" value="meshes/m.obj"/></shape>
            </scene>"#,
            ),
            (
                "scenes/a/include/pre.xml",
                r#"<scene version="3.0.0"><default name="res" value="48"/></scene>"#,
            ),
            ("scenes/a/meshes/m.obj", "v 0 0 0\n"),
            ("common/textures/env.exr", ""),
        ],
    );
    let d = load_mitsuba_xml(&s.0.join("scenes/a/main.xml"), &[])
        .unwrap()
        .to_json_value();
    let mesh = d["shape_0"]["filename"].as_str().unwrap();
    assert!(
        Path::new(mesh).is_absolute() && mesh.ends_with("scenes/a/meshes/m.obj"),
        "{mesh}"
    );
    let env = d["emitter_1"]["filename"].as_str().unwrap();
    assert!(
        Path::new(env).is_absolute() && env.ends_with("common/textures/env.exr"),
        "{env}"
    );
}

#[test]
fn errors_in_included_files_name_that_file() {
    let s = Scratch::new(
        "inclerr",
        &[
            (
                "main.xml",
                "<scene version=\"3.0.0\">\n<include filename=\"sub.xml\"/>\n</scene>",
            ),
            (
                "sub.xml",
                "<scene version=\"3.0.0\">\n\n<shape type=\"spher\"/>\n</scene>",
            ),
        ],
    );
    let e = load_mitsuba_xml(&s.0.join("main.xml"), &[]).unwrap_err();
    let Error::Scene { location, .. } = &e else {
        panic!("{e}")
    };
    assert!(location.file.as_ref().unwrap().ends_with("sub.xml"), "{e}");
    assert_eq!(location.line, Some(3), "{e}");
}

// --- conformance scenes -----------------------------------------------------------------

fn peer_dir() -> Option<PathBuf> {
    let dir = crate::peer_data_dir();
    if dir.join("tests/scenes/participating_media").is_dir() {
        Some(dir)
    } else {
        eprintln!(
            "SKIP: Mitsuba conformance scenes not found at {} (set TURBIDA_PEER_DIR)",
            dir.display()
        );
        None
    }
}

fn load_peer(path: &Path) -> Result<SceneDesc> {
    let stem = path.file_stem().unwrap().to_str().unwrap();
    let integrator = stem.rsplit('_').next().unwrap();
    load_mitsuba_xml(path, &defs(&[("spp", "868"), ("integrator", integrator)]))
}

fn of_kind<'a>(v: &'a Value, tag: &str) -> Vec<&'a Value> {
    let (_, types) = category(tag).unwrap();
    v.as_object()
        .unwrap()
        .values()
        .filter(|o| o["type"].as_str().is_some_and(|t| types.contains(&t)))
        .collect()
}

#[test]
fn mitsuba_media_scenes_parse() {
    let Some(peer) = peer_dir() else { return };
    let dir = peer.join("tests/scenes/participating_media");
    // (scene, shapes, top-level emitters, shapes with an area emitter, media)
    let expected = [
        ("test_hetero_sigmat_albedo_volpath", 3, 1, 0, 1),
        ("test_hetero_sigmat_volpath", 3, 1, 0, 1),
        (
            "test_hetero_spectral_sigmat_no_scattering_volpath",
            3,
            1,
            0,
            1,
        ),
        ("test_hetero_spectral_sigmat_volpathmis", 3, 1, 0, 1),
        ("test_homo_area_light_volpath", 4, 0, 1, 1),
        ("test_homo_dielectric_envmap_volpath", 2, 1, 0, 1),
        ("test_homo_emitter_inside_medium_volpath", 5, 1, 1, 1),
        ("test_homo_null_envmap_volpath", 3, 1, 0, 1),
        ("test_homo_obj_inside_medium_volpath", 5, 1, 0, 1),
        ("test_homo_roughdielectric_spot_volpath", 2, 1, 0, 1),
        ("test_homo_spectral_sigmat_volpathmis", 3, 1, 0, 1),
        ("test_surf_area_light_volpath", 4, 1, 1, 0),
    ];
    let mut found: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "xml"))
        .collect();
    found.sort();
    assert_eq!(found.len(), 12, "12 mainline scenes");
    for (name, shapes, emitters, area, media) in expected {
        let path = dir.join(format!("{name}.xml"));
        let v = load_peer(&path)
            .unwrap_or_else(|e| panic!("{name}: {e}"))
            .to_json_value();
        let sh = of_kind(&v, "shape");
        assert_eq!(sh.len(), shapes, "{name}: shapes");
        assert_eq!(of_kind(&v, "emitter").len(), emitters, "{name}: emitters");
        assert_eq!(
            sh.iter().filter(|s| s.get("emitter").is_some()).count(),
            area,
            "{name}"
        );
        assert_eq!(of_kind(&v, "medium").len(), media, "{name}: media");
        for s in &sh {
            let f = s["filename"].as_str().unwrap();
            assert!(
                Path::new(f).is_absolute() && Path::new(f).is_file(),
                "{name}: {f}"
            );
        }
        let suffix = name.rsplit('_').next().unwrap();
        assert_eq!(v["integrator"]["type"], "moment", "{name}");
        assert_eq!(v["integrator"]["integrator"]["type"], suffix, "{name}");
        let film = &v["sensor"]["film"];
        assert_eq!(
            (film["width"].as_u64(), film["height"].as_u64()),
            (Some(48), Some(48))
        );
        assert_eq!(film["rfilter"]["type"], "box");
        assert_eq!(
            v["sensor"]["sampler"]["sample_count"],
            json!(868),
            "{name}: -D spp"
        );
        assert_eq!(v["sensor"]["near_clip"], json!(1.0));
        for e in of_kind(&v, "emitter")
            .into_iter()
            .filter(|e| e["type"] == "envmap")
        {
            let f = e["filename"].as_str().unwrap();
            assert!(
                f.ends_with("common/textures/museum.exr") && Path::new(f).is_file(),
                "{f}"
            );
        }
    }
}

#[test]
fn mitsuba_media_scene_details() {
    let Some(peer) = peer_dir() else { return };
    let dir = peer.join("tests/scenes/participating_media");
    let v = load_peer(&dir.join("test_homo_emitter_inside_medium_volpath.xml")).unwrap();
    let v = v.to_json_value();
    let torus = of_kind(&v, "shape")
        .into_iter()
        .find(|s| s.get("emitter").is_some())
        .unwrap();
    assert_eq!(
        torus["emitter"]["radiance"],
        json!({"type": "spectrum", "value": [[400f32, 0f32], [500f32, 0.3f32], [600f32, 0.8f32], [700f32, 1.1f32]]})
    );
    assert_eq!(v["medium1"]["scale"], json!(5.0));
    assert_eq!(v["integrator"]["integrator"]["max_depth"], json!(6));

    let v = load_peer(&dir.join("test_hetero_sigmat_albedo_volpath.xml"))
        .unwrap()
        .to_json_value();
    let m = &v["medium1"];
    assert_eq!(m["sigma_t"]["type"], "gridvolume");
    assert!(
        m["sigma_t"]["filename"]
            .as_str()
            .unwrap()
            .ends_with("textures/sigmat.vol")
    );
    assert_eq!(
        m["albedo"]["to_world"],
        json!([{"scale": [1.5, 1.5, 1.5]}, {"translate": [-0.5, -0.5, -0.5]}])
    );
    assert_eq!(m["sigma_t"]["use_grid_bbox"], json!(false));

    let v = load_peer(&dir.join("test_homo_roughdielectric_spot_volpath.xml")).unwrap();
    let v = v.to_json_value();
    let sh = of_kind(&v, "shape");
    assert_eq!(sh[0]["bsdf"]["int_ior"], json!(1.3f32), "$int_ior default");
    assert_eq!(v["integrator"]["integrator"]["max_depth"], json!(16));

    // Without -D, the preamble's defaults apply.
    let v = load_mitsuba_xml(&dir.join("test_homo_null_envmap_volpath.xml"), &[]).unwrap();
    let v = v.to_json_value();
    assert_eq!(v["sensor"]["sampler"]["sample_count"], json!(64));
    assert_eq!(v["integrator"]["integrator"]["type"], "volpath");
}

#[test]
fn pr17_emissive_scenes_load_with_source_emission() {
    let Some(peer) = peer_dir() else { return };
    let dir = peer.join("pr17-emissive/tests/scenes/participating_media");
    if !dir.is_dir() {
        eprintln!("SKIP: no pr17-emissive folder in {}", peer.display());
        return;
    }
    for (name, media) in [
        (
            "test_hetero_sigmat_albedo_emissive_volpath",
            &["medium1"][..],
        ),
        ("test_homo_emissive_sphere_volpath", &["medium1"][..]),
        (
            "test_homo_emitter_inside_emissive_medium_volpath",
            &["medium2"][..],
        ),
    ] {
        let v = load_peer(&dir.join(format!("{name}.xml")))
            .unwrap_or_else(|e| panic!("{name}: {e}"))
            .to_json_value();
        for m in media {
            assert_eq!(v[m]["emission_model"], "source", "{name}: {}", v[m]);
        }
    }
}
