//! Participating media: where the coefficients σa, σs and the emitted radiance Le live, and
//! the majorants that bound them along a ray.
//!
//! The shape is pbrt-v4's (`base/medium.h`, `media.h`; STYLE.md A3): a medium answers two
//! questions only,
//!
//! * [`Medium::sample_point`]: the coefficients at one render-space point, and
//! * [`Medium::majorants`]: a [`MajorantIter`] of [`MajorantSegment`]s, piecewise-constant
//!   upper bounds `σ_maj` ≥ σt over the ray,
//!
//! and the one tracking routine [`crate::tracking::sample_t_maj`] turns those into tentative
//! collisions for the integrator. Phase functions are not part of a medium: the scene pairs
//! each [`Medium`] with a `PhaseFunction`.
//!
//! **Emission convention** (pbrt-v4, `VolPathIntegrator::Li`): [`MediumProperties::le`] is the
//! emitted *radiance* Le, and the source term j of the RTE is σa·Le by default
//! ([`EmissionModel::Absorption`]), or Le itself ([`EmissionModel::Source`], Mitsuba PR 678's
//! `volumelight`). An integrator using [`crate::tracking::sample_t_maj`] adds
//! `beta · j / sigma_maj[0]` (times its MIS weight) at *every tentative collision*, real or
//! null, so emission needs σ_maj > 0 wherever j > 0: a medium may raise its majorant by an
//! extra null density `sigma_n` ([`MajorantIter::with_null_density`]) for that.
//!
//! Variants: [`HomogeneousMedium`] (one segment per ray), [`GridMedium`] (dense voxel grids,
//! Mitsuba's `heterogeneous` + `gridvolume`, pbrt's `uniformgrid`/`rgbgrid`) and
//! [`ProceduralMedium`] (noise fBm, exponential height fog, plasma fractal); the last two are
//! bounded by a coarse [`MajorantGrid`] traversed by a 3D-DDA.

mod cumulus;
mod emission;
mod grid;
mod grid_medium;
mod height_fog;
mod homogeneous;
mod majorant;
mod noise;
mod plasma;
mod procedural;
mod vol_file;

pub use cumulus::Cumulus;
pub use emission::Emission;
pub use grid::{Filter, RgbGrid, VoxelGrid};
pub use grid_medium::{GridAlbedo, GridMedium, GridMediumDesc, GridSigmaT, OutsideBounds};
pub use height_fog::HeightFog;
pub use homogeneous::HomogeneousMedium;
pub use majorant::{DEFAULT_MAJORANT_RES, DdaIter, MajorantGrid};
pub use noise::{FbmNoise, NoiseBasis};
pub use plasma::Plasma;
pub use procedural::{Density, ProceduralMedium};
pub use vol_file::{VolData, encode_vol, parse_vol, read_raw_f32, read_vol};

use crate::math::Ray;
use crate::spectrum::{SampledSpectrum, SampledWavelengths, Spectrum};
use glam::Vec3;

/// The coefficients of a medium at one point, at the path's wavelengths.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct MediumProperties {
    /// Absorption coefficient σa (1/scene-unit). Negative where the albedo exceeds 1 (an
    /// RGB albedo grid upsampled as Mitsuba does); σa + σs is always the true σt.
    pub sigma_a: SampledSpectrum,
    /// Scattering coefficient σs (1/scene-unit).
    pub sigma_s: SampledSpectrum,
    /// Emitted radiance Le; the RTE source term is σa·Le (pbrt-v4) or Le itself, by the
    /// medium's [`EmissionModel`], see the module docs.
    pub le: SampledSpectrum,
}

impl MediumProperties {
    /// Extinction σt = σa + σs.
    #[must_use]
    pub fn sigma_t(&self) -> SampledSpectrum {
        self.sigma_a + self.sigma_s
    }
}

/// A ray interval `[t_min, t_max)` over which `σ_maj` bounds σt at every wavelength.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MajorantSegment {
    /// Start of the interval (ray parameter).
    pub t_min: f32,
    /// End of the interval (ray parameter; may be `f32::INFINITY`).
    pub t_max: f32,
    /// The majorant, per unit of ray parameter (= per scene unit for a unit-length `ray.d`).
    pub sigma_maj: SampledSpectrum,
}

/// The majorant segments along one ray, in order (pbrt-v4 `RayMajorantIterator`), each raised
/// by the medium's extra null density `sigma_n` (Mitsuba PR 678; zero by default).
#[derive(Clone, Debug)]
pub struct MajorantIter<'a> {
    source: MajorantSource<'a>,
    /// Added to every segment's majorant (per unit of t).
    sigma_n: SampledSpectrum,
}

/// Where the segments of a [`MajorantIter`] come from.
#[derive(Clone, Debug)]
enum MajorantSource<'a> {
    /// At most one segment: a homogeneous medium, or `None` for a ray that misses a medium's
    /// bounds.
    Homogeneous(Option<MajorantSegment>),
    /// Segments of a coarse majorant grid, one per cell crossed (pbrt-v4 `DDAMajorantIterator`).
    Dda(DdaIter<'a>),
}

impl<'a> MajorantIter<'a> {
    /// At most one segment.
    #[must_use]
    pub fn homogeneous(segment: Option<MajorantSegment>) -> Self {
        Self {
            source: MajorantSource::Homogeneous(segment),
            sigma_n: SampledSpectrum::ZERO,
        }
    }
    /// The cells of a majorant grid.
    #[must_use]
    pub fn dda(it: DdaIter<'a>) -> Self {
        Self {
            source: MajorantSource::Dda(it),
            sigma_n: SampledSpectrum::ZERO,
        }
    }
    /// Every segment's majorant raised by `sigma_n` (per unit of t): extra null collisions,
    /// which an emissive medium of zero extinction needs to have its emission estimated at all.
    #[must_use]
    pub fn with_null_density(mut self, sigma_n: SampledSpectrum) -> Self {
        self.sigma_n = sigma_n;
        // Empty cells carry σ_n too, so they must be yielded.
        if let (MajorantSource::Dda(it), false) = (&mut self.source, sigma_n.is_zero()) {
            it.set_keep_empty_cells();
        }
        self
    }
}

impl Iterator for MajorantIter<'_> {
    type Item = MajorantSegment;
    fn next(&mut self) -> Option<MajorantSegment> {
        let mut seg = match &mut self.source {
            MajorantSource::Homogeneous(seg) => seg.take(),
            MajorantSource::Dda(it) => it.next(),
        }?;
        seg.sigma_maj += self.sigma_n;
        Some(seg)
    }
}

/// How a medium's emitted radiance [`MediumProperties::le`] enters the RTE.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum EmissionModel {
    /// Source term σa·Le: Le is the radiance of matter in thermal equilibrium (Kirchhoff's
    /// law; pbrt-v4 `VolPathIntegrator`). A medium with σa = 0 emits nothing.
    #[default]
    Absorption,
    /// Source term Le itself, an emission coefficient (radiance per unit length), whatever
    /// σa is: Mitsuba PR 678's `volumelight` (a σt = 0 sphere of Le = 1 and radius r shows
    /// 2·√(r² − ρ²) at distance ρ from its centre).
    Source,
}

impl EmissionModel {
    /// The RTE source term at a point with coefficients `mp`.
    #[must_use]
    pub fn source_term(self, mp: &MediumProperties) -> SampledSpectrum {
        match self {
            Self::Absorption => mp.sigma_a.clamp_zero() * mp.le,
            Self::Source => mp.le,
        }
    }
}

/// A participating medium (closed family: one `match` per method).
#[derive(Clone, Debug)]
pub enum Medium {
    /// Constant coefficients everywhere.
    Homogeneous(HomogeneousMedium),
    /// Dense voxel grids of density / σt, albedo and emission.
    Grid(GridMedium),
    /// A procedural density (noise fBm, height fog, plasma).
    Procedural(ProceduralMedium),
}

impl Medium {
    /// Whether the medium emits anywhere (so the integrator must evaluate σa·Le).
    #[must_use]
    pub fn is_emissive(&self) -> bool {
        match self {
            Self::Homogeneous(m) => m.is_emissive(),
            Self::Grid(m) => m.is_emissive(),
            Self::Procedural(m) => m.is_emissive(),
        }
    }
    /// Whether a tentative collision can be a null one: false for a homogeneous medium
    /// without a null density, whose majorant is σt itself (at every wavelength, so the
    /// hero wavelength's collision is always real).
    #[must_use]
    pub fn has_null_collisions(&self) -> bool {
        match self {
            Self::Homogeneous(m) => m.has_null_density(),
            Self::Grid(_) | Self::Procedural(_) => true,
        }
    }
    /// σt where it is the same everywhere (a homogeneous medium), so that transmittance has
    /// the closed form exp(−σt·d); `None` for heterogeneous media.
    #[must_use]
    pub fn constant_sigma_t(&self, wl: &SampledWavelengths) -> Option<SampledSpectrum> {
        match self {
            Self::Homogeneous(m) => Some(m.sigma_t(wl)),
            Self::Grid(_) | Self::Procedural(_) => None,
        }
    }
    /// σa, and the properties a flight is tracked against, where absorption may be carried
    /// as the weight exp(−σa·t) while flights are tracked against σs alone (see `volpath`'s
    /// *Absorption as a weight*): a homogeneous medium that emits nothing (its source term
    /// σa·Le needs collisions at σa) and has no extra null density. The properties are
    /// σa = 0, the medium's σs and no emission; `None` for other media.
    #[must_use]
    pub fn absorption_as_weight(
        &self,
        wl: &SampledWavelengths,
    ) -> Option<(SampledSpectrum, MediumProperties)> {
        match self {
            Self::Homogeneous(m) if !m.is_emissive() && !m.has_null_density() => {
                let mp = m.sample_point(Vec3::ZERO, wl);
                Some((
                    mp.sigma_a,
                    MediumProperties {
                        sigma_a: SampledSpectrum::ZERO,
                        sigma_s: mp.sigma_s,
                        le: SampledSpectrum::ZERO,
                    },
                ))
            }
            _ => None,
        }
    }
    /// σt = σa + σs at render-space point `p` alone (what transmittance needs), without the
    /// albedo and emission lookups of [`Medium::sample_point`].
    #[must_use]
    pub fn sigma_t_point(&self, p: Vec3, wl: &SampledWavelengths) -> SampledSpectrum {
        match self {
            Self::Homogeneous(m) => m.sigma_t(wl),
            Self::Grid(m) => m.sigma_t_point(p, wl),
            Self::Procedural(m) => m.sigma_t_point(p, wl),
        }
    }
    /// The coefficients at render-space point `p`.
    #[must_use]
    pub fn sample_point(&self, p: Vec3, wl: &SampledWavelengths) -> MediumProperties {
        match self {
            Self::Homogeneous(m) => m.sample_point(p, wl),
            Self::Grid(m) => m.sample_point(p, wl),
            Self::Procedural(m) => m.sample_point(p, wl),
        }
    }
    /// Majorant segments covering `[0, t_max]` of the render-space `ray` (t in the ray's own
    /// parametrisation; `σ_maj` per unit of t only if `ray.d` is unit length, which
    /// [`crate::tracking::sample_t_maj`] ensures). Regions not covered have σt = 0.
    #[must_use]
    pub fn majorants(&self, ray: &Ray, t_max: f32, wl: &SampledWavelengths) -> MajorantIter<'_> {
        match self {
            Self::Homogeneous(m) => m.majorants(ray, t_max, wl),
            Self::Grid(m) => m.majorants(ray, t_max, wl),
            Self::Procedural(m) => m.majorants(ray, t_max, wl),
        }
    }
}

/// Checks that a spectrum parameter is finite and non-negative everywhere it can be; `what`
/// names the parameter in the message.
pub(crate) fn validate_spectrum(what: &str, s: &Spectrum) -> Result<(), String> {
    let bad = |detail: String| Err(format!("{what}: {detail}"));
    match s {
        Spectrum::Constant(v) => {
            if !(v.is_finite() && *v >= 0.0) {
                return bad(format!("expected a finite value >= 0, got {v}"));
            }
        }
        Spectrum::Rgb { scale, coeffs, .. } => {
            if !(scale.is_finite() && *scale >= 0.0) {
                return bad(format!("expected a finite RGB scale >= 0, got {scale}"));
            }
            // Jakob–Hanika uses ±∞ coefficients for exact 0 / 1, so only NaN is rejected.
            if coeffs.iter().any(|c| c.is_nan()) {
                return bad("RGB sigmoid coefficients are NaN".into());
            }
        }
        Spectrum::PiecewiseLinear { lambda, value } => {
            if lambda.len() != value.len() || lambda.is_empty() {
                return bad(
                    "piecewise-linear spectrum needs equally many (>0) λ and values".into(),
                );
            }
            if let Some(v) = value.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
                return bad(format!("expected finite values >= 0, got {v}"));
            }
        }
        Spectrum::Blackbody { temperature, scale } => {
            if !(temperature.is_finite() && *temperature >= 0.0) {
                return bad(format!(
                    "expected a finite temperature >= 0 K, got {temperature}"
                ));
            }
            if !(scale.is_finite() && *scale >= 0.0) {
                return bad(format!(
                    "expected a finite blackbody scale >= 0, got {scale}"
                ));
            }
        }
    }
    Ok(())
}

/// Checks a scalar parameter: finite and >= 0.
pub(crate) fn validate_non_negative(what: &str, v: f32) -> Result<(), String> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(format!("{what}: expected a finite value >= 0, got {v}"))
    }
}

#[cfg(test)]
mod tests;
