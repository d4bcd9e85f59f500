//! The volumetric path tracer: the null-scattering path integral with spectral MIS (Miller,
//! Georgiev & Jarosz 2019, "A Null-Scattering Path Integral Formulation of Light Transport";
//! pbrt-v4 `VolPathIntegrator`). Distances are drawn by delta tracking against the medium's
//! majorant segments at the hero wavelength; the ratios `r_u` (unidirectional) and `r_l`
//! (light sampling) carry the path pdfs of *every* wavelength, so chromatic media are
//! estimated with the single-sample MIS of Miller et al. §5 instead of terminating the
//! secondary wavelengths. Direct light is sampled at every real scattering vertex, with
//! transmittance by ratio tracking (Novák et al. 2014) and MIS against phase/BSDF sampling.
//!
//! Medium boundaries follow Mitsuba 3: crossing a shape that names an interior and/or exterior
//! medium enters the interior when travelling against the outward normal and the exterior
//! otherwise (vacuum if unnamed); shapes that name no medium leave it unchanged. A `null`
//! BSDF is an index-matched boundary; the straight-through part of `thindielectric` is also
//! a null event (no new vertex, not counted in `max_depth`), and shadow rays cross both,
//! weighted by the surface's null transmittance (Mitsuba `eval_null_transmission`).
//!
//! # Splitting
//! Where a camera path meets a delta reflection beside another lobe (`dielectric`,
//! `thindielectric`, the coating of `plastic`) before any real vertex, it follows both
//! lobes instead of choosing one with the probability P of the reflection
//! (`split_specular`, on by default; pbrt-v3's Whitted-style splitting, "branched" tracing
//! in Cycles): the other lobe as itself, with its weight times 1 − P, and the reflection as
//! a branch with its own sample stream ([`Sampler::fork`]) and weight f·|cos θ|. The branch
//! plays Russian roulette at its first vertex with probability P, so what costs a whole
//! path — the branch's continuation — happens as often as before, while its first segment,
//! the environment or emitter seen in the reflection, is counted every time.
//! Choosing the lobe by the coin is what made glass spheres under a bright environment
//! noisy: the rare reflection of a window carries L/R. Measured on Mitsuba's peer scenes
//! (64², 64 spp, 6 seeds, MSE against 2048-spp references; instructions at 32², 15 spp):
//!
//! | scene | MSE | instructions |
//! |---|---|---|
//! | homo_obj_inside_medium | −41 % | +9 % |
//! | surf_area_light (a plastic sphere) | −41 % | +8 % |
//! | homo_area_light | −30 % | +3 % |
//! | homo_emitter_inside_medium | −22 % | +8 % |
//! | homo_dielectric_envmap | −11 % | +9 % |
//!
//! On obj_inside, following the branch without roulette gave −45 % for +33 %, and splitting
//! at every crossing before the first real vertex (the sphere's far side too) −53 % for
//! +91 %.
//!
//! # Absorption as a weight
//! Flights are tracked against σt, and a collision scatters with the albedo as its weight.
//! In a homogeneous medium that no light can be seen from (one enclosed by glass,
//! `Scene::nee_blocked`), a collision earns nothing of its own, since it cannot sample a
//! light; it only starts a new, albedo-weighted path. There, and where the medium emits
//! nothing, flights are tracked against σs instead, and absorption is carried as the weight
//! exp(−σa·t) over each flight ([`crate::medium::Medium::absorption_as_weight`]; the
//! transmittance of a homogeneous medium factors as exp(−σa·t)·exp(−σs·t), and the first
//! factor is known).
//! The light that crosses the medium unscattered, most of what such media show, then
//! arrives with its weight every time instead of by a coin per collision. In the
//! spectral-MIS ratios σs takes σt's place: they hold the pdfs of the tracking, and the
//! weight exp(−σa·t) has none. (`absorption_as_weight`, on by default; `false` tracks
//! against σt everywhere.)
//!
//! Where lights can be sampled from the medium, every collision is a next-event estimate,
//! and tracking against σs gives fewer of them: on grey-albedo copies of homo_null_envmap
//! (albedo 0.1–0.9) it raised the per-pixel variance by 10–62 %. Behind glass it lowered
//! it by 6–36 % for albedo 0.9–0.3 (copies of homo_roughdielectric_spot and
//! homo_dielectric_envmap). Measured on Mitsuba's peer scenes (64², 64 spp, 6 seeds, MSE
//! against 2048-spp references; instructions at 32², 15 spp):
//!
//! | scene | MSE | instructions |
//! |---|---|---|
//! | homo_roughdielectric_spot (albedo 0.1) | −43 % | +2 % |
//! | homo_dielectric_envmap (albedo 0.99, 0.7, 0.99) | −1 % | |
//!
//! # Expected emission
//! A flight in a homogeneous medium reaches the next surface with probability
//! P = exp(−σ_maj(λ₀)·d) and otherwise collides; where that surface emits, the flight scores
//! its emission only if it gets there: a coin with variance L²·P·(1 − P) per flight. Since
//! every tentative collision of such a medium ends the flight (no null collisions), P is
//! known before the flight is drawn ([`crate::tracking::free_flight`]), and the emission is
//! scored at once with weight P and the spectral-MIS ratios the flight would carry there;
//! a flight that then does reach the emitter scores nothing more. Its expectation over the
//! flight is the coin's, so it is unbiased. It is not the conditional expectation of the
//! whole estimator: a flight that collides still goes on to bring the light c of its
//! continuation. Per ray, with the emitter's radiance L (times the path weight), the coin's
//! second moment exceeds the new one by P·(1 − P)·L·(L − 2c): it gains where the emitter is
//! brighter than twice what a scattered continuation brings back, as a lamp in a medium is.
//! The surface is queried up to the exit from the emitters' boxes ([`Scene::emitter_exit`])
//! instead of only up to the first collision. (`expected_emission`, on by default; `false`
//! scores by the coin.) Where the flight ends on another surface (a `null` boundary with the
//! emitter behind it), nothing changes.
//!
//! **Through glass.** Where the surface the flight would reach is a smooth `dielectric` with
//! vacuum beyond (a medium in a glass under an environment map, [`Scene::escape_media`]), the
//! flight's light is known too once its ray is: refracted with the expected weight of the
//! lobe choice, (1 − F)·f·|cos θ|/pdf = f·|cos θ|, along a direction fixed by the surface,
//! to the infinite lights if the refracted ray escapes. It is scored at once with P, and the
//! path that then reaches the surface, refracts and escapes scores nothing more; the
//! reflection and everything after it are unchanged. It removes the coins of the flight and
//! of the Fresnel choice from the light seen through the glass, which is what varies most
//! under a map with bright windows. By the second-moment difference above it pays only for
//! light brighter than what a scattered continuation brings: it is scored where the
//! transmitted radiance exceeds [`crate::scene::ESCAPE_CONTRAST`] times the environment's
//! mean, and the coins are kept elsewhere (under a constant sky, everywhere). It costs a
//! full query for the flight's surface and, for bright directions, one for the refracted ray
//! (`escape_through_dielectric`); the path that refracts and escapes then needs no query of
//! its own. At a vertex reached through vacuum (clear glass, or the
//! vacuum Mitsuba's scenes leave inside a sphere outside a nested one) the flight had no
//! coin, and the escape is scored at the vertex with the expectation over the lobe choice.
//!
//! | scene (same measures) | MSE | instructions |
//! |---|---|---|
//! | homo_dielectric_envmap (a medium in two water spheres under `museum.exr`) | −32 % | +17 % |
//! | the other peer scenes (no smooth dielectric) | 0 | 0 |
//!
//! **What is left behind glass, and what did not help** (measured before *Escape sampling*,
//! below, which now takes the escapes after a vertex in the sphere). On
//! homo_dielectric_envmap the whole variance is the map's contrast: under a constant sky of
//! the map's mean it is 1.2e-4 per pixel against 4.2e-3 (64², 64 spp). By `max_depth` 3 / 4 / 6 / 8 / 16 it is 0.82 /
//! 2.04 / 2.75 / 3.52 / 4.19 e-3, while depths 9–16 add 3 % of the image. A directional guide
//! of the light refracted in, tabulated per cell of a grid over the medium before the render
//! and mixed with the phase function (one-sample MIS, path guiding without learning), gave
//! at best −18 % MSE (4,096 cells × 512 bins × 16 points); with a pre-pass of 2.5 % of
//! the benchmark's render time −8 %, of 30 % −15 %. A guide of the full incident radiance,
//! estimated by 16 paths per bin (64 cells × 512 bins), gave −8 %: the radiance in a
//! refracting sphere changes faster with position than such a grid resolves, and guided
//! sampling weighs the directions it under-samples by up to 1/(1 − fraction) at every vertex
//! of a long path. Capping the roulette's survival at Mitsuba's 0.95 instead of
//! [`RR_MAX_SURVIVAL`]: −1.7 % instructions, +3.5 % MSE. Bright escapes whose refracted ray
//! meets the other glass (21 % of them) keep their coins.
//!
//! An emitter embedded in a dense medium (homo_emitter_inside_medium: a torus lamp inside
//! σt = 5) is seen through it, and scattered light finds it by phase sampling: there the
//! coin was half the variance of the image. Measured on Mitsuba's peer scenes (64², 64 spp,
//! 6 seeds, MSE against 2048-spp references; instructions of the render at 32², 16 spp):
//!
//! | scene | MSE | instructions |
//! |---|---|---|
//! | homo_emitter_inside_medium | −28.6 % | +5.4 % |
//! | homo_area_light (lamp outside the medium) | 0 | +1 % |
//! | homo_obj_inside_medium, surf_area_light | 0 | 0 |
//!
//! # Escape sampling
//! A medium inside a smooth dielectric with vacuum outside sees the infinite lights only
//! through the refraction, so next-event estimation from it scores nothing, and only phase
//! sampling finds the bright windows of a map: behind glass they were half the variance
//! that was left (above). Where the shape is a sphere, or a mesh whose vertices lie within
//! 2 % of one (`escape_guide.rs`), each scattering vertex samples the escape instead: a
//! direction of an infinite light drawn from its own distribution; the direction from the
//! vertex that the sphere refracts into it (a Newton solve in the plane of the centre, the
//! vertex and the light's direction); and the real ray along it, through the mesh with its
//! shading normals, whose light is the expected escape of that ray,
//! f·T·(1 − F)·L. Its density is the light's times the Jacobian of the refraction,
//! |dω_out/dω_in| on the sphere; the sphere only shapes the density, so any sphere gives an
//! unbiased estimate, and one close to the shape a good one. It is next-event estimation
//! through one smooth refraction (Walter et al. 2009, "Single Scattering in Refractive Media
//! with Triangle Mesh Boundaries"; Hanika et al. 2015, "Manifold Next Event Estimation"),
//! without their solve on the mesh itself.
//!
//! It is combined with the phase-sampled escape by the balance heuristic, with weights that
//! depend on the directions only (not on the wavelengths, whose spectral MIS is kept inside
//! each strategy): the phase sample's weight p_phase / (p_phase + p_escape) multiplies the
//! escape its flight scores by expectation and, where the coins are kept, the escape after
//! the refraction its flight reaches. The light sample's four dimensions are the ones next-
//! event estimation would have used. A phase sample whose weight is below 1 keeps the coins
//! of its flight and lobe choice instead of the expected escape: the bright directions,
//! where the expectation paid, are the ones escape sampling takes, and the expectation's
//! query is saved (−1.8 % instructions, MSE +0.2 %). (`escape_sampling`, on by default;
//! `false` skips them.)
//!
//! | scene (same measures) | MSE | instructions |
//! |---|---|---|
//! | homo_dielectric_envmap (the water sphere fits a sphere, its base does not) | −32 % | +11.5 % |
//! | the other peer scenes (no sphere behind glass) | 0 (the same bits) | 0 |
//!
//! MSE over 12 seeds: 4.39e-3 without, 3.00e-3 with. The balance heuristic beat the power
//! heuristic (MSE +0.3 %). On homo_dielectric_envmap
//! the escape after a medium vertex was 46 % of the variance, 42 % through the sphere and
//! 4 % through the base; the paths that never scatter 39 % (16 % of the total is their pixel
//! footprint), and escapes after an internal reflection 17 % (64², 64 spp, every escape
//! scored by expectation, 6 seeds).
//!
//! **What is left on homo_dielectric_envmap with escape sampling** (64², 64 spp, 12 seeds,
//! variance across seeds: 2.72e-3 per pixel and channel). The pixel footprint is 0.64e-3 of
//! it (2.07e-3 with every camera ray through the pixel's centre). Of those 2.07e-3, by the
//! last events before the light is scored: paths that never scatter 1.24e-3 (0.87e-3 of
//! that after three or more surface events, almost all in the base, a disc in which light
//! runs through chains of partial internal reflections), escapes after an internal
//! reflection that follows a medium vertex 0.68e-3, the phase-sampled direct escapes 0.26e-3
//! and the escape samples 0.19e-3 (negative covariances make up the difference). The noise is
//! of the luminance: the variance of the channels' mean is 84 % of the channels'. Measured
//! and not kept: splitting the specular chains further (both lobes at every delta
//! crossing before the third or sixth event, the branch surviving its roulette with 4 or
//! 8 times the reflection's probability): MSE −10.6 % for +33 % instructions (third
//! event) and −13.7 % for +72 % (sixth); the first split's branch followed without its
//! roulette: −3.2 % for +11 %; the Russian roulette's survival times 2: −3.1 % for +1.5 %,
//! times 0.5: +35 % for −7 %.

use std::ops::ControlFlow;

use super::LobeChoice;
use crate::accel::{Aggregate, ClosestHit, SegmentHits};
use crate::bsdf::{BsdfFlags, TransportMode};
use crate::light::LightSampleContext;
use crate::math::{Frame, Ray, Vec3, offset_ray_origin, origin_offset};
use crate::medium::{MajorantIter, MajorantSegment};
use crate::sampler::Sampler;
use crate::sampling::Pcg32;
use crate::scene::{Scene, ShapeInfo};
use crate::spectrum::{SampledSpectrum, SampledWavelengths};
use crate::tracking::{free_flight, sample_flight_to_surface, sample_t_maj_with};

/// The medium on the far side of a surface crossed along `d` (geometric normal `ng`).
#[must_use]
pub fn medium_after(info: &ShapeInfo, current: Option<u32>, d: Vec3, ng: Vec3) -> Option<u32> {
    if info.interior.is_none() && info.exterior.is_none() {
        current
    } else if d.dot(ng) < 0.0 {
        info.interior
    } else {
        info.exterior
    }
}

/// Below this estimated transmittance, shadow rays play Russian roulette (pbrt-v4).
const SHADOW_RR_THRESHOLD: f32 = 0.05;

/// Russian roulette on a shadow ray's transmittance `t_ray` (pbrt-v4): where its
/// MIS-normalised value T/avg(r_l + r_u) is below [`SHADOW_RR_THRESHOLD`] everywhere, the ray
/// survives with probability ¼ and weight 4, else it scores 0. Measured and not kept: the
/// same roulette before the ray's query, on the transmittance to a sphere fitted to the
/// medium's shape (render instructions −1.5 % on homo_emitter_inside_medium, −1.2 % on
/// homo_null_envmap, +0.7 % on homo_obj_inside_medium, at 32², 16 spp).
fn shadow_roulette(
    t_ray: SampledSpectrum,
    r_l: SampledSpectrum,
    r_u: SampledSpectrum,
    rng: &mut Pcg32,
) -> SampledSpectrum {
    if (t_ray / (r_l + r_u).average()).max_component() < SHADOW_RR_THRESHOLD {
        if rng.uniform() < 0.75 {
            SampledSpectrum::ZERO
        } else {
            t_ray / 0.25
        }
    } else {
        t_ray
    }
}

/// Radiance along a camera ray with the null-scattering volumetric path tracer.
pub fn volpath_li(
    scene: &Scene,
    ray: Ray,
    t_max: f32,
    wl: &SampledWavelengths,
    sampler: &mut Sampler,
) -> SampledSpectrum {
    // Mitsuba: max_depth 0 renders nothing, not even emitters seen directly.
    if scene.integrator.max_depth == 0 {
        return SampledSpectrum::ZERO;
    }
    let start = PathState {
        ray,
        t_max,
        beta: SampledSpectrum::ONE,
        r_u: SampledSpectrum::ONE,
        r_l: SampledSpectrum::ONE,
        depth: 0,
        specular_bounce: false,
        eta_scale: 1.0,
        medium: scene.camera_medium,
        prev_ctx: LightSampleContext {
            p: ray.o,
            n: Vec3::ZERO,
        },
        may_split: scene.integrator.split_specular,
        survive: 1.0,
    };
    trace(scene, wl, sampler, start)
}

/// The state of a path between two vertices: what [`trace`] carries from one vertex to the
/// next, so that a path can branch (see *Splitting* in the module documentation).
#[derive(Clone, Copy)]
struct PathState {
    /// The ray to the next vertex, and how far it may go.
    ray: Ray,
    t_max: f32,
    /// Throughput β and the spectral-MIS ratios r_u (unidirectional) and r_l (light
    /// sampling) of pbrt-v4's `VolPathIntegrator`.
    beta: SampledSpectrum,
    r_u: SampledSpectrum,
    r_l: SampledSpectrum,
    /// Real scattering vertices so far (null events do not count).
    depth: u32,
    /// The last real vertex was a delta lobe: an emitter hit next takes no MIS weight.
    specular_bounce: bool,
    /// Product of η² over refractions, for Russian roulette.
    eta_scale: f32,
    medium: Option<u32>,
    /// The last real vertex, the reference of MIS for emitters found by BSDF or phase
    /// sampling.
    prev_ctx: LightSampleContext,
    /// The path may still split at a delta reflection (a camera path before its first
    /// real vertex).
    may_split: bool,
    /// Probability with which the path survives its first vertex (1 except for a branch;
    /// see *Splitting* in the module documentation).
    survive: f32,
}

/// Russian roulette of a branch at its first vertex (see *Splitting* in the module
/// documentation): `false` ends it; a survivor's throughput is divided by the survival
/// probability, once.
fn branch_roulette(survive: &mut f32, beta: &mut SampledSpectrum, rng: &mut Pcg32) -> bool {
    if *survive >= 1.0 {
        return true;
    }
    if rng.uniform() >= *survive {
        return false;
    }
    *beta /= *survive;
    *survive = 1.0;
    true
}

/// Follow one path (or branch) from `start`; returns its radiance estimate.
fn trace(
    scene: &Scene,
    wl: &SampledWavelengths,
    sampler: &mut Sampler,
    start: PathState,
) -> SampledSpectrum {
    let settings = &scene.integrator;
    let max_depth = settings.max_depth;
    let mut l = SampledSpectrum::ZERO;
    let PathState {
        mut ray,
        mut t_max,
        mut beta,
        mut r_u,
        mut r_l,
        mut depth,
        mut specular_bounce,
        mut eta_scale,
        mut medium,
        mut prev_ctx,
        mut may_split,
        mut survive,
    } = start;
    let mut rng = sampler.rng();
    let n_lights = scene.lights.len();
    // See `escape_scored` below.
    let mut skip_escape = false;
    // Escape sampling (module documentation): the MIS weight of the phase-sampled direction
    // for the escape its flight would score, set at a medium vertex that sampled the escape
    // through a sphere proxy; and the same weight for the coin-scored escape after the
    // refraction its flight reaches.
    let mut w_next_flight = 1.0f32;
    let mut w_next_env = 1.0f32;

    for segment in 0u32.. {
        // A branch that reached its first vertex in a medium (or crossed a null boundary)
        // plays its roulette before going on.
        if segment > 0 && !branch_roulette(&mut survive, &mut beta, &mut rng) {
            return l;
        }
        // The next surface, found only as far as the flight needs it; its SurfaceHit is built
        // only if the flight reaches it.
        let mut surface = LazySurface::new(&scene.aggregate, ray, t_max);
        let mut pending_absorption: Option<(SampledSpectrum, Vec3)> = None;
        // The emission of the surface this flight ends on was scored with the probability of
        // reaching it (see *Expected emission*), so reaching it scores nothing more.
        let mut emission_scored = false;
        // The same for the escape beyond the smooth dielectric this flight ends on.
        let mut escape_scored = false;
        // The surface hit of the flight's closest surface, where it was built already.
        let mut known_hit: Option<(ClosestHit, crate::shape::SurfaceHit)> = None;
        // This segment follows the refraction whose escape the last flight scored.
        let escape_was_scored = std::mem::take(&mut skip_escape);
        let w_flight = std::mem::replace(&mut w_next_flight, 1.0);
        let w_env = std::mem::replace(&mut w_next_env, 1.0);
        // ---- Transport through the current medium up to the next surface --------------------
        if let Some(mi) = medium {
            let inst = &scene.media[mi as usize];
            if !inst.medium.has_null_collisions() {
                // The first collision ends the flight: the query need not look past it.
                surface.lookahead = 1.0;
            }
            let mut scattered: Option<Ray> = None;
            let mut terminated = false;
            let u0 = sampler.get_1d();
            // Absorption as a weight (module documentation): (σa, what the flight is
            // tracked against), and where the flight's absorption was last applied.
            let absorb = if settings.absorption_as_weight && scene.nee_blocked(Some(mi)) {
                inst.medium.absorption_as_weight(wl)
            } else {
                None
            };
            let mut p_last = ray.o;
            let majorants = |r: &Ray, tm: f32| match absorb {
                Some((_, mp)) => MajorantIter::homogeneous(Some(MajorantSegment {
                    t_min: 0.0,
                    t_max: tm,
                    sigma_maj: mp.sigma_t() * r.d.length(),
                })),
                None => inst.medium.majorants(r, tm, wl),
            };
            // Expected emission: where every tentative collision ends the flight, the
            // emitter it would reach unscattered is scored now, weighted by the probability
            // of reaching it.
            if settings.expected_emission
                && !inst.medium.has_null_collisions()
                && !(depth == 0 && settings.hide_emitters)
                && let Some(t_exit) = scene.emitter_exit(&ray, t_max)
                && let Some(closest) = surface.up_to(t_exit)
                && let Some(li) = scene.shape_info[closest.shape as usize].light
            {
                emission_scored = true;
                let (p_pass, ratio) = free_flight(&ray, closest.t(), majorants);
                if p_pass > 0.0 {
                    let hit = scene.aggregate.surface_hit(&ray, closest);
                    let mut beta_p = beta * ratio * p_pass;
                    if let Some((sigma_a, _)) = absorb {
                        beta_p *= (-(sigma_a * (hit.p - ray.o).length())).exp();
                    }
                    l += surface_emission(
                        scene,
                        li,
                        &hit,
                        &ray,
                        specular_bounce || depth == 0,
                        &prev_ctx,
                        beta_p,
                        r_u * ratio,
                        r_l * ratio,
                        wl,
                    );
                }
            } else if settings.expected_emission
                // After a vertex that sampled its escape, the escape of a bright direction
                // takes the phase sample's small MIS weight: its coin costs little noise,
                // and the expectation a query (see *Escape sampling*).
                && w_flight == 1.0
                && !inst.medium.has_null_collisions()
                && depth + 2 <= max_depth
                && scene.escapes_through_dielectric(medium)
                && let Some(closest) = surface.up_to(t_max).copied()
                && scene.shape_info[closest.shape as usize].light.is_none()
                && scene.materials[scene.shape_info[closest.shape as usize].material as usize]
                    .is_smooth_dielectric()
            {
                // The same through a smooth dielectric: the flight would refract out, with
                // the expected weight of the lobe choice, and escape to the infinite lights.
                let (hit, escape) =
                    flight_escape(scene, &ray, &closest, medium, wl, scene.escape_min_radiance);
                if let Some(esc) = escape {
                    escape_scored = true;
                    let (p_pass, ratio) = free_flight(&ray, closest.t(), majorants);
                    if p_pass > 0.0 {
                        let mut beta_p = beta * ratio * esc.weight * p_pass;
                        if let Some((sigma_a, _)) = absorb {
                            beta_p *= (-(sigma_a * (hit.p - ray.o).length())).exp();
                        }
                        // After a delta lobe the escape takes no MIS weight (and a phase
                        // sample that has one keeps the coins, above).
                        l += beta_p * esc.le / (r_u * ratio).average();
                    }
                }
                // The vertex reuses the hit if the flight gets there.
                known_hit = Some((closest, hit));
            }
            let t_maj = sample_flight_to_surface(
                &ray,
                t_max,
                u0,
                &mut rng,
                majorants,
                |t| surface.before(t),
                |p| match absorb {
                    Some((_, mp)) => mp,
                    None => inst.medium.sample_point(p, wl),
                },
                |p, mp, sigma_maj, t_maj, rng| {
                    if let Some((sigma_a, _)) = absorb {
                        beta *= (-(sigma_a * (p - p_last).length())).exp();
                        p_last = p;
                    }
                    // Emission at every tentative collision (pbrt-v4): the source term j
                    // (σa·Le, or Le for EmissionModel::Source) weighted by 1/σ_maj.
                    if depth < max_depth && !mp.le.is_zero() {
                        let pdf = sigma_maj[0] * t_maj[0];
                        let betap = beta * t_maj / pdf;
                        let r_e = r_u * sigma_maj * t_maj / pdf;
                        if !r_e.is_zero() {
                            l += betap * inst.emission_model.source_term(mp) / r_e.average();
                        }
                    }
                    // Real or null collision, with probabilities σt/σ_maj and σn/σ_maj at the
                    // hero wavelength. A real collision always scatters and carries the albedo
                    // σs/σt as a weight (absorption as weight, as Mitsuba's volpath), instead of
                    // pbrt-v4's analogue absorption event with probability σa/σ_maj: in a
                    // chromatic medium the hero wavelength's absorption would end paths that
                    // still carry the other wavelengths, which measured 2-3x the per-sample
                    // variance of Mitsuba's volpath in its peer scenes. Russian roulette on the
                    // MIS-normalised throughput ends paths instead. σs/σt > 1 where an RGB albedo
                    // grid's spectrum exceeds 1 (σa < 0); σt = σa + σs stays the true extinction.
                    let sigma_t = (mp.sigma_a + mp.sigma_s).clamp_zero();
                    let p_scatter = sigma_t[0] / sigma_maj[0];
                    let u_mode = rng.uniform();
                    if u_mode < p_scatter {
                        // Real scattering.
                        if depth + 2 > max_depth {
                            terminated = true;
                            return ControlFlow::Break(());
                        }
                        depth += 1;
                        let pdf = t_maj[0] * sigma_t[0];
                        beta *= t_maj * mp.sigma_s / pdf;
                        r_u *= t_maj * sigma_t / pdf;
                        if beta.is_zero() || r_u.is_zero() {
                            terminated = true;
                            return ControlFlow::Break(());
                        }
                        let wo = -ray.d;
                        let ctx = LightSampleContext { p, n: Vec3::ZERO };
                        // Next-event estimation from the medium vertex; where no light can
                        // be seen from this medium it would score zero, and only its sample
                        // dimensions are consumed.
                        // Behind glass, the escape through it is sampled instead where the
                        // medium lies in a sphere proxy (module documentation).
                        let guide = if settings.escape_sampling
                            && n_lights > 0
                            && scene.nee_blocked(Some(mi))
                            && !inst.medium.has_null_collisions()
                            && depth + 2 <= max_depth
                            && scene.escapes_through_dielectric(Some(mi))
                        {
                            scene.escape_proxy(mi, p)
                        } else {
                            None
                        };
                        if n_lights > 0 && scene.nee_blocked(Some(mi)) {
                            match guide {
                                Some(proxy) => {
                                    l += escape_sample(
                                        scene, inst, proxy, mi, p, wo, wl, sampler, beta, r_u,
                                    );
                                }
                                None => skip_light_sample(sampler),
                            }
                        } else if n_lights > 0 {
                            let phase = &inst.phase;
                            l += sample_ld(
                                scene,
                                &ctx,
                                Some(mi),
                                wl,
                                sampler,
                                rng,
                                beta,
                                r_u,
                                |wi| {
                                    let f = phase.eval(wo, wi, wl);
                                    (f, phase.pdf(wo, wi, wl))
                                },
                            );
                        }
                        // Phase-function sampling for the continuation.
                        let Some(ps) = inst.phase.sample(wo, sampler.get_2d(), wl) else {
                            terminated = true;
                            return ControlFlow::Break(());
                        };
                        if ps.pdf <= 0.0 {
                            terminated = true;
                            return ControlFlow::Break(());
                        }
                        if let Some(proxy) = guide {
                            let p_escape = proxy.pdf(p, ps.wi, |w| escape_pdf_out(scene, &ctx, w));
                            w_next_flight = ps.pdf / (ps.pdf + p_escape);
                        }
                        beta *= ps.p / ps.pdf;
                        r_l = r_u / ps.pdf;
                        prev_ctx = ctx;
                        scattered = Some(Ray::new(p, ps.wi));
                        specular_bounce = false;
                        ControlFlow::Break(())
                    } else {
                        // Null scattering: continue the tentative walk.
                        let sigma_n = (sigma_maj - mp.sigma_a - mp.sigma_s).clamp_zero();
                        let pdf = t_maj[0] * sigma_n[0];
                        if pdf == 0.0 {
                            beta = SampledSpectrum::ZERO;
                        } else {
                            beta *= t_maj * sigma_n / pdf;
                            r_u *= t_maj * sigma_n / pdf;
                            r_l *= t_maj * sigma_maj / pdf;
                        }
                        if beta.is_zero() || r_u.is_zero() {
                            ControlFlow::Break(())
                        } else {
                            ControlFlow::Continue(())
                        }
                    }
                },
            );
            if terminated || beta.is_zero() || r_u.is_zero() || !beta.is_finite() {
                return l;
            }
            if let Some(next) = scattered {
                ray = next;
                t_max = f32::INFINITY;
                // Medium vertices play the same roulette as surface vertices: with absorption
                // as a weight, it is what ends paths in a medium of albedo < 1.
                if depth > settings.rr_depth {
                    match russian_roulette(beta * eta_scale / r_u.average(), sampler.get_1d()) {
                        Some(q) => beta /= q,
                        None => return l,
                    }
                }
                continue;
            }
            beta *= t_maj / t_maj[0];
            r_u *= t_maj / t_maj[0];
            r_l *= t_maj / t_maj[0];
            if !beta.is_finite() {
                return l;
            }
            pending_absorption = absorb.map(|(sigma_a, _)| (sigma_a, p_last));
        }
        // The refracted ray whose escape was scored is known to escape: no query.
        let hit = if escape_was_scored && medium.is_none() {
            None
        } else {
            surface.finish()
        };
        if let Some((sigma_a, p_last)) = pending_absorption.take() {
            let t_end = hit.as_ref().map_or(t_max, ClosestHit::t);
            let d = (ray.at(t_end) - p_last).length();
            beta *= if d.is_finite() {
                (-(sigma_a * d)).exp()
            } else {
                sigma_a.map(|a| if a > 0.0 { 0.0 } else { 1.0 })
            };
            if beta.is_zero() {
                return l;
            }
        }

        // ---- Escape: infinite lights ---------------------------------------------------------
        let Some(closest) = hit else {
            if !escape_was_scored && !(depth == 0 && settings.hide_emitters) {
                for &li in &scene.infinite_lights {
                    let light = &scene.lights[li as usize];
                    let le = light.le(ray.d, wl);
                    if le.is_zero() {
                        continue;
                    }
                    if depth == 0 || specular_bounce {
                        l += beta * le * w_env / r_u.average();
                    } else {
                        let p_l = scene.light_sampler.pmf(prev_ctx.p, li as usize)
                            * light.pdf_li(&prev_ctx, ray.d, ray.o, ray.d, 0);
                        l += beta * le / (r_u + r_l * p_l).average();
                    }
                }
            }
            break;
        };
        let shape_id = closest.shape;
        t_max = f32::INFINITY;
        let info = &scene.shape_info[shape_id as usize];
        let material = &scene.materials[info.material as usize];
        if material.is_null() && info.light.is_none() {
            // Index-matched boundary that emits nothing: only its point and normal matter.
            let (p, ng) = scene.aggregate.point_normal(&ray, &closest);
            medium = medium_after(info, medium, ray.d, ng);
            ray = Ray::new(offset_ray_origin(p, ng, ray.d), ray.d);
            continue;
        }
        let hit = match known_hit {
            Some((c, h)) if c == closest => h,
            _ => scene.aggregate.surface_hit(&ray, &closest),
        };

        // ---- Emission of a surface that was hit -----------------------------------------------
        if let Some(li) = info.light
            && !emission_scored
            && !(depth == 0 && settings.hide_emitters)
        {
            l += surface_emission(
                scene,
                li,
                &hit,
                &ray,
                depth == 0 || specular_bounce,
                &prev_ctx,
                beta,
                r_u,
                r_l,
                wl,
            );
        }

        // A branch's first surface vertex, after its emission (see *Splitting* in the module
        // documentation).
        if !branch_roulette(&mut survive, &mut beta, &mut rng) {
            return l;
        }
        if material.is_null() {
            // Index-matched boundary: same direction, possibly a new medium.
            medium = medium_after(info, medium, ray.d, hit.ng);
            ray = Ray::new(offset_ray_origin(hit.p, hit.ng, ray.d), ray.d);
            continue;
        }
        let frame = Frame::from_zx(hit.ns, hit.dpdu);
        let wo = frame.to_local(-ray.d);
        if wo.z == 0.0 {
            break;
        }
        let bsdf = material.bsdf(hit.uv, wl);
        let flags = bsdf.flags();
        // The light-sampling context of this vertex, for its own next-event estimation and
        // for the MIS weight of an emitter its BSDF sample finds (the same in both).
        let surface_ctx = LightSampleContext::surface(hit.p, hit.ns, -ray.d, flags);

        // ---- Next-event estimation at a surface (needs a vertex that can still scatter) --------
        let can_scatter = depth + 2 <= max_depth;
        // Expected emission through glass at a vertex reached through vacuum (module
        // documentation): the flight had no coin, the lobe choice has.
        if settings.expected_emission
            && medium.is_none()
            && !escape_scored
            && can_scatter
            && !scene.infinite_lights.is_empty()
            && info.light.is_none()
            && material.is_smooth_dielectric()
            && let Some(esc) = escape_through_dielectric(
                scene,
                info,
                &bsdf,
                &frame,
                wo,
                &hit,
                None,
                wl,
                scene.escape_min_radiance,
            )
        {
            l += beta * esc.weight * esc.le / r_u.average();
            escape_scored = true;
        }
        if can_scatter && n_lights > 0 && flags.is_non_specular() {
            let ctx = surface_ctx;
            l += sample_ld_surface(
                scene, &ctx, &hit, info, medium, wl, sampler, &mut rng, beta, r_u, &bsdf, &frame,
                wo,
            );
        }

        // ---- BSDF sampling -----------------------------------------------------------------
        let uc = sampler.get_1d();
        let u = sampler.get_2d();
        let Some(choice) =
            LobeChoice::new(&bsdf, wo, uc, u, may_split && depth == 0 && can_scatter)
        else {
            break;
        };
        if let Some(refl) = choice.branch {
            // Splitting (module documentation): the reflection as a branch of its own with
            // weight f·|cos θ|, on its own sample stream; this path takes the other lobe.
            may_split = false;
            let wi = frame.to_world(refl.wi);
            let branch = PathState {
                ray: Ray::new(offset_ray_origin(hit.p, hit.ng, wi), wi),
                t_max: f32::INFINITY,
                beta: beta * refl.f * refl.wi.z.abs(),
                r_u,
                // After a delta lobe r_l is not read before the next real vertex sets it.
                r_l: r_u,
                depth: depth + 1,
                specular_bounce: true,
                eta_scale,
                medium,
                prev_ctx: surface_ctx,
                may_split: false,
                survive: refl.pdf,
            };
            if !branch.beta.is_zero() {
                l += trace(scene, wl, &mut sampler.fork(), branch);
            }
        }
        let (bs, split_weight) = (choice.sample, choice.weight);
        if bs.pdf <= 0.0 || bs.f.is_zero() {
            break;
        }
        let wi_world = frame.to_world(bs.wi);
        let is_null_event = bs.flags.contains(BsdfFlags::NULL);
        if !is_null_event {
            if !can_scatter {
                break;
            }
            depth += 1;
        }
        beta *= bs.f * (bs.wi.z.abs() / bs.pdf * split_weight);
        if is_null_event {
            // Straight through (thin dielectric): the previous real vertex stays the MIS
            // reference, as for a null boundary.
        } else {
            r_l = r_u / bs.pdf;
            specular_bounce = bs.flags.is_specular();
            prev_ctx = surface_ctx;
        }
        // The escape this refraction leads to was scored by the flight that reached it.
        skip_escape = escape_scored && bs.flags == BsdfFlags::SPECULAR_TRANSMISSION;
        if bs.flags.contains(BsdfFlags::TRANSMISSION) {
            eta_scale *= bs.eta * bs.eta;
            medium = medium_after(info, medium, wi_world, hit.ng);
        }
        // A refraction into vacuum that the flight from a medium vertex reached, through
        // glass that escape sampling passes (`escape_sample`): the escape it may lead to
        // takes that vertex's weight.
        if bs.flags == BsdfFlags::SPECULAR_TRANSMISSION
            && medium.is_none()
            && info.light.is_none()
            && material.is_smooth_dielectric()
        {
            w_next_env = w_flight;
        }
        ray = Ray::new(offset_ray_origin(hit.p, hit.ng, wi_world), wi_world);

        // ---- Russian roulette on the MIS-normalised throughput (see `russian_roulette`) -------
        // Mitsuba's volpath starts it after `rr_depth` real events (`depth > rr_depth`, unlike
        // its path tracer's `>=`): with the peer scenes' max_depth 6 and rr_depth 5 it never
        // plays, and playing it at depth 5 multiplied rare caustic paths (a medium vertex,
        // then a thin-dielectric reflection into the light) by 1/q, fireflies of 10-20 σ.
        if depth > settings.rr_depth {
            match russian_roulette(beta * eta_scale / r_u.average(), sampler.get_1d()) {
                Some(q) => beta /= q,
                None => break,
            }
        }
        if beta.is_zero() || !beta.is_finite() {
            break;
        }
    }
    l
}

/// Russian roulette on the MIS-normalised throughput `rr_beta` (times η²): survive with
/// probability q = min(max_λ rr_beta, [`RR_MAX_SURVIVAL`]); returns q, or `None` when the
/// path ends.
fn russian_roulette(rr_beta: SampledSpectrum, u: f32) -> Option<f32> {
    let q = rr_beta.max_component().min(RR_MAX_SURVIVAL);
    (u < q).then_some(q)
}

/// Cap of the survival probability. Mitsuba caps at 0.95, which kills 5 % of the paths per
/// vertex even at throughput 1: in a high-albedo medium (clouds, a = 0.99 slabs of optical
/// depth 16) the few long diffusion paths that survive then carry weights 0.95⁻ⁿ, and T of
/// the τ = 16 slab had an 11 % standard error. pbrt-v4 survives with probability rrBeta
/// itself; the cap below 1 only keeps albedo-1 media with unbounded `max_depth` finite.
const RR_MAX_SURVIVAL: f32 = 0.999;

/// Direct light at a medium vertex (`eval(wi) = (phase value, phase pdf)`).
#[allow(clippy::too_many_arguments)]
fn sample_ld(
    scene: &Scene,
    ctx: &LightSampleContext,
    medium: Option<u32>,
    wl: &SampledWavelengths,
    sampler: &mut Sampler,
    rng: &mut Pcg32,
    beta: SampledSpectrum,
    r_p: SampledSpectrum,
    eval: impl Fn(Vec3) -> (SampledSpectrum, f32),
) -> SampledSpectrum {
    let Some((ls, light_pdf)) = sample_light(scene, ctx, sampler, wl) else {
        return SampledSpectrum::ZERO;
    };
    let (f_hat, scatter_pdf) = eval(ls.wi);
    if f_hat.is_zero() {
        return SampledSpectrum::ZERO;
    }
    shadow_contribution(
        scene,
        ctx.p,
        ls.p_light,
        medium,
        wl,
        rng,
        beta,
        r_p,
        f_hat,
        ls.l,
        light_pdf,
        scatter_pdf,
        ls.is_delta,
    )
}

/// Pick a light with the scene's [`crate::light::LightSampler`] and sample a point on it: the
/// sample and its pdf (selection × solid angle), or `None` when it carries nothing.
fn sample_light(
    scene: &Scene,
    ctx: &LightSampleContext,
    sampler: &mut Sampler,
    wl: &SampledWavelengths,
) -> Option<(crate::light::LightLiSample, f32)> {
    let chosen = scene.light_sampler.sample(ctx.p, sampler.get_1d());
    let u_light = sampler.get_2d();
    let uc = sampler.get_1d();
    let chosen = chosen?;
    let ls = scene.lights[chosen.index].sample_li(ctx, u_light, uc, wl)?;
    if ls.pdf <= 0.0 || ls.l.is_zero() {
        return None;
    }
    let light_pdf = ls.pdf * chosen.pmf;
    Some((ls, light_pdf))
}

/// The sample dimensions [`sample_light`] takes, consumed without sampling: a vertex whose
/// light sample is skipped keeps the dimension layout of every other vertex.
fn skip_light_sample(sampler: &mut Sampler) {
    sampler.get_1d();
    sampler.get_2d();
    sampler.get_1d();
}

/// Direct light at a surface vertex.
#[allow(clippy::too_many_arguments)]
fn sample_ld_surface(
    scene: &Scene,
    ctx: &LightSampleContext,
    hit: &crate::shape::SurfaceHit,
    info: &ShapeInfo,
    medium: Option<u32>,
    wl: &SampledWavelengths,
    sampler: &mut Sampler,
    rng: &mut Pcg32,
    beta: SampledSpectrum,
    r_p: SampledSpectrum,
    bsdf: &crate::bsdf::Bsdf,
    frame: &Frame,
    wo: Vec3,
) -> SampledSpectrum {
    let Some((ls, light_pdf)) = sample_light(scene, ctx, sampler, wl) else {
        return SampledSpectrum::ZERO;
    };
    // The shadow ray starts on the side it leaves towards, in that side's medium.
    let start_medium = if ls.wi.dot(hit.ng) * (-frame.to_world(wo)).dot(hit.ng) > 0.0 {
        medium_after(info, medium, ls.wi, hit.ng)
    } else {
        medium
    };
    if scene.nee_blocked(start_medium) {
        return SampledSpectrum::ZERO;
    }
    let wi = frame.to_local(ls.wi);
    let f_hat = bsdf.f(wo, wi, TransportMode::Radiance) * wi.z.abs();
    // Light leaking through where shading and geometric normals disagree.
    if f_hat.is_zero() || ls.wi.dot(hit.ng) * wi.z <= 0.0 {
        return SampledSpectrum::ZERO;
    }
    let scatter_pdf = bsdf.pdf(wo, wi, TransportMode::Radiance);
    let o = offset_ray_origin(hit.p, hit.ng, ls.wi);
    shadow_contribution(
        scene,
        o,
        ls.p_light,
        start_medium,
        wl,
        rng,
        beta,
        r_p,
        f_hat,
        ls.l,
        light_pdf,
        scatter_pdf,
        ls.is_delta,
    )
}

/// The MIS-weighted emission of area light `li` at `hit`, reached along `ray` with
/// throughput `beta` and ratios `r_u`, `r_l`; with weight 1 where no light sample could have
/// found it (`unweighted`: the camera ray, or after a delta lobe).
#[allow(clippy::too_many_arguments)]
fn surface_emission(
    scene: &Scene,
    li: u32,
    hit: &crate::shape::SurfaceHit,
    ray: &Ray,
    unweighted: bool,
    prev_ctx: &LightSampleContext,
    beta: SampledSpectrum,
    r_u: SampledSpectrum,
    r_l: SampledSpectrum,
    wl: &SampledWavelengths,
) -> SampledSpectrum {
    let light = &scene.lights[li as usize];
    let le = light.l(hit.p, hit.ng, hit.uv, -ray.d, wl);
    if le.is_zero() {
        SampledSpectrum::ZERO
    } else if unweighted {
        beta * le / r_u.average()
    } else {
        let p_l = scene.light_sampler.pmf(prev_ctx.p, li as usize)
            * light.pdf_li(prev_ctx, ray.d, hit.p, hit.ng, hit.prim);
        beta * le / (r_u + r_l * p_l).average()
    }
}

/// What a flight that reaches the smooth dielectric at `hit` unscattered brings from the
/// infinite lights through it: see [`escape_through_dielectric`].
struct Escape {
    /// The expected weight of the refraction over the lobe choice: f·|cos θ| of the refracted
    /// lobe (chosen with probability 1 − F, or split off with weight 1 − F, and then weighing
    /// f·|cos θ|/(1 − F)).
    weight: SampledSpectrum,
    /// The infinite lights' radiance along the refracted ray.
    le: SampledSpectrum,
}

/// The light a path in `medium` that reaches the smooth dielectric at `hit` (`info`, its
/// `bsdf` in `frame`, `wo` local) brings by refracting into vacuum and escaping the scene
/// (see *Expected emission* in the module documentation); `None` where the refracted ray
/// does not escape (total internal reflection, another medium beyond, a surface in the way,
/// a ray that enters the shape) or brings nothing.
#[allow(clippy::too_many_arguments)]
fn escape_through_dielectric(
    scene: &Scene,
    info: &ShapeInfo,
    bsdf: &crate::bsdf::Bsdf,
    frame: &Frame,
    wo: Vec3,
    hit: &crate::shape::SurfaceHit,
    medium: Option<u32>,
    wl: &SampledWavelengths,
    min_radiance: f32,
) -> Option<Escape> {
    if wo.z == 0.0 {
        return None;
    }
    // u = 1 lies in the refraction's interval of the lobe choice wherever there is one; the
    // vertex builds the same frame and lobe, so the ray below is the one it follows.
    let refraction = bsdf.sample_f(wo, 1.0, crate::math::Vec2::ZERO, TransportMode::Radiance)?;
    if refraction.flags != BsdfFlags::SPECULAR_TRANSMISSION
        || refraction.pdf.is_nan()
        || refraction.pdf <= 0.0
    {
        return None;
    }
    let wi = frame.to_world(refraction.wi);
    // A ray that enters the shape meets it again (shapes that bound media are closed).
    if wi.dot(hit.ng) <= 0.0 || medium_after(info, medium, wi, hit.ng).is_some() {
        return None;
    }
    let le = scene
        .infinite_lights
        .iter()
        .fold(SampledSpectrum::ZERO, |acc, &li| {
            acc + scene.lights[li as usize].le(wi, wl)
        });
    let weight = refraction.f * refraction.wi.z.abs();
    // Only light brighter than what a scattered continuation brings, estimated by the
    // environment's mean, gains from it ([`crate::scene::ESCAPE_CONTRAST`]); the rest keeps
    // the coins, and its ray needs no query here. Both sides of the comparison are outside
    // radiance: the transmitted share 1 − F, without the η² by which radiance is denser
    // inside, which a scattered continuation carries too.
    if refraction.pdf * le.average() <= min_radiance {
        return None;
    }
    let escape = Ray::new(offset_ray_origin(hit.p, hit.ng, wi), wi);
    // Any hit blocks it: an occlusion query stops at the first.
    if scene.aggregate.occluded(&escape, f32::INFINITY) {
        return None;
    }
    Some(Escape { weight, le })
}

/// The escape of a flight along `ray` in `medium` beyond `closest`, its first surface (a
/// smooth dielectric that emits nothing): the surface hit, and
/// [`escape_through_dielectric`] there. The expected escape of a phase-sampled flight and
/// [`escape_sample`] take it from here, so that both strategies of the escape's MIS score
/// the same paths.
fn flight_escape(
    scene: &Scene,
    ray: &Ray,
    closest: &ClosestHit,
    medium: Option<u32>,
    wl: &SampledWavelengths,
    min_radiance: f32,
) -> (crate::shape::SurfaceHit, Option<Escape>) {
    let hit = scene.aggregate.surface_hit(ray, closest);
    let info = &scene.shape_info[closest.shape as usize];
    let frame = Frame::from_zx(hit.ns, hit.dpdu);
    let bsdf = scene.materials[info.material as usize].bsdf(hit.uv, wl);
    let escape = escape_through_dielectric(
        scene,
        info,
        &bsdf,
        &frame,
        frame.to_local(-ray.d),
        &hit,
        medium,
        wl,
        min_radiance,
    );
    (hit, escape)
}

/// Density per steradian of the exit directions that [`escape_sample`] draws from `ctx`: one
/// of the infinite lights chosen uniformly, then its own sampling.
fn escape_pdf_out(scene: &Scene, ctx: &LightSampleContext, w: Vec3) -> f32 {
    let n = scene.infinite_lights.len();
    if n == 0 {
        return 0.0;
    }
    scene
        .infinite_lights
        .iter()
        .map(|&li| scene.lights[li as usize].pdf_li(ctx, w, Vec3::ZERO, Vec3::ZERO, 0))
        .sum::<f32>()
        / n as f32
}

/// Escape sampling at medium vertex `p` (module documentation): an infinite light's
/// direction drawn from its own distribution, the direction from `p` that the sphere proxy
/// refracts into it, and the light that the real ray along it brings through the glass,
/// weighed by MIS against the phase function (balance heuristic). It takes the dimensions
/// of the light sample it replaces ([`skip_light_sample`]).
#[allow(clippy::too_many_arguments)]
fn escape_sample(
    scene: &Scene,
    inst: &crate::scene::MediumInstance,
    proxy: &super::escape_guide::SphereProxy,
    medium: u32,
    p: Vec3,
    wo: Vec3,
    wl: &SampledWavelengths,
    sampler: &mut Sampler,
    beta: SampledSpectrum,
    r_u: SampledSpectrum,
) -> SampledSpectrum {
    let u_pick = sampler.get_1d();
    let u = sampler.get_2d();
    // The light sample's last dimension (an area light's triangle choice), unused here.
    sampler.get_1d();
    let lights = &scene.infinite_lights;
    if lights.is_empty() {
        return SampledSpectrum::ZERO;
    }
    let ctx = LightSampleContext { p, n: Vec3::ZERO };
    let k = ((u_pick * lights.len() as f32) as usize).min(lights.len() - 1);
    let Some((w_out, _)) = scene.lights[lights[k] as usize].sample_direction(&ctx, u) else {
        return SampledSpectrum::ZERO;
    };
    let Some(smp) = proxy.sample(p, w_out, |w| escape_pdf_out(scene, &ctx, w)) else {
        return SampledSpectrum::ZERO;
    };
    // The real ray: its first surface must be the glass it escapes through, as for the
    // phase-sampled flight's escape.
    let ray = Ray::new(p, smp.wi);
    let Some(closest) = scene.aggregate.intersect_t(&ray, f32::INFINITY) else {
        return SampledSpectrum::ZERO;
    };
    let info = &scene.shape_info[closest.shape as usize];
    let material = &scene.materials[info.material as usize];
    if info.light.is_some() || !material.is_smooth_dielectric() {
        return SampledSpectrum::ZERO;
    }
    let (hit, escape) = flight_escape(scene, &ray, &closest, Some(medium), wl, 0.0);
    let Some(esc) = escape else {
        return SampledSpectrum::ZERO;
    };
    // A homogeneous medium (no null collisions): the transmittance in closed form.
    let mp = inst.medium.sample_point(p, wl);
    let sigma_t = (mp.sigma_a + mp.sigma_s).clamp_zero();
    let tr = (-(sigma_t * (hit.p - p).length())).exp();
    let f = inst.phase.eval(wo, smp.wi, wl);
    let p_phase = inst.phase.pdf(wo, smp.wi, wl);
    beta * f * tr * esc.weight * esc.le / ((smp.pdf + p_phase) * r_u.average())
}

/// How far ahead of a tentative collision the scene is queried: one query covers the next
/// few collisions of a null-collision chain instead of one query each. Where every
/// collision is real (a homogeneous medium), the query stops at the collision instead: a
/// shorter ray visits fewer BVH nodes (homo_null_envmap 407 → 400 M instructions, 32²,
/// 15 spp; the same hits, so the same image).
const SURFACE_LOOKAHEAD: f32 = 2.0;

/// The first surface along a flight's ray, queried lazily: up to a tentative collision
/// (times [`SURFACE_LOOKAHEAD`]) while the flight is in a medium, in full only once it has
/// left the medium (see [`sample_t_maj_to_surface`]). The queries give the same closest hit
/// as one query up to `t_max`: a hit before a query's bound is the closest overall.
struct LazySurface<'a> {
    aggregate: &'a Aggregate,
    ray: Ray,
    t_max: f32,
    /// Query bound over the collision distance ([`SURFACE_LOOKAHEAD`] or 1).
    lookahead: f32,
    /// No surface before this distance.
    clear: f32,
    /// The closest hit, once a query found it.
    hit: Option<ClosestHit>,
}

impl<'a> LazySurface<'a> {
    fn new(aggregate: &'a Aggregate, ray: Ray, t_max: f32) -> Self {
        Self {
            aggregate,
            ray,
            t_max,
            lookahead: SURFACE_LOOKAHEAD,
            clear: 0.0,
            hit: None,
        }
    }

    /// The distance of the closest surface if it lies before `t`.
    fn before(&mut self, t: f32) -> Option<f32> {
        if let Some(h) = &self.hit {
            return (h.t() < t).then_some(h.t());
        }
        if t <= self.clear || self.clear >= self.t_max {
            return None;
        }
        let bound = (t * self.lookahead).min(self.t_max);
        self.hit = self.aggregate.intersect_t(&self.ray, bound);
        self.clear = bound;
        self.hit.as_ref().map(ClosestHit::t).filter(|&ts| ts < t)
    }

    /// The closest hit if it lies before `t` (at most `t_max`), queried now if need be.
    fn up_to(&mut self, t: f32) -> Option<&ClosestHit> {
        let bound = t.min(self.t_max);
        if self.hit.is_none() && self.clear < bound {
            self.hit = self.aggregate.intersect_t(&self.ray, bound);
            self.clear = bound;
        }
        self.hit.as_ref().filter(|h| h.t() <= bound)
    }

    /// The closest hit up to `t_max`.
    fn finish(self) -> Option<ClosestHit> {
        if self.hit.is_some() || self.clear >= self.t_max {
            self.hit
        } else {
            self.aggregate.intersect_t(&self.ray, self.t_max)
        }
    }
}

/// Whether surface point `p` is within the origin offset ([`offset_ray_origin`]) of the
/// plane through `p0` with normal `n0`: the same crossing as the one at `p0`.
fn same_crossing(p0: Vec3, n0: Vec3, p: Vec3) -> bool {
    (p - p0).dot(n0).abs() <= origin_offset(p0)
}

/// Trace the shadow ray from `o` to `p_light` through null boundaries and media (ratio
/// tracking with spectral MIS) and return the MIS-weighted contribution.
#[allow(clippy::too_many_arguments)]
fn shadow_contribution(
    scene: &Scene,
    mut o: Vec3,
    p_light: Vec3,
    mut medium: Option<u32>,
    wl: &SampledWavelengths,
    rng: &mut Pcg32,
    beta: SampledSpectrum,
    r_p: SampledSpectrum,
    f_hat: SampledSpectrum,
    le: SampledSpectrum,
    light_pdf: f32,
    scatter_pdf: f32,
    is_delta: bool,
) -> SampledSpectrum {
    let mut t_ray = SampledSpectrum::ONE;
    let mut r_l = SampledSpectrum::ONE;
    let mut r_u = SampledSpectrum::ONE;
    // Bounded: a shadow ray takes at most this many queries ([`SEGMENT_HITS`] crossings
    // each).
    let mut found = SegmentHits::new(0.0);
    'queries: for _ in 0..256 {
        let d = p_light - o;
        let dist = d.length();
        if !(dist > 0.0 && dist.is_finite()) {
            break;
        }
        let dir = d / dist;
        let ray = Ray::new(o, dir);
        let seg = dist * (1.0 - 1e-4);
        // Every surface up to the first that stops the ray, in one traversal.
        scene
            .aggregate
            .intersect_segment(&ray, seg, &scene.shadow_stops, &mut found);
        // A surface that stops the ray ends the list: nothing reaches the light.
        if found
            .hits
            .last()
            .is_some_and(|h| scene.shadow_stops[h.shape as usize])
        {
            return SampledSpectrum::ZERO;
        }
        let reaches_light = found.complete >= seg;
        let mut t_prev = 0.0;
        // The last crossing: shape, point and geometric normal.
        let mut crossed: Option<(u32, Vec3, Vec3)> = None;
        for i in 0..=found.hits.len() {
            let closest = found.hits.get(i);
            let t_end = match closest {
                Some(h) => h.t(),
                None if reaches_light => seg,
                None => break,
            };
            if let Some(mi) = medium {
                let inst = &scene.media[mi as usize];
                let len = t_end - t_prev;
                if let Some(sigma_t) = inst.medium.constant_sigma_t(wl) {
                    // Homogeneous: Beer–Lambert in closed form (the ray is unit length). Ratio
                    // tracking against σ_maj = σt would score 0 or 1 (σn = 0 at every
                    // tentative collision); the closed form has no variance and samples
                    // nothing, so the spectral-MIS ratios r_l and r_u keep their values
                    // (Mitsuba's volpath tracks here too). At equal samples (64², 256 spp,
                    // 8 seeds) it lowered the MSE by 15 % in homogeneous_box, 31 % in
                    // hg_sphere_sun and 32 % in chromatic_medium.
                    t_ray *= (-(sigma_t * len)).exp();
                    // Roulette before the work past the boundary, as ratio tracking plays
                    // it at its collisions below.
                    if closest.is_some() {
                        t_ray = shadow_roulette(t_ray, r_l, r_u, rng);
                    }
                } else {
                    let sub = Ray::new(ray.at(t_prev), dir);
                    let u = rng.uniform();
                    let t_maj = sample_t_maj_with(
                        &sub,
                        len,
                        u,
                        rng,
                        wl,
                        &inst.medium,
                        |p| inst.medium.sigma_t_point(p, wl),
                        |_p, sigma_t, sigma_maj, t_maj, rng| {
                            let sigma_n = (sigma_maj - *sigma_t).clamp_zero();
                            let pdf = t_maj[0] * sigma_maj[0];
                            t_ray *= t_maj * sigma_n / pdf;
                            r_l *= t_maj * sigma_maj / pdf;
                            r_u *= t_maj * sigma_n / pdf;
                            t_ray = shadow_roulette(t_ray, r_l, r_u, rng);
                            if t_ray.is_zero() {
                                ControlFlow::Break(())
                            } else {
                                ControlFlow::Continue(())
                            }
                        },
                    );
                    t_ray *= t_maj / t_maj[0];
                    r_l *= t_maj / t_maj[0];
                    r_u *= t_maj / t_maj[0];
                }
            }
            if t_ray.is_zero() || !t_ray.is_finite() {
                return SampledSpectrum::ZERO;
            }
            let Some(closest) = closest else {
                break 'queries;
            };
            let (p, ng) = scene.aggregate.point_normal(&ray, closest);
            t_prev = t_end;
            if let Some((shape, p0, n0)) = crossed {
                // Two hits of one crossing (the triangles of an edge or vertex the ray
                // passes through): the second lies on the first's plane, where a restarted
                // query's offset origin skipped it. (The medium's transmittance up to it was
                // applied: the same product as over the whole stretch.)
                if closest.shape == shape && same_crossing(p0, n0, p) {
                    continue;
                }
            }
            let info = &scene.shape_info[closest.shape as usize];
            let material = &scene.materials[info.material as usize];
            if !material.is_null() {
                let h = scene.aggregate.surface_hit(&ray, closest);
                let frame = Frame::from_zx(h.ns, h.dpdu);
                let tr = material
                    .bsdf(h.uv, wl)
                    .null_transmission(frame.to_local(-dir));
                if tr.is_zero() {
                    return SampledSpectrum::ZERO;
                }
                t_ray *= tr;
            }
            medium = medium_after(info, medium, dir, ng);
            crossed = Some((closest.shape, p, ng));
        }
        // The query ended before the light (at a surface it could not see past): go on
        // from the last crossing.
        let Some((_, p, ng)) = crossed else { break };
        o = offset_ray_origin(p, ng, dir);
    }
    r_l *= r_p * light_pdf;
    r_u *= r_p * scatter_pdf;
    if is_delta {
        beta * f_hat * t_ray * le / r_l.average()
    } else {
        beta * f_hat * t_ray * le / (r_l + r_u).average()
    }
}
