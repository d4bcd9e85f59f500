//! The user documentation in `docs/` is tested against the code, so that it cannot drift:
//!
//! * every fenced ```` ```json ```` block of `docs/scene-format.md` and `docs/mitsuba-xml.md`
//!   loads: a whole scene (`"type": "scene"`) is parsed and built with `docs/` as the base
//!   folder (```` ```json no-build ```` blocks, which name files that do not exist, are only
//!   parsed); any other block must be one plugin and is parsed inside a scene;
//! * every ```` ```xml ```` block of `docs/mitsuba-xml.md` imports (and builds, unless marked
//!   `no-build`; ```` ```xml no-import ```` blocks, fragments that need files, are skipped),
//!   and a ```` ```json mitsuba ```` block right after it is exactly what the importer produces;
//! * every plugin type of [`PluginDesc`], and every variant of a tagged object nested in a
//!   plugin (the `density` of `procedural`), has a section heading in `docs/scene-format.md`,
//!   and that section's parameter table lists exactly the keys of the schema, with the
//!   schema's defaults and required keys.

use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde_json::{Value, json};
use turbida::scene::{PluginDesc, SceneDesc, build};

fn docs_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs")
}

fn read_doc(name: &str) -> String {
    let path = docs_dir().join(name);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()))
}

/// A fenced code block: its info string (```` ```json no-build ```` → `["json", "no-build"]`),
/// its text, and the 1-based line of its opening fence.
struct Block {
    info: Vec<String>,
    text: String,
    line: usize,
}

impl Block {
    fn lang(&self) -> &str {
        self.info.first().map_or("", String::as_str)
    }
    fn has(&self, flag: &str) -> bool {
        self.info.iter().skip(1).any(|f| f == flag)
    }
}

fn code_blocks(doc: &str) -> Vec<Block> {
    let mut blocks = Vec::new();
    let mut open: Option<Block> = None;
    for (i, line) in doc.lines().enumerate() {
        let trimmed = line.trim_start();
        match open.as_mut() {
            None => {
                if let Some(info) = trimmed.strip_prefix("```") {
                    open = Some(Block {
                        info: info.split_whitespace().map(str::to_string).collect(),
                        text: String::new(),
                        line: i + 1,
                    });
                }
            }
            Some(b) => {
                if trimmed.starts_with("```") {
                    blocks.push(open.take().expect("a block is open"));
                } else {
                    b.text.push_str(line);
                    b.text.push('\n');
                }
            }
        }
    }
    assert!(open.is_none(), "a code block is never closed");
    blocks
}

/// Check one JSON block; `Err` says what is wrong.
fn check_json_block(doc: &str, b: &Block) -> Result<(), String> {
    let value: Value = serde_json::from_str(&b.text).map_err(|e| format!("not valid JSON: {e}"))?;
    let Some(ty) = value.get("type").and_then(Value::as_str) else {
        return Err(
            "a JSON example must be a whole scene or one plugin (an object with \"type\")".into(),
        );
    };
    let file = docs_dir().join(doc);
    if ty == "scene" {
        let desc = SceneDesc::from_json_str(&b.text, Some(&file)).map_err(|e| e.to_string())?;
        if !b.has("no-build") {
            build(&desc, Some(&docs_dir()), None).map_err(|e| format!("does not build: {e}"))?;
        }
    } else {
        SceneDesc::from_json_value(json!({"type": "scene", "x": value}), Some(&file))
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// Check one ```xml block (and the ```json mitsuba block after it, if any).
fn check_xml_block(doc: &str, b: &Block, expected: Option<&Block>) -> Result<(), String> {
    let file = docs_dir().join(doc);
    let desc = turbida::mitsuba::parse_mitsuba_xml_str(&b.text, Some(&file), &docs_dir(), &[])
        .map_err(|e| e.to_string())?;
    if !b.has("no-build") {
        build(&desc, Some(&docs_dir()), None).map_err(|e| format!("does not build: {e}"))?;
    }
    if let Some(j) = expected {
        let want = SceneDesc::from_json_str(&j.text, Some(&file))
            .map_err(|e| format!("its ```json mitsuba block (line {}): {e}", j.line))?;
        if want != desc {
            return Err(format!(
                "the importer produces\n{}\nbut the ```json mitsuba block (line {}) says\n{}",
                desc.to_json_string(),
                j.line,
                want.to_json_string()
            ));
        }
    }
    Ok(())
}

fn check_doc_examples(doc: &str) -> usize {
    let text = read_doc(doc);
    let blocks = code_blocks(&text);
    let mut failures = String::new();
    let mut checked = 0;
    for (i, b) in blocks.iter().enumerate() {
        let result = match b.lang() {
            "json" if b.has("mitsuba") => {
                if i > 0 && blocks[i - 1].lang() == "xml" {
                    continue; // checked with its XML block
                }
                Err("a ```json mitsuba block must follow an ```xml block".into())
            }
            "json" => check_json_block(doc, b),
            "xml" if b.has("no-import") => continue,
            "xml" => {
                let next = blocks
                    .get(i + 1)
                    .filter(|n| n.lang() == "json" && n.has("mitsuba"));
                check_xml_block(doc, b, next)
            }
            _ => continue,
        };
        checked += 1;
        if let Err(e) = result {
            let _ = writeln!(
                failures,
                "docs/{doc}:{}: ```{} block: {e}\n",
                b.line,
                b.lang()
            );
        }
    }
    assert!(failures.is_empty(), "doc examples that fail:\n\n{failures}");
    checked
}

#[test]
fn scene_format_examples_load() {
    let n = check_doc_examples("scene-format.md");
    assert!(n >= 50, "expected an example per plugin, found {n} blocks");
}

#[test]
fn mitsuba_xml_examples_import() {
    let n = check_doc_examples("mitsuba-xml.md");
    assert!(n >= 2, "found only {n} blocks");
}

// --- the schema ------------------------------------------------------------------------------

/// The words between backticks in `s`: "expected one of `a`, `b`" → [a, b].
fn backticked(s: &str) -> Vec<String> {
    s.split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect()
}

/// Every plugin type, from the schema's own error message for an unknown type.
fn plugin_types() -> Vec<String> {
    let err = SceneDesc::from_json_str(r#"{"type": "scene", "x": {"type": "nonexistent"}}"#, None)
        .expect_err("\"nonexistent\" is not a plugin type")
        .to_string();
    let (_, list) = err
        .split_once("expected one of")
        .unwrap_or_else(|| panic!("unexpected message for an unknown type: {err}"));
    let types = backticked(list);
    assert!(
        types.len() > 40 && types.iter().any(|t| t == "diffuse"),
        "could not read the plugin types from: {err}"
    );
    types
}

/// Where a tagged object is tried: as a plugin of its own, or as the value of `key` inside a
/// minimal instance of another plugin (nested tagged families such as `procedural.density`).
#[derive(Clone)]
enum Site {
    Plugin,
    Nested {
        parent: serde_json::Map<String, Value>,
        key: String,
    },
}

impl Site {
    fn embed(&self, obj: Value) -> Value {
        match self {
            Self::Plugin => obj,
            Self::Nested { parent, key } => {
                let mut p = parent.clone();
                p.insert(key.clone(), obj);
                Value::Object(p)
            }
        }
    }
    fn extract(&self, plugin: Value) -> Value {
        match self {
            Self::Plugin => plugin,
            Self::Nested { key, .. } => plugin[key.as_str()].clone(),
        }
    }
    fn parse(&self, obj: &serde_json::Map<String, Value>) -> Result<PluginDesc, String> {
        serde_json::from_value::<PluginDesc>(self.embed(Value::Object(obj.clone())))
            .map_err(|e| e.to_string())
    }
}

/// The keys a type accepts, from serde's message for an unknown key.
fn schema_keys(site: &Site, ty: &str) -> BTreeSet<String> {
    let mut probe = serde_json::Map::new();
    probe.insert("type".into(), json!(ty));
    probe.insert("__doc_probe__".into(), json!(0));
    let err = site.parse(&probe).expect_err("the probe key is unknown");
    if err.contains("there are no fields") {
        return BTreeSet::new();
    }
    let (_, list) = err
        .split_once("expected")
        .unwrap_or_else(|| panic!("unexpected message for an unknown key of {ty}: {err}"));
    backticked(list).into_iter().collect()
}

/// The variants of the tagged enum at `site`, if `{"type": "__none__"}` there is refused as an
/// unknown variant.
fn variants(site: &Site) -> Option<Vec<String>> {
    let mut probe = serde_json::Map::new();
    probe.insert("type".into(), json!("__none__"));
    let err = site.parse(&probe).err()?;
    let rest = err.strip_prefix("unknown variant `__none__`, expected one of")?;
    Some(backticked(rest))
}

/// The smallest valid instance of a type, serialised: the keys that had to be supplied
/// (required) and the serialised object (defaults of the others).
fn schema_defaults(site: &Site, ty: &str) -> (BTreeSet<String>, serde_json::Map<String, Value>) {
    let (required, obj) = minimal(site, ty);
    let plugin = site.parse(&obj).expect("the minimal instance parses");
    let value = site.extract(serde_json::to_value(&plugin).expect("serialises"));
    let Value::Object(mut m) = value else {
        panic!("{ty} does not serialise to an object");
    };
    m.remove("type");
    for k in &required {
        m.remove(k);
    }
    (required, m)
}

/// `{"type": ty}` plus a filler for every required key.
fn minimal(site: &Site, ty: &str) -> (BTreeSet<String>, serde_json::Map<String, Value>) {
    let static_fillers = [
        json!("x"),
        json!(1.0),
        json!([]),
        json!([1.0, 1.0, 1.0]),
        json!({"type": "diffuse"}),
    ];
    let mut obj = serde_json::Map::new();
    obj.insert("type".into(), json!(ty));
    let mut required = BTreeSet::new();
    'fill: for _ in 0..8 {
        let Err(err) = site.parse(&obj) else {
            return (required, obj);
        };
        let key = err
            .strip_prefix("missing field `")
            .and_then(|r| r.split('`').next())
            .unwrap_or_else(|| panic!("{ty}: cannot make a minimal instance: {err}"))
            .to_string();
        // A nested tagged enum of its own: take its first variant.
        let dynamic = match site {
            Site::Plugin => variants(&Site::Nested {
                parent: obj.clone(),
                key: key.clone(),
            })
            .and_then(|v| v.into_iter().next())
            .map(|v| json!({"type": v})),
            Site::Nested { .. } => None,
        };
        for f in static_fillers.iter().cloned().chain(dynamic) {
            obj.insert(key.clone(), f);
            match site.parse(&obj) {
                Ok(_) => {}
                // Progress: now another key of the same object is missing.
                Err(e)
                    if e.strip_prefix("missing field `")
                        .and_then(|r| r.split('`').next())
                        .is_some_and(|k| k != key && k != "type" && !obj.contains_key(k)) => {}
                Err(_) => continue,
            }
            required.insert(key);
            continue 'fill;
        }
        panic!("{ty}: no filler value is accepted for the required key {key}");
    }
    panic!("{ty}: too many required keys");
}

/// Nested tagged families other than plugins: `(site, variants)` for every key of every plugin
/// that holds an internally tagged enum of its own (such as `procedural.density`).
fn nested_families(plugin_types: &[String]) -> Vec<(String, Site, Vec<String>)> {
    let mut out = Vec::new();
    for ty in plugin_types {
        let (_, parent) = minimal(&Site::Plugin, ty);
        for key in schema_keys(&Site::Plugin, ty) {
            let site = Site::Nested {
                parent: parent.clone(),
                key: key.clone(),
            };
            if let Some(v) = variants(&site) {
                if v.iter().any(|x| x == "diffuse") {
                    continue; // a nested plugin, documented in its own section
                }
                out.push((format!("{ty}.{key}"), site, v));
            }
        }
    }
    out
}

/// A heading line: its level and text.
fn heading(line: &str) -> Option<(usize, &str)> {
    let level = line.chars().take_while(|&c| c == '#').count();
    (level > 0 && line[level..].starts_with(' ')).then(|| (level, line[level..].trim()))
}

/// The lines of the section whose heading names `` `ty` ``, up to the next heading of the
/// same or a higher level.
fn section<'a>(doc: &'a str, ty: &str) -> Option<(usize, Vec<&'a str>)> {
    let lines: Vec<&str> = doc.lines().collect();
    let tag = format!("`{ty}`");
    let start = lines.iter().position(|l| {
        heading(l).is_some_and(|(_, t)| t.split([',', ' ', '/']).any(|w| w == tag))
    })?;
    let (level, _) = heading(lines[start]).expect("a heading");
    let end = lines[start + 1..]
        .iter()
        .position(|l| heading(l).is_some_and(|(lv, _)| lv <= level))
        .map_or(lines.len(), |p| start + 1 + p);
    Some((start + 1, lines[start + 1..end].to_vec()))
}

/// One row of a parameter table: key, type cell, default cell.
struct Row {
    key: String,
    ty: String,
    default: String,
}

fn cells(line: &str) -> Vec<String> {
    line.trim()
        .trim_matches('|')
        .split('|')
        .map(|c| c.trim().to_string())
        .collect()
}

/// The rows of the `| Parameter | Type | Default | Meaning |` table in a section, if any.
fn parameter_table(lines: &[&str]) -> Option<Vec<Row>> {
    let head = lines.iter().position(|l| {
        let c = cells(l);
        l.trim_start().starts_with('|')
            && c.len() == 4
            && c[0] == "Parameter"
            && c[1] == "Type"
            && c[2] == "Default"
    })?;
    let rows = lines[head + 2..]
        .iter()
        .take_while(|l| l.trim_start().starts_with('|'))
        .map(|l| {
            let c = cells(l);
            Row {
                key: c[0].trim_matches('`').to_string(),
                ty: c.get(1).cloned().unwrap_or_default(),
                default: c.get(2).cloned().unwrap_or_default(),
            }
        })
        .collect();
    Some(rows)
}

/// Whether a default cell (`` `0.5` ``, `` `"bk7"` ``, `` `[0, 1, 0]` ``) states `want`.
fn default_matches(cell: &str, want: &Value) -> bool {
    let Some(lit) = cell.strip_prefix('`').and_then(|c| c.strip_suffix('`')) else {
        return false;
    };
    let Ok(got) = serde_json::from_str::<Value>(lit) else {
        return false;
    };
    approx_eq(&got, want)
}

/// JSON equality with numbers compared to single precision.
fn approx_eq(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (
                x.as_f64().unwrap_or(f64::NAN),
                y.as_f64().unwrap_or(f64::NAN),
            );
            (x - y).abs() <= 1e-6 * x.abs().max(y.abs()).max(1.0)
        }
        (Value::Array(x), Value::Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(a, b)| approx_eq(a, b))
        }
        _ => a == b,
    }
}

/// A schema value as it should be written in a table (single-precision numbers shortest).
fn show(v: &Value) -> String {
    match v {
        Value::Number(n) if !(n.is_i64() || n.is_u64()) => {
            format!("{}", n.as_f64().unwrap_or(f64::NAN) as f32)
        }
        Value::Array(a) => format!("[{}]", a.iter().map(show).collect::<Vec<_>>().join(", ")),
        _ => v.to_string(),
    }
}

/// The type a default value demands in the table's Type column, where the JSON shows it.
fn type_ok(cell: &str, default: &Value) -> bool {
    match default {
        Value::Bool(_) => cell == "boolean",
        Value::Number(n) if n.is_i64() || n.is_u64() => cell == "integer",
        Value::String(_) => cell == "string" || cell == "IOR",
        Value::Number(_) => ["float", "spectrum", "texture", "volume"].contains(&cell),
        _ => true,
    }
}

/// Every documented type: plugins, then the variants of nested families.
fn documented_types() -> Vec<(String, Site, String)> {
    let plugins = plugin_types();
    let mut out: Vec<(String, Site, String)> = plugins
        .iter()
        .map(|t| (t.clone(), Site::Plugin, format!("plugin `{t}`")))
        .collect();
    for (at, site, variants) in nested_families(&plugins) {
        for v in variants {
            out.push((v.clone(), site.clone(), format!("`{v}` (in {at})")));
        }
    }
    out
}

#[test]
fn every_plugin_has_a_section() {
    let doc = read_doc("scene-format.md");
    let missing: Vec<String> = documented_types()
        .into_iter()
        .filter(|(t, _, _)| section(&doc, t).is_none())
        .map(|(_, _, what)| what)
        .collect();
    assert!(
        missing.is_empty(),
        "docs/scene-format.md has no section heading naming these types: {}",
        missing.join(", ")
    );
}

#[test]
fn parameter_tables_match_the_schema() {
    let doc = read_doc("scene-format.md");
    let mut problems = String::new();
    for (ty, site, what) in documented_types() {
        let Some((line, lines)) = section(&doc, &ty) else {
            continue; // reported by every_plugin_has_a_section
        };
        let mut complain = |m: String| {
            let _ = writeln!(problems, "docs/scene-format.md:{line}: {what}: {m}");
        };
        let keys = schema_keys(&site, &ty);
        let Some(rows) = parameter_table(&lines) else {
            if !keys.is_empty() {
                complain(format!(
                    "no parameter table, but the schema has keys {keys:?}"
                ));
            }
            continue;
        };
        let documented: BTreeSet<String> = rows.iter().map(|r| r.key.clone()).collect();
        for k in keys.difference(&documented) {
            complain(format!("key `{k}` is in the schema but not in the table"));
        }
        for k in documented.difference(&keys) {
            complain(format!("key `{k}` is in the table but not in the schema"));
        }
        let (required, defaults) = schema_defaults(&site, &ty);
        for r in &rows {
            if required.contains(&r.key) {
                if r.default != "required" {
                    complain(format!(
                        "`{}` is required; its Default cell must say \"required\", not {:?}",
                        r.key, r.default
                    ));
                }
            } else if let Some(want) = defaults.get(&r.key) {
                if !default_matches(&r.default, want) {
                    complain(format!(
                        "`{}` defaults to `{}` in the schema, the table says {:?}",
                        r.key,
                        show(want),
                        r.default
                    ));
                }
                if !type_ok(&r.ty, want) {
                    complain(format!(
                        "`{}` has default `{}`, which does not fit its Type cell {:?}",
                        r.key,
                        show(want),
                        r.ty
                    ));
                }
            } else if keys.contains(&r.key) && r.default != "—" {
                complain(format!(
                    "`{}` is optional with no default value; its Default cell must be \"—\", \
                     not {:?}",
                    r.key, r.default
                ));
            }
        }
    }
    assert!(
        problems.is_empty(),
        "parameter tables out of date:\n{problems}"
    );
}

/// The helpers above read what they claim to read (a broken reader would pass vacuously).
#[test]
fn schema_readers_work() {
    let p = Site::Plugin;
    assert_eq!(
        schema_keys(&p, "diffuse"),
        BTreeSet::from(["reflectance".to_string()])
    );
    assert!(schema_keys(&p, "box").is_empty());
    let (required, defaults) = schema_defaults(&p, "obj");
    assert_eq!(required, BTreeSet::from(["filename".to_string()]));
    assert_eq!(defaults["face_normals"], json!(false));
    let (required, defaults) = schema_defaults(&p, "dielectric");
    assert!(required.is_empty());
    assert_eq!(defaults["int_ior"], json!("bk7"));
    assert!(variants(&p).is_some_and(|v| v.len() > 40));
    assert!(default_matches("`[0, 1, 0]`", &json!([0.0, 1.0, 0.0])));
    assert!(default_matches("`0.01`", &json!(0.01f32)));
    assert!(!default_matches("0.5", &json!(0.5)));
}
