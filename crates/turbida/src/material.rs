//! Scene-level materials: Mitsuba 3 BSDF plugins with their parameters and textures.
//! [`Material::bsdf`] looks the textures up at a hit and returns the per-hit [`Bsdf`].
//!
//! Parameter names and defaults are Mitsuba's (`Default` impls of the `*Params` structs).
//! IORs are given as numbers; resolve Mitsuba's names with [`crate::bsdf::ior::lookup_ior`].

use crate::bsdf::fresnel::fresnel_diffuse_reflectance;
use crate::bsdf::{
    Bsdf, ConductorBsdf, DielectricBsdf, DiffuseBsdf, MicrofacetDistribution, MicrofacetType,
    PlasticBsdf, RoughConductorBsdf, RoughDielectricBsdf, RoughPlasticBsdf, RoughPlasticTables,
    ThinDielectricBsdf,
};
use crate::math::Vec2;
use crate::spectrum::{SampledWavelengths, Spectrum};
use crate::texture::Texture;
use std::sync::Arc;

/// Mitsuba's default interior IOR of dielectrics ("bk7").
pub const BK7_IOR: f32 = 1.5046;
/// Mitsuba's default exterior IOR ("air").
pub const AIR_IOR: f32 = 1.000_277;
/// Mitsuba's default interior IOR of plastics ("polypropylene").
pub const POLYPROPYLENE_IOR: f32 = 1.49;

/// Parameters of `dielectric` and `thindielectric`.
#[derive(Clone, Debug, PartialEq)]
pub struct DielectricParams {
    /// Interior IOR (default bk7, 1.5046).
    pub int_ior: f32,
    /// Exterior IOR (default air, 1.000277).
    pub ext_ior: f32,
    /// Reflection multiplier (default 1).
    pub specular_reflectance: Texture,
    /// Transmission multiplier (default 1).
    pub specular_transmittance: Texture,
}

impl Default for DielectricParams {
    fn default() -> Self {
        Self {
            int_ior: BK7_IOR,
            ext_ior: AIR_IOR,
            specular_reflectance: 1.0.into(),
            specular_transmittance: 1.0.into(),
        }
    }
}

/// Roughness parameters shared by the rough plugins.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Roughness {
    /// "beckmann" (default) or "ggx".
    pub distribution: MicrofacetType,
    /// Roughness along the tangent (Mitsuba `alpha_u`, or `alpha`; default 0.1).
    pub alpha_u: f32,
    /// Roughness along the bitangent (Mitsuba `alpha_v`, or `alpha`; default 0.1).
    pub alpha_v: f32,
    /// Visible-normal sampling (default true).
    pub sample_visible: bool,
}

impl Default for Roughness {
    fn default() -> Self {
        Self {
            distribution: MicrofacetType::Beckmann,
            alpha_u: 0.1,
            alpha_v: 0.1,
            sample_visible: true,
        }
    }
}

/// Parameters of `conductor` and `roughconductor`.
#[derive(Clone, Debug, PartialEq)]
pub struct ConductorParams {
    /// Real part of the IOR (default from material "none": 0).
    pub eta: Spectrum,
    /// Imaginary part (default from material "none": 1).
    pub k: Spectrum,
    /// Reflectance multiplier (default 1).
    pub specular_reflectance: Texture,
}

impl Default for ConductorParams {
    fn default() -> Self {
        Self {
            eta: Spectrum::Constant(0.0),
            k: Spectrum::Constant(1.0),
            specular_reflectance: 1.0.into(),
        }
    }
}

/// Parameters of `plastic` and `roughplastic`.
#[derive(Clone, Debug, PartialEq)]
pub struct PlasticParams {
    /// Base reflectance (default 0.5).
    pub diffuse_reflectance: Texture,
    /// Coating reflection multiplier (default 1).
    pub specular_reflectance: Texture,
    /// Interior IOR (default polypropylene, 1.49).
    pub int_ior: f32,
    /// Exterior IOR (default air).
    pub ext_ior: f32,
    /// Mitsuba `nonlinear` (default false).
    pub nonlinear: bool,
}

impl Default for PlasticParams {
    fn default() -> Self {
        Self {
            diffuse_reflectance: 0.5.into(),
            specular_reflectance: 1.0.into(),
            int_ior: POLYPROPYLENE_IOR,
            ext_ior: AIR_IOR,
            nonlinear: false,
        }
    }
}

/// A surface material (closed family of Mitsuba BSDF plugins).
#[derive(Clone, Debug, PartialEq)]
pub enum Material {
    /// Mitsuba `diffuse`.
    Diffuse {
        /// Reflectance (default 0.5).
        reflectance: Texture,
    },
    /// Mitsuba `dielectric`.
    Dielectric(DielectricParams),
    /// Mitsuba `thindielectric`.
    ThinDielectric(DielectricParams),
    /// Mitsuba `roughdielectric`.
    RoughDielectric(DielectricParams, Roughness),
    /// Mitsuba `conductor`.
    Conductor(ConductorParams),
    /// Mitsuba `roughconductor`.
    RoughConductor(ConductorParams, Roughness),
    /// Mitsuba `plastic`.
    Plastic(PlasticParams, PlasticDerived),
    /// Mitsuba `roughplastic` (isotropic: `alpha_u` is used).
    RoughPlastic(PlasticParams, Roughness, PlasticDerived),
    /// Mitsuba `null`.
    Null,
    /// Mitsuba `twosided` with one nested material.
    TwoSided(Box<Material>),
}

/// Quantities Mitsuba precomputes for plastics.
#[derive(Clone, Debug, PartialEq)]
pub struct PlasticDerived {
    /// mean(specular)/(mean(diffuse) + mean(specular)).
    pub specular_sampling_weight: f32,
    /// F_dr(1/η) for `plastic`.
    pub fdr_int: f32,
    /// Coating tables for `roughplastic`.
    pub tables: Option<Arc<RoughPlasticTables>>,
}

fn check_ior(int_ior: f32, ext_ior: f32) -> Result<(), String> {
    for (name, v) in [("int_ior", int_ior), ("ext_ior", ext_ior)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(format!("{name}: expected a finite IOR > 0, got {v}"));
        }
    }
    Ok(())
}

fn check_roughness(r: &Roughness) -> Result<(), String> {
    for (name, v) in [("alpha_u", r.alpha_u), ("alpha_v", r.alpha_v)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(format!("{name}: expected a finite roughness > 0, got {v}"));
        }
    }
    Ok(())
}

fn check_dielectric(p: &DielectricParams) -> Result<(), String> {
    check_ior(p.int_ior, p.ext_ior)?;
    p.specular_reflectance
        .validate_non_negative("specular_reflectance")?;
    p.specular_transmittance
        .validate_non_negative("specular_transmittance")
}

fn check_conductor(p: &ConductorParams) -> Result<(), String> {
    for (name, s) in [("eta", &p.eta), ("k", &p.k)] {
        Texture::Constant(s.clone()).validate_non_negative(name)?;
    }
    p.specular_reflectance
        .validate_non_negative("specular_reflectance")
}

fn plastic_derived(p: &PlasticParams, rough: Option<&Roughness>) -> Result<PlasticDerived, String> {
    check_ior(p.int_ior, p.ext_ior)?;
    p.diffuse_reflectance
        .validate_non_negative("diffuse_reflectance")?;
    p.specular_reflectance
        .validate_non_negative("specular_reflectance")?;
    let eta = p.int_ior / p.ext_ior;
    let (d, s) = (p.diffuse_reflectance.mean(), p.specular_reflectance.mean());
    let specular_sampling_weight = if d + s > 0.0 { s / (d + s) } else { 0.5 };
    let tables = rough.map(|r| {
        let distr =
            MicrofacetDistribution::new(r.distribution, r.alpha_u, r.alpha_u, r.sample_visible);
        Arc::new(RoughPlasticTables::new(&distr, eta))
    });
    Ok(PlasticDerived {
        specular_sampling_weight,
        fdr_int: fresnel_diffuse_reflectance(1.0 / eta),
        tables,
    })
}

impl Material {
    /// Mitsuba `diffuse`.
    pub fn diffuse(reflectance: Texture) -> Result<Self, String> {
        reflectance.validate_non_negative("reflectance")?;
        Ok(Self::Diffuse { reflectance })
    }
    /// Mitsuba `dielectric`.
    pub fn dielectric(p: DielectricParams) -> Result<Self, String> {
        check_dielectric(&p)?;
        Ok(Self::Dielectric(p))
    }
    /// Mitsuba `thindielectric`.
    pub fn thin_dielectric(p: DielectricParams) -> Result<Self, String> {
        check_dielectric(&p)?;
        Ok(Self::ThinDielectric(p))
    }
    /// Mitsuba `roughdielectric`.
    pub fn rough_dielectric(p: DielectricParams, r: Roughness) -> Result<Self, String> {
        check_dielectric(&p)?;
        check_roughness(&r)?;
        Ok(Self::RoughDielectric(p, r))
    }
    /// Mitsuba `conductor`.
    pub fn conductor(p: ConductorParams) -> Result<Self, String> {
        check_conductor(&p)?;
        Ok(Self::Conductor(p))
    }
    /// Mitsuba `roughconductor`.
    pub fn rough_conductor(p: ConductorParams, r: Roughness) -> Result<Self, String> {
        check_conductor(&p)?;
        check_roughness(&r)?;
        Ok(Self::RoughConductor(p, r))
    }
    /// Mitsuba `plastic`.
    pub fn plastic(p: PlasticParams) -> Result<Self, String> {
        let d = plastic_derived(&p, None)?;
        Ok(Self::Plastic(p, d))
    }
    /// Mitsuba `roughplastic` (isotropic: `r.alpha_u` is Mitsuba's `alpha`). Tabulates the
    /// coating (a few ms).
    pub fn rough_plastic(p: PlasticParams, r: Roughness) -> Result<Self, String> {
        check_roughness(&r)?;
        let d = plastic_derived(&p, Some(&r))?;
        Ok(Self::RoughPlastic(p, r, d))
    }

    /// Whether this is Mitsuba's `null` (the integrator passes straight through).
    #[must_use]
    pub fn is_null(&self) -> bool {
        matches!(self, Self::Null)
    }

    /// The relative IOR η_int/η_ext of a smooth `dielectric` (also two-sided).
    #[must_use]
    pub fn smooth_dielectric_eta(&self) -> Option<f32> {
        match self {
            Self::Dielectric(p) => Some(p.int_ior / p.ext_ior),
            Self::TwoSided(m) => m.smooth_dielectric_eta(),
            _ => None,
        }
    }

    /// Whether this is a smooth `dielectric` (also two-sided): a delta reflection beside a
    /// delta refraction, so the refracted direction is known before the lobe is chosen.
    #[must_use]
    pub fn is_smooth_dielectric(&self) -> bool {
        match self {
            Self::Dielectric(_) => true,
            Self::TwoSided(m) => m.is_smooth_dielectric(),
            _ => false,
        }
    }

    /// Whether a shadow ray may pass through the surface: its BSDF's null transmission
    /// ([`Bsdf::null_transmission`]) is non-zero only for `null` and `thindielectric` (also
    /// two-sided); every other surface stops shadow rays.
    #[must_use]
    pub fn transmits_shadow_rays(&self) -> bool {
        match self {
            Self::Null | Self::ThinDielectric(_) => true,
            Self::TwoSided(m) => m.transmits_shadow_rays(),
            _ => false,
        }
    }

    /// The BSDF at surface coordinates `uv` for the path's wavelengths.
    #[must_use]
    pub fn bsdf(&self, uv: Vec2, wl: &SampledWavelengths) -> Bsdf {
        let distr = |r: &Roughness| {
            MicrofacetDistribution::new(r.distribution, r.alpha_u, r.alpha_v, r.sample_visible)
        };
        match self {
            Self::Diffuse { reflectance } => Bsdf::Diffuse(DiffuseBsdf {
                reflectance: reflectance.eval(uv, wl),
            }),
            Self::Dielectric(p) => Bsdf::Dielectric(DielectricBsdf {
                eta: p.int_ior / p.ext_ior,
                specular_reflectance: p.specular_reflectance.eval(uv, wl),
                specular_transmittance: p.specular_transmittance.eval(uv, wl),
            }),
            Self::ThinDielectric(p) => Bsdf::ThinDielectric(ThinDielectricBsdf {
                eta: p.int_ior / p.ext_ior,
                specular_reflectance: p.specular_reflectance.eval(uv, wl),
                specular_transmittance: p.specular_transmittance.eval(uv, wl),
            }),
            Self::RoughDielectric(p, r) => Bsdf::RoughDielectric(RoughDielectricBsdf {
                distr: distr(r),
                eta: p.int_ior / p.ext_ior,
                specular_reflectance: p.specular_reflectance.eval(uv, wl),
                specular_transmittance: p.specular_transmittance.eval(uv, wl),
            }),
            Self::Conductor(p) => Bsdf::Conductor(ConductorBsdf {
                eta: p.eta.sample(wl),
                k: p.k.sample(wl),
                specular_reflectance: p.specular_reflectance.eval(uv, wl),
            }),
            Self::RoughConductor(p, r) => Bsdf::RoughConductor(RoughConductorBsdf {
                distr: distr(r),
                eta: p.eta.sample(wl),
                k: p.k.sample(wl),
                specular_reflectance: p.specular_reflectance.eval(uv, wl),
            }),
            Self::Plastic(p, d) => Bsdf::Plastic(PlasticBsdf {
                diffuse_reflectance: p.diffuse_reflectance.eval(uv, wl),
                specular_reflectance: p.specular_reflectance.eval(uv, wl),
                eta: p.int_ior / p.ext_ior,
                fdr_int: d.fdr_int,
                specular_sampling_weight: d.specular_sampling_weight,
                nonlinear: p.nonlinear,
            }),
            Self::RoughPlastic(p, r, d) => Bsdf::RoughPlastic(RoughPlasticBsdf {
                distr: MicrofacetDistribution::new(
                    r.distribution,
                    r.alpha_u,
                    r.alpha_u,
                    r.sample_visible,
                ),
                diffuse_reflectance: p.diffuse_reflectance.eval(uv, wl),
                specular_reflectance: p.specular_reflectance.eval(uv, wl),
                eta: p.int_ior / p.ext_ior,
                tables: Arc::clone(
                    d.tables
                        .as_ref()
                        .expect("roughplastic tables built by its constructor"),
                ),
                specular_sampling_weight: d.specular_sampling_weight,
                nonlinear: p.nonlinear,
            }),
            Self::Null => Bsdf::Null,
            Self::TwoSided(m) => match m.bsdf(uv, wl) {
                // twosided(twosided(x)) = twosided(x); null stays null.
                b @ (Bsdf::TwoSided(_) | Bsdf::Null) => b,
                b => Bsdf::TwoSided(Box::new(b)),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constructors_validate() {
        let bad_ior = DielectricParams {
            int_ior: -1.0,
            ..Default::default()
        };
        assert!(
            Material::dielectric(bad_ior)
                .unwrap_err()
                .contains("int_ior")
        );
        let r = Roughness {
            alpha_v: 0.0,
            ..Default::default()
        };
        assert!(
            Material::rough_dielectric(DielectricParams::default(), r)
                .unwrap_err()
                .contains("alpha_v")
        );
        let p = PlasticParams {
            diffuse_reflectance: (-0.5).into(),
            ..Default::default()
        };
        assert!(
            Material::plastic(p)
                .unwrap_err()
                .contains("diffuse_reflectance")
        );
        let c = ConductorParams {
            eta: Spectrum::Constant(f32::NAN),
            ..Default::default()
        };
        assert!(Material::conductor(c).unwrap_err().contains("eta"));
        assert!(Material::diffuse(f32::INFINITY.into()).is_err());
        assert!(Material::Null.is_null() && !Material::diffuse(0.5.into()).unwrap().is_null());
    }

    #[test]
    fn plastic_sampling_weight_as_mitsuba() {
        // Mitsuba: s_mean/(d_mean + s_mean) = 1/(0.5 + 1) for the defaults.
        let Material::Plastic(_, d) = Material::plastic(PlasticParams::default()).unwrap() else {
            unreachable!()
        };
        assert!((d.specular_sampling_weight - 1.0 / 1.5).abs() < 1e-6);
    }
}
