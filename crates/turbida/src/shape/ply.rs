//! PLY reader: ascii, binary little and big endian; any scalar types.
//!
//! Reads `vertex` (x y z, optional nx ny nz, optional u v | s t | texture_u texture_v |
//! texture_s texture_t) and `face` (`vertex_indices` or `vertex_index` list, fan-
//! triangulated); every other element and property is skipped. Texture coordinates are used
//! as stored (Mitsuba 3.9.1's `ply` does not flip v, unlike its `obj`).

use super::mesh::MeshData;
use crate::math::{Vec2, Vec3};
use std::path::Path;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Ty {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Ty {
    fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "char" | "int8" => Self::I8,
            "uchar" | "uint8" => Self::U8,
            "short" | "int16" => Self::I16,
            "ushort" | "uint16" => Self::U16,
            "int" | "int32" => Self::I32,
            "uint" | "uint32" => Self::U32,
            "float" | "float32" => Self::F32,
            "double" | "float64" => Self::F64,
            _ => return None,
        })
    }
    fn size(self) -> usize {
        match self {
            Self::I8 | Self::U8 => 1,
            Self::I16 | Self::U16 => 2,
            Self::I32 | Self::U32 | Self::F32 => 4,
            Self::F64 => 8,
        }
    }
}

enum Prop {
    Scalar(String, Ty),
    List(String, Ty, Ty),
}

struct Element {
    name: String,
    count: usize,
    props: Vec<Prop>,
}

#[derive(Clone, Copy, PartialEq)]
enum Format {
    Ascii,
    Little,
    Big,
}

/// The body as a stream of numbers.
struct Body<'a> {
    data: &'a [u8],
    pos: usize,
    format: Format,
    /// Current line (ascii only), for error messages.
    line: usize,
}

impl Body<'_> {
    fn next(&mut self, ty: Ty) -> Result<f64, String> {
        if self.format == Format::Ascii {
            // Skip whitespace, counting lines.
            while self.pos < self.data.len() && self.data[self.pos].is_ascii_whitespace() {
                if self.data[self.pos] == b'\n' {
                    self.line += 1;
                }
                self.pos += 1;
            }
            let start = self.pos;
            while self.pos < self.data.len() && !self.data[self.pos].is_ascii_whitespace() {
                self.pos += 1;
            }
            if start == self.pos {
                return Err("unexpected end of file".into());
            }
            let tok = std::str::from_utf8(&self.data[start..self.pos]).unwrap_or("?");
            return tok
                .parse::<f64>()
                .map_err(|_| format!("'{tok}' is not a number"));
        }
        let n = ty.size();
        let Some(bytes) = self.data.get(self.pos..self.pos + n) else {
            return Err("unexpected end of file".into());
        };
        self.pos += n;
        let mut b = [0u8; 8];
        b[..n].copy_from_slice(bytes);
        if self.format == Format::Big {
            b[..n].reverse();
        }
        Ok(match ty {
            Ty::I8 => f64::from(b[0] as i8),
            Ty::U8 => f64::from(b[0]),
            Ty::I16 => f64::from(i16::from_le_bytes([b[0], b[1]])),
            Ty::U16 => f64::from(u16::from_le_bytes([b[0], b[1]])),
            Ty::I32 => f64::from(i32::from_le_bytes([b[0], b[1], b[2], b[3]])),
            Ty::U32 => f64::from(u32::from_le_bytes([b[0], b[1], b[2], b[3]])),
            Ty::F32 => f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]])),
            Ty::F64 => f64::from_le_bytes(b),
        })
    }
}

fn parse_header(text: &str, file: &str) -> Result<(Format, Vec<Element>), String> {
    let mut lines = text.lines().enumerate();
    if lines.next().map(|(_, l)| l.trim()) != Some("ply") {
        return Err(format!("{file}: not a PLY file (first line must be 'ply')"));
    }
    let mut format = None;
    let mut elements: Vec<Element> = Vec::new();
    for (i, line) in lines {
        let at = format!("{file}:{}", i + 1);
        let toks: Vec<&str> = line.split_whitespace().collect();
        match toks.as_slice() {
            ["format", f, _] => {
                format = Some(match *f {
                    "ascii" => Format::Ascii,
                    "binary_little_endian" => Format::Little,
                    "binary_big_endian" => Format::Big,
                    _ => return Err(format!("{at}: unknown PLY format '{f}'")),
                });
            }
            ["element", name, count] => elements.push(Element {
                name: (*name).to_string(),
                count: count
                    .parse()
                    .map_err(|_| format!("{at}: bad element count '{count}'"))?,
                props: Vec::new(),
            }),
            ["property", "list", ct, it, name] => {
                let (Some(ct), Some(it)) = (Ty::parse(ct), Ty::parse(it)) else {
                    return Err(format!("{at}: unknown property type in '{line}'"));
                };
                let e = elements
                    .last_mut()
                    .ok_or_else(|| format!("{at}: property before any element"))?;
                e.props.push(Prop::List((*name).to_string(), ct, it));
            }
            ["property", ty, name] => {
                let ty =
                    Ty::parse(ty).ok_or_else(|| format!("{at}: unknown property type '{ty}'"))?;
                let e = elements
                    .last_mut()
                    .ok_or_else(|| format!("{at}: property before any element"))?;
                e.props.push(Prop::Scalar((*name).to_string(), ty));
            }
            ["end_header"] => {
                let format =
                    format.ok_or_else(|| format!("{file}: PLY header has no 'format' line"))?;
                return Ok((format, elements));
            }
            ["comment", ..] | ["obj_info", ..] | [] => {}
            _ => return Err(format!("{at}: malformed PLY header line '{line}'")),
        }
    }
    Err(format!("{file}: PLY header has no 'end_header'"))
}

pub(super) fn read_ply(path: &Path) -> Result<MeshData, String> {
    let file = path.display().to_string();
    let data = std::fs::read(path).map_err(|e| format!("{file}: cannot read PLY file: {e}"))?;
    let marker = b"end_header";
    let hdr_end = data
        .windows(marker.len())
        .position(|w| w == marker)
        .ok_or_else(|| format!("{file}: PLY header has no 'end_header'"))?;
    let mut body_start = hdr_end + marker.len();
    // The header ends with "end_header\n" (or "\r\n").
    if data.get(body_start) == Some(&b'\r') {
        body_start += 1;
    }
    if data.get(body_start) == Some(&b'\n') {
        body_start += 1;
    }
    let header = String::from_utf8_lossy(&data[..body_start]);
    let (format, elements) = parse_header(&header, &file)?;
    let mut body = Body {
        data: &data[body_start..],
        pos: 0,
        format,
        line: header.lines().count() + 1,
    };

    let mut positions = Vec::new();
    let (mut normals, mut uvs) = (Vec::new(), Vec::new());
    let (mut has_n, mut has_uv) = (false, false);
    let mut indices = Vec::new();
    for e in &elements {
        let names: Vec<&str> = e
            .props
            .iter()
            .map(|p| match p {
                Prop::Scalar(n, _) | Prop::List(n, _, _) => n.as_str(),
            })
            .collect();
        let find = |n: &str| names.iter().position(|&x| x == n);
        let find_pair =
            |pairs: &[(&str, &str)]| pairs.iter().find_map(|(a, b)| Some((find(a)?, find(b)?)));
        let is_vertex = e.name == "vertex";
        let (xyz, nxyz, uv) = if is_vertex {
            let xyz = match (find("x"), find("y"), find("z")) {
                (Some(x), Some(y), Some(z)) => [x, y, z],
                _ => return Err(format!("{file}: element 'vertex' lacks x, y, z properties")),
            };
            let n = match (find("nx"), find("ny"), find("nz")) {
                (Some(x), Some(y), Some(z)) => Some([x, y, z]),
                _ => None,
            };
            let uv = find_pair(&[
                ("u", "v"),
                ("s", "t"),
                ("texture_u", "texture_v"),
                ("texture_s", "texture_t"),
            ]);
            has_n = n.is_some();
            has_uv = uv.is_some();
            (xyz, n, uv)
        } else {
            ([0; 3], None, None)
        };
        let face_list = if e.name == "face" {
            Some(
                find("vertex_indices")
                    .or_else(|| find("vertex_index"))
                    .ok_or_else(|| format!("{file}: element 'face' lacks a vertex_indices list"))?,
            )
        } else {
            None
        };
        let mut vals = vec![0.0f64; e.props.len()];
        let mut list: Vec<u32> = Vec::new();
        for k in 0..e.count {
            let err = |b: &Body, m: String| {
                let line = if format == Format::Ascii {
                    format!(", line {}", b.line)
                } else {
                    String::new()
                };
                format!("{file}: element '{}' #{k}{line}: {m}", e.name)
            };
            for (j, p) in e.props.iter().enumerate() {
                match p {
                    Prop::Scalar(_, ty) => vals[j] = body.next(*ty).map_err(|m| err(&body, m))?,
                    Prop::List(_, ct, it) => {
                        let n = body.next(*ct).map_err(|m| err(&body, m))?;
                        if !(n >= 0.0 && n.fract() == 0.0) {
                            return Err(err(&body, format!("bad list length {n}")));
                        }
                        let keep = face_list == Some(j);
                        if keep {
                            list.clear();
                        }
                        for _ in 0..n as usize {
                            let x = body.next(*it).map_err(|m| err(&body, m))?;
                            if keep {
                                if !(x >= 0.0 && x.fract() == 0.0 && x < f64::from(u32::MAX)) {
                                    return Err(err(&body, format!("bad vertex index {x}")));
                                }
                                list.push(x as u32);
                            }
                        }
                    }
                }
            }
            if is_vertex {
                let f = |i: [usize; 3]| {
                    Vec3::new(vals[i[0]] as f32, vals[i[1]] as f32, vals[i[2]] as f32)
                };
                positions.push(f(xyz));
                if let Some(n) = nxyz {
                    normals.push(f(n));
                }
                if let Some((u, v)) = uv {
                    uvs.push(Vec2::new(vals[u] as f32, vals[v] as f32));
                }
            } else if face_list.is_some() {
                if list.len() < 3 {
                    return Err(err(
                        &body,
                        format!("face has {} vertices, need 3", list.len()),
                    ));
                }
                for t in 1..list.len() - 1 {
                    indices.push([list[0], list[t], list[t + 1]]);
                }
            }
        }
    }
    if let Some((f, t)) = indices
        .iter()
        .enumerate()
        .find(|(_, t)| t.iter().any(|&i| i as usize >= positions.len()))
    {
        return Err(format!(
            "{file}: element 'face' (triangle #{f}): vertex index in {t:?} out of range (have {} vertices)",
            positions.len()
        ));
    }
    Ok(MeshData {
        positions,
        normals: has_n.then_some(normals),
        uvs: has_uv.then_some(uvs),
        indices,
    })
}
