//! Volumetric emission Le: none, constant, an RGB radiance grid, or a temperature grid
//! turned into blackbody radiance.
//!
//! Le is radiance; the RTE source term is σa·Le (pbrt-v4; see [`super`] module docs).
//! Temperature grids follow pbrt-v4 `GridMedium` (`temperature`, `temperatureoffset`,
//! `temperaturescale`, `Lescale`): T = (grid − `offset)·temperature_scale`, and
//! Le(λ) = scale · B(λ, `T)/B(λ_peak`, T), Planck's law normalised to peak 1
//! ([`Spectrum::Blackbody`]), so the colour of fire comes from the Planck spectrum itself, not
//! from an RGB approximation. Temperatures at or below [`Emission::MIN_TEMPERATURE`] emit
//! nothing (pbrt-v4 uses the same 100 K cut-off).

use super::grid::{Filter, RgbGrid, VoxelGrid};
use super::{validate_non_negative, validate_spectrum};
use crate::spectrum::{SampledSpectrum, SampledWavelengths, Spectrum};
use glam::Vec3;

/// Emitted radiance of a medium.
#[derive(Clone, Debug, PartialEq, Default)]
pub enum Emission {
    /// No emission.
    #[default]
    None,
    /// The same Le everywhere in the medium.
    Constant(Spectrum),
    /// RGB radiance per voxel, upsampled with `RgbKind::Illuminant`, times `scale`.
    RgbGrid {
        /// The radiance grid (upsampled with `RgbKind::Illuminant`).
        grid: RgbGrid,
        /// Multiplier.
        scale: f32,
    },
    /// Blackbody radiance of a temperature grid (kelvin after offset and scale).
    Temperature {
        /// Raw temperature values.
        grid: VoxelGrid,
        /// Subtracted from the raw value (K).
        offset: f32,
        /// Multiplies the offset value, giving kelvin.
        temperature_scale: f32,
        /// Multiplier of the normalised Planck spectrum.
        scale: f32,
    },
}

impl Emission {
    /// Temperatures at or below this (K) do not emit (pbrt-v4 `GridMedium`).
    pub const MIN_TEMPERATURE: f32 = 100.0;

    /// Constant emission, validated.
    pub fn constant(le: Spectrum) -> Result<Self, String> {
        validate_spectrum("medium emission Le", &le)?;
        Ok(Self::Constant(le))
    }
    /// RGB radiance grid times `scale`, validated.
    pub fn rgb_grid(grid: RgbGrid, scale: f32) -> Result<Self, String> {
        validate_non_negative("medium emission scale", scale)?;
        Ok(Self::RgbGrid { grid, scale })
    }
    /// Temperature grid → blackbody, validated.
    pub fn temperature(
        grid: VoxelGrid,
        offset: f32,
        temperature_scale: f32,
        scale: f32,
    ) -> Result<Self, String> {
        if !offset.is_finite() {
            return Err(format!(
                "medium temperature offset: expected a finite value, got {offset}"
            ));
        }
        validate_non_negative("medium temperature scale", temperature_scale)?;
        validate_non_negative("medium emission scale", scale)?;
        Ok(Self::Temperature {
            grid,
            offset,
            temperature_scale,
            scale,
        })
    }
    /// Whether anything can be emitted.
    #[must_use]
    pub fn is_emissive(&self) -> bool {
        match self {
            Self::None => false,
            Self::Constant(s) => s.max_value() > 0.0,
            Self::RgbGrid { grid, scale } => *scale > 0.0 && grid.max_value() > 0.0,
            Self::Temperature {
                grid,
                offset,
                temperature_scale,
                scale,
            } => {
                *scale > 0.0
                    && (grid.max_value() - offset) * temperature_scale > Self::MIN_TEMPERATURE
            }
        }
    }
    /// Le at unit-cube point `u` of the medium's grid domain (ignored by `Constant`).
    #[must_use]
    pub fn le(&self, u: Vec3, wl: &SampledWavelengths, filter: Filter) -> SampledSpectrum {
        match self {
            Self::None => SampledSpectrum::ZERO,
            Self::Constant(s) => s.sample(wl),
            Self::RgbGrid { grid, scale } => *scale * grid.lookup(u, wl, filter),
            Self::Temperature {
                grid,
                offset,
                temperature_scale,
                scale,
            } => {
                // Interpolate the temperature, then evaluate Planck (pbrt-v4): interpolating
                // spectra instead would blend two colours rather than give the mid temperature.
                let temperature = (grid.lookup(u, filter) - offset) * temperature_scale;
                if temperature <= Self::MIN_TEMPERATURE {
                    return SampledSpectrum::ZERO;
                }
                Spectrum::Blackbody {
                    temperature,
                    scale: *scale,
                }
                .sample(wl)
            }
        }
    }
    /// Heap bytes held.
    #[must_use]
    pub fn heap_bytes(&self) -> usize {
        match self {
            Self::None | Self::Constant(_) => 0,
            Self::RgbGrid { grid, .. } => grid.heap_bytes(),
            Self::Temperature { grid, .. } => grid.heap_bytes(),
        }
    }
}
