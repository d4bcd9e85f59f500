//! Shared helpers of the statistical scene tests (`furnace.rs`, `analytic_scenes.rs`,
//! `determinism.rs`): scene loading, rendering at a fixed seed, per-pixel statistics over
//! independent seeds, Student-t critical values with a Šidák correction, and failure dumps.
//!
//! How the statistics work (STYLE.md, "Numerical testability", items 7, 8 and 10): a test
//! renders the same scene with `K` independent seeds at `spp` samples per pixel. For every
//! pixel and channel the `K` renders give a mean and a sample standard deviation `s`, so the
//! standard error of the mean is `s/√K`, and `(mean − expected)/(s/√K)` follows Student's t
//! with `K − 1` degrees of freedom (to the extent that one render's pixel, a mean of `spp`
//! samples, is normal). A pixel-channel passes when |t| is below the two-sided critical
//! value at the per-test level `α₁ = 1 − (1 − α)^(1/N)` (Šidák over the `N` pixel-channels
//! tested), so that a correct renderer fails an image with probability `α`; the one-sided
//! variant ([`Tail::Upper`]) checks "never above" bounds. Image averages (one per channel,
//! their standard error taken from the spread of the `K` image averages) and region
//! averages (standard error from the per-pixel ones: pixels are seeded independently) are
//! compared within a fixed number of standard errors, stated by each test.
//!
//! On a failed pixel test, the mean, standard-error and t images are written as EXR under
//! `target/tmp/scene_tests/` (`CARGO_TARGET_TMPDIR`) and the message names them.
//!
//! Each test module uses only some of these helpers.
#![allow(dead_code)]

use std::fmt::Write as _;
use std::path::PathBuf;

use turbida::integrator::{Progress, RenderOptions, RenderOutput, render};
use turbida::io::image::Image;
use turbida::scene::{Scene, SceneDesc, build};

/// Parse and build a scene from JSON text; panics with the loader's message on error.
#[must_use]
pub fn load(json: &str) -> Scene {
    let desc = SceneDesc::from_json_str(json, None)
        .unwrap_or_else(|e| panic!("scene does not parse: {e}\n{json}"));
    build(&desc, None, None).unwrap_or_else(|e| panic!("scene does not build: {e}\n{json}"))
}

/// Render `scene` with `spp` samples per pixel, `seed` and `threads` worker threads.
#[must_use]
pub fn render_with(scene: &Scene, spp: u32, seed: u32, threads: usize) -> RenderOutput {
    render(
        scene,
        &RenderOptions {
            spp: Some(spp),
            seed: Some(seed),
            threads: Some(threads),
            time_limit: None,
        },
        &Progress::default(),
    )
    .expect("render succeeds")
}

/// Worker threads for the statistical tests: the result does not depend on it (see
/// `determinism.rs`), so use two.
pub const THREADS: usize = 2;

/// Per-pixel statistics of `k` renders with independent seeds.
#[derive(Clone, Debug)]
pub struct SeedStats {
    /// Image width.
    pub width: usize,
    /// Image height.
    pub height: usize,
    /// Number of independent renders.
    pub k: usize,
    /// Samples per pixel of each render.
    pub spp: u32,
    /// Mean over the renders, per pixel and channel.
    pub mean: Vec<[f64; 3]>,
    /// Standard error of `mean` (sample standard deviation over the renders / √k).
    pub se: Vec<[f64; 3]>,
    /// Mean over the renders of the image average, per channel.
    pub image_mean: [f64; 3],
    /// Standard error of `image_mean`.
    pub image_se: [f64; 3],
    /// Non-finite samples summed over the renders.
    pub nonfinite_samples: u64,
}

/// Render `scene` `k` times with seeds `first_seed, first_seed + 1, …` at `spp` samples per
/// pixel and collect the per-pixel mean and standard error.
#[must_use]
pub fn render_seeds(scene: &Scene, spp: u32, k: usize, first_seed: u32) -> SeedStats {
    assert!(k >= 2, "the spread needs at least two renders");
    let mut sum = Vec::new();
    let mut sum2 = Vec::new();
    let mut img_sum = [0.0f64; 3];
    let mut img_sum2 = [0.0f64; 3];
    let (mut width, mut height) = (0, 0);
    let mut nonfinite_samples = 0;
    for i in 0..k {
        let out = render_with(scene, spp, first_seed + i as u32, THREADS);
        nonfinite_samples += out.nonfinite_samples;
        let img = out.image;
        if i == 0 {
            width = img.width;
            height = img.height;
            sum = vec![[0.0f64; 3]; img.data.len()];
            sum2 = vec![[0.0f64; 3]; img.data.len()];
        }
        let mut avg = [0.0f64; 3];
        for (j, px) in img.data.iter().enumerate() {
            for c in 0..3 {
                let v = f64::from(px[c]);
                sum[j][c] += v;
                sum2[j][c] += v * v;
                avg[c] += v;
            }
        }
        for c in 0..3 {
            let a = avg[c] / img.data.len() as f64;
            img_sum[c] += a;
            img_sum2[c] += a * a;
        }
    }
    let kf = k as f64;
    let stat = |s: f64, s2: f64| {
        let m = s / kf;
        // Unbiased sample variance; clamp the rounding residue of constant pixels.
        let var = ((s2 - kf * m * m) / (kf - 1.0)).max(0.0);
        (m, (var / kf).sqrt())
    };
    let mut mean = vec![[0.0; 3]; sum.len()];
    let mut se = vec![[0.0; 3]; sum.len()];
    for j in 0..sum.len() {
        for c in 0..3 {
            (mean[j][c], se[j][c]) = stat(sum[j][c], sum2[j][c]);
        }
    }
    let mut image_mean = [0.0; 3];
    let mut image_se = [0.0; 3];
    for c in 0..3 {
        (image_mean[c], image_se[c]) = stat(img_sum[c], img_sum2[c]);
    }
    SeedStats {
        width,
        height,
        k,
        spp,
        mean,
        se,
        image_mean,
        image_se,
        nonfinite_samples,
    }
}

impl SeedStats {
    /// Σ over pixels and channels of the variance of one render's pixel value.
    #[must_use]
    pub fn summed_variance(&self) -> f64 {
        self.se
            .iter()
            .flatten()
            .map(|se| se * se * self.k as f64)
            .sum()
    }

    /// Mean at pixel (x, y).
    #[must_use]
    pub fn mean_at(&self, x: usize, y: usize) -> [f64; 3] {
        self.mean[y * self.width + x]
    }

    /// Standard error at pixel (x, y).
    #[must_use]
    pub fn se_at(&self, x: usize, y: usize) -> [f64; 3] {
        self.se[y * self.width + x]
    }

    /// Largest per-pixel standard error (all channels).
    #[must_use]
    pub fn max_se(&self) -> f64 {
        self.se.iter().flatten().fold(0.0, |a, &b| a.max(b))
    }

    /// Mean of the per-pixel standard errors (all channels).
    #[must_use]
    pub fn mean_se(&self) -> f64 {
        self.se.iter().flatten().sum::<f64>() / (3 * self.se.len()) as f64
    }

    /// Smallest and largest per-pixel mean over the pixels where `mask` is true (all
    /// channels).
    #[must_use]
    pub fn range(&self, mask: impl Fn(usize, usize) -> bool) -> (f64, f64) {
        let mut r = (f64::INFINITY, f64::NEG_INFINITY);
        for y in 0..self.height {
            for x in 0..self.width {
                if mask(x, y) {
                    for v in self.mean_at(x, y) {
                        r = (r.0.min(v), r.1.max(v));
                    }
                }
            }
        }
        r
    }

    /// Average of the per-pixel means over the pixels where `mask` is true, per channel,
    /// with the standard error of that average estimated from the per-pixel standard errors
    /// (pixels are independent: every pixel sample is seeded from its own pixel).
    #[must_use]
    pub fn region_mean(&self, mask: impl Fn(usize, usize) -> bool) -> ([f64; 3], [f64; 3], usize) {
        let mut m = [0.0; 3];
        let mut v = [0.0; 3];
        let mut n = 0usize;
        for y in 0..self.height {
            for x in 0..self.width {
                if mask(x, y) {
                    n += 1;
                    let (a, s) = (self.mean_at(x, y), self.se_at(x, y));
                    for c in 0..3 {
                        m[c] += a[c];
                        v[c] += s[c] * s[c];
                    }
                }
            }
        }
        assert!(n > 0, "the region is empty");
        let nf = n as f64;
        (m.map(|x| x / nf), v.map(|x| x.sqrt() / nf), n)
    }

    /// Write the mean, the standard error and the t statistic against `expected` as EXR
    /// files under the test target's temporary folder; returns the file prefix.
    pub fn dump(&self, name: &str, expected: &dyn Fn(usize, usize) -> Option<[f64; 3]>) -> String {
        let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("scene_tests");
        let _ = std::fs::create_dir_all(&dir);
        let file: String = name
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '-' {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        let prefix = dir.join(file);
        let mut mean = Image::new(self.width, self.height);
        let mut se = Image::new(self.width, self.height);
        let mut t = Image::new(self.width, self.height);
        for y in 0..self.height {
            for x in 0..self.width {
                let (m, s) = (self.mean_at(x, y), self.se_at(x, y));
                mean.set(x, y, m.map(|v| v as f32));
                se.set(x, y, s.map(|v| v as f32));
                if let Some(e) = expected(x, y) {
                    t.set(
                        x,
                        y,
                        [0, 1, 2].map(|c| ((m[c] - e[c]) / s[c].max(1e-300)) as f32),
                    );
                }
            }
        }
        for (img, suffix) in [(mean, "mean"), (se, "se"), (t, "t")] {
            let _ = img.write(&prefix.with_extension(format!("{suffix}.exr")), 0.0);
        }
        prefix.display().to_string()
    }

    /// Check every pixel-channel where `expected` is `Some` against it with a Student-t
    /// test at family-wise level `alpha` (Šidák over the tested pixel-channels): two-sided
    /// for [`Tail::Both`] (mean = expected), one-sided for [`Tail::Upper`] (mean ≤
    /// expected). A pixel-channel with zero spread must satisfy the same relation to
    /// `exact_tol`. On failure, dump the images and panic with the worst pixels.
    pub fn assert_pixels(
        &self,
        name: &str,
        tail: Tail,
        alpha: f64,
        exact_tol: f64,
        expected: &dyn Fn(usize, usize) -> Option<[f64; 3]>,
    ) -> PixelReport {
        let mut n_tests = 0usize;
        for y in 0..self.height {
            for x in 0..self.width {
                if expected(x, y).is_some() {
                    n_tests += 3;
                }
            }
        }
        assert!(n_tests > 0, "{name}: no pixel is tested");
        let alpha_1 = sidak(alpha, n_tests);
        // A one-sided level α₁ has the two-sided critical value of level 2α₁.
        let t_crit = match tail {
            Tail::Both => student_t_critical(alpha_1, (self.k - 1) as f64),
            Tail::Upper => student_t_critical(2.0 * alpha_1, (self.k - 1) as f64),
        };
        let mut bad = Vec::new();
        let mut max_abs_t = 0.0f64;
        for y in 0..self.height {
            for x in 0..self.width {
                let Some(e) = expected(x, y) else { continue };
                let (m, s) = (self.mean_at(x, y), self.se_at(x, y));
                for c in 0..3 {
                    let d = m[c] - e[c];
                    // The statistic that must stay below the critical value.
                    let (d_test, t) = match tail {
                        Tail::Both => (d.abs(), (d / s[c]).abs()),
                        Tail::Upper => (d, d / s[c]),
                    };
                    if s[c] == 0.0 {
                        if d_test.is_nan() || d_test > exact_tol {
                            bad.push((f64::INFINITY, x, y, c, m[c], e[c], s[c]));
                        }
                        continue;
                    }
                    max_abs_t = max_abs_t.max(t.abs());
                    if t.is_nan() || t > t_crit {
                        bad.push((t, x, y, c, m[c], e[c], s[c]));
                    }
                }
            }
        }
        let report = PixelReport {
            n_tests,
            alpha_1,
            t_crit,
            max_abs_t,
        };
        if !bad.is_empty() {
            bad.sort_by(|a, b| b.0.total_cmp(&a.0));
            let mut msg = format!(
                "{name}: {} of {n_tests} pixel-channels fail {tail:?} t ≤ {t_crit:.3} \
                 (Šidák α = {alpha}, α₁ = {alpha_1:.3e}, K = {}, spp = {}); worst:\n",
                bad.len(),
                self.k,
                self.spp
            );
            for (t, x, y, c, m, e, s) in bad.iter().take(8) {
                let _ = writeln!(
                    msg,
                    "  pixel ({x}, {y}) channel {c}: mean {m:.6} expected {e:.6} se {s:.3e} t {t:.2}"
                );
            }
            let prefix = self.dump(name, expected);
            let _ = write!(msg, "images: {prefix}.{{mean,se,t}}.exr");
            panic!("{msg}");
        }
        report
    }

    /// The bound, in estimated standard errors, that an unbiased image average exceeds as
    /// rarely as a normal variable exceeds `k_sigma` σ: the standard error comes from the
    /// spread of only `K` image averages, so the statistic is Student's t with K − 1 degrees
    /// of freedom. With K = 16, |t| > 3 happens in 0.9 % of unbiased checks, not the 0.27 %
    /// that "3σ" promises (a change of the random streams then failed 2 of the suite's
    /// checks at |t| = 3.1 and 3.3, both passing at three other first seeds); the
    /// equivalent bound is 3.586.
    #[must_use]
    pub fn t_bound(&self, k_sigma: f64) -> f64 {
        student_t_critical(normal_two_sided_p(k_sigma), self.k as f64 - 1.0)
    }

    /// Check the image average against `expected` per channel within `k_sigma` standard
    /// errors (estimated from the spread of the `K` image averages; see [`Self::t_bound`]).
    pub fn assert_image_mean(&self, name: &str, k_sigma: f64, expected: [f64; 3]) {
        let t = self.t_bound(k_sigma);
        for (c, e) in expected.iter().enumerate() {
            let (m, se) = (self.image_mean[c], self.image_se[c]);
            let d = m - e;
            assert!(
                d.abs() <= t * se,
                "{name}: image mean, channel {c}: {m:.6} vs expected {e:.6}: |Δ| = {:.3e} > \
                 {t:.3} se = {:.3e} (the t({}) bound as rare as {k_sigma}σ; K = {}, spp = {})",
                d.abs(),
                t * se,
                self.k - 1,
                self.k,
                self.spp
            );
        }
    }

    /// Check that the image average does not exceed `bound` by more than `k_sigma`
    /// standard errors, per channel (one-sided; the same t bound as
    /// [`Self::assert_image_mean`]).
    pub fn assert_image_mean_at_most(&self, name: &str, k_sigma: f64, bound: [f64; 3]) {
        let t = self.t_bound(k_sigma);
        for (c, b) in bound.iter().enumerate() {
            let (m, se) = (self.image_mean[c], self.image_se[c]);
            let d = m - b;
            assert!(
                d <= t * se,
                "{name}: image mean, channel {c}: {m:.6} exceeds the bound {b:.6} by {d:.3e} > \
                 {t:.3} se = {:.3e} (the t({}) bound as rare as {k_sigma}σ; K = {}, spp = {})",
                t * se,
                self.k - 1,
                self.k,
                self.spp
            );
        }
    }
}

/// Which side(s) of the expected value a pixel test rejects.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tail {
    /// mean = expected (two-sided).
    Both,
    /// mean ≤ expected (one-sided: reject means significantly above).
    Upper,
}

/// Outcome of [`SeedStats::assert_pixels`], for printing.
#[derive(Clone, Copy, Debug)]
pub struct PixelReport {
    /// Pixel-channels tested.
    pub n_tests: usize,
    /// Per-test level after the Šidák correction.
    pub alpha_1: f64,
    /// Two-sided critical |t|.
    pub t_crit: f64,
    /// Largest |t| seen.
    pub max_abs_t: f64,
}

/// Šidák per-test level for a family of `n` tests at level `alpha`.
#[must_use]
pub fn sidak(alpha: f64, n: usize) -> f64 {
    // 1 − (1 − α)^(1/n), written to keep precision for tiny α/n.
    -((-alpha).ln_1p() / n as f64).exp_m1()
}

/// P(|Z| > `k`) for a standard normal Z: Z² is χ² with one degree of freedom.
#[must_use]
pub fn normal_two_sided_p(k: f64) -> f64 {
    turbida::sampling::chi2::chi2_upper_tail(k * k, 1)
}

/// Two-sided critical value of Student's t with `dof` degrees of freedom at level `alpha`:
/// P(|T| > t) = alpha.
#[must_use]
pub fn student_t_critical(alpha: f64, dof: f64) -> f64 {
    assert!(alpha > 0.0 && alpha < 1.0 && dof > 0.0);
    // P(|T| > t) decreases in t; bisect.
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    while student_t_two_sided_p(hi, dof) > alpha {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if student_t_two_sided_p(mid, dof) > alpha {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

/// P(|T| > t) for Student's t with `dof` degrees of freedom: `I_{ν/(ν+t²)}(ν/2, 1/2)`.
#[must_use]
pub fn student_t_two_sided_p(t: f64, dof: f64) -> f64 {
    let x = dof / (dof + t * t);
    regularized_incomplete_beta(x, 0.5 * dof, 0.5)
}

use turbida::sampling::chi2::ln_gamma;

/// `I_x(a, b)`, the regularised incomplete beta function (continued fraction, Lentz;
/// Numerical Recipes §6.4).
fn regularized_incomplete_beta(x: f64, a: f64, b: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let ln_front = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln();
    if x < (a + 1.0) / (a + b + 2.0) {
        ln_front.exp() * beta_cf(x, a, b) / a
    } else {
        1.0 - ln_front.exp() * beta_cf(1.0 - x, b, a) / b
    }
}

fn beta_cf(x: f64, a: f64, b: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..1000 {
        let m = f64::from(m);
        let m2 = 2.0 * m;
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 + aa * d;
        if d.abs() < TINY {
            d = TINY;
        }
        c = 1.0 + aa / c;
        if c.abs() < TINY {
            c = TINY;
        }
        d = 1.0 / d;
        h *= d * c;
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 + aa * d;
        if d.abs() < TINY {
            d = TINY;
        }
        c = 1.0 + aa / c;
        if c.abs() < TINY {
            c = TINY;
        }
        d = 1.0 / d;
        let del = d * c;
        h *= del;
        if (del - 1.0).abs() < 1e-15 {
            break;
        }
    }
    h
}

/// Samples per pixel of [`constant_env_reference`]: the Sobol sampler's largest power of two
/// (its index is limited to 2¹⁶). Over one dimension (the wavelength) Sobol converges
/// quickly: 2¹² and 2¹⁶ samples agree to 3·10⁻⁷.
pub const ENV_REFERENCE_SPP: u32 = 1 << 16;

/// The pixel value of a constant environment of RGB `radiance` seen directly: a 1×1 render
/// of the empty scene with [`ENV_REFERENCE_SPP`] Sobol samples. A white furnace must
/// reproduce it. It differs from `radiance` itself by the RGB→spectrum upsampling error
/// (about 2.6·10⁻⁴ for (1, 1, 1), see `analytic_scenes.rs`), which is comparable to the
/// standard error of a furnace test's image average, so furnace tests compare against this
/// value rather than against `radiance`.
#[must_use]
pub fn constant_env_reference(radiance: [f32; 3]) -> [f64; 3] {
    constant_env_reference_json(&format!("{radiance:?}"))
}

/// [`constant_env_reference`] for a radiance given as JSON text (a number, an RGB triple
/// or a spectrum plugin).
#[must_use]
pub fn constant_env_reference_json(radiance: &str) -> [f64; 3] {
    let json = format!(
        r#"{{"type": "scene", {},
            "integrator": {{"type": "path", "max_depth": -1}},
            "env": {{"type": "constant", "radiance": {radiance}}}}}"#,
        perspective([0.0, 0.0, 3.0], [0.0, 0.0, 0.0], 30.0, 1, 1, "sobol")
    );
    let out = render_with(&load(&json), ENV_REFERENCE_SPP, 0, THREADS);
    out.image.data[0].map(f64::from)
}

/// Average of an image per channel (f64 accumulation).
#[must_use]
pub fn image_average(img: &Image) -> [f64; 3] {
    let mut s = [0.0f64; 3];
    for px in &img.data {
        for c in 0..3 {
            s[c] += f64::from(px[c]);
        }
    }
    s.map(|v| v / img.data.len() as f64)
}

/// A perspective sensor block (`"sensor": {...}`) with a box filter: camera at `origin`
/// looking at `target` (up +y), horizontal field of view `fov` degrees, `w`×`h` pixels.
#[must_use]
pub fn perspective(
    origin: [f32; 3],
    target: [f32; 3],
    fov: f32,
    w: u32,
    h: u32,
    sampler: &str,
) -> String {
    format!(
        r#""sensor": {{"type": "perspective", "fov": {fov}, "fov_axis": "x",
            "to_world": [{{"lookat": {{"origin": {origin:?}, "target": {target:?}, "up": [0, 1, 0]}}}}],
            "film": {{"type": "hdrfilm", "width": {w}, "height": {h}, "rfilter": {{"type": "box"}}}},
            "sampler": {{"type": "{sampler}", "sample_count": 16}}}}"#
    )
}

/// Camera-space tangent of the angle between the optical axis and the ray through film
/// position (u, v) ∈ [0, 1]² of a perspective camera with horizontal `fov` degrees and
/// aspect `w/h`, squared.
#[must_use]
pub fn perspective_tan2(u: f64, v: f64, fov: f64, aspect: f64) -> f64 {
    let t = (0.5 * fov.to_radians()).tan();
    let x = (1.0 - 2.0 * u) * t;
    let y = (1.0 - 2.0 * v) * t / aspect;
    x * x + y * y
}

/// Whether every point of pixel (x, y) of a `w`×`h` perspective camera (horizontal `fov`)
/// sees a sphere of radius `r` centred on the optical axis at distance `d`, or (`inside`
/// false) whether no point of the pixel does.
#[must_use]
pub fn pixel_on_sphere(
    x: usize,
    y: usize,
    w: usize,
    h: usize,
    fov: f64,
    r: f64,
    d: f64,
    inside: bool,
) -> bool {
    // The ray at angle θ from the axis hits the sphere iff sin θ < r/d, i.e.
    // tan²θ < r²/(d² − r²).
    let limit = r * r / (d * d - r * r);
    let aspect = w as f64 / h as f64;
    let corners = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)];
    if inside {
        corners.iter().all(|(a, b)| {
            perspective_tan2(
                (x as f64 + a) / w as f64,
                (y as f64 + b) / h as f64,
                fov,
                aspect,
            ) < limit
        })
    } else {
        // The pixel is a convex patch of the image plane and the silhouette a disk in it:
        // the pixel misses the disk iff its nearest point to the centre lies outside.
        let cx = (w as f64 / 2.0).clamp(x as f64, x as f64 + 1.0);
        let cy = (h as f64 / 2.0).clamp(y as f64, y as f64 + 1.0);
        perspective_tan2(cx / w as f64, cy / h as f64, fov, aspect) > limit
    }
}

/// `[a, b, c]` in scientific notation with two decimals, for messages.
#[must_use]
pub fn sci(v: [f64; 3]) -> String {
    format!("[{:.2e}, {:.2e}, {:.2e}]", v[0], v[1], v[2])
}

/// The expected image of a `w`×`h` render with a box filter: `f(u, v)` (film position in
/// [0, 1]², (0, 0) top-left) averaged over each pixel on a `sub`×`sub` midpoint grid.
#[must_use]
pub fn pixel_averages(w: usize, h: usize, sub: usize, f: impl Fn(f64, f64) -> f64) -> Vec<f64> {
    let mut out = vec![0.0; w * h];
    for (k, e) in out.iter_mut().enumerate() {
        let (px, py) = (k % w, k / w);
        let mut s = 0.0;
        for a in 0..sub {
            for b in 0..sub {
                let u = (px as f64 + (a as f64 + 0.5) / sub as f64) / w as f64;
                let v = (py as f64 + (b as f64 + 0.5) / sub as f64) / h as f64;
                s += f(u, v);
            }
        }
        *e = s / (sub * sub) as f64;
    }
    out
}

/// Camera-space (x, y) at unit depth of film position (u, v) for a perspective camera of
/// horizontal field of view `fov` degrees and aspect `aspect` (Mitsuba: +x is image-left).
#[must_use]
pub fn perspective_xy(u: f64, v: f64, fov: f64, aspect: f64) -> (f64, f64) {
    let t = (0.5 * fov.to_radians()).tan();
    ((1.0 - 2.0 * u) * t, (1.0 - 2.0 * v) * t / aspect)
}

/// A variance-reducing estimator `new` against the `plain` one it replaces, on the same
/// scene: each channel's image average agrees within `k_sigma` standard errors of the
/// difference (and `plain`'s exceeds `min_mean`, so the comparison has power), and `new`'s
/// summed per-pixel variance is below `max_ratio` of `plain`'s. `what` names the pair.
pub fn assert_same_image_less_noise(
    new: &SeedStats,
    plain: &SeedStats,
    k_sigma: f64,
    min_mean: f64,
    max_ratio: f64,
    what: &str,
) {
    for c in 0..3 {
        let d = new.image_mean[c] - plain.image_mean[c];
        let se = new.image_se[c].hypot(plain.image_se[c]);
        assert!(
            plain.image_mean[c] > min_mean,
            "{what}: channel {c} is dark"
        );
        assert!(
            d.abs() <= k_sigma * se,
            "{what}, channel {c}: {:.5} vs {:.5}: |Δ| = {:.2e} > {k_sigma} se ({se:.2e})",
            new.image_mean[c],
            plain.image_mean[c],
            d.abs()
        );
    }
    let ratio = new.summed_variance() / plain.summed_variance();
    println!("{what}: variance ratio {ratio:.4}");
    assert!(
        ratio < max_ratio,
        "{what}: the variance is {ratio:.3} of the plain estimator's (expected < {max_ratio})"
    );
}

/// The environment map of the glass-sphere tests (expected escape, escape sampling):
/// `WINDOW_MAP_W` × `WINDOW_MAP_H` texels of `WINDOW_MAP_DIM`, and a patch of
/// `WINDOW_MAP_BRIGHT` (a window) above and behind a sphere at the origin seen from +z.
pub const WINDOW_MAP_W: usize = 32;
/// See [`WINDOW_MAP_W`].
pub const WINDOW_MAP_H: usize = 16;
/// See [`WINDOW_MAP_W`].
pub const WINDOW_MAP_DIM: f32 = 0.2;
/// See [`WINDOW_MAP_W`].
pub const WINDOW_MAP_BRIGHT: f32 = 40.0;

/// The window map ([`WINDOW_MAP_W`]), written under the test target's temporary folder in
/// `dir`; its path.
#[must_use]
pub fn window_map(dir: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(dir);
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("window.exr");
    let mut img = Image::new(WINDOW_MAP_W, WINDOW_MAP_H);
    for (k, p) in img.data.iter_mut().enumerate() {
        let (x, y) = (k % WINDOW_MAP_W, k / WINDOW_MAP_W);
        let window = (3..6).contains(&y) && (10..14).contains(&x);
        *p = [if window {
            WINDOW_MAP_BRIGHT
        } else {
            WINDOW_MAP_DIM
        }; 3];
    }
    img.write(&path, 0.0).unwrap();
    path
}
