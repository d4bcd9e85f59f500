//! The wavelengths a camera path carries: a hero wavelength plus three rotations of it in
//! primary sample space (Wilkie et al. 2014, "Hero Wavelength Spectral Sampling"), each warped
//! by the visible-importance density of pbrt-v4 / Mitsuba 3 so that the tails of 360–830 nm,
//! where the CIE curves are tiny, get few samples.

use super::colour::d65_normalised;
use super::sampled::{N_SPECTRUM_SAMPLES, SampledSpectrum};
use crate::conventions::{LAMBDA_MAX, LAMBDA_MIN};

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

/// Density of the visible-importance wavelength distribution at `lambda` (pbrt-v4
/// `VisibleWavelengthsPDF`): ∝ 1/cosh²(0.0072(λ − 538)) on [360, 830] nm.
#[must_use]
pub fn visible_wavelengths_pdf(lambda: f32) -> f32 {
    if !(LAMBDA_MIN..=LAMBDA_MAX).contains(&lambda) {
        return 0.0;
    }
    let c = (0.0072 * (lambda - 538.0)).cosh();
    VISIBLE_PDF_PEAK / (c * c)
}

/// The maximum of [`visible_wavelengths_pdf`], at 538 nm (1/nm).
const VISIBLE_PDF_PEAK: f32 = 0.003_939_804_2;

/// Inverse CDF of [`visible_wavelengths_pdf`] (pbrt-v4 `SampleVisibleWavelengths`).
#[must_use]
pub fn sample_visible_wavelengths(u: f32) -> f32 {
    visible_inverse_cdf(u).0
}

/// λ = 538 − 138.888889·atanh(z) with z = 0.85691062 − 1.82750197·u, and z itself.
///
/// atanh z = ½·ln((1 + z)/(1 − z)): `f32::atanh` is a call into `log1pf`, which was 4.6 % of
/// a cloud render's time at four per camera sample; `logf` is about three times cheaper and
/// as accurate here (|z| ≤ 0.971).
#[inline]
fn visible_inverse_cdf(u: f32) -> (f32, f32) {
    let z = 0.856_910_62 - 1.827_501_97 * u;
    (538.0 - 69.444_444 * ((1.0 + z) / (1.0 - z)).ln(), z)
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
            // λ = 538 − 138.888889·atanh(z), and 0.0072·138.888889 = 1, so the pdf's
            // 1/cosh²(0.0072(λ − 538)) is 1/cosh²(atanh z) = 1 − z²: no cosh per wavelength
            // (four cosh were 2 % of a cloud render). A clamped end keeps the pdf there.
            let (l, z) = visible_inverse_cdf(up);
            if (LAMBDA_MIN..=LAMBDA_MAX).contains(&l) {
                lambda[i] = l;
                pdf[i] = VISIBLE_PDF_PEAK * (1.0 - z * z);
            } else {
                lambda[i] = l.clamp(LAMBDA_MIN, LAMBDA_MAX);
                pdf[i] = visible_wavelengths_pdf(lambda[i]);
            }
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

    /// `sample_visible` returns pbrt-v4's inverse CDF 538 − 138.888889·atanh(z) (with `f32::atanh`)
    /// at the four rotations of u, and the pdf it computes from its inverse-CDF argument equals
    /// [`visible_wavelengths_pdf`] at the wavelength it returns.
    #[test]
    fn sampled_pdf_equals_the_pdf_of_the_wavelength() {
        /// Points of u in [0, 1).
        const N_U: usize = 10_000;
        /// Relative tolerance (f32 rounding of atanh and cosh).
        const REL_TOL: f32 = 2e-5;
        /// Wavelength tolerance in nm (f32 rounding of atanh against ln).
        const NM_TOL: f32 = 1e-3;
        for k in 0..N_U {
            let u = k as f32 / N_U as f32;
            let wl = SampledWavelengths::sample_visible(u);
            for i in 0..N_SPECTRUM_SAMPLES {
                let up = (u + i as f32 / N_SPECTRUM_SAMPLES as f32) % 1.0;
                let atanh = 538.0 - 138.888_889 * (0.856_910_62 - 1.827_501_97 * up).atanh();
                let l = atanh.clamp(LAMBDA_MIN, LAMBDA_MAX);
                assert!(
                    (wl.lambda[i] - l).abs() <= NM_TOL,
                    "{} vs {l}",
                    wl.lambda[i]
                );
                let want = visible_wavelengths_pdf(wl.lambda[i]);
                assert!(
                    (wl.pdf[i] - want).abs() <= REL_TOL * want,
                    "λ {} pdf {} vs {want}",
                    wl.lambda[i],
                    wl.pdf[i]
                );
            }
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
