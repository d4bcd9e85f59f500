//! Integrators and the render loop.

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
}

impl Default for IntegratorSettings {
    fn default() -> Self {
        Self {
            kind: IntegratorKind::Path,
            max_depth: u32::MAX,
            rr_depth: 5,
            hide_emitters: false,
            light_sampler: crate::light::LightSamplerKind::default(),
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
