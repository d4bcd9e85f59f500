//! Mitsuba `roughdielectric`: microfacet reflection and refraction at a rough interface
//! (Walter et al. 2007, "Microfacet Models for Refraction through Rough Surfaces", eqs. 20,
//! 21), with the 1/η² radiance scaling on refraction that Mitsuba adds in radiance mode.

use super::fresnel::{fresnel_dielectric, reflect_m, refract_m};
use super::microfacet::MicrofacetDistribution;
use super::{BsdfFlags, BsdfSample, TransportMode};
use crate::math::{Vec2, Vec3};
use crate::spectrum::SampledSpectrum;

/// Rough dielectric interface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoughDielectricBsdf {
    /// Microfacet distribution.
    pub distr: MicrofacetDistribution,
    /// Relative IOR η_int/η_ext.
    pub eta: f32,
    /// Multiplier of the reflected part.
    pub specular_reflectance: SampledSpectrum,
    /// Multiplier of the transmitted part.
    pub specular_transmittance: SampledSpectrum,
}

/// The generalised half vector (Walter et al. 2007, eq. 16) turned to the macro normal's side,
/// and the relative IOR η_t/η_i seen from `wo`'s side.
fn half_vector(wo: Vec3, wi: Vec3, eta: f32) -> (Vec3, f32, bool) {
    let reflect = wo.z * wi.z > 0.0;
    let eta_rel = if wo.z > 0.0 { eta } else { 1.0 / eta };
    let m = (wo + wi * if reflect { 1.0 } else { eta_rel }).normalize_or_zero();
    (if m.z < 0.0 { -m } else { m }, eta_rel, reflect)
}

impl RoughDielectricBsdf {
    /// The distribution that sampling uses: visible normals (the default, GGX and Beckmann)
    /// sample the distribution itself, whose weights G1(wi, m)·(1/η²) are bounded; only D·cos
    /// sampling (`sample_visible = false`) gets Walter et al.'s widened lobe (eq. 32
    /// discussion, factor 1.2 − 0.2√|cos θo|), as Mitsuba, to tame its weights.
    fn sampling_distr(&self, cos_o: f32) -> MicrofacetDistribution {
        if self.distr.samples_visible() {
            self.distr
        } else {
            self.distr.scaled(1.2 - 0.2 * cos_o.abs().sqrt())
        }
    }

    /// BSDF value, without |cos θi|.
    #[must_use]
    pub fn f(&self, wo: Vec3, wi: Vec3, mode: TransportMode) -> SampledSpectrum {
        if wo.z == 0.0 || wi.z == 0.0 {
            return SampledSpectrum::ZERO;
        }
        let (m, eta, reflect) = half_vector(wo, wi, self.eta);
        let d = self.distr.d(m);
        if d == 0.0 {
            return SampledSpectrum::ZERO;
        }
        let fr = fresnel_dielectric(wo.dot(m), self.eta).r;
        let g = self.distr.g(wo, wi, m);
        if reflect {
            self.specular_reflectance * (fr * d * g / (4.0 * wo.z.abs() * wi.z.abs()))
        } else {
            // Walter et al. 2007, eq. 21.
            let (o_m, i_m) = (wo.dot(m), wi.dot(m));
            let denom = (o_m + eta * i_m).powi(2);
            let value = (1.0 - fr) * d * g * eta * eta * o_m * i_m / (wo.z * wi.z * denom);
            let scale = if mode == TransportMode::Radiance {
                1.0 / (eta * eta)
            } else {
                1.0
            };
            self.specular_transmittance * (value * scale).abs()
        }
    }

    /// Solid-angle density of [`Self::sample_f`].
    #[must_use]
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        if wo.z == 0.0 || wi.z == 0.0 {
            return 0.0;
        }
        let (m, eta, reflect) = half_vector(wo, wi, self.eta);
        let (o_m, i_m) = (wo.dot(m), wi.dot(m));
        // Neither side may see the back of the microfacet.
        if o_m * wo.z <= 0.0 || i_m * wi.z <= 0.0 {
            return 0.0;
        }
        // Jacobian of the half-vector map (Walter et al. 2007, eqs. 14, 17).
        let dm_dwi = if reflect {
            1.0 / (4.0 * i_m)
        } else {
            eta * eta * i_m / (o_m + eta * i_m).powi(2)
        };
        let wo_up = if wo.z > 0.0 { wo } else { -wo };
        let fr = fresnel_dielectric(o_m, self.eta).r;
        let lobe = if reflect { fr } else { 1.0 - fr };
        self.sampling_distr(wo.z).pdf(wo_up, m) * lobe * dm_dwi.abs()
    }

    /// Sample a microfacet normal, then reflect with probability F or refract.
    #[must_use]
    pub fn sample_f(&self, wo: Vec3, uc: f32, u: Vec2, mode: TransportMode) -> Option<BsdfSample> {
        if wo.z == 0.0 {
            return None;
        }
        let wo_up = if wo.z > 0.0 { wo } else { -wo };
        let (m, _) = self.sampling_distr(wo.z).sample(wo_up, u)?;
        // D·cos sampling can pick a facet that `wo` sees from behind (visible normals never
        // do, up to rounding); refracting through it
        // would reach directions whose half vector is another, front-facing facet, outside
        // what `pdf` accounts for.
        if wo_up.dot(m) <= 0.0 {
            return None;
        }
        let fr = fresnel_dielectric(wo.dot(m), self.eta);
        let (wi, flags, eta) = if uc <= fr.r {
            (reflect_m(wo, m), BsdfFlags::GLOSSY_REFLECTION, 1.0)
        } else {
            (
                refract_m(wo, m, fr.cos_theta_t, fr.eta_ti),
                BsdfFlags::GLOSSY_TRANSMISSION,
                fr.eta_it,
            )
        };
        let wi = wi.try_normalize()?;
        // The sampled side must agree with the lobe (a microfacet can send light below the
        // horizon of the macro surface).
        let same_side = wi.z * wo.z > 0.0;
        if same_side != (flags == BsdfFlags::GLOSSY_REFLECTION) {
            return None;
        }
        let pdf = self.pdf(wo, wi);
        if pdf <= 0.0 {
            return None;
        }
        Some(BsdfSample {
            f: self.f(wo, wi, mode),
            wi,
            pdf,
            flags,
            eta,
        })
    }
}
