//! The wavelengths a camera path carries: a hero wavelength plus three rotations of it in
//! primary sample space (Wilkie et al. 2014, "Hero Wavelength Spectral Sampling"), each warped
//! by a density matched to the output's three colour-matching functions (not to luminance
//! alone, as pbrt-v4 and Mitsuba 3 do), so that the tails of 360–830 nm, where the curves are
//! tiny, get few samples and the colour noise is low.

use super::cie::{CIE_X, CIE_Y, CIE_Z, N_CIE};
use super::colour::XYZ_TO_SRGB;
use super::colour::d65_normalised;
use super::sampled::{N_SPECTRUM_SAMPLES, SampledSpectrum};
use crate::conventions::{LAMBDA_MAX, LAMBDA_MIN};
use crate::sampling::PiecewiseConstant1D;
use std::sync::LazyLock;

/// The 4 wavelengths (nm) of a path and the pdf each was sampled with (1/nm).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampledWavelengths {
    /// Wavelengths in nm. Set at construction only: the D65 values below are derived from
    /// them.
    pub lambda: [f32; N_SPECTRUM_SAMPLES],
    /// Sampling density of each wavelength, per nm. Zero once a secondary is terminated.
    pub pdf: [f32; N_SPECTRUM_SAMPLES],
    /// The normalised D65 illuminant at each wavelength ([`d65_normalised`]), which every RGB
    /// emitter multiplies in: looked up once per path instead of at every light sample (two
    /// per path vertex in a cloud: the sun's and the sky's spectrum).
    d65: [f32; N_SPECTRUM_SAMPLES],
}

/// Half-width (nm) of the box that smooths the density's curve (see [`wavelength_density`]).
/// Wider boxes give a flatter density, which the four rotated wavelengths stratify better;
/// over 5, 10 and 20 nm the MSE fell at each step in `homo_null_envmap`,
/// `homo_spectral_sigmat` and `homo_dielectric_envmap` (64², 64 spp, 6 seeds), by 1–5 %.
const SMOOTH_HALF_WIDTH: usize = 20;

/// Floor of the density relative to its maximum: every wavelength of 360–830 nm keeps a
/// positive density (an unbiased estimate of any spectrum's colour), the far tails a small
/// one.
const DENSITY_FLOOR: f64 = 1e-3;

/// The wavelength density as 1 nm cells over 360–830 nm (cell `c` is [360 + c, 361 + c]).
///
/// Why this shape: a camera sample estimates the three linear-sRGB values
/// I_k = ∫ c̄_k(λ) L(λ) dλ, with c̄_k = (`XYZ_TO_SRGB` · (x̄, ȳ, z̄))_k the colour-matching
/// functions of the output's primaries, by c̄_k(λ) L(λ)/p(λ). For a flat L the density that
/// minimises Σ_k Var is p ∝ ‖c̄(λ)‖₂ = √(Σ_k c̄_k²) (Lagrange: ∂/∂p of Σ_k ∫ c̄_k² L²/p + μ∫p).
/// The luminance-shaped density of pbrt-v4 and Mitsuba 3 (∝ 1/cosh²(0.0072(λ − 538)), for
/// ȳ alone) puts too few samples where r̄ and b̄ are large against ȳ, around 450 and 610 nm
/// (and at b̄'s negative lobe), which shows as colour noise. This curve is smoothed by a box
/// of ±[`SMOOTH_HALF_WIDTH`] nm and floored at [`DENSITY_FLOOR`] of its peak.
///
/// Measured against the luminance-shaped density (MSE against the references, 64², 64 spp,
/// 4–6 seeds; the paths are otherwise the same): homogeneous_box −46 %, chromatic_medium
/// −30 %, hetero_cloud −21 %, hg_sphere_sun −18 %, homo_spectral_sigmat −20 %,
/// homo_dielectric_envmap −15 %, homo_null_envmap −13 %.
fn wavelength_density() -> &'static PiecewiseConstant1D {
    static DENSITY: LazyLock<PiecewiseConstant1D> = LazyLock::new(|| {
        // ‖c̄‖₂ at the CIE table's nodes (360, 361, …, 830 nm).
        let norm: Vec<f64> = (0..N_CIE)
            .map(|i| {
                let xyz = [CIE_X[i], CIE_Y[i], CIE_Z[i]].map(f64::from);
                XYZ_TO_SRGB
                    .iter()
                    .map(|row| {
                        let c: f64 = row.iter().zip(xyz).map(|(&m, v)| f64::from(m) * v).sum();
                        c * c
                    })
                    .sum::<f64>()
                    .sqrt()
            })
            .collect();
        let cells: Vec<f64> = (0..N_CIE - 1)
            .map(|c| {
                // The nodes within the half-width of the cell's two ends.
                let lo = c.saturating_sub(SMOOTH_HALF_WIDTH);
                let hi = (c + 1 + SMOOTH_HALF_WIDTH).min(N_CIE - 1);
                norm[lo..=hi].iter().sum::<f64>() / (hi - lo + 1) as f64
            })
            .collect();
        let peak = cells.iter().copied().fold(0.0, f64::max);
        let cells: Vec<f32> = cells
            .iter()
            .map(|&v| v.max(DENSITY_FLOOR * peak) as f32)
            .collect();
        PiecewiseConstant1D::new(&cells)
    });
    &DENSITY
}

/// Width of the sampled range, 360–830 nm.
const SPAN: f32 = LAMBDA_MAX - LAMBDA_MIN;

/// Density (1/nm) of the camera paths' wavelengths at `lambda` (see `wavelength_density`);
/// 0 outside 360–830 nm.
#[must_use]
pub fn visible_wavelengths_pdf(lambda: f32) -> f32 {
    if !(LAMBDA_MIN..=LAMBDA_MAX).contains(&lambda) {
        return 0.0;
    }
    wavelength_density().pdf((lambda - LAMBDA_MIN) / SPAN) / SPAN
}

/// The wavelength (nm) at CDF value `u` of [`visible_wavelengths_pdf`], and its density.
#[must_use]
#[inline]
pub fn sample_visible_wavelength(u: f32) -> (f32, f32) {
    let (x, pdf, _) = wavelength_density().sample_continuous(u);
    ((LAMBDA_MIN + x * SPAN).min(LAMBDA_MAX), pdf / SPAN)
}

/// The wavelength (nm) at CDF value `u` of [`visible_wavelengths_pdf`].
#[must_use]
pub fn sample_visible_wavelengths(u: f32) -> f32 {
    sample_visible_wavelength(u).0
}

impl SampledWavelengths {
    /// Hero-wavelength sample from one uniform number `u`.
    #[must_use]
    pub fn sample_visible(u: f32) -> Self {
        let mut lambda = [0.0; N_SPECTRUM_SAMPLES];
        let mut pdf = [0.0; N_SPECTRUM_SAMPLES];
        for i in 0..N_SPECTRUM_SAMPLES {
            let mut up = u + i as f32 / N_SPECTRUM_SAMPLES as f32;
            if up >= 1.0 {
                up -= 1.0;
            }
            (lambda[i], pdf[i]) = sample_visible_wavelength(up);
        }
        Self::with_pdf(lambda, pdf)
    }
    /// Fixed wavelengths with unit pdf (for tests and tabulation).
    #[must_use]
    pub fn fixed(lambda: [f32; N_SPECTRUM_SAMPLES]) -> Self {
        Self::with_pdf(lambda, [1.0; N_SPECTRUM_SAMPLES])
    }
    fn with_pdf(lambda: [f32; N_SPECTRUM_SAMPLES], pdf: [f32; N_SPECTRUM_SAMPLES]) -> Self {
        Self {
            lambda,
            pdf,
            d65: lambda.map(d65_normalised),
        }
    }
    /// [`d65_normalised`] at the wavelengths.
    #[must_use]
    #[inline]
    pub fn d65(&self) -> SampledSpectrum {
        SampledSpectrum(self.d65)
    }
    /// Keep only the hero wavelength: used where the path's direction depends on λ
    /// (dispersion, or a chromatic medium sampled without spectral MIS).
    pub fn terminate_secondary(&mut self) {
        if self.secondary_terminated() {
            return;
        }
        for i in 1..N_SPECTRUM_SAMPLES {
            self.pdf[i] = 0.0;
        }
        self.pdf[0] /= N_SPECTRUM_SAMPLES as f32;
    }
    /// Whether only the hero wavelength remains.
    #[must_use]
    pub fn secondary_terminated(&self) -> bool {
        self.pdf[1..].iter().all(|&p| p == 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Number of points of the midpoint rule used to integrate the pdf.
    const N_QUAD: usize = 100_000;

    #[test]
    fn visible_pdf_integrates_to_one() {
        let h = (LAMBDA_MAX - LAMBDA_MIN) as f64 / N_QUAD as f64;
        let s: f64 = (0..N_QUAD)
            .map(|i| {
                f64::from(visible_wavelengths_pdf(
                    LAMBDA_MIN + (i as f64 + 0.5) as f32 * h as f32,
                )) * h
            })
            .sum();
        assert!((s - 1.0).abs() < 2e-3, "∫pdf = {s}");
    }

    #[test]
    fn visible_sampling_inverts_cdf() {
        // CDF(sample(u)) == u, with the CDF integrated numerically.
        for &u in &[0.05_f32, 0.25, 0.5, 0.75, 0.95] {
            let l = sample_visible_wavelengths(u);
            let n = 20_000;
            let h = (l - LAMBDA_MIN) / n as f32;
            let cdf: f32 = (0..n)
                .map(|i| visible_wavelengths_pdf(LAMBDA_MIN + (i as f32 + 0.5) * h) * h)
                .sum();
            assert!((cdf - u).abs() < 2e-3, "u={u} cdf={cdf}");
        }
    }

    /// `sample_visible` returns [`sample_visible_wavelength`] at the four rotations of u,
    /// and the pdf it carries is [`visible_wavelengths_pdf`] of the wavelength it returns.
    #[test]
    fn sampled_pdf_equals_the_pdf_of_the_wavelength() {
        /// Points of u in [0, 1).
        const N_U: usize = 10_000;
        /// Distance (nm) from a cell boundary within which λ may round into the other cell.
        const EDGE_NM: f32 = 1e-3;
        for k in 0..N_U {
            let u = k as f32 / N_U as f32;
            let wl = SampledWavelengths::sample_visible(u);
            for i in 0..N_SPECTRUM_SAMPLES {
                let up = (u + i as f32 / N_SPECTRUM_SAMPLES as f32) % 1.0;
                let (l, p) = sample_visible_wavelength(up);
                assert_eq!((wl.lambda[i], wl.pdf[i]), (l, p));
                let want = visible_wavelengths_pdf(l);
                let edge = (l - l.round()).abs() < EDGE_NM;
                let neighbours =
                    [l - 2.0 * EDGE_NM, l + 2.0 * EDGE_NM].map(visible_wavelengths_pdf);
                assert!(
                    p == want || (edge && neighbours.contains(&p)),
                    "λ {l} pdf {p} vs {want}"
                );
            }
        }
    }

    /// χ² goodness of fit of [`sample_visible_wavelengths`] against the density.
    #[test]
    fn visible_sampling_matches_its_pdf_chi2() {
        use crate::sampling::chi2::{chi2_upper_tail, pooled_chi2};
        /// Samples.
        const N: usize = 500_000;
        /// Bins of 5 nm.
        const BIN_NM: usize = 5;
        /// Significance level.
        const ALPHA: f64 = 0.01;
        const SEED: u64 = 11;
        let bins = (LAMBDA_MAX - LAMBDA_MIN) as usize / BIN_NM;
        let mut observed = vec![0.0f64; bins];
        let mut rng = crate::sampling::Pcg32::new(SEED, 0);
        for _ in 0..N {
            let l = sample_visible_wavelengths(rng.uniform());
            let b = ((l - LAMBDA_MIN) as usize / BIN_NM).min(bins - 1);
            observed[b] += 1.0;
        }
        // The density is constant on 1 nm cells: each bin's mass is the sum of its cells'.
        let expected: Vec<f64> = (0..bins)
            .map(|b| {
                (0..BIN_NM)
                    .map(|c| {
                        let l = LAMBDA_MIN + (b * BIN_NM + c) as f32 + 0.5;
                        f64::from(visible_wavelengths_pdf(l))
                    })
                    .sum::<f64>()
                    * N as f64
            })
            .collect();
        let (chi2, dof) = pooled_chi2(&observed, &expected);
        let p = chi2_upper_tail(chi2, dof);
        assert!(p > ALPHA, "χ² = {chi2} ({dof} dof), p = {p}");
    }

    /// The reason for the density: a camera sample's four wavelengths estimate the linear
    /// sRGB of a spectrum with under half the variance of the luminance-shaped density of
    /// pbrt-v4 and Mitsuba 3 (its inverse CDF is written out here), for white (D65) and for
    /// a red and a blue reflectance under D65 (ratios 0.09, 0.35 and 0.05 when written).
    /// The variance is over the hero's u, by the midpoint rule.
    #[test]
    fn colour_noise_is_below_the_luminance_shaped_density() {
        /// Points of the hero's u in [0, 1/4) (the rotations cover the rest).
        const N_U: usize = 20_000;
        /// Largest allowed ratio of the variances (ours / luminance-shaped).
        const MAX_RATIO: f64 = 0.5;
        let luminance_shaped = |u: f32| {
            let z = 0.856_910_62 - 1.827_501_97 * u;
            let l = (538.0 - 138.888_89 * z.atanh()).clamp(LAMBDA_MIN, LAMBDA_MAX);
            let c = (0.0072 * (l - 538.0)).cosh();
            (l, 0.003_939_804_2 / (c * c))
        };
        let sigmoid = |x: f32| 1.0 / (1.0 + (-x).exp());
        let spectra: [(&str, &dyn Fn(f32) -> f32); 3] = [
            ("white", &|l| d65_normalised(l)),
            ("red", &|l| {
                d65_normalised(l) * (0.2 + 0.8 * sigmoid((l - 590.0) / 15.0))
            }),
            ("blue", &|l| {
                d65_normalised(l) * (0.2 + 0.8 * sigmoid((500.0 - l) / 15.0))
            }),
        ];
        let m = crate::spectrum::XYZ_TO_SRGB;
        for (name, spectrum) in spectra {
            let variance = |sample: &dyn Fn(f32) -> (f32, f32)| {
                let (mut s1, mut s2) = ([0.0f64; 3], [0.0f64; 3]);
                for k in 0..N_U {
                    let u = (k as f32 + 0.5) / (N_U * N_SPECTRUM_SAMPLES) as f32;
                    let mut rgb = [0.0f64; 3];
                    for i in 0..N_SPECTRUM_SAMPLES {
                        let (l, p) = sample(u + i as f32 / N_SPECTRUM_SAMPLES as f32);
                        let xyz = crate::spectrum::cie_xyz_bar(l) * (spectrum(l) / p);
                        for (c, row) in rgb.iter_mut().zip(m) {
                            *c += f64::from(row[0] * xyz.x + row[1] * xyz.y + row[2] * xyz.z)
                                / N_SPECTRUM_SAMPLES as f64;
                        }
                    }
                    for c in 0..3 {
                        s1[c] += rgb[c] / N_U as f64;
                        s2[c] += rgb[c] * rgb[c] / N_U as f64;
                    }
                }
                (0..3).map(|c| s2[c] - s1[c] * s1[c]).sum::<f64>()
            };
            let ours = variance(&sample_visible_wavelength);
            let theirs = variance(&luminance_shaped);
            assert!(
                ours < MAX_RATIO * theirs,
                "{name}: variance {ours:.4e} vs {theirs:.4e} with the luminance-shaped density"
            );
        }
    }

    #[test]
    fn hero_rotation_stays_in_range() {
        for k in 0..100 {
            let wl = SampledWavelengths::sample_visible(k as f32 / 100.0);
            for i in 0..4 {
                assert!((LAMBDA_MIN..=LAMBDA_MAX).contains(&wl.lambda[i]));
                assert!(wl.pdf[i] > 0.0);
            }
        }
    }
}
