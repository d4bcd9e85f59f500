//! The unidirectional path tracer: next-event estimation with multiple importance sampling
//! (Veach 1997, ch. 9; pbrt-v4 `PathIntegrator::Li`) and Russian roulette.

use super::LobeChoice;
use crate::bsdf::TransportMode;
use crate::light::LightSampleContext;
use crate::math::{Frame, Ray, offset_ray_origin};
use crate::sampler::Sampler;
use crate::sampling::power_heuristic;
use crate::scene::Scene;
use crate::spectrum::{SampledSpectrum, SampledWavelengths};

/// Radiance arriving at the camera along `ray` (which starts at the camera, `t_max` = far
/// clip), at wavelengths `wl`.
pub fn path_li(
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
        depth: 0,
        specular_bounce: true,
        prev_ctx: LightSampleContext {
            p: ray.o,
            n: crate::math::Vec3::ZERO,
        },
        prev_bsdf_pdf: 0.0,
        eta_scale: 1.0,
        may_split: scene.integrator.split_specular,
        survive: 1.0,
    };
    trace(scene, wl, sampler, start)
}

/// The state of a path between two vertices, so that it can branch (the splitting of
/// `volpath`, whose module documentation has the details and measurements).
#[derive(Clone, Copy)]
struct PathState {
    ray: Ray,
    t_max: f32,
    beta: SampledSpectrum,
    /// Number of scattering vertices so far; a vertex found after `depth` bounces closes a
    /// path of `depth + 1` segments.
    depth: u32,
    specular_bounce: bool,
    prev_ctx: LightSampleContext,
    prev_bsdf_pdf: f32,
    eta_scale: f32,
    /// The path may still split at a delta reflection (before its first vertex).
    may_split: bool,
    /// Probability with which the path survives its first vertex (< 1 for a branch).
    survive: f32,
}

/// Follow one path (or branch) from `start`.
fn trace(
    scene: &Scene,
    wl: &SampledWavelengths,
    sampler: &mut Sampler,
    start: PathState,
) -> SampledSpectrum {
    let settings = &scene.integrator;
    let mut l = SampledSpectrum::ZERO;
    let PathState {
        mut ray,
        mut t_max,
        mut beta,
        mut depth,
        mut specular_bounce,
        mut prev_ctx,
        mut prev_bsdf_pdf,
        mut eta_scale,
        mut may_split,
        mut survive,
    } = start;
    let n_lights = scene.lights.len();

    loop {
        let Some((shape_id, hit)) = scene.aggregate.intersect(&ray, t_max) else {
            // Escaped: infinite lights.
            if depth == 0 && settings.hide_emitters {
                break;
            }
            for &li in &scene.infinite_lights {
                let light = &scene.lights[li as usize];
                let le = light.le(ray.d, wl);
                if le.is_zero() {
                    continue;
                }
                let w = if specular_bounce {
                    1.0
                } else {
                    power_heuristic(
                        prev_bsdf_pdf,
                        scene.light_sampler.pmf(prev_ctx.p, li as usize)
                            * light.pdf_li(&prev_ctx, ray.d, ray.o, ray.d, 0),
                    )
                };
                l += beta * le * w;
            }
            break;
        };
        t_max = f32::INFINITY;
        let info = &scene.shape_info[shape_id as usize];
        let wo_world = -ray.d;

        // Emission of an area light that was hit.
        if let Some(li) = info.light {
            if !(depth == 0 && settings.hide_emitters) {
                let light = &scene.lights[li as usize];
                let le = light.l(hit.p, hit.ng, hit.uv, wo_world, wl);
                if !le.is_zero() {
                    let w = if specular_bounce {
                        1.0
                    } else {
                        power_heuristic(
                            prev_bsdf_pdf,
                            scene.light_sampler.pmf(prev_ctx.p, li as usize)
                                * light.pdf_li(&prev_ctx, ray.d, hit.p, hit.ng, hit.prim),
                        )
                    };
                    l += beta * le * w;
                }
            }
        }

        // A branch's first vertex, after its emission: Russian roulette with the
        // probability the lobe had.
        if survive < 1.0 {
            if sampler.get_1d() >= survive {
                break;
            }
            beta /= survive;
            survive = 1.0;
        }

        let material = &scene.materials[info.material as usize];
        if material.is_null() {
            // Index-matched boundary: continue the ray unchanged, without a new vertex.
            ray = Ray::new(offset_ray_origin(hit.p, hit.ng, ray.d), ray.d);
            continue;
        }
        if depth + 2 > settings.max_depth {
            break;
        }

        let frame = Frame::from_zx(hit.ns, hit.dpdu);
        let wo = frame.to_local(wo_world);
        if wo.z == 0.0 {
            break;
        }
        let bsdf = material.bsdf(hit.uv, wl);
        let flags = bsdf.flags();
        // The light-sampling context of this vertex, for its own next-event estimation and
        // for the MIS weight of an emitter its BSDF sample finds (the same in both).
        let surface_ctx = LightSampleContext::surface(hit.p, hit.ns, -ray.d, flags);

        // Next-event estimation.
        if n_lights > 0 && flags.is_non_specular() {
            let ctx = surface_ctx;
            let chosen = scene.light_sampler.sample(ctx.p, sampler.get_1d());
            let u_light = sampler.get_2d();
            let uc = sampler.get_1d();
            if let Some(chosen) = chosen
                && let Some(ls) = scene.lights[chosen.index].sample_li(&ctx, u_light, uc, wl)
            {
                if ls.pdf > 0.0 && !ls.l.is_zero() {
                    let wi = frame.to_local(ls.wi);
                    let f = bsdf.f(wo, wi, TransportMode::Radiance) * wi.z.abs();
                    // Guard against light leaks where shading and geometric normals disagree.
                    if !f.is_zero() && ls.wi.dot(hit.ng) * wi.z > 0.0 {
                        let o = offset_ray_origin(hit.p, hit.ng, ls.wi);
                        let d = ls.p_light - o;
                        let dist = d.length();
                        let shadow = Ray::new(o, d / dist);
                        if !scene.aggregate.occluded(&shadow, dist * (1.0 - 1e-4)) {
                            let light_pdf = chosen.pmf * ls.pdf;
                            let w = if ls.is_delta {
                                1.0
                            } else {
                                power_heuristic(
                                    light_pdf,
                                    bsdf.pdf(wo, wi, TransportMode::Radiance),
                                )
                            };
                            l += beta * f * ls.l * (w / light_pdf);
                        }
                    }
                }
            }
        } else if n_lights > 0 {
            // Keep the sample dimensions aligned between specular and non-specular vertices.
            let _ = (sampler.get_1d(), sampler.get_2d(), sampler.get_1d());
        }

        // Continue the path by sampling the BSDF.
        let uc = sampler.get_1d();
        let u = sampler.get_2d();
        let Some(choice) = LobeChoice::new(&bsdf, wo, uc, u, may_split && depth == 0) else {
            break;
        };
        if let Some(refl) = choice.branch {
            // Splitting (`volpath`'s module documentation): the reflection as a branch with
            // weight f·|cos θ| on a stream of its own; this path takes the other lobe.
            may_split = false;
            let wi = frame.to_world(refl.wi);
            let branch = PathState {
                ray: Ray::new(offset_ray_origin(hit.p, hit.ng, wi), wi),
                t_max: f32::INFINITY,
                beta: beta * refl.f * refl.wi.z.abs(),
                depth: depth + 1,
                specular_bounce: true,
                prev_ctx: surface_ctx,
                prev_bsdf_pdf: refl.pdf,
                eta_scale,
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
        beta *= bs.f * (bs.wi.z.abs() / bs.pdf * split_weight);
        specular_bounce = bs.flags.is_specular();
        prev_bsdf_pdf = bs.pdf;
        prev_ctx = surface_ctx;
        if bs.flags.contains(crate::bsdf::BsdfFlags::TRANSMISSION) {
            eta_scale *= bs.eta * bs.eta;
        }
        ray = Ray::new(offset_ray_origin(hit.p, hit.ng, wi_world), wi_world);
        depth += 1;

        // Russian roulette on the throughput with the radiance-scaling of refraction removed
        // (pbrt-v4), so that paths inside glass are not killed for being "dark".
        if depth >= settings.rr_depth {
            let q = (beta.max_component() * eta_scale).min(0.95);
            if sampler.get_1d() >= q {
                break;
            }
            beta /= q;
        }
        if !beta.is_finite() {
            break;
        }
    }
    l
}
