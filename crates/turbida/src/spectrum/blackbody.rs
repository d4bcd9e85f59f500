//! Planck's law, normalised to peak 1 (pbrt-v4 `BlackbodySpectrum`).

/// Second radiation constant c₂ = h c / `k_B` (m·K), CODATA 2018.
const C2: f64 = 1.438_776_877e-2;
/// Wien's displacement constant b (m·K): the peak of B(λ, T) is at λ = b / T.
const WIEN_B: f64 = 2.897_771_955e-3;

/// Planck's law B(λ, T) divided by its value at Wien's peak λₘ = b/T, so its maximum over
/// all λ is 1. From B ∝ λ⁻⁵ / (exp(c₂/(λT)) − 1):
/// B(λ)/B(λₘ) = (λₘ/λ)⁵ (exp(c₂/b) − 1) / (exp(c₂/(λT)) − 1), with c₂/b ≈ 4.965 fixed, which
/// stays in range where B itself would overflow f32. Zero for `temperature` ≤ 0.
#[must_use]
pub fn blackbody_normalised(lambda_nm: f32, temperature: f32) -> f32 {
    if temperature <= 0.0 || lambda_nm <= 0.0 {
        return 0.0;
    }
    let lambda = f64::from(lambda_nm) * 1e-9;
    let t = f64::from(temperature);
    let lambda_max = WIEN_B / t;
    let r = lambda_max / lambda;
    let v = r.powi(5) * (C2 / WIEN_B).exp_m1() / (C2 / (lambda * t)).exp_m1();
    v as f32
}

/// Maximum of [`blackbody_normalised`] over [`lo`, `hi`] nm: 1 if Wien's peak lies inside,
/// otherwise the value at the end nearer the peak (B is unimodal in λ).
#[must_use]
pub fn blackbody_normalised_max(temperature: f32, lo: f32, hi: f32) -> f32 {
    if temperature <= 0.0 {
        return 0.0;
    }
    let peak_nm = (WIEN_B / f64::from(temperature) * 1e9) as f32;
    if (lo..=hi).contains(&peak_nm) {
        1.0
    } else {
        blackbody_normalised(lo, temperature).max(blackbody_normalised(hi, temperature))
    }
}
