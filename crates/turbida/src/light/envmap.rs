//! Mitsuba 3 `envmap`: a lat-long (equirectangular) environment of linear RGB texels,
//! importance-sampled by luminance.
//!
//! Mitsuba 3's lookup (`envmap.cpp`, checked numerically against Mitsuba 3.9.1): for a local
//! direction d, u = atan2(d.x, −d.z)/(2π) wrapped to [0, 1), v = acos(d.y)/π; row 0 is +Y,
//! u = 0 is −Z, u = ¼ is +X. The lookup is bilinear at pixel position
//! (u·W − ½, v·(H − 1)): periodic in u with texel *centres* at (i + ½)/W, but in v the first
//! and last rows sit *on* the poles (row j at v = j/(H − 1)), clamped.

use super::{LightLiSample, LightSampleContext, check_transform};
use crate::math::{INV_PI, Mat3, PI, Transform, Vec2, Vec3, floor};
use crate::sampling::PiecewiseConstant2D;
use crate::spectrum::{
    RgbKind, SampledSpectrum, SampledWavelengths, Spectrum, sigmoid_polynomial4,
};

/// Mitsuba's lat-long coordinates of a unit direction (see the module docs).
#[must_use]
pub fn equirect_uv(d: Vec3) -> Vec2 {
    let u = d.x.atan2(-d.z) * (0.5 * INV_PI);
    let u = u - floor(u);
    // `u - floor(u)` can round to exactly 1 for tiny negative u.
    let u = if u >= 1.0 { 0.0 } else { u };
    Vec2::new(u, d.y.clamp(-1.0, 1.0).acos() * INV_PI)
}

/// Inverse of [`equirect_uv`]: θ = πv from +Y, φ = 2πu from −Z towards +X.
#[must_use]
pub fn equirect_direction(uv: Vec2) -> Vec3 {
    let (sin_t, cos_t) = (PI * uv.y).sin_cos();
    let (sin_p, cos_p) = (2.0 * PI * uv.x).sin_cos();
    Vec3::new(sin_t * sin_p, cos_t, -sin_t * cos_p)
}

/// A texel's illuminant spectrum `scale·sigmoid(coeffs)·D65` (Jakob–Hanika, as
/// [`Spectrum::from_rgb`] with [`RgbKind::Illuminant`] makes it), in 16 bytes: a 256 × 128 map
/// then fits in the L2 cache, where `Spectrum` values (56 bytes) did not.
#[derive(Clone, Copy, Debug)]
struct Texel {
    coeffs: [f32; 3],
    scale: f32,
}

/// Environment map light.
#[derive(Clone, Debug)]
pub struct EnvMap {
    /// Texels per row.
    width: usize,
    /// Rows.
    height: usize,
    /// Texel spectra, row-major from +Y.
    texels: Vec<Texel>,
    /// Radiance multiplier (Mitsuba `scale`).
    scale: f32,
    /// Map-to-render rotation.
    to_world: Transform,
    /// Sampling density over the patches between texel centres, shifted by ½ texel in u
    /// (see `new`).
    distribution: PiecewiseConstant2D,
    /// Per render-space axis (+x, −x, +y, −y, +z, −z): the distribution times the clamped
    /// cosine to it (plus [`HEMISPHERE_FLOOR`]), for points lit from that hemisphere only;
    /// empty for maps of more than [`HEMISPHERE_MAX_CELLS`] cells.
    hemispheres: Vec<PiecewiseConstant2D>,
    /// Mean luminance over the sphere, for light selection.
    mean_luminance: f32,
    /// Radius of the scene's bounding sphere, set by `Light::preprocess`.
    pub(super) scene_radius: f32,
}

impl EnvMap {
    /// An environment map of `width × height` linear Rec.709 texels (row 0 = +Y), radiance
    /// multiplied by `scale`; `to_world` must be a rotation (possibly with a reflection).
    pub fn new(
        width: usize,
        height: usize,
        rgb: Vec<[f32; 3]>,
        scale: f32,
        to_world: Transform,
    ) -> Result<Self, String> {
        if width == 0 || height == 0 {
            return Err(format!(
                "envmap: resolution must be > 0, got {width} × {height}"
            ));
        }
        if rgb.len() != width * height {
            return Err(format!(
                "envmap: got {} texels, expected width·height = {}",
                rgb.len(),
                width * height
            ));
        }
        if let Some(i) = rgb
            .iter()
            .position(|c| c.iter().any(|v| !(v.is_finite() && *v >= 0.0)))
        {
            return Err(format!(
                "envmap: texel {i} is {:?}; expected finite values ≥ 0",
                rgb[i]
            ));
        }
        if !(scale.is_finite() && scale >= 0.0) {
            return Err(format!(
                "envmap: `scale` must be finite and ≥ 0, got {scale}"
            ));
        }
        check_transform(&to_world, "envmap: `to_world`")?;
        let m = Mat3::from_mat4(to_world.m);
        if !(m.transpose() * m).abs_diff_eq(Mat3::IDENTITY, 1e-4) {
            return Err("envmap: `to_world` must be a rotation (no scale or shear)".into());
        }
        let lum: Vec<f32> = rgb
            .iter()
            .map(|c| scale * (0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]))
            .collect();
        // One cell per bilinear patch: cell (i, j) spans texel centres i..i+1 (periodic) and
        // rows j..j+1, where the lookup interpolates exactly these 4 texels. Their mean is
        // > 0 wherever the radiance is, so the sampler covers the whole support. The sin θ
        // factor makes the density close to uniform in solid angle times luminance.
        let nv = (height - 1).max(1);
        let mut func = vec![0.0; width * nv];
        for j in 0..nv {
            let (r0, r1) = (j.min(height - 1), (j + 1).min(height - 1));
            let sin_theta = (PI * (j as f32 + 0.5) / nv as f32).sin();
            for i in 0..width {
                let i1 = (i + 1) % width;
                let sum = lum[r0 * width + i]
                    + lum[r0 * width + i1]
                    + lum[r1 * width + i]
                    + lum[r1 * width + i1];
                func[j * width + i] = 0.25 * sum * sin_theta;
            }
        }
        // Solid-angle mean of the luminance (for light selection): the patches weighted by sin θ.
        let sin_sum: f32 = (0..nv)
            .map(|j| (PI * (j as f32 + 0.5) / nv as f32).sin())
            .sum::<f32>()
            * width as f32;
        let mean_luminance = func.iter().sum::<f32>() / sin_sum.max(f32::MIN_POSITIVE);
        let distribution = PiecewiseConstant2D::new(&func, width, nv)?;
        let hemispheres = if width * nv <= HEMISPHERE_MAX_CELLS {
            let m_inv = to_world.m_inv;
            AXES.iter()
                .map(|&axis| {
                    let a = m_inv.transform_vector3(axis).normalize();
                    let mut f = func.clone();
                    for j in 0..nv {
                        for i in 0..width {
                            // The patch's centre direction (the grid is shifted by half a
                            // texel, see `sample_li`).
                            let uv = Vec2::new(
                                ((i as f32 + 1.0) / width as f32).rem_euclid(1.0),
                                (j as f32 + 0.5) / nv as f32,
                            );
                            let cos = equirect_direction(uv).dot(a);
                            f[j * width + i] *= cos.max(0.0) + HEMISPHERE_FLOOR;
                        }
                    }
                    PiecewiseConstant2D::new(&f, width, nv)
                })
                .collect::<Result<Vec<_>, _>>()?
        } else {
            Vec::new()
        };
        let texels = rgb
            .into_iter()
            .map(|c| match Spectrum::from_rgb(c, RgbKind::Illuminant) {
                Spectrum::Rgb { scale, coeffs, .. } => Texel { coeffs, scale },
                other => unreachable!("an illuminant RGB is a sigmoid spectrum, got {other:?}"),
            })
            .collect();
        Ok(Self {
            width,
            height,
            texels,
            scale,
            to_world,
            distribution,
            hemispheres,
            mean_luminance,
            scene_radius: 1.0,
        })
    }

    /// Mean luminance over the sphere (solid-angle weighted, `scale` included).
    #[must_use]
    pub fn mean_luminance(&self) -> f32 {
        self.mean_luminance
    }

    /// The 4 texels (index, weight) that the bilinear lookup at `uv` blends (Mitsuba 3).
    fn lookup_weights(&self, uv: Vec2) -> [(usize, f32); 4] {
        let x = uv.x * self.width as f32 - 0.5;
        let x0 = floor(x);
        let fx = x - x0;
        let i0 = (x0 as i64).rem_euclid(self.width as i64) as usize;
        let i1 = (i0 + 1) % self.width;
        let (j0, j1, fy) = if self.height == 1 {
            (0, 0, 0.0)
        } else {
            let y = (uv.y * (self.height - 1) as f32).clamp(0.0, (self.height - 1) as f32);
            let j0 = (floor(y) as usize).min(self.height - 2);
            (j0, j0 + 1, y - j0 as f32)
        };
        let w = self.width;
        [
            (j0 * w + i0, (1.0 - fx) * (1.0 - fy)),
            (j0 * w + i1, fx * (1.0 - fy)),
            (j1 * w + i0, (1.0 - fx) * fy),
            (j1 * w + i1, fx * fy),
        ]
    }

    /// Radiance at map coordinates `uv`. Each texel is `scale·unit(λ)` (Jakob–Hanika with the
    /// brightness factored out); the bilinear blend interpolates the scales and the unit
    /// spectra separately and multiplies them, as Mitsuba 3's spectral textures do (measured
    /// on its `gridvolume`; on edges between bright and dark texels this differs visibly from
    /// blending the spectra themselves).
    ///
    /// Every texel carries the same D65 factor, so it multiplies the blend once rather than
    /// each texel (4 table lookups instead of 16; the environment lookups were 16 % of
    /// `homo_null_envmap`).
    fn eval_uv(&self, uv: Vec2, wl: &SampledWavelengths) -> SampledSpectrum {
        // The texels' sigmoids, without their D65 factor.
        let mut unit = SampledSpectrum::ZERO;
        let mut s = 0.0;
        for (i, w) in self.lookup_weights(uv) {
            if w > 0.0 {
                let t = self.texels[i];
                s += w * t.scale;
                unit += SampledSpectrum(sigmoid_polynomial4(t.coeffs, wl.lambda)) * w;
            }
        }
        if unit.is_zero() {
            return SampledSpectrum::ZERO;
        }
        unit * wl.d65() * s * self.scale
    }

    /// Local map direction of the render-space direction `w`.
    fn to_local(&self, w: Vec3) -> Option<Vec3> {
        self.to_world.m_inv.transform_vector3(w).try_normalize()
    }

    pub(super) fn le(&self, ray_d: Vec3, wl: &SampledWavelengths) -> SampledSpectrum {
        match self.to_local(ray_d) {
            Some(d) => self.eval_uv(equirect_uv(d), wl),
            None => SampledSpectrum::ZERO,
        }
    }

    /// A direction drawn as [`Self::sample_li`] draws it, its lat-long coordinates and its
    /// density, without the radiance.
    fn sample_uv(&self, n: Vec3, u: Vec2) -> Option<(Vec3, Vec2, f32)> {
        if self.distribution.integral() <= 0.0 {
            return None;
        }
        let (p, pdf_map) = self.distribution_for(n).sample_continuous(u);
        // Undo the half-texel shift of the sampling grid.
        let uu = p.x + 0.5 / self.width as f32;
        let uv = Vec2::new(if uu >= 1.0 { uu - 1.0 } else { uu }, p.y);
        let sin_theta = (PI * uv.y).sin();
        if !(pdf_map > 0.0 && sin_theta > 0.0) {
            return None;
        }
        // dω = 2π² sin θ du dv (θ = πv, φ = 2πu).
        let pdf = pdf_map / (2.0 * PI * PI * sin_theta);
        let wi = self.to_world.vector(equirect_direction(uv)).normalize();
        Some((wi, uv, pdf))
    }

    /// A direction drawn as [`Self::sample_li`] draws it and its density.
    pub(super) fn sample_direction(&self, n: Vec3, u: Vec2) -> Option<(Vec3, f32)> {
        self.sample_uv(n, u).map(|(wi, _, pdf)| (wi, pdf))
    }

    pub(super) fn sample_li(
        &self,
        ctx: &LightSampleContext,
        u: Vec2,
        wl: &SampledWavelengths,
    ) -> Option<LightLiSample> {
        let (wi, uv, pdf) = self.sample_uv(ctx.n, u)?;
        Some(LightLiSample {
            l: self.eval_uv(uv, wl),
            wi,
            pdf,
            p_light: ctx.p + wi * (2.0 * self.scene_radius),
            is_delta: false,
        })
    }

    /// Density of [`Self::sample_li`] at `wi` for a point lit from the hemisphere of `n`
    /// (see [`LightSampleContext::n`]).
    pub(super) fn pdf_li(&self, n: Vec3, wi: Vec3) -> f32 {
        let Some(d) = self.to_local(wi) else {
            return 0.0;
        };
        if self.distribution.integral() <= 0.0 {
            return 0.0;
        }
        // sqrt(x² + z²), not sqrt(1 − y²): accurate near the poles.
        let sin_theta = (d.x * d.x + d.z * d.z).sqrt();
        if sin_theta <= 0.0 {
            return 0.0;
        }
        let uv = equirect_uv(d);
        let up = (uv.x - 0.5 / self.width as f32).rem_euclid(1.0);
        self.distribution_for(n).pdf(Vec2::new(up, uv.y)) / (2.0 * PI * PI * sin_theta)
    }

    /// The distribution for a point lit from the hemisphere of `n`: the axis's cosine-
    /// weighted one where `n` lies within [`AXIS_ALIGNED`] of a render-space axis (floors,
    /// walls), else the whole map's. Next-event estimation on a floor under a sky then
    /// spends no samples below the horizon, where its BSDF is 0 (homo_null_envmap, whose
    /// museum map has 26 % of its sampling mass below the horizon: MSE −12 %, 64², 64 spp,
    /// 6 seeds); the floor keeps every direction sampled, so a normal a little off the axis,
    /// or a surface lit from the other side, stays unbiased.
    fn distribution_for(&self, n: Vec3) -> &PiecewiseConstant2D {
        if self.hemispheres.is_empty() {
            return &self.distribution;
        }
        let k = if n.x.abs() >= AXIS_ALIGNED {
            usize::from(n.x < 0.0)
        } else if n.y.abs() >= AXIS_ALIGNED {
            2 + usize::from(n.y < 0.0)
        } else if n.z.abs() >= AXIS_ALIGNED {
            4 + usize::from(n.z < 0.0)
        } else {
            return &self.distribution;
        };
        &self.hemispheres[k]
    }
}

/// The render-space axes of [`EnvMap`]'s hemisphere distributions.
const AXES: [Vec3; 6] = [
    Vec3::X,
    Vec3::NEG_X,
    Vec3::Y,
    Vec3::NEG_Y,
    Vec3::Z,
    Vec3::NEG_Z,
];
/// A unit normal whose component along an axis is at least this (within 2.6°) uses the
/// axis's hemisphere distribution.
const AXIS_ALIGNED: f32 = 0.999;
/// Added to the clamped cosine of a hemisphere distribution, so that it samples every
/// direction the whole map does: 0.02 and 0.005 gave the same MSE on homo_null_envmap.
const HEMISPHERE_FLOOR: f32 = 0.02;
/// Largest map (in sampling cells) that gets the six hemisphere distributions (each holds
/// 12 bytes per cell: function, CDF and guide table; 9.4 MB for the six at this size, a
/// 512 × 257 map).
const HEMISPHERE_MAX_CELLS: usize = 512 * 256;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::light::Light;
    use crate::light::test_util::wl;
    use crate::sampling::chi2::{Chi2Test, SphericalDomain};

    /// χ² histogram resolution (cos θ × φ).
    const RES: (usize, usize) = (21, 41);
    /// Samples per χ² test.
    const N_SAMPLES: usize = 300_000;
    /// Significance level.
    const ALPHA: f64 = 0.01;
    /// Fixed seed.
    const SEED: u64 = 2024;

    #[test]
    fn equirect_round_trip_and_axes() {
        assert!((equirect_uv(-Vec3::Z) - Vec2::new(0.0, 0.5)).length() < 1e-6);
        assert!((equirect_uv(Vec3::X) - Vec2::new(0.25, 0.5)).length() < 1e-6);
        assert!((equirect_uv(Vec3::Z) - Vec2::new(0.5, 0.5)).length() < 1e-6);
        assert!(equirect_uv(Vec3::Y).y.abs() < 1e-6);
        for k in 0..200 {
            let uv = Vec2::new((k as f32 * 0.618_034).fract(), (k as f32 + 0.5) / 200.0);
            let back = equirect_uv(equirect_direction(uv));
            let du = (back.x - uv.x).abs();
            assert!(
                du.min(1.0 - du) < 1e-4 && (back.y - uv.y).abs() < 1e-4,
                "{uv} → {back}"
            );
        }
    }

    #[test]
    fn lookup_matches_mitsuba() {
        // Mitsuba 3.9.1 scalar_rgb: envmap from an 8×4 bitmap with texel (i, j) = (i+1, j+1, 0),
        // scale 1, eval along the (normalised) ray direction d gave (red, green):
        const MITSUBA: [([f32; 3], f32, f32); 10] = [
            ([0.0, 1.0, 0.0], 4.5, 1.0),
            ([0.0, -1.0, 0.0], 4.5, 4.0),
            ([0.0, 0.0, -1.0], 4.5, 2.5),
            ([1.0, 0.0, 0.0], 2.5, 2.5),
            ([0.0, 0.0, 1.0], 4.5, 2.5),
            ([-1.0, 0.0, 0.0], 6.5, 2.5),
            ([1.0, 0.0, -1.0], 1.5, 2.5),
            ([0.3, 0.2, -0.9], 1.63234, 2.30159),
            ([0.1, 0.99, 0.1], 3.5, 1.1355),
            ([-0.2, -0.5, 0.3], 5.24867, 3.4034),
        ];
        let (w, h) = (8, 4);
        let rgb = (0..w * h)
            .map(|k| [(k % w + 1) as f32, (k / w + 1) as f32, 0.0])
            .collect();
        let env = EnvMap::new(w, h, rgb, 1.0, Transform::IDENTITY).unwrap();
        for (d, red, green) in MITSUBA {
            let uv = equirect_uv(Vec3::from(d).normalize());
            let (mut r, mut g) = (0.0, 0.0);
            for (i, wt) in env.lookup_weights(uv) {
                r += wt * (i % w + 1) as f32;
                g += wt * (i / w + 1) as f32;
            }
            assert!(
                (r - red).abs() < 1e-3 && (g - green).abs() < 1e-3,
                "{d:?}: ({r}, {g})"
            );
        }
    }

    #[test]
    fn constant_map_gives_upsampled_texel_times_scale() {
        let c = [0.2, 0.5, 0.9];
        let rot = Transform::rotate(Vec3::new(1.0, 2.0, 0.5), 40.0);
        let env = Light::EnvMap(EnvMap::new(3, 2, vec![c; 6], 2.0, rot).unwrap());
        let expect = Spectrum::from_rgb(c, RgbKind::Illuminant).sample(&wl()) * 2.0;
        for d in [Vec3::X, Vec3::Y, -Vec3::Y, Vec3::new(0.3, -0.4, 0.2)] {
            let l = env.le(d, &wl());
            assert!((0..4).all(|k| (l[k] - expect[k]).abs() <= 1e-5 * expect[k].max(1.0)));
        }
    }

    fn spot_map(w: usize, h: usize) -> Vec<[f32; 3]> {
        (0..w * h)
            .map(|k| {
                let (i, j) = (k % w, k / w);
                if (i, j) == (11, 2) {
                    [30.0, 20.0, 10.0]
                } else {
                    [0.2, 0.3, 0.4 + 0.1 * (i % 3) as f32]
                }
            })
            .collect()
    }

    /// Midpoint points per bin side for the χ² expected counts.
    const CHI2_SUBDIVISIONS: usize = 32;

    /// Lit from every direction (a medium point), from above (a floor), from −x (a wall),
    /// and from a normal within [`AXIS_ALIGNED`] of +z.
    const CONTEXT_NORMALS: [Vec3; 4] = [
        Vec3::ZERO,
        Vec3::Y,
        Vec3::NEG_X,
        Vec3::new(0.0, 0.03, 0.99955),
    ];

    #[test]
    fn chi2_sample_li_vs_pdf_li() {
        let (w, h) = (16, 8);
        let rot = Transform::rotate(Vec3::new(0.3, 1.0, -0.2), 70.0);
        let env = Light::EnvMap(EnvMap::new(w, h, spot_map(w, h), 1.5, rot).unwrap());
        for n in CONTEXT_NORMALS {
            let ctx = LightSampleContext {
                p: Vec3::new(0.1, 0.2, 0.3),
                n,
            };
            // The density is constant per map cell and jumps between cells (the spot, and by
            // up to 6× across a hemisphere's horizon): the default 8² midpoint points per bin
            // misplaced enough expected counts to fail (p = 7e-5 and 6e-10 at n = +y and
            // near +z, 0.04 for the whole map); 32² integrate them (p ≥ 0.04).
            let t = Chi2Test::new(SphericalDomain, RES, N_SAMPLES, SEED)
                .with_subdivisions(CHI2_SUBDIVISIONS);
            let r = t.run(
                |u| env.sample_li(&ctx, u, 0.5, &wl()).map(|s| s.wi),
                |wi| env.pdf_li(&ctx, wi, Vec3::ZERO, Vec3::ZERO, 0),
            );
            assert!(
                (r.pdf_integral - 1.0).abs() < 1e-2,
                "n = {n}: ∫pdf = {}",
                r.pdf_integral
            );
            r.assert_pass(ALPHA, &format!("envmap sample_li, n = {n}"));
        }
    }

    /// A hemisphere distribution puts below the horizon no more than its floor's share, and
    /// a map too large for them, or a normal off the axes, keeps the whole map's.
    #[test]
    fn hemisphere_distributions_avoid_the_far_side() {
        /// Samples drawn per case.
        const N: usize = 20_000;
        let (w, h) = (32, 16);
        let map = vec![[1.0; 3]; w * h];
        let env = EnvMap::new(w, h, map, 1.0, Transform::IDENTITY).unwrap();
        let below = |n: Vec3| {
            let ctx = LightSampleContext { p: Vec3::ZERO, n };
            let mut rng = crate::sampling::Pcg32::new(SEED, 7);
            (0..N)
                .filter_map(|_| env.sample_li(&ctx, rng.uniform2(), &wl()))
                .filter(|s| s.wi.dot(n) < 0.0)
                .count() as f64
                / N as f64
        };
        // A uniform map: half the sphere is below; the floor's share is
        // 2·0.02/(π/2·… ) ≈ 0.02·4π / (π + 0.02·4π) ≈ 7 %.
        for n in [Vec3::Y, Vec3::NEG_Y, Vec3::X, Vec3::NEG_Z] {
            let f = below(n);
            assert!(f < 0.1, "n = {n}: {f} of the samples below the horizon");
        }
        let f = below(Vec3::new(0.6, 0.8, 0.0));
        assert!(
            (f - 0.5).abs() < 0.03,
            "off-axis normal: {f} below, expected ½"
        );
        let big = EnvMap::new(
            1024,
            257,
            vec![[1.0; 3]; 1024 * 257],
            1.0,
            Transform::IDENTITY,
        )
        .unwrap();
        assert!(big.hemispheres.is_empty() && env.hemispheres.len() == 6);
    }

    #[test]
    fn sample_value_and_pdf_agree_with_le_and_pdf_li() {
        let (w, h) = (16, 8);
        let env =
            Light::EnvMap(EnvMap::new(w, h, spot_map(w, h), 1.0, Transform::IDENTITY).unwrap());
        let mut rng = crate::sampling::Pcg32::new(SEED, 1);
        for i in 0..2000 {
            let ctx = LightSampleContext {
                p: Vec3::ZERO,
                n: CONTEXT_NORMALS[i % CONTEXT_NORMALS.len()],
            };
            let s = env.sample_li(&ctx, rng.uniform2(), 0.5, &wl()).unwrap();
            let pdf = env.pdf_li(&ctx, s.wi, Vec3::ZERO, Vec3::ZERO, 0);
            assert!(
                (pdf - s.pdf).abs() <= 2e-3 * s.pdf,
                "pdf {} vs pdf_li {pdf}",
                s.pdf
            );
            let le = env.le(s.wi, &wl());
            assert!((0..4).all(|k| (le[k] - s.l[k]).abs() <= 1e-3 * s.l[k].max(1e-3)));
        }
    }

    #[test]
    fn black_map_and_bad_input() {
        let env = EnvMap::new(4, 2, vec![[0.0; 3]; 8], 1.0, Transform::IDENTITY).unwrap();
        let ctx = LightSampleContext {
            p: Vec3::ZERO,
            n: Vec3::ZERO,
        };
        assert!(env.sample_li(&ctx, Vec2::splat(0.5), &wl()).is_none());
        assert_eq!(env.pdf_li(Vec3::ZERO, Vec3::X), 0.0);
        let id = Transform::IDENTITY;
        assert!(
            EnvMap::new(0, 2, vec![], 1.0, id)
                .unwrap_err()
                .contains("resolution")
        );
        assert!(
            EnvMap::new(2, 2, vec![[1.0; 3]; 3], 1.0, id)
                .unwrap_err()
                .contains("texels")
        );
        assert!(
            EnvMap::new(1, 1, vec![[-1.0, 0.0, 0.0]], 1.0, id)
                .unwrap_err()
                .contains("texel 0")
        );
        assert!(
            EnvMap::new(1, 1, vec![[1.0; 3]], f32::NAN, id)
                .unwrap_err()
                .contains("scale")
        );
        let s = Transform::scale(Vec3::splat(2.0));
        assert!(
            EnvMap::new(1, 1, vec![[1.0; 3]], 1.0, s)
                .unwrap_err()
                .contains("rotation")
        );
    }
}
