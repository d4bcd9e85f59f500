//! Wavefront OBJ reader (`v`, `vt`, `vn`, `f`; other statements are ignored).
//!
//! Semantics follow Mitsuba 3's `obj` plugin: one render vertex per distinct `v/vt/vn`
//! triple, polygons fan-triangulated, and texture coordinates flipped to uv = (u, 1 − v)
//! (checked against Mitsuba 3.9.1).

use super::mesh::MeshData;
use crate::math::{Vec2, Vec3};
use std::collections::HashMap;
use std::path::Path;

/// Parse up to `N` floats after the keyword; at least `min` must be present.
fn floats<const N: usize>(
    toks: &[&str],
    min: usize,
    at: &dyn Fn() -> String,
) -> Result<[f32; N], String> {
    if toks.len() < min {
        return Err(format!(
            "{}: expected {min} numbers, found {}",
            at(),
            toks.len()
        ));
    }
    let mut out = [0.0; N];
    for (o, t) in out.iter_mut().zip(toks) {
        *o = t
            .parse()
            .map_err(|_| format!("{}: '{t}' is not a number", at()))?;
    }
    Ok(out)
}

/// Resolve a 1-based (or negative, relative) OBJ index against `count` elements.
fn resolve(s: &str, count: usize, what: &str, at: &dyn Fn() -> String) -> Result<u32, String> {
    let i: i64 = s
        .parse()
        .map_err(|_| format!("{}: malformed face: bad {what} index '{s}'", at()))?;
    let r = if i > 0 { i - 1 } else { count as i64 + i };
    if i == 0 || r < 0 || r >= count as i64 {
        return Err(format!(
            "{}: {what} index {i} out of range (have {count})",
            at()
        ));
    }
    Ok(r as u32)
}

pub(super) fn read_obj(path: &Path) -> Result<MeshData, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("{}: cannot read OBJ file: {e}", path.display()))?;
    let (mut v, mut vt, mut vn) = (Vec::new(), Vec::new(), Vec::new());
    // Distinct (v, vt, vn) triples → render vertex index.
    let mut keys: HashMap<(u32, u32, u32), u32> = HashMap::new();
    let mut verts: Vec<(u32, u32, u32)> = Vec::new();
    let mut indices = Vec::new();
    const NONE: u32 = u32::MAX;
    for (lineno, line) in text.lines().enumerate() {
        let at = || format!("{}:{}", path.display(), lineno + 1);
        let line = line.split('#').next().unwrap_or("");
        let toks: Vec<&str> = line.split_whitespace().collect();
        let Some((&kw, rest)) = toks.split_first() else {
            continue;
        };
        match kw {
            "v" => v.push(Vec3::from(floats::<3>(rest, 3, &at)?)),
            "vt" => vt.push(Vec2::from(floats::<2>(rest, 1, &at)?)),
            "vn" => vn.push(Vec3::from(floats::<3>(rest, 3, &at)?)),
            "f" => {
                if rest.len() < 3 {
                    return Err(format!(
                        "{}: malformed face: needs at least 3 vertices, found {}",
                        at(),
                        rest.len()
                    ));
                }
                let mut face = Vec::with_capacity(rest.len());
                for t in rest {
                    let mut parts = t.split('/');
                    let pv = parts.next().unwrap_or("");
                    let pt = parts.next().unwrap_or("");
                    let pn = parts.next().unwrap_or("");
                    if parts.next().is_some() {
                        return Err(format!("{}: malformed face vertex '{t}'", at()));
                    }
                    let key = (
                        resolve(pv, v.len(), "vertex", &at)?,
                        if pt.is_empty() {
                            NONE
                        } else {
                            resolve(pt, vt.len(), "texcoord", &at)?
                        },
                        if pn.is_empty() {
                            NONE
                        } else {
                            resolve(pn, vn.len(), "normal", &at)?
                        },
                    );
                    let next = verts.len() as u32;
                    let id = *keys.entry(key).or_insert(next);
                    if id == next {
                        verts.push(key);
                    }
                    face.push(id);
                }
                for k in 1..face.len() - 1 {
                    indices.push([face[0], face[k], face[k + 1]]);
                }
            }
            _ => {}
        }
    }
    if indices.is_empty() {
        return Err(format!("{}: OBJ file has no faces", path.display()));
    }
    let positions = verts.iter().map(|k| v[k.0 as usize]).collect();
    let uvs = verts.iter().any(|k| k.1 != NONE).then(|| {
        verts
            .iter()
            .map(|k| {
                if k.1 == NONE {
                    Vec2::ZERO
                } else {
                    let t: Vec2 = vt[k.1 as usize];
                    Vec2::new(t.x, 1.0 - t.y)
                }
            })
            .collect()
    });
    let normals = verts.iter().any(|k| k.2 != NONE).then(|| {
        verts
            .iter()
            .map(|k| {
                if k.2 == NONE {
                    Vec3::ZERO
                } else {
                    vn[k.2 as usize]
                }
            })
            .collect()
    });
    Ok(MeshData {
        positions,
        normals,
        uvs,
        indices,
    })
}
