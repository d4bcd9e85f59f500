//! The runtime scene: everything the integrators read, built once from a [`super::SceneDesc`].

use std::sync::Arc;

use crate::accel::Aggregate;
use crate::camera::Camera;
use crate::film::Filter;
use crate::integrator::IntegratorSettings;
use crate::light::Light;
use crate::material::Material;
use crate::math::{Bounds3, Ray};
use crate::sampler::{IndependentSampler, Sampler, SobolSampler};
use crate::shape::Shape;

/// Film settings.
#[derive(Clone, Debug)]
pub struct FilmSettings {
    /// Pixels across.
    pub width: u32,
    /// Pixels down.
    pub height: u32,
    /// Reconstruction filter.
    pub filter: Filter,
}

/// Sampler family.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SamplerKind {
    /// Independent.
    Independent,
    /// Owen-scrambled Sobol.
    Sobol,
}

/// Sampler settings.
#[derive(Clone, Copy, Debug)]
pub struct SamplerSettings {
    /// Family.
    pub kind: SamplerKind,
    /// Samples per pixel.
    pub spp: u32,
    /// Seed.
    pub seed: u32,
}

impl SamplerSettings {
    /// A sampler for one worker.
    #[must_use]
    pub fn make(&self, seed: u32) -> Sampler {
        match self.kind {
            SamplerKind::Independent => Sampler::Independent(IndependentSampler::new(seed)),
            SamplerKind::Sobol => Sampler::Sobol(SobolSampler::new(seed)),
        }
    }
}

/// Per-shape records.
#[derive(Clone, Debug)]
pub struct ShapeInfo {
    /// Index into [`Scene::materials`].
    pub material: u32,
    /// Index into [`Scene::lights`] if the shape emits.
    pub light: Option<u32>,
    /// Medium inside, if any (index into the scene's media).
    pub interior: Option<u32>,
    /// Medium outside, if any.
    pub exterior: Option<u32>,
}

/// A medium with its phase function.
#[derive(Clone, Debug)]
pub struct MediumInstance {
    /// Coefficients and majorants.
    pub medium: crate::medium::Medium,
    /// Phase function.
    pub phase: crate::phase::PhaseFunction,
    /// How the medium's Le enters the RTE (σa·Le or Le).
    pub emission_model: crate::medium::EmissionModel,
}

/// A scene ready to render.
#[derive(Debug)]
pub struct Scene {
    /// The camera.
    pub camera: Camera,
    /// Film.
    pub film: FilmSettings,
    /// Sampler.
    pub sampler: SamplerSettings,
    /// Integrator.
    pub integrator: IntegratorSettings,
    /// Shapes in render space.
    pub shapes: Vec<Arc<Shape>>,
    /// One record per shape.
    pub shape_info: Vec<ShapeInfo>,
    /// Materials.
    pub materials: Vec<Material>,
    /// All lights (area lights included).
    pub lights: Vec<Light>,
    /// Which light next-event estimation samples.
    pub light_sampler: crate::light::LightSampler,
    /// Indices of the infinite lights in `lights`.
    pub infinite_lights: Vec<u32>,
    /// Ray-intersection accelerator over `shapes`.
    pub aggregate: Aggregate,
    /// Participating media referenced by shapes and the camera.
    pub media: Vec<MediumInstance>,
    /// Medium the camera sits in.
    pub camera_medium: Option<u32>,
    /// Per medium: no light can be seen from inside it, so next-event estimation there is
    /// skipped (see `visibility.rs`).
    pub nee_blocked: Vec<bool>,
    /// Per shape: its material stops shadow rays ([`Material::transmits_shadow_rays`]).
    pub shadow_stops: Vec<bool>,
    /// World bounds of the emitting shapes (area lights), or of their union where there are
    /// more than `MAX_EMITTER_BOUNDS`; empty without area lights.
    pub emitter_bounds: Vec<Bounds3>,
    /// Per medium: a flight in it may leave through a smooth dielectric into vacuum and
    /// escape to an infinite light (see `visibility.rs`, [`Scene::escapes_through_dielectric`]).
    pub escape_media: Vec<bool>,
    /// The least radiance (averaged over the path's wavelengths, times the refraction's
    /// share 1 − F) that volpath scores as expected emission through glass: below it the
    /// coins are kept. See [`ESCAPE_CONTRAST`].
    pub escape_min_radiance: f32,
    /// Per shape that bounds an escape medium and fits a sphere: the medium and the sphere,
    /// for volpath's escape sampling (`integrator/escape_guide.rs`).
    pub(crate) escape_proxies: Vec<(u32, crate::integrator::escape_guide::SphereProxy)>,
}

/// Expected emission through glass (volpath's *Expected emission*) replaces the coin of a
/// flight that would bring radiance L unscattered by its expectation; per ray that lowers
/// the second moment by P·(1 − P)·L·(L − 2c), where c is what a scattered continuation
/// brings, and raises it where L < 2c. With c estimated by the mean radiance L̄ of the
/// environment, it is used only where the transmitted radiance (1 − F)·L exceeds this many
/// times L̄: under a constant sky it never is, under a map with bright windows it is for the
/// windows. Measured on homo_dielectric_envmap (64², 64 spp, 6 seeds): MSE 4.51e-3 with no
/// threshold, 4.35e-3, 4.34e-3, 4.44e-3, 4.94e-3 at 1, 2, 4, 8 L̄; 6.56e-3 without expected
/// escape. L̄ underestimates c where the medium scatters forward the light of the bright part
/// itself: a slab of albedo 0.5, τ = 1, g = 0.9 behind index-matched glass under a half-space
/// sky (L = 2 L̄, c ≈ 0.9 L) had 25 times the variance of the coin in T without the threshold
/// and 9 times with 2 L̄ (`tests/python/test_slab.py`). 4 L̄ keeps the coins there, for 2 %
/// more MSE than 2 L̄ on the peer scene.
pub const ESCAPE_CONTRAST: f32 = 4.0;

/// Area lights tested one box each by [`Scene::emitter_entry`]; more share one box.
pub const MAX_EMITTER_BOUNDS: usize = 8;

impl Scene {
    /// Whether next-event estimation from a point in `medium` always scores zero.
    #[must_use]
    #[inline]
    pub fn nee_blocked(&self, medium: Option<u32>) -> bool {
        medium.is_some_and(|m| self.nee_blocked[m as usize])
    }

    /// How many shapes have a sphere proxy for volpath's escape sampling.
    #[must_use]
    pub fn escape_proxy_count(&self) -> usize {
        self.escape_proxies.len()
    }

    /// The sphere proxy of the first shape bounding `medium` whose proxy holds `p`.
    #[must_use]
    #[inline]
    pub(crate) fn escape_proxy(
        &self,
        medium: u32,
        p: crate::math::Vec3,
    ) -> Option<&crate::integrator::escape_guide::SphereProxy> {
        self.escape_proxies
            .iter()
            .find(|(m, s)| *m == medium && s.contains(p))
            .map(|(_, s)| s)
    }

    /// Whether a flight in `medium` may refract out through a smooth dielectric into vacuum
    /// and escape to an infinite light.
    #[must_use]
    #[inline]
    pub fn escapes_through_dielectric(&self, medium: Option<u32>) -> bool {
        medium.is_some_and(|m| self.escape_media[m as usize])
    }

    /// The largest ray parameter in `[0, t_max]` at which `ray` is inside the bounds of an
    /// emitting shape, if it enters one: no emitter is hit past it.
    #[must_use]
    pub fn emitter_exit(&self, ray: &Ray, t_max: f32) -> Option<f32> {
        let inv_d = ray.d.recip();
        self.emitter_bounds
            .iter()
            .filter_map(|b| b.intersect(ray.o, inv_d, t_max).map(|(_, t1)| t1))
            .max_by(f32::total_cmp)
    }
}
