//! Mitsuba `bitmap`: an image texture from already-loaded linear RGB texels, each upsampled
//! to a spectrum once at construction. Row 0 of the image lies at v = 0 (checked against
//! Mitsuba 3.9.1: `bitmap` returns row 0 at uv = (0.1, 0.1)); texel centres are at
//! ((i + ½)/width, (j + ½)/height).

use super::spectrum_mean;
use crate::math::{Transform, Vec2, Vec3};
use crate::spectrum::{RgbKind, SampledSpectrum, SampledWavelengths, Spectrum};

/// How lookups outside [0, 1)² are folded back (Mitsuba `wrap_mode`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WrapMode {
    /// Periodic (Mitsuba's default).
    Repeat,
    /// Clamp to the edge texel.
    Clamp,
    /// Periodic with every other copy mirrored.
    Mirror,
}

impl WrapMode {
    /// From Mitsuba's name: "repeat", "clamp" or "mirror".
    pub fn from_name(name: &str) -> Result<Self, String> {
        match name {
            "repeat" => Ok(Self::Repeat),
            "clamp" => Ok(Self::Clamp),
            "mirror" => Ok(Self::Mirror),
            _ => Err(format!(
                "wrap_mode: expected \"repeat\", \"clamp\" or \"mirror\", got {name:?}"
            )),
        }
    }

    /// Fold texel index `i` into [0, n).
    #[must_use]
    pub fn fold(self, i: i64, n: usize) -> usize {
        let n = n as i64;
        let j = match self {
            Self::Repeat => i.rem_euclid(n),
            Self::Clamp => i.clamp(0, n - 1),
            Self::Mirror => {
                let j = i.rem_euclid(2 * n);
                if j >= n { 2 * n - 1 - j } else { j }
            }
        };
        j as usize
    }
}

/// Image texture.
#[derive(Clone, Debug, PartialEq)]
pub struct Bitmap {
    width: usize,
    height: usize,
    texels: Vec<Spectrum>,
    bilinear: bool,
    wrap: WrapMode,
    to_uv: Transform,
    max_value: f32,
    min_value: f32,
    mean: f32,
}

impl Bitmap {
    /// A texture of `width`×`height` linear RGB texels, row-major from row 0 (at v = 0).
    /// `bilinear` = Mitsuba `filter_type` "bilinear" (its default), else "nearest".
    pub fn new(
        width: usize,
        height: usize,
        rgb: Vec<[f32; 3]>,
        kind: RgbKind,
        bilinear: bool,
        wrap: WrapMode,
        to_uv: Transform,
    ) -> Result<Self, String> {
        if width == 0 || height == 0 {
            return Err(format!(
                "bitmap: expected a non-empty image, got {width}x{height}"
            ));
        }
        if rgb.len() != width * height {
            return Err(format!(
                "bitmap: expected {} texels for {width}x{height}, got {}",
                width * height,
                rgb.len()
            ));
        }
        if let Some(i) = rgb
            .iter()
            .position(|t| t.iter().any(|v| !v.is_finite() || *v < 0.0))
        {
            return Err(format!(
                "bitmap: expected finite texel values >= 0, texel {i} (x={}, y={}) is {:?}",
                i % width,
                i / width,
                rgb[i]
            ));
        }
        let texels: Vec<Spectrum> = rgb.iter().map(|&c| Spectrum::from_rgb(c, kind)).collect();
        let max_value = texels.iter().map(Spectrum::max_value).fold(0.0, f32::max);
        let min_value = texels
            .iter()
            .map(super::spectrum_min)
            .fold(f32::INFINITY, f32::min);
        let mean = texels.iter().map(spectrum_mean).sum::<f32>() / texels.len() as f32;
        Ok(Self {
            width,
            height,
            texels,
            bilinear,
            wrap,
            to_uv,
            max_value,
            min_value,
            mean,
        })
    }

    fn texel(&self, x: i64, y: i64) -> &Spectrum {
        let (x, y) = (
            self.wrap.fold(x, self.width),
            self.wrap.fold(y, self.height),
        );
        &self.texels[y * self.width + x]
    }

    /// Value at `uv` (after `to_uv`).
    #[must_use]
    pub fn eval(&self, uv: Vec2, wl: &SampledWavelengths) -> SampledSpectrum {
        let p = self.to_uv.point(Vec3::new(uv.x, uv.y, 0.0));
        let (x, y) = (p.x * self.width as f32, p.y * self.height as f32);
        if !x.is_finite() || !y.is_finite() {
            return SampledSpectrum::ZERO;
        }
        if !self.bilinear {
            return self.texel(x.floor() as i64, y.floor() as i64).sample(wl);
        }
        // Bilinear between the four nearest texel centres.
        let (x, y) = (x - 0.5, y - 0.5);
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let (x0, y0) = (x0 as i64, y0 as i64);
        self.texel(x0, y0).sample(wl) * ((1.0 - fx) * (1.0 - fy))
            + self.texel(x0 + 1, y0).sample(wl) * (fx * (1.0 - fy))
            + self.texel(x0, y0 + 1).sample(wl) * ((1.0 - fx) * fy)
            + self.texel(x0 + 1, y0 + 1).sample(wl) * (fx * fy)
    }

    /// Upper bound over texels and wavelengths.
    #[must_use]
    pub fn max_value(&self) -> f32 {
        self.max_value
    }

    /// Lower bound over texels.
    #[must_use]
    pub fn min_value(&self) -> f32 {
        self.min_value
    }

    /// Mean over texels and wavelengths.
    #[must_use]
    pub fn mean(&self) -> f32 {
        self.mean
    }

    /// Image size (width, height).
    #[must_use]
    pub fn size(&self) -> (usize, usize) {
        (self.width, self.height)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wl() -> SampledWavelengths {
        SampledWavelengths::fixed([450.0, 500.0, 550.0, 600.0])
    }

    /// 3×2 grey image with distinct texel values (grey so the test does not depend on the
    /// RGB upsampling): row 0 = 0.1, 0.2, 0.3; row 1 = 0.4, 0.5, 0.6.
    fn image(bilinear: bool, wrap: WrapMode) -> Bitmap {
        let rgb = (1..=6).map(|i| [i as f32 / 10.0; 3]).collect();
        Bitmap::new(
            3,
            2,
            rgb,
            RgbKind::Albedo,
            bilinear,
            wrap,
            Transform::IDENTITY,
        )
        .unwrap()
    }

    fn at(b: &Bitmap, u: f32, v: f32) -> f32 {
        b.eval(Vec2::new(u, v), &wl()).average()
    }

    #[test]
    fn nearest_lookup_and_wrap_match_mitsuba() {
        // Cases mirror Mitsuba 3.9.1 `bitmap` (filter_type nearest) on a 3×2 image, where
        // row 0 is at v = 0 and e.g. repeat(-0.1) → last column, mirror(1.1) → last column,
        // mirror(1.5) → middle column, clamp(1.2) in v → row 1.
        let tol = 0.02; // the RGB upsampling of a grey may deviate slightly from grey
        let r = image(false, WrapMode::Repeat);
        assert!((at(&r, 0.1, 0.1) - 0.1).abs() < tol);
        assert!((at(&r, 0.1, 0.9) - 0.4).abs() < tol);
        assert!((at(&r, 0.5, 0.1) - 0.2).abs() < tol);
        assert!((at(&r, 1.1, 0.1) - 0.1).abs() < tol);
        assert!((at(&r, -0.1, 0.1) - 0.3).abs() < tol);
        assert!((at(&r, 0.1, 1.2) - 0.1).abs() < tol);
        let m = image(false, WrapMode::Mirror);
        assert!((at(&m, 1.1, 0.1) - 0.3).abs() < tol);
        assert!((at(&m, -0.1, 0.1) - 0.1).abs() < tol);
        assert!((at(&m, 1.5, 0.1) - 0.2).abs() < tol);
        assert!((at(&m, 0.1, 1.2) - 0.4).abs() < tol);
        let c = image(false, WrapMode::Clamp);
        assert!((at(&c, 1.1, 0.1) - 0.3).abs() < tol);
        assert!((at(&c, -0.1, 0.1) - 0.1).abs() < tol);
        assert!((at(&c, 0.1, 1.2) - 0.4).abs() < tol);
    }

    #[test]
    fn bilinear_matches_mitsuba() {
        // Mitsuba 3.9.1: at a texel centre the texel itself; halfway between two centres the
        // average; at uv = (0,0) with repeat the average of the four corner texels.
        let tol = 0.02;
        let b = image(true, WrapMode::Repeat);
        let v = at(&b, 1.0 / 6.0, 0.25);
        assert!((v - 0.1).abs() < tol, "{v}");
        assert!((at(&b, 1.0 / 3.0, 0.25) - 0.15).abs() < tol);
        assert!((at(&b, 0.0, 0.0) - (0.1 + 0.3 + 0.4 + 0.6) / 4.0).abs() < tol);
    }

    #[test]
    fn rejects_bad_input() {
        let t = Transform::IDENTITY;
        assert!(Bitmap::new(0, 2, vec![], RgbKind::Albedo, true, WrapMode::Repeat, t).is_err());
        let e = Bitmap::new(
            2,
            1,
            vec![[0.0; 3]],
            RgbKind::Albedo,
            true,
            WrapMode::Repeat,
            t,
        );
        assert!(e.unwrap_err().contains("2 texels"));
        let nan = vec![[0.0; 3], [f32::NAN, 0.0, 0.0]];
        let e = Bitmap::new(2, 1, nan, RgbKind::Albedo, true, WrapMode::Repeat, t);
        assert!(e.unwrap_err().contains("texel 1"));
        assert!(WrapMode::from_name("wrap").is_err());
    }
}
