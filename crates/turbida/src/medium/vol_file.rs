//! Readers for Mitsuba `.vol` grids and raw little-endian float32 grids.
//!
//! `.vol` layout (Mitsuba 3 `src/volumes/grid.cpp`; shared/peer/mitsuba-media/README.md §3):
//! bytes 0–2 `"VOL"`, byte 3 version 3, then little-endian int32 encoding (1 = float32),
//! int32 xres, yres, zres, int32 channels (1, 3 or 6), 6 float32 bbox (xmin, ymin, zmin,
//! xmax, ymax, zmax), and from byte 48 the data `data[((z·yres + y)·xres + x)·channels + c]`.

use crate::math::{Bounds3, Vec3};
use std::path::Path;

/// Size of the `.vol` header in bytes.
const HEADER_BYTES: usize = 48;

/// A grid as read from a file: resolution, channel count, bounding box and interleaved data.
#[derive(Clone, Debug, PartialEq)]
pub struct VolData {
    /// Resolution (x, y, z).
    pub res: [usize; 3],
    /// Channels per voxel (1, 3 or 6).
    pub channels: usize,
    /// The box stored in the file (used only with `use_grid_bbox`).
    pub bbox: Bounds3,
    /// Values, x fastest, channels interleaved.
    pub data: Vec<f32>,
}

impl VolData {
    /// Channel `c` of every voxel (for 3- or 6-channel files used per channel).
    #[must_use]
    pub fn channel(&self, c: usize) -> Vec<f32> {
        self.data
            .iter()
            .skip(c)
            .step_by(self.channels)
            .copied()
            .collect()
    }
}

fn read_file(path: &Path) -> Result<Vec<u8>, String> {
    std::fs::read(path).map_err(|e| format!("{}: cannot read grid file: {e}", path.display()))
}

/// Reads a Mitsuba `.vol` file.
pub fn read_vol(path: &Path) -> Result<VolData, String> {
    parse_vol(&read_file(path)?, &path.display().to_string())
}

/// Parses the bytes of a `.vol` file; `name` names it in errors.
pub fn parse_vol(bytes: &[u8], name: &str) -> Result<VolData, String> {
    if bytes.len() < HEADER_BYTES {
        return Err(format!(
            "{name}: truncated .vol header: {} bytes, expected at least {HEADER_BYTES}",
            bytes.len()
        ));
    }
    if &bytes[0..3] != b"VOL" {
        return Err(format!(
            "{name}: not a .vol file (expected magic \"VOL\", got {:?})",
            &bytes[0..3]
        ));
    }
    if bytes[3] != 3 {
        return Err(format!(
            "{name}: unsupported .vol version {} (expected 3)",
            bytes[3]
        ));
    }
    let i32_at =
        |o: usize| i32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]);
    let f32_at =
        |o: usize| f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]);
    let encoding = i32_at(4);
    if encoding != 1 {
        return Err(format!(
            "{name}: unsupported .vol encoding {encoding} (only 1 = float32)"
        ));
    }
    let dims = [i32_at(8), i32_at(12), i32_at(16)];
    if dims.iter().any(|&d| d <= 0) {
        return Err(format!(
            "{name}: .vol resolution must be positive, got {dims:?}"
        ));
    }
    let channels = i32_at(20);
    if ![1, 3, 6].contains(&channels) {
        return Err(format!(
            "{name}: .vol channel count must be 1, 3 or 6, got {channels}"
        ));
    }
    let res = dims.map(|d| d as usize);
    let channels = channels as usize;
    let b: [f32; 6] = std::array::from_fn(|i| f32_at(24 + 4 * i));
    let bbox = Bounds3::new(Vec3::new(b[0], b[1], b[2]), Vec3::new(b[3], b[4], b[5]));
    let n = res
        .iter()
        .try_fold(channels, |a, &d| a.checked_mul(d))
        .filter(|n| n.checked_mul(4).is_some())
        .ok_or_else(|| format!("{name}: .vol resolution {res:?} overflows"))?;
    let expected = HEADER_BYTES + 4 * n;
    if bytes.len() < expected {
        return Err(format!(
            "{name}: truncated .vol data: {} bytes, a {}x{}x{}x{channels} grid needs {expected}",
            bytes.len(),
            res[0],
            res[1],
            res[2]
        ));
    }
    let data = bytes[HEADER_BYTES..expected]
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    Ok(VolData {
        res,
        channels,
        bbox,
        data,
    })
}

/// Encodes a grid as a `.vol` file (float32, version 3).
#[must_use]
pub fn encode_vol(v: &VolData) -> Vec<u8> {
    let mut out = Vec::with_capacity(HEADER_BYTES + 4 * v.data.len());
    out.extend_from_slice(b"VOL\x03");
    let dims = [
        1,
        v.res[0] as i32,
        v.res[1] as i32,
        v.res[2] as i32,
        v.channels as i32,
    ];
    for d in dims {
        out.extend_from_slice(&d.to_le_bytes());
    }
    for x in [v.bbox.min.to_array(), v.bbox.max.to_array()].concat() {
        out.extend_from_slice(&x.to_le_bytes());
    }
    for x in &v.data {
        out.extend_from_slice(&x.to_le_bytes());
    }
    out
}

/// Reads a headerless little-endian float32 grid of the given resolution and channel count
/// (bounding box: the unit cube), laid out as `.vol` data: `data[((z·ry + y)·rx + x)·c + ch]`.
/// The file must hold exactly that many values; its size is checked before it is read.
pub fn read_raw_f32(path: &Path, res: [usize; 3], channels: usize) -> Result<VolData, String> {
    let name = path.display();
    if res.contains(&0) || channels == 0 {
        return Err(format!(
            "{name}: raw grid resolution {res:?} and {channels} channel(s) must be >= 1"
        ));
    }
    let n = res
        .iter()
        .try_fold(channels, |a, &d| a.checked_mul(d))
        .and_then(|n| n.checked_mul(4).map(|b| (n, b)));
    let Some((n, want)) = n else {
        return Err(format!("{name}: raw grid resolution {res:?} overflows"));
    };
    let got = std::fs::metadata(path)
        .map_err(|e| format!("{name}: cannot read grid file: {e}"))?
        .len();
    if got != want as u64 {
        let voxel_bytes = 4 * (n / channels) as u64;
        let mut magic = [0u8; 3];
        let is_vol = std::fs::File::open(path)
            .and_then(|mut f| std::io::Read::read_exact(&mut f, &mut magic))
            .is_ok()
            && &magic == b"VOL";
        let hint = if is_vol {
            " (it starts with \"VOL\": for a .vol file leave out \"resolution\")".to_string()
        } else if got > 0 && got % voxel_bytes == 0 {
            format!(
                " (the size fits {} channel(s) at this resolution)",
                got / voxel_bytes
            )
        } else {
            String::new()
        };
        return Err(format!(
            "{name}: a headerless float32 grid of {}x{}x{} voxels with {channels} channel(s) \
             needs {want} bytes, the file has {got}{hint}",
            res[0], res[1], res[2]
        ));
    }
    let bytes = read_file(path)?;
    if bytes.len() != want {
        return Err(format!(
            "{name}: the file changed while being read ({} bytes, expected {want})",
            bytes.len()
        ));
    }
    let data = bytes
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    Ok(VolData {
        res,
        channels,
        bbox: Bounds3::new(Vec3::ZERO, Vec3::ONE),
        data,
    })
}
