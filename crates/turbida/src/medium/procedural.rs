//! Procedural medium: σa = `scale·density(p)·sigma_a(λ)`, σs = `scale·density(p)·sigma_s(λ)`
//! inside a medium-space box, vacuum outside (pbrt-v4 `CloudMedium` shape), optional
//! constant emission Le; bounded by its own [`MajorantGrid`] of the density's conservative
//! cell maxima ([`Density::max_over`]).

use super::height_fog::HeightFog;
use super::majorant::MajorantGrid;
use super::noise::FbmNoise;
use super::plasma::Plasma;
use super::{MajorantIter, MediumProperties, validate_non_negative, validate_spectrum};
use crate::math::{Bounds3, Ray, Transform};
use crate::spectrum::{SampledSpectrum, SampledWavelengths, Spectrum};
use glam::Vec3;

/// A procedural density source (closed family; each variant in its own file).
#[derive(Clone, Debug, PartialEq)]
pub enum Density {
    /// fBm of Perlin or Worley noise.
    Noise(FbmNoise),
    /// Exponential height fog a·e^(−b·h).
    HeightFog(HeightFog),
    /// Diamond–square plasma fractal.
    Plasma(Plasma),
    /// A cumulus cloud (puff envelope eroded by Worley fBm).
    Cumulus(super::cumulus::Cumulus),
}

impl Density {
    /// Density at medium-space `p`.
    #[must_use]
    pub fn eval(&self, p: Vec3) -> f32 {
        match self {
            Self::Noise(d) => d.density(p),
            Self::HeightFog(d) => d.density(p),
            Self::Plasma(d) => d.density(p),
            Self::Cumulus(d) => d.density(p),
        }
    }
    /// A conservative maximum over a medium-space box (see each variant's docs).
    #[must_use]
    pub fn max_over(&self, b: Bounds3) -> f32 {
        match self {
            Self::Noise(d) => d.max_over(b),
            Self::HeightFog(d) => d.max_over(b),
            Self::Plasma(d) => d.max_over(b),
            Self::Cumulus(d) => d.max_over(b),
        }
    }
}

/// A medium whose density is computed, not stored.
#[derive(Clone, Debug, PartialEq)]
pub struct ProceduralMedium {
    density: Density,
    sigma_a: Spectrum,
    sigma_s: Spectrum,
    scale: f32,
    le: Option<Spectrum>,
    bounds: Bounds3,
    render_from_medium: Transform,
    medium_from_render: Transform,
    majorant: MajorantGrid,
}

impl ProceduralMedium {
    /// Validated medium over medium-space `bounds`, σ per unit density `sigma_a`, `sigma_s`,
    /// times `scale`; `majorant_res` cells (16³ is pbrt's default).
    pub fn new(
        density: Density,
        sigma_a: Spectrum,
        sigma_s: Spectrum,
        scale: f32,
        bounds: Bounds3,
        render_from_medium: Transform,
        majorant_res: [usize; 3],
    ) -> Result<Self, String> {
        validate_spectrum("procedural medium sigma_a", &sigma_a)?;
        validate_spectrum("procedural medium sigma_s", &sigma_s)?;
        validate_non_negative("procedural medium scale", scale)?;
        if !bounds.diagonal().is_finite() || !super::majorant::has_positive_extent(&bounds) {
            return Err(format!(
                "procedural medium bounds: expected a finite box of positive extent, got {bounds:?}"
            ));
        }
        let majorant =
            MajorantGrid::from_cell_bound(majorant_res, bounds, |b| density.max_over(b))?;
        let medium_from_render = render_from_medium.inverse();
        Ok(Self {
            density,
            sigma_a,
            sigma_s,
            scale,
            le: None,
            bounds,
            render_from_medium,
            medium_from_render,
            majorant,
        })
    }
    /// The same medium emitting radiance `le` (source term σa·Le).
    pub fn with_emission(mut self, le: Spectrum) -> Result<Self, String> {
        validate_spectrum("procedural medium emission Le", &le)?;
        self.le = Some(le);
        Ok(self)
    }
    /// The density source.
    #[must_use]
    pub fn density(&self) -> &Density {
        &self.density
    }
    /// The majorant grid (in density units).
    #[must_use]
    pub fn majorant_grid(&self) -> &MajorantGrid {
        &self.majorant
    }
    /// Medium space → render space.
    #[must_use]
    pub fn render_from_medium(&self) -> &Transform {
        &self.render_from_medium
    }
    /// Whether Le is non-zero.
    #[must_use]
    pub fn is_emissive(&self) -> bool {
        self.le.as_ref().is_some_and(|le| le.max_value() > 0.0)
    }
    /// σt at render-space `p` (zero outside the bounds), as [`Self::sample_point`]'s σa + σs.
    #[must_use]
    pub fn sigma_t_point(&self, p: Vec3, wl: &SampledWavelengths) -> SampledSpectrum {
        let p = self.medium_from_render.point(p);
        if !self.bounds.contains(p) {
            return SampledSpectrum::ZERO;
        }
        let d = self.scale * self.density.eval(p);
        d * self.sigma_a.sample(wl) + d * self.sigma_s.sample(wl)
    }
    /// The coefficients at render-space `p` (zero outside the bounds).
    #[must_use]
    pub fn sample_point(&self, p: Vec3, wl: &SampledWavelengths) -> MediumProperties {
        let p = self.medium_from_render.point(p);
        if !self.bounds.contains(p) {
            return MediumProperties::default();
        }
        let d = self.scale * self.density.eval(p);
        MediumProperties {
            sigma_a: d * self.sigma_a.sample(wl),
            sigma_s: d * self.sigma_s.sample(wl),
            le: self
                .le
                .as_ref()
                .map_or(SampledSpectrum::ZERO, |le| le.sample(wl)),
        }
    }
    /// DDA segments through the majorant grid.
    #[must_use]
    pub fn majorants(&self, ray: &Ray, t_max: f32, wl: &SampledWavelengths) -> MajorantIter<'_> {
        let ray_m = Ray::new(
            self.medium_from_render.point(ray.o),
            self.medium_from_render.vector(ray.d),
        );
        let unit =
            self.scale * (self.sigma_a.sample(wl) + self.sigma_s.sample(wl)) * ray.d.length();
        MajorantIter::dda(self.majorant.dda(&ray_m, t_max, unit))
    }
}
