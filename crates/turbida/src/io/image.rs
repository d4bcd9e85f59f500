//! Linear RGB images: read EXR, Radiance HDR, PFM, PNG and JPEG; write EXR, PNG and PFM.
//!
//! Pixels are linear Rec.709/sRGB, row-major with row 0 at the top. Writes are atomic: the
//! file is written under a temporary name in the same folder and renamed, so a failure never
//! leaves a partial file behind.

use crate::spectrum::{srgb_eotf, srgb_oetf};
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

/// A linear RGB image, row-major, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `width · height` pixels, row by row from the top.
    pub data: Vec<[f32; 3]>,
}

/// The lower-case extension of `path`, or "" if it has none.
fn extension(path: &Path) -> String {
    path.extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase()
}

fn unsupported(path: &Path, what: &str) -> String {
    format!(
        "{}: unsupported image extension '{}' ({what})",
        path.display(),
        path.extension().and_then(|e| e.to_str()).unwrap_or("")
    )
}

/// Fail early, with a clear message, when the file does not exist.
fn check_exists(path: &Path) -> Result<(), String> {
    if path.is_file() {
        Ok(())
    } else {
        Err(format!("{}: image file not found", path.display()))
    }
}

impl Image {
    /// A black image of `width × height` pixels.
    #[must_use]
    pub fn new(width: usize, height: usize) -> Self {
        Self {
            width,
            height,
            data: vec![[0.0; 3]; width * height],
        }
    }

    /// The pixel at column `x`, row `y` (from the top).
    #[must_use]
    pub fn get(&self, x: usize, y: usize) -> [f32; 3] {
        self.data[y * self.width + x]
    }

    /// Set the pixel at column `x`, row `y` (from the top).
    pub fn set(&mut self, x: usize, y: usize, v: [f32; 3]) {
        self.data[y * self.width + x] = v;
    }

    /// Read a linear image by extension: `.exr` (RGB, RGBA or Y; half or float), `.hdr`
    /// (Radiance), `.pfm`, or `.png`/`.jpg`/`.jpeg` (8-bit sRGB, decoded to linear).
    pub fn read(path: &Path) -> Result<Self, String> {
        match extension(path).as_str() {
            "exr" => read_exr(path),
            "hdr" => {
                check_exists(path)?;
                decode_with_image_crate(path, false)
            }
            "pfm" => read_pfm(path),
            "png" | "jpg" | "jpeg" => Self::read_ldr(path, true),
            _ => Err(unsupported(
                path,
                "expected .exr, .hdr, .pfm, .png, .jpg or .jpeg",
            )),
        }
    }

    /// Read an 8- or 16-bit `.png`/`.jpg`/`.jpeg`, applying the sRGB EOTF when
    /// `srgb_to_linear` (colours), or keeping the stored values /255 when not (data textures).
    pub fn read_ldr(path: &Path, srgb_to_linear: bool) -> Result<Self, String> {
        match extension(path).as_str() {
            "png" | "jpg" | "jpeg" => {
                check_exists(path)?;
                decode_with_image_crate(path, srgb_to_linear)
            }
            _ => Err(unsupported(path, "expected .png, .jpg or .jpeg")),
        }
    }

    /// Write by extension: `.exr` (linear float32 RGB), `.pfm` (linear), or `.png` (scaled
    /// by 2^`exposure_stops`, sRGB-encoded, clamped, 8-bit). The exposure applies to PNG only.
    pub fn write(&self, path: &Path, exposure_stops: f32) -> Result<(), String> {
        if self.data.len() != self.width * self.height || self.width == 0 || self.height == 0 {
            return Err(format!(
                "{}: cannot write a {}×{} image holding {} pixels",
                path.display(),
                self.width,
                self.height,
                self.data.len()
            ));
        }
        let ext = extension(path);
        if !matches!(ext.as_str(), "exr" | "png" | "pfm") {
            return Err(unsupported(path, "expected .exr, .png or .pfm for writing"));
        }
        let tmp = temporary_path(path, &ext);
        let result = match ext.as_str() {
            "exr" => self.write_exr(&tmp),
            "png" => self.write_png(&tmp, exposure_stops),
            _ => self.write_pfm(&tmp),
        }
        .and_then(|()| fs::rename(&tmp, path).map_err(|e| e.to_string()));
        result.map_err(|e| {
            let _ = fs::remove_file(&tmp);
            format!("{}: cannot write image: {e}", path.display())
        })
    }

    fn write_exr(&self, tmp: &Path) -> Result<(), String> {
        exr::prelude::write_rgb_file(tmp, self.width, self.height, |x, y| {
            let p = self.get(x, y);
            (p[0], p[1], p[2])
        })
        .map_err(|e| e.to_string())
    }

    fn write_png(&self, tmp: &Path, exposure_stops: f32) -> Result<(), String> {
        let k = exposure_stops.exp2();
        let encode = |v: f32| {
            let v = if v.is_nan() {
                0.0
            } else {
                (v * k).clamp(0.0, 1.0)
            };
            (srgb_oetf(v) * 255.0 + 0.5) as u8
        };
        let bytes: Vec<u8> = self.data.iter().flat_map(|p| p.map(encode)).collect();
        ::image::save_buffer_with_format(
            tmp,
            &bytes,
            self.width as u32,
            self.height as u32,
            ::image::ExtendedColorType::Rgb8,
            ::image::ImageFormat::Png,
        )
        .map_err(|e| e.to_string())
    }

    fn write_pfm(&self, tmp: &Path) -> Result<(), String> {
        // PFM: "PF", size, and a negative scale for little-endian; rows bottom to top.
        let mut out = format!("PF\n{} {}\n-1.0\n", self.width, self.height).into_bytes();
        for y in (0..self.height).rev() {
            for x in 0..self.width {
                for v in self.get(x, y) {
                    out.extend_from_slice(&v.to_le_bytes());
                }
            }
        }
        let mut f = fs::File::create(tmp).map_err(|e| e.to_string())?;
        f.write_all(&out)
            .and_then(|()| f.sync_all())
            .map_err(|e| e.to_string())
    }
}

/// `.name.tmp-PID.ext` beside `path`: same folder (so the rename is atomic), same extension
/// (so encoders that look at it pick the right format).
fn temporary_path(path: &Path, ext: &str) -> PathBuf {
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("image");
    path.with_file_name(format!(".{name}.tmp-{}.{ext}", std::process::id()))
}

fn decode_with_image_crate(path: &Path, srgb_to_linear: bool) -> Result<Image, String> {
    let decoded = ::image::ImageReader::open(path)
        .and_then(::image::ImageReader::with_guessed_format)
        .map_err(|e| format!("{}: cannot open image: {e}", path.display()))?
        .decode()
        .map_err(|e| format!("{}: corrupt or unsupported image: {e}", path.display()))?;
    let rgb = decoded.to_rgb32f();
    let (width, height) = (rgb.width() as usize, rgb.height() as usize);
    let f = |v: f32| if srgb_to_linear { srgb_eotf(v) } else { v };
    let data = rgb
        .pixels()
        .map(|p| [f(p.0[0]), f(p.0[1]), f(p.0[2])])
        .collect();
    Ok(Image {
        width,
        height,
        data,
    })
}

fn read_exr(path: &Path) -> Result<Image, String> {
    check_exists(path)?;
    let corrupt =
        |e: exr::error::Error| format!("{}: corrupt or unsupported EXR: {e}", path.display());
    let exr_image = exr::prelude::read_first_flat_layer_from_file(path).map_err(corrupt)?;
    let layer = exr_image.layer_data;
    let (width, height) = (layer.size.width(), layer.size.height());
    let channels = &layer.channel_data.list;
    // Match channel names without any layer prefix ("diffuse.R" → "R").
    let find = |name: &str| {
        channels.iter().find(|c| {
            let full = c.name.to_string();
            full.rsplit('.')
                .next()
                .is_some_and(|n| n.eq_ignore_ascii_case(name))
        })
    };
    let sources = match (find("R"), find("G"), find("B"), find("Y")) {
        (Some(r), Some(g), Some(b), _) => [r, g, b],
        (_, _, _, Some(y)) => [y, y, y],
        _ if channels.len() == 1 => [&channels[0], &channels[0], &channels[0]],
        _ => {
            let names: Vec<String> = channels.iter().map(|c| c.name.to_string()).collect();
            return Err(format!(
                "{}: EXR has no R, G, B or Y channels (found {names:?})",
                path.display()
            ));
        }
    };
    let data = (0..width * height)
        .map(|i| sources.map(|c| c.sample_data.value_by_flat_index(i).to_f32()))
        .collect();
    Ok(Image {
        width,
        height,
        data,
    })
}

fn read_pfm(path: &Path) -> Result<Image, String> {
    let bytes = fs::read(path).map_err(|e| {
        if e.kind() == std::io::ErrorKind::NotFound {
            format!("{}: image file not found", path.display())
        } else {
            format!("{}: cannot read: {e}", path.display())
        }
    })?;
    let corrupt = |what: &str| format!("{}: corrupt PFM: {what}", path.display());
    // Header: three whitespace-separated tokens after the magic, then one whitespace byte.
    let mut pos = 0;
    let mut tokens = Vec::new();
    while tokens.len() < 4 {
        while pos < bytes.len() && bytes[pos].is_ascii_whitespace() {
            pos += 1;
        }
        let start = pos;
        while pos < bytes.len() && !bytes[pos].is_ascii_whitespace() {
            pos += 1;
        }
        if start == pos || pos >= bytes.len() {
            return Err(corrupt("truncated header"));
        }
        tokens.push(String::from_utf8_lossy(&bytes[start..pos]).into_owned());
    }
    pos += 1;
    let channels = match tokens[0].as_str() {
        "PF" => 3,
        "Pf" => 1,
        _ => return Err(corrupt("expected 'PF' or 'Pf' magic")),
    };
    let width: usize = tokens[1].parse().map_err(|_| corrupt("bad width"))?;
    let height: usize = tokens[2].parse().map_err(|_| corrupt("bad height"))?;
    let scale: f32 = tokens[3].parse().map_err(|_| corrupt("bad scale"))?;
    if scale == 0.0 || !scale.is_finite() {
        return Err(corrupt("scale must be non-zero"));
    }
    let n = width
        .checked_mul(height)
        .and_then(|n| n.checked_mul(channels * 4));
    if n != Some(bytes.len().saturating_sub(pos)) {
        return Err(corrupt(&format!(
            "expected {width}×{height}×{channels} floats of data"
        )));
    }
    let little = scale < 0.0;
    let floats: Vec<f32> = bytes[pos..]
        .chunks_exact(4)
        .map(|b| {
            let b = [b[0], b[1], b[2], b[3]];
            if little {
                f32::from_le_bytes(b)
            } else {
                f32::from_be_bytes(b)
            }
        })
        .collect();
    let mut img = Image::new(width, height);
    for y in 0..height {
        // PFM rows run bottom to top.
        let row = &floats[(height - 1 - y) * width * channels..][..width * channels];
        for x in 0..width {
            let p = &row[x * channels..][..channels];
            img.set(
                x,
                y,
                if channels == 3 {
                    [p[0], p[1], p[2]]
                } else {
                    [p[0]; 3]
                },
            );
        }
    }
    Ok(img)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A per-test scratch folder under the system temp dir.
    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("turbida-io-{}-{name}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// A test image with distinct, non-trivial values per pixel and channel.
    fn gradient(w: usize, h: usize) -> Image {
        let mut img = Image::new(w, h);
        for y in 0..h {
            for x in 0..w {
                img.set(
                    x,
                    y,
                    [
                        x as f32 / w as f32,
                        y as f32 / h as f32 * 2.5,
                        0.125 + x as f32,
                    ],
                );
            }
        }
        img
    }

    /// The folder holds exactly `n` entries (no temporaries left behind).
    fn assert_entries(dir: &Path, n: usize) {
        let names: Vec<_> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), n, "{names:?}");
    }

    #[test]
    fn exr_and_pfm_round_trip_exactly() {
        let dir = scratch("float");
        let img = gradient(7, 5);
        for name in ["a.exr", "a.pfm"] {
            let p = dir.join(name);
            img.write(&p, 3.0).unwrap();
            assert_eq!(Image::read(&p).unwrap(), img, "{name}");
        }
        assert_entries(&dir, 2);
        fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn png_round_trips_within_8_bit_quantisation() {
        let dir = scratch("png");
        let img = gradient(6, 4)
            .data
            .iter()
            .map(|p| p.map(|v| v.min(1.0)))
            .collect();
        let img = Image {
            width: 6,
            height: 4,
            data: img,
        };
        let p = dir.join("a.png");
        img.write(&p, 0.0).unwrap();
        let back = Image::read(&p).unwrap();
        for (a, b) in img.data.iter().zip(&back.data) {
            for c in 0..3 {
                // One 8-bit step of the sRGB curve is at most 1/255 · dEOTF/dv ≤ 0.0092.
                assert!((a[c] - b[c]).abs() < 0.01, "{a:?} vs {b:?}");
            }
        }
        // Exposure +1 stop doubles before encoding; the raw (non-linearised) read is v/255.
        let half = Image {
            width: 1,
            height: 1,
            data: vec![[0.25, 0.5, 0.0]],
        };
        half.write(&p, 1.0).unwrap();
        let raw = Image::read_ldr(&p, false).unwrap().get(0, 0);
        assert!(
            (raw[0] - srgb_oetf(0.5)).abs() < 0.5 / 255.0 + 1e-6,
            "{raw:?}"
        );
        assert_eq!(raw[1], 1.0);
        fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn hdr_and_jpeg_are_read() {
        let dir = scratch("hdr");
        let rgb =
            ::image::Rgb32FImage::from_fn(4, 3, |x, y| ::image::Rgb([x as f32, y as f32, 0.5]));
        let p = dir.join("a.hdr");
        ::image::DynamicImage::ImageRgb32F(rgb).save(&p).unwrap();
        let back = Image::read(&p).unwrap();
        // Radiance RGBE keeps 8 mantissa bits per channel.
        assert!((back.get(3, 2)[0] - 3.0).abs() < 0.02 && (back.get(3, 2)[2] - 0.5).abs() < 0.01);
        let grey = ::image::RgbImage::from_pixel(8, 8, ::image::Rgb([188, 188, 188]));
        let p = dir.join("a.jpg");
        grey.save(&p).unwrap();
        let v = Image::read(&p).unwrap().get(4, 4)[0];
        assert!((v - srgb_eotf(188.0 / 255.0)).abs() < 0.01, "{v}");
        fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn exr_luminance_and_half_channels_are_read() {
        use exr::prelude::{
            AnyChannel, AnyChannels, Encoding, FlatSamples, Layer, LayerAttributes, WritableImage,
            f16,
        };
        let dir = scratch("exr-y");
        let p = dir.join("y.exr");
        let values: Vec<f16> = (0..6).map(|i| f16::from_f32(i as f32 * 0.25)).collect();
        let channels =
            AnyChannels::sort(vec![AnyChannel::new("Y", FlatSamples::F16(values))].into());
        let layer = Layer::new(
            (3, 2),
            LayerAttributes::default(),
            Encoding::FAST_LOSSLESS,
            channels,
        );
        exr::prelude::Image::from_layer(layer)
            .write()
            .to_file(&p)
            .unwrap();
        let img = Image::read(&p).unwrap();
        assert_eq!((img.width, img.height), (3, 2));
        assert_eq!(img.get(2, 1), [1.25; 3]);
        fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn errors_name_the_file_and_the_problem() {
        let dir = scratch("errors");
        let missing = dir.join("missing.exr");
        let e = Image::read(&missing).unwrap_err();
        assert!(e.contains("missing.exr") && e.contains("not found"), "{e}");
        for name in ["bad.exr", "bad.pfm", "bad.png", "bad.hdr"] {
            let p = dir.join(name);
            fs::write(&p, b"PF\n3 3\n-1.0\nnot an image").unwrap();
            let e = Image::read(&p).unwrap_err();
            assert!(e.contains(name) && e.contains("corrupt"), "{e}");
        }
        let e = Image::read(&dir.join("a.tiff")).unwrap_err();
        assert!(e.contains("unsupported") && e.contains("tiff"), "{e}");
        let e = Image::new(2, 2).write(&dir.join("a.bmp"), 0.0).unwrap_err();
        assert!(e.contains("unsupported"), "{e}");
        // A failed write leaves neither the target nor a temporary behind.
        let e = Image::new(2, 2)
            .write(&dir.join("no-such-dir").join("a.exr"), 0.0)
            .unwrap_err();
        assert!(e.contains("a.exr"), "{e}");
        assert_entries(&dir, 4);
        fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn reads_the_museum_environment_map() {
        // The shared Mitsuba test texture (512×256 half-float RGB).
        let museum = crate::peer_data_dir().join("common/textures/museum.exr");
        let path = museum.as_path();
        if !path.is_file() {
            println!(
                "SKIPPED reads_the_museum_environment_map: {} is absent",
                path.display()
            );
            return;
        }
        let img = Image::read(path).unwrap();
        assert_eq!((img.width, img.height), (512, 256));
        let mut sum = [0.0_f64; 3];
        for p in &img.data {
            for c in 0..3 {
                sum[c] += f64::from(p[c]);
            }
        }
        let mean = sum.map(|s| s / img.data.len() as f64);
        let expected = [0.3970, 0.3162, 0.2784];
        for c in 0..3 {
            assert!((mean[c] - expected[c]).abs() < 1e-3, "mean {mean:?}");
        }
    }
}
