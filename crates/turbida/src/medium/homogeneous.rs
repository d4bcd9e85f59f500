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

/// The key (the medium's [`HomogeneousMedium::id`], the wavelengths' bits) and value of the
/// last [`HomogeneousMedium::coefficients`] on this thread.
type CoefficientMemo = Option<((u64, [u32; 4]), SampledSpectrum, SampledSpectrum)>;

thread_local! {
    static LAST: std::cell::Cell<CoefficientMemo> = const { std::cell::Cell::new(None) };
}

/// Ids of media for the memo: unique per process, so a medium of a later scene (which may
/// live at a freed medium's address) never reads an earlier one's coefficients.
static NEXT_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

fn next_id() -> u64 {
    NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

/// A medium with constant coefficients and unbounded extent (shapes bound it).
#[derive(Clone, Debug)]
pub struct HomogeneousMedium {
    /// Set with the coefficients, which never change afterwards (clones share them).
    id: u64,
    coefficients: Coefficients,
    scale: f32,
    le: Option<Spectrum>,
    /// Extra null density added to the majorant (1/scene-unit).
    sigma_n: f32,
    /// (σa, σs) when both are the same at every wavelength (the common grey fog): read at
    /// every collision, they are then not sampled from their spectra (the same bits).
    grey: Option<(f32, f32)>,
}

/// Equal where the optical properties are (the memo's id aside).
impl PartialEq for HomogeneousMedium {
    fn eq(&self, other: &Self) -> bool {
        self.coefficients == other.coefficients
            && self.scale == other.scale
            && self.le == other.le
            && self.sigma_n == other.sigma_n
            && self.grey == other.grey
    }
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
            id: next_id(),
            coefficients,
            scale,
            le: None,
            sigma_n: 0.0,
            grey: None,
        }
        .with_grey())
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
            id: next_id(),
            coefficients,
            scale,
            le: None,
            sigma_n: 0.0,
            grey: None,
        }
        .with_grey())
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
    /// Fills in [`Self::grey`] if the coefficients do not depend on λ.
    fn with_grey(mut self) -> Self {
        let grey = match &self.coefficients {
            Coefficients::AbsorptionScattering { sigma_a, sigma_s } => {
                sigma_a.is_grey() && sigma_s.is_grey()
            }
            Coefficients::ExtinctionAlbedo { sigma_t, albedo } => {
                sigma_t.is_grey() && albedo.is_grey()
            }
        };
        self.grey = None;
        if grey {
            let (a, s) = self.coefficients(&SampledWavelengths::fixed([550.0; 4]));
            self.grey = Some((a[0], s[0]));
        }
        self
    }
    fn coefficients(&self, wl: &SampledWavelengths) -> (SampledSpectrum, SampledSpectrum) {
        if let Some((a, s)) = self.grey {
            return (SampledSpectrum::splat(a), SampledSpectrum::splat(s));
        }
        // A path asks for the same medium's coefficients at the same wavelengths at every
        // collision, majorant and shadow ray: the last answer is kept per thread, keyed by
        // the medium and the wavelengths' bits. Render instructions (32², 16 spp):
        // homo_emitter_inside_medium −4.1 %, homo_dielectric_envmap −4.7 %; the same bits.
        let key = (self.id, wl.lambda.map(f32::to_bits));
        LAST.with(|last| {
            if let Some((k, a, s)) = last.get()
                && k == key
            {
                return (a, s);
            }
            let (a, s) = self.sampled_coefficients(wl);
            last.set(Some((key, a, s)));
            (a, s)
        })
    }
    /// (σa, σs) at the path's wavelengths, computed.
    fn sampled_coefficients(&self, wl: &SampledWavelengths) -> (SampledSpectrum, SampledSpectrum) {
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
    /// Whether the majorant carries a null density (`with_null_density` > 0).
    #[must_use]
    pub fn has_null_density(&self) -> bool {
        self.sigma_n > 0.0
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Pcg32;
    use crate::spectrum::RgbKind;

    /// The per-thread memo of the coefficients answers each medium with its own values:
    /// media queried in turn at the same wavelengths, a medium built where a dropped one
    /// lived, and new wavelengths.
    #[test]
    fn the_coefficient_memo_never_answers_for_another_medium() {
        let medium = |r: f32| {
            HomogeneousMedium::from_sigma_t_albedo(
                Spectrum::Constant(2.0),
                Spectrum::from_rgb([r, 0.5, 0.2], RgbKind::Albedo),
                1.0,
            )
            .unwrap()
        };
        let wl = SampledWavelengths::fixed([450.0, 520.0, 610.0, 700.0]);
        let wl2 = SampledWavelengths::fixed([455.0, 520.0, 610.0, 700.0]);
        let (a, b) = (medium(0.9), medium(0.1));
        for _ in 0..3 {
            for m in [&a, &b] {
                for w in [&wl, &wl2] {
                    assert_eq!(m.coefficients(w), m.sampled_coefficients(w));
                }
            }
        }
        assert_ne!(a.coefficients(&wl), b.coefficients(&wl));
        // Boxes freed and allocated in turn tend to reuse one address.
        for k in 0..8 {
            let m = Box::new(medium(0.1 + 0.1 * k as f32));
            assert_eq!(
                m.coefficients(&wl),
                m.sampled_coefficients(&wl),
                "medium {k}"
            );
        }
        // Clones share the id and the coefficients.
        let c = a.clone();
        assert_eq!(c.coefficients(&wl), a.sampled_coefficients(&wl));
    }

    /// The precomputed grey coefficients are the bits the spectra give at every wavelength,
    /// and coloured media are not taken for grey.
    #[test]
    fn grey_coefficients_equal_the_sampled_spectra() {
        const N_WAVELENGTH_SETS: usize = 200;
        let grey_rgb = |v: f32, kind| Spectrum::from_rgb([v; 3], kind);
        let media = [
            HomogeneousMedium::from_sigma_t_albedo(
                grey_rgb(1.0, RgbKind::Unbounded),
                grey_rgb(0.9, RgbKind::Albedo),
                2.0,
            ),
            HomogeneousMedium::from_sigma_t_albedo(
                Spectrum::Constant(3.0),
                grey_rgb(0.37, RgbKind::Albedo),
                1.5,
            ),
            HomogeneousMedium::from_sigma_a_s(
                Spectrum::Constant(0.2),
                grey_rgb(4.5, RgbKind::Unbounded),
                1.0,
            ),
            HomogeneousMedium::from_sigma_t_albedo(
                Spectrum::Constant(1.0),
                Spectrum::from_rgb([0.99, 0.5, 0.5], RgbKind::Albedo),
                3.0,
            ),
        ];
        let mut rng = Pcg32::new(23, 0);
        for (k, m) in media.into_iter().enumerate() {
            let m = m.unwrap();
            assert_eq!(m.grey.is_some(), k < 3, "medium {k}");
            let slow = HomogeneousMedium {
                grey: None,
                ..m.clone()
            };
            for _ in 0..N_WAVELENGTH_SETS {
                let wl = SampledWavelengths::sample_visible(rng.uniform());
                let (a, b) = (m.coefficients(&wl), slow.coefficients(&wl));
                for i in 0..4 {
                    assert_eq!(a.0[i].to_bits(), b.0[i].to_bits(), "medium {k}");
                    assert_eq!(a.1[i].to_bits(), b.1[i].to_bits(), "medium {k}");
                }
            }
        }
        assert!(!Spectrum::from_rgb([0.5; 3], RgbKind::Illuminant).is_grey());
    }
}
