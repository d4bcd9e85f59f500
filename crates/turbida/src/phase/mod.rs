//! Phase functions: the angular distribution of light scattered in a medium.
//!
//! # Angle convention (stated once, pinned by the `*_scatters_forward` tests)
//!
//! `wo` and `wi` both point *away* from the scattering point ([`crate::conventions`]): `wo`
//! towards where the path came from, `wi` towards the light. Light therefore propagates along
//! `−wi` before and along `wo` after the event, and the physical scattering angle Θ between
//! those propagation directions has
//!
//! ```text
//!     cos Θ = dot(−wi, wo) = −dot(wo, wi)        (Θ = 0, cos Θ = 1: forward, wi = −wo)
//! ```
//!
//! Every model below is written in the papers' variable μ = cos Θ (forward = +1, as in
//! Henyey & Greenstein 1941, Bohren & Huffman 1983 and miepython), so HG is
//! `(1 − g²)/(4π (1 + g² − 2gμ)^{3/2})` — the same function as pbrt-v4's
//! `HenyeyGreenstein(Dot(wo, wi), g)` with its `1 + g² + 2g·dot` form. g > 0 scatters forward,
//! and [`PhaseFunction::mean_cosine`] is g = ⟨cos Θ⟩ = −⟨dot(wo, wi)⟩. Tabulated data
//! ([`Tabulated`]) is given against cos Θ too.

// The docs write the papers' symbols (g_HG, w_D, S₁) as plain math, not as code.
#![allow(clippy::doc_markdown)]

mod cornette_shanks;
mod draine;
mod hg;
mod isotropic;
mod jendersie_deon;
pub mod mie;
mod nishita;
mod rayleigh;
pub(crate) mod tabulated;
mod two_lobe_hg;

#[cfg(test)]
mod test_util;

pub use cornette_shanks::CornetteShanks;
pub use draine::Draine;
pub use hg::HenyeyGreenstein;
pub use jendersie_deon::JendersieDeon;
pub use tabulated::{Tabulated, scattering_cosine_grid};
pub use two_lobe_hg::TwoLobeHg;

use crate::math::{Frame, PI, Vec2, Vec3};
use crate::spectrum::{SampledSpectrum, SampledWavelengths};
use std::sync::Arc;

/// A direction sampled from a phase function.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhaseSample {
    /// The sampled direction, pointing away from the scattering point.
    pub wi: Vec3,
    /// The phase function's value p(wo, wi) at each of the path's wavelengths (1/sr).
    pub p: SampledSpectrum,
    /// The density of `wi` per steradian.
    pub pdf: f32,
}

/// The scattering angle of a pair of directions, as cos Θ together with 1 − cos Θ and
/// 1 + cos Θ computed from |wo + wi|² and |wo − wi|² without cancellation, so that lobes as
/// narrow as g = 0.999 (width ~(1 − g)² in 1 − cos Θ) still evaluate to f32 precision.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScatteringCosine {
    /// 1 − cos Θ ∈ [0, 2].
    pub one_minus: f32,
    /// 1 + cos Θ ∈ [0, 2].
    pub one_plus: f32,
}

impl ScatteringCosine {
    /// From unit directions `wo`, `wi` in the renderer's convention (both pointing away).
    #[must_use]
    pub fn new(wo: Vec3, wi: Vec3) -> Self {
        // |wo + wi|² = 2 + 2·dot = 2(1 − cos Θ); |wo − wi|² = 2(1 + cos Θ).
        Self {
            one_minus: (0.5 * (wo + wi).length_squared()).clamp(0.0, 2.0),
            one_plus: (0.5 * (wo - wi).length_squared()).clamp(0.0, 2.0),
        }
    }
    /// cos Θ.
    #[must_use]
    pub fn cos(&self) -> f32 {
        if self.one_minus < self.one_plus {
            1.0 - self.one_minus
        } else {
            self.one_plus - 1.0
        }
    }
    /// cos Θ in f64, accurate near ±1 (for table look-ups).
    #[must_use]
    pub fn cos_f64(&self) -> f64 {
        if self.one_minus < self.one_plus {
            1.0 - f64::from(self.one_minus)
        } else {
            f64::from(self.one_plus) - 1.0
        }
    }
    /// 1 + g² − 2g cos Θ, the HG denominator, as (1 − g)² + 2g(1 − cos Θ) for g ≥ 0 and
    /// (1 + g)² + 2|g|(1 + cos Θ) for g < 0: both terms are non-negative, so no cancellation.
    #[must_use]
    pub fn hg_denominator(&self, g: f32) -> f32 {
        if g >= 0.0 {
            (1.0 - g) * (1.0 - g) + 2.0 * g * self.one_minus
        } else {
            (1.0 + g) * (1.0 + g) - 2.0 * g * self.one_plus
        }
    }
}

/// The direction `wi` whose scattering angle from `wo` has cosine `cos_theta` (see the module
/// docs: the angle to −wo), at azimuth 2π·`u_phi` about −wo.
#[must_use]
pub fn direction_from_scattering(wo: Vec3, cos_theta: f64, u_phi: f32) -> Vec3 {
    let cos_theta = cos_theta.clamp(-1.0, 1.0);
    // sin² = (1 − μ)(1 + μ) keeps precision when μ is within 1e-7 of ±1.
    let sin_theta = ((1.0 - cos_theta) * (1.0 + cos_theta)).max(0.0).sqrt();
    let phi = 2.0 * PI * u_phi;
    let local = Vec3::new(
        sin_theta as f32 * phi.cos(),
        sin_theta as f32 * phi.sin(),
        cos_theta as f32,
    );
    Frame::from_z(-wo).to_world(local)
}

/// Wavelength (nm) at which a spectral phase function reports its mean cosine.
pub const MEAN_COSINE_LAMBDA: f32 = 550.0;

/// A phase function: one closed family, dispatched by one `match` per method.
#[derive(Clone, Debug)]
pub enum PhaseFunction {
    /// Uniform over the sphere, 1/(4π).
    Isotropic,
    /// Henyey & Greenstein 1941.
    HenyeyGreenstein(HenyeyGreenstein),
    /// A blend of two HG lobes.
    TwoLobeHg(TwoLobeHg),
    /// Rayleigh scattering by particles much smaller than λ, 3/(16π)(1 + cos²Θ).
    Rayleigh,
    /// Cornette & Shanks 1992.
    CornetteShanks(CornetteShanks),
    /// Nishita et al. 1987's "hazy" Mie approximation.
    NishitaHazy,
    /// Nishita et al. 1987's "murky" Mie approximation.
    NishitaMurky,
    /// Draine 2003.
    Draine(Draine),
    /// Jendersie & d'Eon 2023's approximate Mie for water droplets: HG + Draine.
    JendersieDeon(JendersieDeon),
    /// A table in cos Θ, optionally per wavelength (e.g. from the Mie solver).
    Tabulated(Arc<Tabulated>),
}

impl PhaseFunction {
    /// Value for a wavelength-independent function.
    fn eval_grey(&self, c: ScatteringCosine) -> f32 {
        match self {
            Self::Isotropic => isotropic::p(),
            Self::HenyeyGreenstein(f) => f.p(c),
            Self::TwoLobeHg(f) => f.p(c),
            Self::Rayleigh => rayleigh::p(c),
            Self::CornetteShanks(f) => f.p(c),
            Self::NishitaHazy => nishita::HAZY.p(c),
            Self::NishitaMurky => nishita::MURKY.p(c),
            Self::Draine(f) => f.p(c),
            Self::JendersieDeon(f) => f.p(c),
            Self::Tabulated(t) => t.p(MEAN_COSINE_LAMBDA, c),
        }
    }

    /// The phase function p(wo, wi) (1/sr) at each wavelength: the same value at all four
    /// except for wavelength-dependent tables.
    #[must_use]
    pub fn eval(&self, wo: Vec3, wi: Vec3, wl: &SampledWavelengths) -> SampledSpectrum {
        let c = ScatteringCosine::new(wo, wi);
        match self {
            Self::Tabulated(t) => SampledSpectrum(wl.lambda.map(|l| t.p(l, c))),
            _ => SampledSpectrum::splat(self.eval_grey(c)),
        }
    }

    /// Sample `wi` given `wo` and two uniform numbers. Wavelength-dependent tables sample at the
    /// hero wavelength `wl.lambda[0]` and return that table's pdf. `None` if no direction
    /// could be produced (never for valid parameters, but callers must not assume it).
    #[must_use]
    pub fn sample(&self, wo: Vec3, u: Vec2, wl: &SampledWavelengths) -> Option<PhaseSample> {
        let cos_theta = match self {
            Self::Isotropic => isotropic::sample_cos_theta(u.x),
            Self::HenyeyGreenstein(f) => f.sample_cos_theta(u.x),
            Self::TwoLobeHg(f) => f.sample_cos_theta(u.x),
            Self::Rayleigh => rayleigh::sample_cos_theta(u.x),
            Self::CornetteShanks(f) => f.sample_cos_theta(u.x),
            Self::NishitaHazy => nishita::HAZY.sample_cos_theta(u.x),
            Self::NishitaMurky => nishita::MURKY.sample_cos_theta(u.x),
            Self::Draine(f) => f.sample_cos_theta(u.x),
            Self::JendersieDeon(f) => f.sample_cos_theta(u.x),
            Self::Tabulated(t) => t.sample_cos_theta(wl.lambda[0], u.x),
        };
        let wi = direction_from_scattering(wo, cos_theta, u.y);
        // Value and pdf from the returned direction itself, so that they agree bit for bit
        // with later `eval`/`pdf` calls on the same pair.
        let pdf = self.pdf(wo, wi, wl);
        let p = self.eval(wo, wi, wl);
        (wi.is_finite() && pdf > 0.0 && pdf.is_finite() && p.is_finite()).then_some(PhaseSample {
            wi,
            p,
            pdf,
        })
    }

    /// The density per steradian with which [`Self::sample`] returns `wi`.
    #[must_use]
    pub fn pdf(&self, wo: Vec3, wi: Vec3, wl: &SampledWavelengths) -> f32 {
        let c = ScatteringCosine::new(wo, wi);
        match self {
            // Cornette–Shanks is Draine with α = 1 and is sampled exactly, like the others.
            Self::Tabulated(t) => t.p(wl.lambda[0], c),
            _ => self.eval_grey(c),
        }
    }

    /// The mean cosine g = ⟨cos Θ⟩ (> 0 forward); at [`MEAN_COSINE_LAMBDA`] for spectral
    /// tables.
    #[must_use]
    pub fn mean_cosine(&self) -> f32 {
        match self {
            Self::Isotropic | Self::Rayleigh => 0.0,
            Self::HenyeyGreenstein(f) => f.g(),
            Self::TwoLobeHg(f) => f.mean_cosine(),
            Self::CornetteShanks(f) => f.mean_cosine(),
            Self::NishitaHazy => nishita::HAZY.mean_cosine(),
            Self::NishitaMurky => nishita::MURKY.mean_cosine(),
            Self::Draine(f) => f.mean_cosine(),
            Self::JendersieDeon(f) => f.mean_cosine(),
            Self::Tabulated(t) => t.mean_cosine_at(MEAN_COSINE_LAMBDA),
        }
    }
}
