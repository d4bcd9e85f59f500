//! Integrators and the render loop.

pub(crate) mod escape_guide;
mod path;
mod render;
mod volpath;

pub use path::path_li;
pub use render::{Progress, RenderOptions, RenderOutput, render, sample_pixel};
pub use volpath::{medium_after, volpath_li};

/// Which light-transport algorithm renders the image, with its settings (all defaults in
/// one place, validated at load time — Tungsten's settings structs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntegratorSettings {
    /// Algorithm.
    pub kind: IntegratorKind,
    /// Longest path in segments (Mitsuba's `max_depth`: 1 = emitters seen directly,
    /// 2 = direct illumination); `u32::MAX` for unbounded.
    pub max_depth: u32,
    /// Number of segments after which Russian roulette starts.
    pub rr_depth: u32,
    /// Hide emitters seen directly by the camera.
    pub hide_emitters: bool,
    /// How next-event estimation chooses a light.
    pub light_sampler: crate::light::LightSamplerKind,
    /// `volpath` and `path`: a camera path follows both lobes of the first delta reflection
    /// beside another lobe it meets (`dielectric`, `thindielectric`, `plastic`; see
    /// `volpath`'s *Splitting*).
    pub split_specular: bool,
    /// `volpath`: in a homogeneous medium that no light can be seen from (lit only through
    /// a refracting boundary), track flights against σs and carry absorption as the weight
    /// exp(−σa·t) (see `volpath`'s *Absorption as a weight*).
    pub absorption_as_weight: bool,
    /// `volpath`: in a medium without null collisions, the emitter a flight would reach
    /// unscattered, or the infinite light it would see by refracting out through a smooth
    /// dielectric, is scored with the probability of reaching it (see `volpath`'s *Expected
    /// emission*).
    pub expected_emission: bool,
    /// `volpath`: at a vertex in a homogeneous medium inside a glass sphere, or a mesh that
    /// fits one, with vacuum outside, sample the infinite lights through the refraction, by
    /// MIS with the phase function (see `volpath`'s *Escape sampling*).
    pub escape_sampling: bool,
}

impl Default for IntegratorSettings {
    fn default() -> Self {
        Self {
            kind: IntegratorKind::Path,
            max_depth: u32::MAX,
            rr_depth: 5,
            hide_emitters: false,
            light_sampler: crate::light::LightSamplerKind::default(),
            split_specular: true,
            absorption_as_weight: true,
            expected_emission: true,
            escape_sampling: true,
        }
    }
}

/// The integrator family.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IntegratorKind {
    /// Surface path tracer with NEE + MIS (media are ignored).
    Path,
    /// Volumetric path tracer (null-scattering formulation).
    Volpath,
}

/// The lobe a path vertex continues with, and the delta reflection it splits off (see
/// `volpath`'s *Splitting*).
pub(crate) struct LobeChoice {
    /// The sample this path follows.
    pub sample: crate::bsdf::BsdfSample,
    /// Factor of its weight f·|cos θ|/pdf: 1 − P where the reflection (probability P) was
    /// split off, else 1. Its `pdf` stays the choice's, as MIS needs.
    pub weight: f32,
    /// The reflection to follow as a branch, with P in its `pdf`.
    pub branch: Option<crate::bsdf::BsdfSample>,
}

impl LobeChoice {
    /// Sample `bsdf` for `wo` with (`uc`, `u`), or split where `split` allows and the BSDF
    /// has a delta reflection beside another lobe; `None` where nothing continues.
    pub(crate) fn new(
        bsdf: &crate::bsdf::Bsdf,
        wo: crate::math::Vec3,
        uc: f32,
        u: crate::math::Vec2,
        split: bool,
    ) -> Option<Self> {
        let mode = crate::bsdf::TransportMode::Radiance;
        if split && let Some((reflection, other)) = bsdf.split_lobes(wo, u, mode) {
            return Some(Self {
                sample: other,
                weight: 1.0 - reflection.pdf,
                branch: Some(reflection),
            });
        }
        Some(Self {
            sample: bsdf.sample_f(wo, uc, u, mode)?,
            weight: 1.0,
            branch: None,
        })
    }
}
