//! Mitsuba 3 XML scene import: reads the subset of Mitsuba's scene format that the
//! participating-media test scenes use and produces the native [`SceneDesc`].
//!
//! Each plugin element becomes a JSON object of our schema and is deserialised on its own as
//! soon as it is complete, so a serde error belongs to that element and can be reported at its
//! line (serde cannot see through internally tagged enums to tell us the field's position).
//! Semantics follow Mitsuba 3's `parser.cpp`: `-D` defines win over `<default>`, which only
//! sets a still undefined name; `$name` is substituted in every attribute; `<path>` and
//! `<include>` extend the file search path as Mitsuba's `FileResolver` does. Every file name is
//! resolved now and written into the description as an absolute path.
//!
//! Anything outside the supported subset is an error naming the file, line and element.

mod values;

#[cfg(test)]
mod tests;

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use roxmltree::{Document, Node};
use serde_json::{Map, Value, json};

use crate::error::{Error, Result, SceneLocation, closest};
use crate::scene::{PluginDesc, SceneDesc, improve_serde_message};

/// Plugin tags and the plugin types each accepts (the supported subset of Mitsuba 3).
const CATEGORIES: &[(&str, &[&str])] = &[
    ("integrator", &["path", "volpath", "volpathmis", "moment"]),
    ("sensor", &["perspective", "orthographic"]),
    ("film", &["hdrfilm"]),
    ("rfilter", &["box", "tent", "gaussian"]),
    (
        "sampler",
        &["independent", "stratified", "multijitter", "ldsampler"],
    ),
    (
        "shape",
        &["sphere", "cube", "rectangle", "disk", "obj", "ply"],
    ),
    (
        "bsdf",
        &[
            "diffuse",
            "dielectric",
            "thindielectric",
            "roughdielectric",
            "conductor",
            "roughconductor",
            "plastic",
            "roughplastic",
            "null",
            "twosided",
        ],
    ),
    ("texture", &["checkerboard", "bitmap"]),
    (
        "emitter",
        &["point", "spot", "directional", "constant", "envmap", "area"],
    ),
    ("medium", &["homogeneous", "heterogeneous"]),
    ("volume", &["gridvolume", "constvolume"]),
    ("phase", &["isotropic", "hg", "rayleigh"]),
];

/// Plugin tags allowed as direct children of `<scene>` (the rest only make sense nested).
const TOP_LEVEL: &[&str] = &[
    "integrator",
    "sensor",
    "shape",
    "bsdf",
    "texture",
    "emitter",
    "medium",
    "volume",
];

/// Property tags.
const PROPERTIES: &[&str] = &[
    "float",
    "integer",
    "boolean",
    "string",
    "rgb",
    "spectrum",
    "point",
    "vector",
    "transform",
];

/// Structural tags.
const STRUCTURAL: &[&str] = &["scene", "path", "default", "include", "ref"];

/// Plugin types whose `filename` is resolved through the search path.
const FILE_TYPES: &[&str] = &["obj", "ply", "bitmap", "envmap", "gridvolume"];

/// The emitter of the unmerged emissive-media branch (mitsuba3 PR #678, mitsuba-data PR 17):
/// only valid nested in a shape, where it makes the shape's interior medium emit.
const VOLUME_LIGHT: &str = "volumelight";

/// Load a Mitsuba 3 XML scene file. `defines` are Mitsuba's `-D name=value` parameters; they
/// override the file's `<default>` values.
pub fn load_mitsuba_xml(path: &Path, defines: &[(String, String)]) -> Result<SceneDesc> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let abs = absolute(path);
    let dir = abs
        .parent()
        .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
    parse_mitsuba_xml_str(&text, Some(path), &dir, defines)
}

/// Parse Mitsuba 3 XML text. `file` names the source in error messages; `base_dir` is where
/// relative `<path>`, `<include>` and file names start (the XML file's directory).
pub fn parse_mitsuba_xml_str(
    text: &str,
    file: Option<&Path>,
    base_dir: &Path,
    defines: &[(String, String)],
) -> Result<SceneDesc> {
    let base_dir = absolute(base_dir);
    let mut parser = Parser {
        vars: defines.iter().cloned().collect(),
        search: vec![base_dir.clone()],
        objects: Map::new(),
        kinds: HashMap::new(),
        counter: 0,
        open_files: file.map(absolute).into_iter().collect(),
        pending_refs: Vec::new(),
    };
    let src = Src {
        file: file.map(Path::to_path_buf),
        dir: base_dir,
    };
    let doc = parse_document(text, &src)?;
    parser.scene(&src, doc.root_element())?;
    parser.check_pending_refs()?;
    let mut top = Map::new();
    top.insert("type".into(), "scene".into());
    top.extend(parser.objects);
    SceneDesc::from_json_value(Value::Object(top), file)
}

/// An absolute path without touching the file system (so missing files still get a path).
fn absolute(p: &Path) -> PathBuf {
    std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf())
}

/// The XML file being read.
struct Src {
    /// For error messages (`None` for in-memory text).
    file: Option<PathBuf>,
    /// Its directory: `<path>` is relative to it and `<include>` prepends it.
    dir: PathBuf,
}

/// A `<ref>` to an id not yet defined, checked once the whole scene has been read (Mitsuba
/// allows forward references).
struct PendingRef {
    /// The referenced id.
    id: String,
    /// The tag the referenced element must have, if the key demands one.
    expected: Option<&'static str>,
    /// Where the `<ref>` was.
    location: SceneLocation,
}

/// Parser state that outlives one file.
struct Parser {
    /// `-D` defines and `<default>` values.
    vars: HashMap<String, String>,
    /// File search path, first entry searched first.
    search: Vec<PathBuf>,
    /// Top-level objects of the scene.
    objects: Map<String, Value>,
    /// Tag of each top-level object, for `<ref>` keys and checks.
    kinds: HashMap<String, &'static str>,
    /// Counter for generated keys.
    counter: usize,
    /// Files being read, to refuse include cycles.
    open_files: Vec<PathBuf>,
    /// Forward references.
    pending_refs: Vec<PendingRef>,
}

fn parse_document<'i>(text: &'i str, src: &Src) -> Result<Document<'i>> {
    Document::parse(text).map_err(|e| Error::Scene {
        location: SceneLocation {
            file: src.file.clone(),
            line: Some(e.pos().row),
            element: String::new(),
        },
        message: format!("malformed XML: {e}"),
    })
}

/// `<tag a="v" …>` as written (before substitution), to name the element in errors.
fn describe(node: Node<'_, '_>) -> String {
    let mut s = format!("<{}", node.tag_name().name());
    for a in node.attributes() {
        // Writing to a String cannot fail.
        let _ = write!(s, " {}=\"{}\"", a.name(), a.value());
    }
    s.push('>');
    s
}

fn category(tag: &str) -> Option<(&'static str, &'static [&'static str])> {
    CATEGORIES.iter().find(|(t, _)| *t == tag).copied()
}

/// All tags the importer knows, for "did you mean" on unknown tags.
fn all_tags() -> impl Iterator<Item = &'static str> {
    CATEGORIES
        .iter()
        .map(|(t, _)| *t)
        .chain(PROPERTIES.iter().copied())
        .chain(STRUCTURAL.iter().copied())
}

fn volume_light_placement_message() -> String {
    "a \"volumelight\" emitter (mitsuba3 PR #678) must be nested in a <shape> that has an \
     interior medium, which it makes emit"
        .into()
}

/// The key under which an unnamed nested element (or a `<ref>` to one) is stored.
fn default_key(tag: &str, parent: &str) -> std::result::Result<String, String> {
    match tag {
        "bsdf" | "emitter" | "film" | "sampler" | "rfilter" | "integrator" | "phase" => {
            Ok(tag.into())
        }
        "medium" if parent == "sensor" => Ok("medium".into()),
        "medium" => Err(format!(
            "a medium inside <{parent}> needs name=\"interior\" or name=\"exterior\""
        )),
        "shape" | "sensor" => Err(format!(
            "a <{tag}> cannot be nested inside <{parent}>; put it in <scene>"
        )),
        _ => Err(format!(
            "a <{tag}> inside <{parent}> needs a name attribute saying which property it sets \
             (e.g. name=\"reflectance\")"
        )),
    }
}

impl Parser {
    fn location(src: &Src, node: Node<'_, '_>) -> SceneLocation {
        let pos = node.document().text_pos_at(node.range().start);
        SceneLocation {
            file: src.file.clone(),
            line: Some(pos.row),
            element: describe(node),
        }
    }

    fn err(src: &Src, node: Node<'_, '_>, message: impl Into<String>) -> Error {
        Error::Scene {
            location: Self::location(src, node),
            message: message.into(),
        }
    }

    /// Replace every `$name` by its define; an undefined name is an error.
    fn substitute(&self, src: &Src, node: Node<'_, '_>, text: &str) -> Result<String> {
        let mut out = String::with_capacity(text.len());
        let mut rest = text;
        while let Some(i) = rest.find('$') {
            out.push_str(&rest[..i]);
            let after = &rest[i + 1..];
            let end = after
                .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                .unwrap_or(after.len());
            let name = &after[..end];
            if name.is_empty() {
                out.push('$');
            } else if let Some(v) = self.vars.get(name) {
                out.push_str(v);
            } else {
                let hint = closest(name, self.vars.keys().map(String::as_str))
                    .map(|c| format!(" (did you mean \"${c}\"?)"))
                    .unwrap_or_default();
                return Err(Self::err(
                    src,
                    node,
                    format!(
                        "undefined parameter \"${name}\"{hint}; define it with \
                         <default name=\"{name}\" value=\"…\"/> or pass -D {name}=…"
                    ),
                ));
            }
            rest = &after[end..];
        }
        out.push_str(rest);
        Ok(out)
    }

    fn attr(&self, src: &Src, node: Node<'_, '_>, name: &str) -> Result<Option<String>> {
        node.attribute(name)
            .map(|v| self.substitute(src, node, v))
            .transpose()
    }

    fn req_attr(&self, src: &Src, node: Node<'_, '_>, name: &str) -> Result<String> {
        self.attr(src, node, name)?.ok_or_else(|| {
            Self::err(
                src,
                node,
                format!(
                    "missing attribute \"{name}\" on <{}>",
                    node.tag_name().name()
                ),
            )
        })
    }

    /// Unknown attributes are errors, not silently ignored.
    fn check_attrs(src: &Src, node: Node<'_, '_>, allowed: &[&str]) -> Result<()> {
        for a in node.attributes() {
            if !allowed.contains(&a.name()) {
                let hint = closest(a.name(), allowed.iter().copied())
                    .map(|c| format!(" (did you mean \"{c}\"?)"))
                    .unwrap_or_default();
                return Err(Self::err(
                    src,
                    node,
                    format!(
                        "unknown attribute \"{}\"{hint} on <{}>; expected one of: {}",
                        a.name(),
                        node.tag_name().name(),
                        allowed.join(", ")
                    ),
                ));
            }
        }
        Ok(())
    }

    fn no_children(src: &Src, node: Node<'_, '_>) -> Result<()> {
        match node.children().find(Node::is_element) {
            Some(c) => Err(Self::err(
                src,
                c,
                format!("<{}> cannot contain elements", node.tag_name().name()),
            )),
            None => Ok(()),
        }
    }

    fn unknown_tag(src: &Src, node: Node<'_, '_>) -> Error {
        let tag = node.tag_name().name();
        let hint = closest(tag, all_tags())
            .map(|c| format!(" (did you mean <{c}>?)"))
            .unwrap_or_default();
        Self::err(
            src,
            node,
            format!("unknown or unsupported element <{tag}>{hint}"),
        )
    }

    /// A `<scene>` root: check the version, then read its children in document order.
    fn scene(&mut self, src: &Src, root: Node<'_, '_>) -> Result<()> {
        if root.tag_name().name() != "scene" {
            return Err(Self::err(
                src,
                root,
                "the root element must be <scene version=\"3.0.0\">",
            ));
        }
        Self::check_attrs(src, root, &["version"])?;
        if let Some(v) = self.attr(src, root, "version")? {
            let major = v
                .split('.')
                .next()
                .and_then(|m| m.trim().parse::<u32>().ok());
            if !matches!(major, Some(2 | 3)) {
                return Err(Self::err(
                    src,
                    root,
                    format!("unsupported scene version \"{v}\"; expected 2.x or 3.x"),
                ));
            }
        }
        for child in root.children().filter(Node::is_element) {
            let tag = child.tag_name().name();
            match tag {
                "path" => {
                    Self::check_attrs(src, child, &["value"])?;
                    let v = self.req_attr(src, child, "value")?;
                    self.search.insert(0, src.dir.join(v));
                }
                "default" => self.default(src, child)?,
                "include" => self.include(src, child)?,
                _ if TOP_LEVEL.contains(&tag) => self.top_level_plugin(src, child, tag)?,
                _ if category(tag).is_some() => {
                    return Err(Self::err(
                        src,
                        child,
                        format!("<{tag}> cannot appear directly in <scene>; nest it in its owner"),
                    ));
                }
                _ if PROPERTIES.contains(&tag) || tag == "ref" => {
                    return Err(Self::err(
                        src,
                        child,
                        format!(
                            "<{tag}> cannot appear directly in <scene>; it belongs in a plugin"
                        ),
                    ));
                }
                _ => return Err(Self::unknown_tag(src, child)),
            }
        }
        Ok(())
    }

    fn top_level_plugin(&mut self, src: &Src, node: Node<'_, '_>, tag: &str) -> Result<()> {
        let (tag, _) = category(tag).expect("top-level tags are plugin tags");
        let value = self.plugin(src, node, tag)?;
        let key = match self.attr(src, node, "id")? {
            Some(id) => {
                if self.objects.contains_key(&id) {
                    return Err(Self::err(src, node, format!("id \"{id}\" is used twice")));
                }
                id
            }
            None => self.fresh_key(tag),
        };
        self.kinds.insert(key.clone(), tag);
        self.objects.insert(key, value);
        Ok(())
    }

    /// `sensor` and `integrator` keep their tag as key; other unnamed objects get `tag_N`.
    fn fresh_key(&mut self, tag: &str) -> String {
        if matches!(tag, "sensor" | "integrator") && !self.objects.contains_key(tag) {
            return tag.into();
        }
        loop {
            let key = format!("{tag}_{}", self.counter);
            self.counter += 1;
            if !self.objects.contains_key(&key) {
                return key;
            }
        }
    }

    /// `<default>` only defines a name that is still undefined (so `-D` wins).
    fn default(&mut self, src: &Src, node: Node<'_, '_>) -> Result<()> {
        Self::check_attrs(src, node, &["name", "value"])?;
        Self::no_children(src, node)?;
        let name = self.req_attr(src, node, "name")?;
        let value = self.req_attr(src, node, "value")?;
        self.vars.entry(name).or_insert(value);
        Ok(())
    }

    /// `<include>`: the including file's directory is searched first for the included file and
    /// while reading it; the search path is restored afterwards (Mitsuba's resolver copy).
    fn include(&mut self, src: &Src, node: Node<'_, '_>) -> Result<()> {
        Self::check_attrs(src, node, &["filename"])?;
        Self::no_children(src, node)?;
        let name = self.req_attr(src, node, "filename")?;
        let saved = self.search.clone();
        self.search.insert(0, src.dir.clone());
        let result = self.include_inner(src, node, &name);
        self.search = saved;
        result
    }

    fn include_inner(&mut self, src: &Src, node: Node<'_, '_>, name: &str) -> Result<()> {
        let path = self.resolve(src, node, name)?;
        if self.open_files.contains(&path) {
            return Err(Self::err(
                src,
                node,
                format!("{} includes itself", path.display()),
            ));
        }
        let text = std::fs::read_to_string(&path).map_err(|e| {
            Self::err(
                src,
                node,
                format!("cannot read included file {}: {e}", path.display()),
            )
        })?;
        let dir = path
            .parent()
            .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
        let sub = Src {
            file: Some(path.clone()),
            dir,
        };
        let doc = parse_document(&text, &sub)?;
        self.open_files.push(path);
        let result = self.scene(&sub, doc.root_element());
        self.open_files.pop();
        result
    }

    /// Mitsuba's `FileResolver::resolve`: the first search directory holding the file wins.
    fn resolve(&self, src: &Src, node: Node<'_, '_>, name: &str) -> Result<PathBuf> {
        let p = Path::new(name);
        let candidates: Vec<PathBuf> = if p.is_absolute() {
            vec![p.to_path_buf()]
        } else {
            self.search.iter().map(|d| d.join(p)).collect()
        };
        for c in &candidates {
            if c.is_file() {
                return Ok(std::fs::canonicalize(c).unwrap_or_else(|_| c.clone()));
            }
        }
        let searched = if p.is_absolute() {
            "(absolute path)".to_string()
        } else {
            self.search
                .iter()
                .map(|d| d.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        };
        Err(Self::err(
            src,
            node,
            format!("file \"{name}\" not found; searched: {searched}"),
        ))
    }

    /// A plugin element → a JSON object of our schema, validated against [`PluginDesc`].
    fn plugin(&mut self, src: &Src, node: Node<'_, '_>, tag: &'static str) -> Result<Value> {
        Self::check_attrs(src, node, &["type", "id", "name"])?;
        let ty = self.req_attr(src, node, "type")?;
        let (_, types) = category(tag).expect("plugin tags have a category");
        if !types.contains(&ty.as_str()) {
            if ty == VOLUME_LIGHT {
                return Err(Self::err(src, node, volume_light_placement_message()));
            }
            let hint = closest(&ty, types.iter().copied())
                .map(|c| format!(" (did you mean \"{c}\"?)"))
                .unwrap_or_default();
            return Err(Self::err(
                src,
                node,
                format!(
                    "unknown or unsupported {tag} type \"{ty}\"{hint}; supported: {}",
                    types.join(", ")
                ),
            ));
        }
        let mut obj = Map::new();
        obj.insert("type".into(), Value::String(ty.clone()));
        let mut lines: HashMap<String, Node<'_, '_>> = HashMap::new();
        let mut volume_light: Option<(Value, Node<'_, '_>)> = None;
        for child in node.children().filter(Node::is_element) {
            let ctag = child.tag_name().name();
            let (key, value) = if ctag == "default" {
                self.default(src, child)?;
                continue;
            } else if tag == "shape"
                && ctag == "emitter"
                && self.attr(src, child, "type")?.as_deref() == Some(VOLUME_LIGHT)
            {
                if volume_light.is_some() {
                    return Err(Self::err(src, child, "a shape has at most one volumelight"));
                }
                volume_light = Some((self.volume_light(src, child)?, child));
                continue;
            } else if PROPERTIES.contains(&ctag) {
                self.property(src, child, ctag)?
            } else if ctag == "ref" {
                self.reference(src, child, tag)?
            } else if let Some((ctag, _)) = category(ctag) {
                let key = match self.attr(src, child, "name")? {
                    Some(n) => n,
                    None => default_key(ctag, tag).map_err(|m| Self::err(src, child, m))?,
                };
                (key, self.plugin(src, child, ctag)?)
            } else if matches!(ctag, "path" | "include" | "scene") {
                return Err(Self::err(
                    src,
                    child,
                    format!("<{ctag}> may only appear directly in <scene>"),
                ));
            } else {
                return Err(Self::unknown_tag(src, child));
            };
            if let Some(first) = lines.get(&key) {
                let line = first.document().text_pos_at(first.range().start).row;
                return Err(Self::err(
                    src,
                    child,
                    format!("\"{key}\" is set twice in this {tag} (first on line {line})"),
                ));
            }
            lines.insert(key.clone(), child);
            obj.insert(key, value);
        }
        if let Some((radiance, at)) = volume_light {
            self.attach_volume_light(src, at, &mut obj, radiance)?;
        }
        if FILE_TYPES.contains(&ty.as_str())
            && let Some(Value::String(name)) = obj.get("filename")
        {
            {
                let at = lines["filename"];
                let path = self.resolve(src, at, name)?;
                obj.insert(
                    "filename".into(),
                    Value::String(path.to_string_lossy().into_owned()),
                );
            }
        }
        let value = Value::Object(obj);
        Self::validate(src, node, tag, &ty, &value, &lines)?;
        Ok(value)
    }

    /// A `volumelight` (mitsuba3 PR #678): its `radiance` (rgb, spectrum, float or a volume).
    /// It has no placement of its own: it inherits its shape's, and grids keep their own.
    fn volume_light(&mut self, src: &Src, node: Node<'_, '_>) -> Result<Value> {
        Self::check_attrs(src, node, &["type", "id", "name"])?;
        let mut radiance = None;
        for child in node.children().filter(Node::is_element) {
            let ctag = child.tag_name().name();
            let (key, value) = if ctag == "volume" {
                let key = self.req_attr(src, child, "name")?;
                (key, self.plugin(src, child, "volume")?)
            } else if matches!(ctag, "rgb" | "spectrum" | "float") {
                self.property(src, child, ctag)?
            } else if ctag == "transform" {
                return Err(Self::err(
                    src,
                    child,
                    "a volumelight takes no to_world: it inherits its shape's placement",
                ));
            } else {
                return Err(Self::unknown_tag(src, child));
            };
            if key != "radiance" {
                return Err(Self::err(
                    src,
                    child,
                    format!(
                        "emitter \"volumelight\": unknown parameter \"{key}\"; expected \"radiance\""
                    ),
                ));
            }
            if radiance.replace(value).is_some() {
                return Err(Self::err(
                    src,
                    child,
                    "\"radiance\" is set twice in this volumelight",
                ));
            }
        }
        radiance.ok_or_else(|| Self::err(src, node, "emitter \"volumelight\" needs a \"radiance\""))
    }

    /// Make the interior medium of `shape` (inline, or a top-level one it refers to) emit
    /// `radiance` with the source-term emission model of PR #678 (Le added without σa).
    fn attach_volume_light(
        &mut self,
        src: &Src,
        at: Node<'_, '_>,
        shape: &mut Map<String, Value>,
        radiance: Value,
    ) -> Result<()> {
        let medium = match shape.get_mut("interior") {
            Some(Value::Object(m)) if m.get("type").and_then(Value::as_str) == Some("ref") => {
                let id = m
                    .get("id")
                    .and_then(Value::as_str)
                    .unwrap_or_default()
                    .to_owned();
                match self.objects.get_mut(&id) {
                    Some(Value::Object(top)) => top,
                    _ => {
                        return Err(Self::err(
                            src,
                            at,
                            format!(
                                "the volumelight's interior medium \"{id}\" must be defined before \
                                 the shape"
                            ),
                        ));
                    }
                }
            }
            Some(Value::Object(inline)) => inline,
            _ => return Err(Self::err(src, at, volume_light_placement_message())),
        };
        if medium.contains_key("radiance") {
            return Err(Self::err(
                src,
                at,
                "the shape's interior medium already emits (one volumelight per medium)",
            ));
        }
        // Mitsuba's `gridvolume` upsamples RGB data without regard to its role, so a radiance
        // grid is a plain unbounded spectrum; an rgb radiance is an emitter colour (× D65).
        // Measured on the PR 17 references: D65 on the grid shifts the image mean by (0.85,
        // 1.06, 1.10) in RGB, the ratio of equal-energy to D65 white.
        let mut radiance = radiance;
        if let Value::Object(v) = &mut radiance
            && v.get("type").and_then(Value::as_str) == Some("gridvolume")
        {
            v.insert("upsampling".into(), Value::String("unbounded".into()));
        }
        medium.insert("radiance".into(), radiance);
        medium.insert("emission_model".into(), Value::String("source".into()));
        Ok(())
    }

    /// Deserialise one element's object; report serde's complaint at the offending child's
    /// line when it can be found.
    fn validate(
        src: &Src,
        node: Node<'_, '_>,
        tag: &str,
        ty: &str,
        value: &Value,
        lines: &HashMap<String, Node<'_, '_>>,
    ) -> Result<()> {
        let Err(e) = serde_path_to_error::deserialize::<_, PluginDesc>(value) else {
            return Ok(());
        };
        let raw = e.inner().to_string();
        let message = improve_serde_message(&raw);
        if let Some(rest) = raw.strip_prefix("unknown field `") {
            let key = rest.split('`').next().unwrap_or_default();
            let at = lines.get(key).copied().unwrap_or(node);
            return Err(Self::err(src, at, format!("{tag} \"{ty}\": {message}")));
        }
        // Find the property whose removal cures the error: that is the one with a bad value.
        if let Value::Object(map) = value {
            for key in map.keys().filter(|k| *k != "type") {
                let mut without = map.clone();
                without.remove(key);
                let cured = match serde_json::from_value::<PluginDesc>(Value::Object(without)) {
                    Ok(_) => true,
                    Err(e2) => e2.to_string() == format!("missing field `{key}`"),
                };
                if cured {
                    let at = lines.get(key).copied().unwrap_or(node);
                    return Err(Self::err(
                        src,
                        at,
                        format!("{tag} \"{ty}\": invalid value for \"{key}\": {message}"),
                    ));
                }
            }
        }
        Err(Self::err(src, node, format!("{tag} \"{ty}\": {message}")))
    }

    /// A typed property → (name, JSON value).
    fn property(&self, src: &Src, node: Node<'_, '_>, tag: &str) -> Result<(String, Value)> {
        let e = |m: String| Self::err(src, node, m);
        if tag == "transform" {
            Self::check_attrs(src, node, &["name"])?;
            let name = self.req_attr(src, node, "name")?;
            return Ok((name, self.transform(src, node)?));
        }
        Self::no_children(src, node)?;
        if matches!(tag, "point" | "vector") {
            Self::check_attrs(src, node, &["name", "value", "x", "y", "z"])?;
            let name = self.req_attr(src, node, "name")?;
            return Ok((name, self.xyz(src, node, 0.0)?));
        }
        Self::check_attrs(src, node, &["name", "value"])?;
        let name = self.req_attr(src, node, "name")?;
        let text = self.req_attr(src, node, "value")?;
        let value = match tag {
            "float" => values::parse_float(&text).map(values::num),
            "integer" => values::parse_integer(&text),
            "boolean" => values::parse_boolean(&text),
            "string" => Ok(Value::String(text)),
            "rgb" => values::parse_rgb(&text),
            "spectrum" => values::parse_spectrum(&text),
            _ => unreachable!("all property tags are handled"),
        }
        .map_err(|m| e(format!("<{tag} name=\"{name}\">: {m}")))?;
        Ok((name, value))
    }

    /// `value="x, y, z"` or `x`/`y`/`z` attributes (each defaulting to `default`).
    fn xyz(&self, src: &Src, node: Node<'_, '_>, default: f64) -> Result<Value> {
        let e = |m: String| Self::err(src, node, m);
        if let Some(v) = self.attr(src, node, "value")? {
            if ["x", "y", "z"].iter().any(|a| node.attribute(*a).is_some()) {
                return Err(e("give either value=\"…\" or x/y/z, not both".into()));
            }
            return values::parse_vec3(&v).map_err(e);
        }
        let mut out = [default; 3];
        for (i, a) in ["x", "y", "z"].iter().enumerate() {
            if let Some(t) = self.attr(src, node, a)? {
                out[i] = values::parse_float(&t).map_err(|m| e(format!("attribute {a}: {m}")))?;
            }
        }
        Ok(json!(out.map(values::num)))
    }

    /// Transform steps in document order → our `TransformOp` list (first listed applies first).
    fn transform(&self, src: &Src, node: Node<'_, '_>) -> Result<Value> {
        let mut ops = Vec::new();
        for op in node.children().filter(Node::is_element) {
            Self::no_children(src, op)?;
            let e = |m: String| Self::err(src, op, m);
            let v3 = |a: &str| -> Result<Option<Value>> {
                self.attr(src, op, a)?
                    .map(|t| values::parse_vec3(&t).map_err(|m| e(format!("attribute {a}: {m}"))))
                    .transpose()
            };
            let step = match op.tag_name().name() {
                "translate" => {
                    Self::check_attrs(src, op, &["value", "x", "y", "z"])?;
                    json!({"translate": self.xyz(src, op, 0.0)?})
                }
                "scale" => {
                    Self::check_attrs(src, op, &["value", "x", "y", "z"])?;
                    let uniform = match self.attr(src, op, "value")? {
                        Some(t) => {
                            let n = values::parse_numbers(&t).map_err(e)?;
                            if n.len() == 1 {
                                Some(values::num(n[0]))
                            } else {
                                None
                            }
                        }
                        None => None,
                    };
                    match uniform {
                        Some(s) => json!({"scale": s}),
                        None => json!({"scale": self.xyz(src, op, 1.0)?}),
                    }
                }
                "rotate" => {
                    Self::check_attrs(src, op, &["x", "y", "z", "angle", "axis"])?;
                    let axis = match v3("axis")? {
                        Some(a) => a,
                        None => self.xyz(src, op, 0.0)?,
                    };
                    if axis
                        .as_array()
                        .is_some_and(|a| a.iter().all(|c| c.as_f64() == Some(0.0)))
                    {
                        return Err(e("rotation axis is zero; give x, y, z or axis".into()));
                    }
                    let angle = values::parse_float(&self.req_attr(src, op, "angle")?)
                        .map_err(|m| e(format!("attribute angle: {m}")))?;
                    json!({"rotate": {"axis": axis, "angle": values::num(angle)}})
                }
                "lookat" => {
                    Self::check_attrs(src, op, &["origin", "target", "up"])?;
                    let origin = v3("origin")?
                        .ok_or_else(|| e("<lookat> needs an origin attribute".into()))?;
                    let target = v3("target")?
                        .ok_or_else(|| e("<lookat> needs a target attribute".into()))?;
                    let mut m = Map::new();
                    m.insert("origin".into(), origin);
                    m.insert("target".into(), target);
                    if let Some(up) = v3("up")? {
                        m.insert("up".into(), up);
                    }
                    json!({"lookat": m})
                }
                "matrix" => {
                    Self::check_attrs(src, op, &["value"])?;
                    let n = values::parse_numbers(&self.req_attr(src, op, "value")?).map_err(e)?;
                    if n.len() != 16 {
                        return Err(e(format!(
                            "<matrix> needs 16 numbers (row-major 4×4), found {}",
                            n.len()
                        )));
                    }
                    json!({"matrix": n.into_iter().map(values::num).collect::<Vec<_>>()})
                }
                other => {
                    let ops = ["translate", "scale", "rotate", "lookat", "matrix"];
                    let hint = closest(other, ops)
                        .map(|c| format!(" (did you mean <{c}>?)"))
                        .unwrap_or_default();
                    return Err(e(format!(
                        "unknown or unsupported transform step <{other}>{hint}; expected one of: \
                         {}",
                        ops.join(", ")
                    )));
                }
            };
            ops.push(step);
        }
        Ok(Value::Array(ops))
    }

    /// `<ref id=… [name=…]/>` → a `ref` object; unknown ids are checked at the end.
    fn reference(
        &mut self,
        src: &Src,
        node: Node<'_, '_>,
        parent: &str,
    ) -> Result<(String, Value)> {
        Self::check_attrs(src, node, &["id", "name"])?;
        Self::no_children(src, node)?;
        let id = self.req_attr(src, node, "id")?;
        let name = self.attr(src, node, "name")?;
        let key = match (name, self.kinds.get(&id)) {
            (Some(n), _) => n,
            (None, Some(kind)) => default_key(kind, parent).map_err(|m| Self::err(src, node, m))?,
            (None, None) => {
                return Err(Self::err(
                    src,
                    node,
                    format!(
                        "<ref id=\"{id}\"> refers to an id not defined so far; define it first or \
                         give name=\"…\""
                    ),
                ));
            }
        };
        let expected = match key.as_str() {
            "interior" | "exterior" | "medium" => Some("medium"),
            "bsdf" => Some("bsdf"),
            _ => None,
        };
        self.pending_refs.push(PendingRef {
            id: id.clone(),
            expected,
            location: Self::location(src, node),
        });
        Ok((key, json!({"type": "ref", "id": id})))
    }

    fn check_pending_refs(&self) -> Result<()> {
        for r in &self.pending_refs {
            let message = match self.kinds.get(&r.id) {
                None => {
                    let hint = closest(&r.id, self.kinds.keys().map(String::as_str))
                        .map(|c| format!(" (did you mean \"{c}\"?)"))
                        .unwrap_or_default();
                    format!("no top-level element has id \"{}\"{hint}", r.id)
                }
                Some(kind) => match r.expected {
                    Some(exp) if exp != *kind => {
                        format!("\"{}\" is a <{kind}>, but a <{exp}> is needed here", r.id)
                    }
                    _ => continue,
                },
            };
            return Err(Error::Scene {
                location: r.location.clone(),
                message,
            });
        }
        Ok(())
    }
}
