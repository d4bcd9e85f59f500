//! Homogeneous medium: the same σa, σs and Le everywhere (pbrt-v4 `HomogeneousMedium`,
//! Mitsuba 3 `homogeneous`).
//!
//! Parameters: either (`sigma_a`, `sigma_s`) or Mitsuba's (`sigma_t`, `albedo`), each a
//! [`Spectrum`] (RGB σt via `RgbKind::Unbounded`, RGB albedo via `RgbKind::Albedo`), times
//! `scale` (1/scene-unit per unit of the spectrum); optional constant emission Le.
//! Mitsuba semantics: σt = `scale·sigma_t`, σs = albedo·σt, σa = σt − σs.

use super::{
    MajorantIter, MajorantSegment, MediumProperties, validate_non_negative, validate_spectrum,
};
use crate::math::Ray;
use crate::spectrum::{SampledSpectrum, SampledWavelengths, Spectrum};
use glam::Vec3;

/// How the coefficients were given.
#[derive(Clone, Debug, PartialEq)]
enum Coefficients {
    /// σa and σs directly (pbrt-v4).
    AbsorptionScattering {
        sigma_a: Spectrum,
        sigma_s: Spectrum,
    },
    /// σt and single-scattering albedo (Mitsuba 3).
    ExtinctionAlbedo { sigma_t: Spectrum, albedo: Spectrum },
}

/// A medium with constant coefficients and unbounded extent (shapes bound it).
#[derive(Clone, Debug, PartialEq)]
pub struct HomogeneousMedium {
    coefficients: Coefficients,
    scale: f32,
    le: Option<Spectrum>,
    /// Extra null density added to the majorant (1/scene-unit).
    sigma_n: f32,
}

impl HomogeneousMedium {
    /// From absorption and scattering spectra times `scale`.
    pub fn from_sigma_a_s(
        sigma_a: Spectrum,
        sigma_s: Spectrum,
        scale: f32,
    ) -> Result<Self, String> {
        validate_spectrum("homogeneous medium sigma_a", &sigma_a)?;
        validate_spectrum("homogeneous medium sigma_s", &sigma_s)?;
        validate_non_negative("homogeneous medium scale", scale)?;
        let coefficients = Coefficients::AbsorptionScattering { sigma_a, sigma_s };
        Ok(Self {
            coefficients,
            scale,
            le: None,
            sigma_n: 0.0,
        })
    }
    /// From extinction and albedo times `scale` (Mitsuba: σt = `scale·sigma_t`, σs = albedo·σt).
    pub fn from_sigma_t_albedo(
        sigma_t: Spectrum,
        albedo: Spectrum,
        scale: f32,
    ) -> Result<Self, String> {
        validate_spectrum("homogeneous medium sigma_t", &sigma_t)?;
        validate_spectrum("homogeneous medium albedo", &albedo)?;
        validate_non_negative("homogeneous medium scale", scale)?;
        // An albedo above 1 would make σa negative.
        let a_max = albedo.max_value();
        if a_max > 1.0 + 1e-4 {
            return Err(format!(
                "homogeneous medium albedo: expected values in [0, 1], max {a_max}"
            ));
        }
        let coefficients = Coefficients::ExtinctionAlbedo { sigma_t, albedo };
        Ok(Self {
            coefficients,
            scale,
            le: None,
            sigma_n: 0.0,
        })
    }
    /// The same medium emitting radiance `le` everywhere (source term σa·Le).
    pub fn with_emission(mut self, le: Spectrum) -> Result<Self, String> {
        validate_spectrum("homogeneous medium emission Le", &le)?;
        self.le = Some(le);
        Ok(self)
    }
    /// The same medium with the majorant raised by a null density `sigma_n` (1/scene-unit):
    /// tentative collisions where σt alone has none (Mitsuba PR 678 `sigma_n`).
    pub fn with_null_density(mut self, sigma_n: f32) -> Result<Self, String> {
        validate_non_negative("homogeneous medium sigma_n", sigma_n)?;
        self.sigma_n = sigma_n;
        Ok(self)
    }
    /// Whether Le is non-zero.
    #[must_use]
    pub fn is_emissive(&self) -> bool {
        self.le.as_ref().is_some_and(|le| le.max_value() > 0.0)
    }
    /// (σa, σs) at the path's wavelengths.
    fn coefficients(&self, wl: &SampledWavelengths) -> (SampledSpectrum, SampledSpectrum) {
        match &self.coefficients {
            Coefficients::AbsorptionScattering { sigma_a, sigma_s } => (
                self.scale * sigma_a.sample(wl),
                self.scale * sigma_s.sample(wl),
            ),
            Coefficients::ExtinctionAlbedo { sigma_t, albedo } => {
                let sigma_t = self.scale * sigma_t.sample(wl);
                let sigma_s = albedo.sample(wl) * sigma_t;
                ((sigma_t - sigma_s).clamp_zero(), sigma_s)
            }
        }
    }
    /// σt = σa + σs at the path's wavelengths (the majorant's, without the null density).
    #[must_use]
    pub fn sigma_t(&self, wl: &SampledWavelengths) -> SampledSpectrum {
        let (sigma_a, sigma_s) = self.coefficients(wl);
        sigma_a + sigma_s
    }
    /// The coefficients (independent of `p`).
    #[must_use]
    pub fn sample_point(&self, _p: Vec3, wl: &SampledWavelengths) -> MediumProperties {
        let (sigma_a, sigma_s) = self.coefficients(wl);
        let le = self
            .le
            .as_ref()
            .map_or(SampledSpectrum::ZERO, |le| le.sample(wl));
        MediumProperties {
            sigma_a,
            sigma_s,
            le,
        }
    }
    /// One segment `[0, t_max]` with `σ_maj` = σt + `sigma_n` (scaled by |d| so it is per unit
    /// of t).
    #[must_use]
    pub fn majorants(&self, ray: &Ray, t_max: f32, wl: &SampledWavelengths) -> MajorantIter<'_> {
        let (sigma_a, sigma_s) = self.coefficients(wl);
        let len = ray.d.length();
        let sigma_maj = (sigma_a + sigma_s) * len;
        MajorantIter::homogeneous(Some(MajorantSegment {
            t_min: 0.0,
            t_max,
            sigma_maj,
        }))
        .with_null_density(SampledSpectrum::splat(self.sigma_n * len))
    }
}
