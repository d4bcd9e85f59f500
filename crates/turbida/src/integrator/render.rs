//! The render loop: parallel over image rows, deterministic per pixel.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use rayon::prelude::*;

use crate::io::image::Image;
use crate::math::{Vec2, Vec3};
use crate::scene::Scene;
use crate::spectrum::{SampledWavelengths, to_xyz, xyz_to_linear_srgb};

use super::IntegratorKind;

/// Options that override the scene's settings.
#[derive(Clone, Debug, Default)]
pub struct RenderOptions {
    /// Samples per pixel (default: the scene sampler's `sample_count`).
    pub spp: Option<u32>,
    /// Seed (default: the scene sampler's).
    pub seed: Option<u32>,
    /// Worker threads (default: all cores).
    pub threads: Option<usize>,
    /// Stop after the pass during which this much time has elapsed.
    pub time_limit: Option<Duration>,
}

/// Shared progress counters, readable from another thread while rendering.
#[derive(Debug, Default)]
pub struct Progress {
    /// Samples finished so far.
    pub samples_done: AtomicU64,
    /// Total samples to take.
    pub samples_total: AtomicU64,
    /// Set to stop early (e.g. Ctrl-C).
    pub cancel: AtomicBool,
}

/// The result of a render.
#[derive(Clone, Debug)]
pub struct RenderOutput {
    /// Linear Rec.709 RGB.
    pub image: Image,
    /// Samples per pixel actually taken.
    pub spp: u32,
    /// Samples whose radiance was NaN or infinite (dropped, never written to a pixel).
    pub nonfinite_samples: u64,
    /// Wall-clock time.
    pub elapsed: Duration,
}

/// Samples per pixel taken in one pass over the image when a time limit is set; the limit is
/// checked between passes. Without a limit the render is one pass of all samples: each pass
/// ends in a barrier where all but one thread wait for the slowest tile, which cost 10 % of
/// the 2-thread speed-up of a one-second render.
const PASS_SPP: u32 = 16;

/// Pixels per work item: small enough that the last items even out the threads' loads,
/// large enough that scheduling costs nothing (a 64x64 image has 256 items).
const TILE_PX: usize = 16;

/// Render `scene` to linear RGB.
///
/// Deterministic whatever the thread count: sample s of pixel (x, y) draws its numbers from
/// its own stream (`Sampler::start_pixel_sample`), and each pixel sums its samples in order of
/// s, within one work item.
pub fn render(
    scene: &Scene,
    opts: &RenderOptions,
    progress: &Progress,
) -> crate::Result<RenderOutput> {
    let spp = opts.spp.unwrap_or(scene.sampler.spp);
    if spp == 0 {
        return Err(crate::Error::Options(
            "the sample count must be at least 1".into(),
        ));
    }
    let seed = opts.seed.unwrap_or(scene.sampler.seed);
    let (w, h) = (scene.film.width as usize, scene.film.height as usize);
    progress
        .samples_total
        .store(w as u64 * h as u64 * u64::from(spp), Ordering::Relaxed);
    progress.samples_done.store(0, Ordering::Relaxed);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.unwrap_or(0))
        .build()
        .map_err(|e| crate::Error::Options(format!("cannot start the worker threads: {e}")))?;
    let start = Instant::now();
    let mut sum = vec![[0.0f64; 3]; w * h];
    let nonfinite = AtomicU64::new(0);
    let pass_spp = if opts.time_limit.is_some() {
        PASS_SPP
    } else {
        spp
    };
    let mut done_spp = 0;
    pool.install(|| {
        while done_spp < spp {
            let pass = pass_spp.min(spp - done_spp);
            // One work item per tile (`with_max_len(1)`): rayon otherwise stops splitting
            // after a few halvings and runs each remaining range on one thread, so the render
            // ended with one thread idle while the other finished a range of costly tiles.
            // hetero_cloud (64², 256 spp, 2 cores): 1.64 s on 1 thread, 0.90 → 0.85 s on 2
            // (speed-up 1.83 → 1.94); the user time (1.65 s) did not change.
            sum.par_chunks_mut(TILE_PX)
                .with_max_len(1)
                .enumerate()
                .for_each(|(tile, pixels)| {
                    if progress.cancel.load(Ordering::Relaxed) {
                        return;
                    }
                    let mut sampler = scene.sampler.make(seed);
                    let mut bad = 0u64;
                    for (i, px) in pixels.iter_mut().enumerate() {
                        let (x, y) = ((tile * TILE_PX + i) % w, (tile * TILE_PX + i) / w);
                        // Summed in a local and stored once: the pixels at a work item's ends
                        // share cache lines with the neighbouring item's, which another
                        // thread may be writing (false sharing). Same additions, same order.
                        let mut acc = *px;
                        for s in done_spp..done_spp + pass {
                            sampler.start_pixel_sample(x as u32, y as u32, s);
                            let xyz = sample_pixel(scene, x, y, &mut sampler);
                            if xyz.is_finite() {
                                acc[0] += f64::from(xyz.x);
                                acc[1] += f64::from(xyz.y);
                                acc[2] += f64::from(xyz.z);
                            } else {
                                bad += 1;
                            }
                        }
                        *px = acc;
                        if progress.cancel.load(Ordering::Relaxed) {
                            break;
                        }
                        progress
                            .samples_done
                            .fetch_add(u64::from(pass), Ordering::Relaxed);
                    }
                    nonfinite.fetch_add(bad, Ordering::Relaxed);
                });
            done_spp += pass;
            if progress.cancel.load(Ordering::Relaxed)
                || opts.time_limit.is_some_and(|t| start.elapsed() >= t)
            {
                break;
            }
        }
    });
    let mut image = Image::new(w, h);
    let inv = 1.0 / f64::from(done_spp.max(1));
    for (i, px) in sum.iter().enumerate() {
        let xyz = Vec3::new(
            (px[0] * inv) as f32,
            (px[1] * inv) as f32,
            (px[2] * inv) as f32,
        );
        let rgb = xyz_to_linear_srgb(xyz);
        image.data[i] = [rgb.x, rgb.y, rgb.z];
    }
    Ok(RenderOutput {
        image,
        spp: done_spp,
        nonfinite_samples: nonfinite.into_inner(),
        elapsed: start.elapsed(),
    })
}

/// One camera sample of pixel (x, y): XYZ of its radiance estimate.
pub fn sample_pixel(
    scene: &Scene,
    x: usize,
    y: usize,
    sampler: &mut crate::sampler::Sampler,
) -> Vec3 {
    // Fixed dimension order: wavelength, film position, lens.
    let wl = SampledWavelengths::sample_visible(sampler.get_1d());
    let offset = scene.film.filter.sample(sampler.get_2d());
    let p_film = Vec2::new(
        (x as f32 + 0.5 + offset.x) / scene.film.width as f32,
        (y as f32 + 0.5 + offset.y) / scene.film.height as f32,
    );
    let u_lens = sampler.get_2d();
    let Some(cr) = scene.camera.generate_ray(p_film, u_lens) else {
        return Vec3::ZERO;
    };
    let ray = crate::math::Ray::new(cr.ray.at(cr.t_min), cr.ray.d);
    let t_max = cr.t_max - cr.t_min;
    let l = match scene.integrator.kind {
        IntegratorKind::Path => super::path_li(scene, ray, t_max, &wl, sampler),
        IntegratorKind::Volpath => super::volpath_li(scene, ray, t_max, &wl, sampler),
    };
    to_xyz(&(l * cr.weight), &wl)
}
