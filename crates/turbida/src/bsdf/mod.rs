//! Per-hit BSDFs in the local shading frame (z = shading normal), reproducing Mitsuba 3's
//! plugins (`diffuse`, `dielectric`, `thindielectric`, `roughdielectric`, `conductor`,
//! `roughconductor`, `plastic`, `roughplastic`, `null`, `twosided`).
//!
//! Conventions (see [`crate::conventions`]): both `wo` and `wi` point away from the surface;
//! `wo` towards the camera side, `wi` towards the light. Unlike Mitsuba's `eval`, [`Bsdf::f`]
//! does **not** include the cosine foreshortening |cos θi| (pbrt-v4 convention); the integrator
//! multiplies it. Mitsuba's `si.wi` is our `wo` and Mitsuba's `wo` is our `wi`.
//!
//! Delta lobes have `f = pdf = 0`; `sample_f` returns for them `pdf` = probability of choosing
//! that lobe and `f` = value·probability/|cos θi|, so that `f·|cos θi|/pdf` is the sample
//! weight (pbrt-v4).

mod conductor;
mod conductor_data;
mod dielectric;
mod diffuse;
pub mod fresnel;
pub mod ior;
pub mod microfacet;
mod plastic;
mod rough_conductor;
mod rough_dielectric;
mod rough_plastic;
mod thin_dielectric;

#[cfg(test)]
mod tests;

pub use conductor::ConductorBsdf;
pub use conductor_data::{conductor_names, lookup_conductor};
pub use dielectric::DielectricBsdf;
pub use diffuse::DiffuseBsdf;
pub use microfacet::{MicrofacetDistribution, MicrofacetType};
pub use plastic::PlasticBsdf;
pub use rough_conductor::RoughConductorBsdf;
pub use rough_dielectric::RoughDielectricBsdf;
pub use rough_plastic::{RoughPlasticBsdf, RoughPlasticTables};
pub use thin_dielectric::ThinDielectricBsdf;

use crate::math::{Vec2, Vec3};
use crate::spectrum::SampledSpectrum;
use std::ops::{BitAnd, BitOr, BitOrAssign};

/// What a path carries through a transmissive interface: radiance (camera paths) is
/// scaled by 1/η² on refraction, importance (light paths) is not (Veach 1997, §5.2).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TransportMode {
    /// Camera paths: transported quantity is radiance.
    Radiance,
    /// Light paths: transported quantity is importance.
    Importance,
}

/// Set of lobe properties (pbrt-v4 `BxDFFlags`, plus `NULL` for Mitsuba's index-matched
/// pass-through).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct BsdfFlags(pub u8);

impl BsdfFlags {
    /// No lobe.
    pub const UNSET: Self = Self(0);
    /// Scatters into the hemisphere of `wo`.
    pub const REFLECTION: Self = Self(1);
    /// Scatters into the opposite hemisphere.
    pub const TRANSMISSION: Self = Self(2);
    /// Lambertian-like lobe.
    pub const DIFFUSE: Self = Self(4);
    /// Rough (non-delta, non-diffuse) lobe.
    pub const GLOSSY: Self = Self(8);
    /// Dirac delta lobe.
    pub const SPECULAR: Self = Self(16);
    /// Straight pass-through with no change of direction (Mitsuba `BSDFFlags::Null`).
    pub const NULL: Self = Self(32);
    /// Delta reflection.
    pub const SPECULAR_REFLECTION: Self = Self(1 | 16);
    /// Delta transmission.
    pub const SPECULAR_TRANSMISSION: Self = Self(2 | 16);
    /// Diffuse reflection.
    pub const DIFFUSE_REFLECTION: Self = Self(1 | 4);
    /// Glossy reflection.
    pub const GLOSSY_REFLECTION: Self = Self(1 | 8);
    /// Glossy transmission.
    pub const GLOSSY_TRANSMISSION: Self = Self(2 | 8);

    /// Whether every bit of `other` is set.
    #[must_use]
    pub fn contains(self, other: Self) -> bool {
        self.0 & other.0 == other.0
    }
    /// Whether any bit of `other` is set.
    #[must_use]
    pub fn intersects(self, other: Self) -> bool {
        self.0 & other.0 != 0
    }
    /// Whether some lobe is diffuse or glossy, i.e. next-event estimation can help.
    #[must_use]
    pub fn is_non_specular(self) -> bool {
        self.intersects(Self::DIFFUSE | Self::GLOSSY)
    }
    /// Whether some lobe is a Dirac delta.
    #[must_use]
    pub fn is_specular(self) -> bool {
        self.intersects(Self::SPECULAR)
    }
}

impl BitOr for BsdfFlags {
    type Output = Self;
    fn bitor(self, o: Self) -> Self {
        Self(self.0 | o.0)
    }
}
impl BitOrAssign for BsdfFlags {
    fn bitor_assign(&mut self, o: Self) {
        self.0 |= o.0;
    }
}
impl BitAnd for BsdfFlags {
    type Output = Self;
    fn bitand(self, o: Self) -> Self {
        Self(self.0 & o.0)
    }
}

/// Result of [`Bsdf::sample_f`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BsdfSample {
    /// BSDF value (without |cos θi|); for delta lobes value·lobe probability/|cos θi|.
    pub f: SampledSpectrum,
    /// Sampled direction towards the light side (unit, local frame).
    pub wi: Vec3,
    /// Solid-angle pdf of `wi`; for delta lobes the probability of the chosen lobe.
    pub pdf: f32,
    /// Properties of the sampled lobe.
    pub flags: BsdfFlags,
    /// Relative IOR η_t/η_i of a sampled transmission, 1 otherwise (pbrt-v4 `BSDFSample::eta`).
    pub eta: f32,
}

impl BsdfSample {
    /// The Monte Carlo weight `f·|cos θi|/pdf`.
    #[must_use]
    pub fn weight(&self) -> SampledSpectrum {
        if self.pdf > 0.0 {
            self.f * (self.wi.z.abs() / self.pdf)
        } else {
            SampledSpectrum::ZERO
        }
    }
}

/// A BSDF evaluated at one hit for the path's wavelengths (textures already looked up).
#[derive(Clone, Debug)]
pub enum Bsdf {
    /// Mitsuba `diffuse`.
    Diffuse(DiffuseBsdf),
    /// Mitsuba `dielectric`.
    Dielectric(DielectricBsdf),
    /// Mitsuba `thindielectric`.
    ThinDielectric(ThinDielectricBsdf),
    /// Mitsuba `roughdielectric`.
    RoughDielectric(RoughDielectricBsdf),
    /// Mitsuba `conductor`.
    Conductor(ConductorBsdf),
    /// Mitsuba `roughconductor`.
    RoughConductor(RoughConductorBsdf),
    /// Mitsuba `plastic`.
    Plastic(PlasticBsdf),
    /// Mitsuba `roughplastic`.
    RoughPlastic(RoughPlasticBsdf),
    /// Mitsuba `null`: the integrator continues the ray unchanged; `f`, `pdf` are 0.
    Null,
    /// Mitsuba `twosided` with one nested BSDF used on both sides.
    TwoSided(Box<Bsdf>),
}

/// Mirror a local direction to the upper hemisphere (for `twosided`).
fn flip_z(w: Vec3) -> Vec3 {
    Vec3::new(w.x, w.y, -w.z)
}

impl Bsdf {
    /// BSDF value for the pair (`wo`, `wi`), without the |cos θi| factor.
    #[must_use]
    pub fn f(&self, wo: Vec3, wi: Vec3, mode: TransportMode) -> SampledSpectrum {
        match self {
            Self::Diffuse(b) => b.f(wo, wi),
            Self::Dielectric(_) | Self::ThinDielectric(_) | Self::Conductor(_) | Self::Null => {
                SampledSpectrum::ZERO
            }
            Self::RoughDielectric(b) => b.f(wo, wi, mode),
            Self::RoughConductor(b) => b.f(wo, wi),
            Self::Plastic(b) => b.f(wo, wi),
            Self::RoughPlastic(b) => b.f(wo, wi),
            // Mitsuba `twosided`: the back side is the front side seen from below.
            Self::TwoSided(b) if wo.z < 0.0 => b.f(flip_z(wo), flip_z(wi), mode),
            Self::TwoSided(b) => b.f(wo, wi, mode),
        }
    }

    /// Sample `wi` given `wo`, one number `uc` to choose a lobe and `u` for the direction.
    #[must_use]
    pub fn sample_f(&self, wo: Vec3, uc: f32, u: Vec2, mode: TransportMode) -> Option<BsdfSample> {
        match self {
            Self::Diffuse(b) => b.sample_f(wo, u),
            Self::Dielectric(b) => b.sample_f(wo, uc, mode),
            Self::ThinDielectric(b) => b.sample_f(wo, uc),
            Self::RoughDielectric(b) => b.sample_f(wo, uc, u, mode),
            Self::Conductor(b) => b.sample_f(wo),
            Self::RoughConductor(b) => b.sample_f(wo, u),
            Self::Plastic(b) => b.sample_f(wo, uc, u),
            Self::RoughPlastic(b) => b.sample_f(wo, uc, u),
            Self::Null => None,
            Self::TwoSided(b) if wo.z < 0.0 => {
                let mut s = b.sample_f(flip_z(wo), uc, u, mode)?;
                s.wi = flip_z(s.wi);
                Some(s)
            }
            Self::TwoSided(b) => b.sample_f(wo, uc, u, mode),
        }
    }

    /// The two outcomes of [`Self::sample_f`]'s lobe choice where one is a delta reflection
    /// (smooth `dielectric`, `thindielectric`, `plastic`): the reflection, with the
    /// probability P of choosing it in its `pdf`, and the other lobe's sample for `u` as
    /// `sample_f` gives it (chosen with probability 1 − P), so that a path may follow both
    /// instead of choosing one. `None` for other BSDFs and where one lobe has probability 1
    /// (total internal reflection).
    #[must_use]
    pub fn split_lobes(
        &self,
        wo: Vec3,
        u: Vec2,
        mode: TransportMode,
    ) -> Option<(BsdfSample, BsdfSample)> {
        let (r, o) = match self {
            Self::Dielectric(b) => (b.sample_f(wo, 0.0, mode)?, b.sample_f(wo, 1.0, mode)?),
            Self::ThinDielectric(b) => (b.sample_f(wo, 0.0)?, b.sample_f(wo, 1.0)?),
            Self::Plastic(b) => (b.sample_f(wo, 0.0, u)?, b.sample_f(wo, 1.0, u)?),
            Self::TwoSided(b) if wo.z < 0.0 => {
                let (mut r, mut o) = b.split_lobes(flip_z(wo), u, mode)?;
                r.wi = flip_z(r.wi);
                o.wi = flip_z(o.wi);
                return Some((r, o));
            }
            Self::TwoSided(b) => return b.split_lobes(wo, u, mode),
            _ => return None,
        };
        (r.flags == BsdfFlags::SPECULAR_REFLECTION && o.flags != r.flags && r.pdf < 1.0)
            .then_some((r, o))
    }

    /// Solid-angle density with which [`Bsdf::sample_f`] produces `wi` (0 for delta lobes).
    #[must_use]
    pub fn pdf(&self, wo: Vec3, wi: Vec3, mode: TransportMode) -> f32 {
        match self {
            Self::Diffuse(b) => b.pdf(wo, wi),
            Self::Dielectric(_) | Self::ThinDielectric(_) | Self::Conductor(_) | Self::Null => 0.0,
            Self::RoughDielectric(b) => b.pdf(wo, wi),
            Self::RoughConductor(b) => b.pdf(wo, wi),
            Self::Plastic(b) => b.pdf(wo, wi),
            Self::RoughPlastic(b) => b.pdf(wo, wi),
            Self::TwoSided(b) if wo.z < 0.0 => b.pdf(flip_z(wo), flip_z(wi), mode),
            Self::TwoSided(b) => b.pdf(wo, wi, mode),
        }
    }

    /// The lobes this BSDF has (so the integrator can skip NEE on purely specular ones).
    #[must_use]
    pub fn flags(&self) -> BsdfFlags {
        match self {
            Self::Diffuse(_) => BsdfFlags::DIFFUSE_REFLECTION,
            Self::Dielectric(_) => {
                BsdfFlags::SPECULAR_REFLECTION | BsdfFlags::SPECULAR_TRANSMISSION
            }
            Self::ThinDielectric(_) => {
                BsdfFlags::SPECULAR_REFLECTION | BsdfFlags::SPECULAR_TRANSMISSION | BsdfFlags::NULL
            }
            Self::RoughDielectric(_) => {
                BsdfFlags::GLOSSY_REFLECTION | BsdfFlags::GLOSSY_TRANSMISSION
            }
            Self::Conductor(_) => BsdfFlags::SPECULAR_REFLECTION,
            Self::RoughConductor(_) => BsdfFlags::GLOSSY_REFLECTION,
            Self::Plastic(_) => BsdfFlags::SPECULAR_REFLECTION | BsdfFlags::DIFFUSE_REFLECTION,
            Self::RoughPlastic(_) => BsdfFlags::GLOSSY_REFLECTION | BsdfFlags::DIFFUSE_REFLECTION,
            Self::Null => BsdfFlags::NULL,
            Self::TwoSided(b) => b.flags(),
        }
    }

    /// Transmittance of the straight-through (`NULL`) part for a ray along `-wo`, which a
    /// volumetric integrator's shadow rays apply when they cross this surface (Mitsuba
    /// `eval_null_transmission`): 1 for `null`, Mitsuba's `thindielectric` transmittance,
    /// 0 otherwise.
    #[must_use]
    pub fn null_transmission(&self, wo: Vec3) -> SampledSpectrum {
        match self {
            Self::Null => SampledSpectrum::ONE,
            Self::ThinDielectric(b) => b.null_transmission(wo),
            Self::TwoSided(b) => b.null_transmission(if wo.z < 0.0 { flip_z(wo) } else { wo }),
            _ => SampledSpectrum::ZERO,
        }
    }
}
