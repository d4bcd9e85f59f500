//! Light sources (Mitsuba 3 emitters): `point`, `spot`, `directional`, `area`, `constant`,
//! `envmap`. Radiance comes out as [`SampledSpectrum`] at the path's wavelengths.
//!
//! `sample_li` returns the radiance *arriving* at the reference point (for point and spot
//! lights that includes the 1/r² falloff, as pbrt-v4's `SampleLi`), not divided by the pdf.
//!
//! Lat-long maps use Mitsuba 3's convention, see [`equirect_uv`].

mod area;
mod constant;
mod directional;
mod emitter_tree;
mod envmap;
mod point;
mod sampler;
mod spot;

pub use area::AreaLight;
pub use constant::ConstantLight;
pub use directional::DirectionalLight;
pub use envmap::{EnvMap, equirect_direction, equirect_uv};
pub use point::PointLight;
pub use sampler::{LightSampler, LightSamplerKind, SampledLight, UNIFORM_FRACTION, luminance};
pub use spot::SpotLight;

use crate::math::{Bounds3, Transform, Vec2, Vec3};
use crate::spectrum::{SampledSpectrum, SampledWavelengths};

/// The point being lit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightSampleContext {
    /// Reference point.
    pub p: Vec3,
    /// The normal of the hemisphere that light can reach the point from, where only one can
    /// (a surface whose BSDF only reflects: its shading normal turned to the viewer's side);
    /// the zero vector in media and on surfaces that transmit. Environment maps sample that
    /// hemisphere ([`EnvMap`]).
    pub n: Vec3,
}

impl LightSampleContext {
    /// The context of surface point `p` with shading normal `ns`, seen from `wo` (towards
    /// the viewer), for a BSDF with lobes `flags`.
    #[must_use]
    pub fn surface(p: Vec3, ns: Vec3, wo: Vec3, flags: crate::bsdf::BsdfFlags) -> Self {
        let n = if flags.contains(crate::bsdf::BsdfFlags::TRANSMISSION) {
            Vec3::ZERO
        } else if wo.dot(ns) < 0.0 {
            -ns
        } else {
            ns
        };
        Self { p, n }
    }
}

/// A light sample as seen from a reference point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightLiSample {
    /// Radiance arriving at the reference point along −`wi` (incl. 1/r² for delta positions).
    pub l: SampledSpectrum,
    /// Unit direction from the reference point towards the light.
    pub wi: Vec3,
    /// Density per steradian; 1 for delta lights.
    pub pdf: f32,
    /// Point for the shadow ray; for infinite and directional lights 2·scene radius away.
    pub p_light: Vec3,
    /// Whether the sample comes from a delta distribution (no MIS possible).
    pub is_delta: bool,
}

/// A light source (closed family; one file per variant).
#[derive(Clone, Debug)]
pub enum Light {
    /// Isotropic point light.
    Point(PointLight),
    /// Mitsuba spot light.
    Spot(SpotLight),
    /// Distant light, optionally with a finite angular size.
    Directional(DirectionalLight),
    /// Emitting shape.
    Area(AreaLight),
    /// Constant environment.
    Constant(ConstantLight),
    /// Lat-long environment map.
    EnvMap(EnvMap),
}

impl Light {
    /// Sample a direction towards the light from `ctx`.
    #[must_use]
    pub fn sample_li(
        &self,
        ctx: &LightSampleContext,
        u: Vec2,
        uc: f32,
        wl: &SampledWavelengths,
    ) -> Option<LightLiSample> {
        match self {
            Self::Point(l) => l.sample_li(ctx, wl),
            Self::Spot(l) => l.sample_li(ctx, wl),
            Self::Directional(l) => Some(l.sample_li(ctx, u, wl)),
            Self::Area(l) => l.sample_li(ctx, u, uc, wl),
            Self::Constant(l) => Some(l.sample_li(ctx, u, wl)),
            Self::EnvMap(l) => l.sample_li(ctx, u, wl),
        }
    }

    /// For an infinite light, a direction drawn as [`Self::sample_li`] draws it from `ctx`
    /// and its density, without the radiance; `None` for the other lights.
    #[must_use]
    pub fn sample_direction(&self, ctx: &LightSampleContext, u: Vec2) -> Option<(Vec3, f32)> {
        match self {
            Self::Constant(_) => Some((
                crate::sampling::sample_uniform_sphere(u),
                crate::sampling::uniform_sphere_pdf(),
            )),
            Self::EnvMap(l) => l.sample_direction(ctx.n, u),
            _ => None,
        }
    }

    /// Solid-angle density of [`Self::sample_li`] for direction `wi`; for area lights
    /// `p_hit`/`n_hit`/`prim` are the point hit on the emitter, its normal and the index of
    /// its primitive (infinite lights ignore them). 0 for delta lights.
    #[must_use]
    pub fn pdf_li(
        &self,
        ctx: &LightSampleContext,
        wi: Vec3,
        p_hit: Vec3,
        n_hit: Vec3,
        prim: u32,
    ) -> f32 {
        match self {
            Self::Point(_) | Self::Spot(_) => 0.0,
            Self::Directional(l) => l.pdf_li(wi),
            Self::Area(l) => l.pdf_li(ctx, p_hit, n_hit, prim),
            Self::Constant(_) => crate::sampling::uniform_sphere_pdf(),
            Self::EnvMap(l) => l.pdf_li(ctx.n, wi),
        }
    }

    /// Radiance leaving an area light at `p` (normal `n`, surface coords `uv`) in direction
    /// `w`; 0 for every other light.
    #[must_use]
    pub fn l(
        &self,
        p: Vec3,
        n: Vec3,
        uv: Vec2,
        w: Vec3,
        wl: &SampledWavelengths,
    ) -> SampledSpectrum {
        match self {
            Self::Area(l) => l.l(p, n, uv, w, wl),
            _ => SampledSpectrum::ZERO,
        }
    }

    /// Radiance of an infinite light seen looking along `ray_d`; 0 for finite lights.
    #[must_use]
    pub fn le(&self, ray_d: Vec3, wl: &SampledWavelengths) -> SampledSpectrum {
        match self {
            Self::Directional(l) => l.le(ray_d, wl),
            Self::Constant(l) => l.le(wl),
            Self::EnvMap(l) => l.le(ray_d, wl),
            Self::Point(_) | Self::Spot(_) | Self::Area(_) => SampledSpectrum::ZERO,
        }
    }

    /// Tell lights at infinity how large the scene is (for `p_light`); call before rendering.
    pub fn preprocess(&mut self, scene_bounds: &Bounds3) {
        let r = scene_radius(scene_bounds);
        match self {
            Self::Directional(l) => l.scene_radius = r,
            Self::Constant(l) => l.scene_radius = r,
            Self::EnvMap(l) => l.scene_radius = r,
            Self::Point(_) | Self::Spot(_) | Self::Area(_) => {}
        }
    }

    /// Whether the light is at infinity, i.e. rays that escape the scene may see it through
    /// [`Self::le`] (constant, envmap, directional — the latter only when it has an angle).
    #[must_use]
    pub fn is_infinite(&self) -> bool {
        matches!(
            self,
            Self::Directional(_) | Self::Constant(_) | Self::EnvMap(_)
        )
    }

    /// Estimated luminous power Φ for light selection ([`LightSampler`]): luminance times
    /// 4π (point), the cone's solid angle (spot), π·area (area), and for lights at infinity
    /// π r² times their irradiance on a disk of the scene's radius `scene_radius` facing
    /// them (see the `sampler` module for why an environment counts one hemisphere).
    #[must_use]
    pub fn power(&self, scene_radius: f32) -> f32 {
        let pi = std::f32::consts::PI;
        let disk = pi * scene_radius * scene_radius;
        match self {
            Self::Point(l) => 4.0 * pi * luminance(&l.intensity),
            Self::Spot(l) => l.power(),
            Self::Directional(l) => disk * l.irradiance_luminance(),
            Self::Area(l) => pi * l.shape.area() * luminance(&l.radiance),
            Self::Constant(l) => disk * pi * luminance(&l.radiance),
            Self::EnvMap(l) => disk * pi * l.mean_luminance(),
        }
    }

    /// Mean radiance luminance over the sphere of directions of a light at infinity that rays
    /// escaping the scene see (constant, envmap); 0 for every other light.
    #[must_use]
    pub fn mean_escape_luminance(&self) -> f32 {
        match self {
            Self::Constant(l) => luminance(&l.radiance),
            Self::EnvMap(l) => l.mean_luminance(),
            _ => 0.0,
        }
    }

    /// Where the light's emitting points lie: the position of a point or spot light, an area
    /// light's shape bounds; `None` for lights at infinity.
    #[must_use]
    pub fn bounds(&self) -> Option<crate::math::Bounds3> {
        let point = |p| Some(crate::math::Bounds3::new(p, p));
        match self {
            Self::Point(l) => point(l.position),
            Self::Spot(l) => point(l.position()),
            Self::Area(l) => Some(l.shape.bounds()),
            Self::Directional(_) | Self::Constant(_) | Self::EnvMap(_) => None,
        }
    }

    /// Whether [`Self::sample_li`] samples a delta distribution.
    #[must_use]
    pub fn is_delta(&self) -> bool {
        match self {
            Self::Point(_) | Self::Spot(_) => true,
            Self::Directional(l) => l.is_delta(),
            Self::Area(_) | Self::Constant(_) | Self::EnvMap(_) => false,
        }
    }
}

/// Radius of the scene's bounding sphere (Mitsuba's `bsphere`), at least 1e-3 so shadow
/// rays to lights at infinity never have zero length.
pub(crate) fn scene_radius(b: &Bounds3) -> f32 {
    if b.is_empty() {
        1.0
    } else {
        (0.5 * b.diagonal().length()).max(1e-3)
    }
}

/// Validate that `t` is finite and non-singular; `what` names the parameter.
pub(crate) fn check_transform(t: &Transform, what: &str) -> Result<(), String> {
    let det = crate::math::Mat3::from_mat4(t.m).determinant();
    if !t.m.is_finite() || !t.m_inv.is_finite() || !det.is_finite() || det.abs() < 1e-12 {
        return Err(format!("{what}: expected a finite, invertible transform"));
    }
    Ok(())
}

#[cfg(test)]
pub(crate) mod test_util {
    use crate::spectrum::SampledWavelengths;

    /// Fixed wavelengths for tests.
    pub fn wl() -> SampledWavelengths {
        SampledWavelengths::fixed([450.0, 520.0, 600.0, 680.0])
    }
}
