//! Fresnel equations as Mitsuba 3 evaluates them (`include/mitsuba/render/fresnel.h`).

use crate::math::{Vec3, safe_sqrt};
use crate::spectrum::SampledSpectrum;

/// Unpolarised Fresnel reflectance of a dielectric interface, and the refraction data.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FresnelDielectric {
    /// Reflectance R (1 on total internal reflection).
    pub r: f32,
    /// Cosine of the transmitted direction, with the sign opposite to `cos_theta_i`.
    pub cos_theta_t: f32,
    /// Relative IOR η_t/η_i seen from the incident side.
    pub eta_it: f32,
    /// Its reciprocal η_i/η_t.
    pub eta_ti: f32,
}

/// Exact unpolarised Fresnel reflectance for an interface of relative IOR `eta` = η_inside /
/// η_outside; `cos_theta_i` < 0 means incidence from inside (Hecht, *Optics*, eqs. 4.34,
/// 4.40; Mitsuba `fresnel`).
#[must_use]
pub fn fresnel_dielectric(cos_theta_i: f32, eta: f32) -> FresnelDielectric {
    let outside = cos_theta_i >= 0.0;
    let (eta_it, eta_ti) = if outside {
        (eta, 1.0 / eta)
    } else {
        (1.0 / eta, eta)
    };
    // Snell: sin²θt = sin²θi / η_it².
    let cos_theta_t_sqr = 1.0 - (1.0 - cos_theta_i * cos_theta_i) * eta_ti * eta_ti;
    let cos_i = cos_theta_i.abs();
    let cos_t = safe_sqrt(cos_theta_t_sqr);
    // A grazing or index-matched interface would give 0/0 below.
    let r = if eta == 1.0 {
        0.0
    } else if cos_i == 0.0 {
        1.0
    } else {
        let a_s = (eta_it * cos_t - cos_i) / (eta_it * cos_t + cos_i);
        let a_p = (eta_it * cos_i - cos_t) / (eta_it * cos_i + cos_t);
        0.5 * (a_s * a_s + a_p * a_p)
    };
    FresnelDielectric {
        r,
        cos_theta_t: -cos_t.copysign(cos_theta_i),
        eta_it,
        eta_ti,
    }
}

/// Unpolarised Fresnel reflectance of a conductor with complex relative IOR `eta + i k`, for
/// `cos_theta_i` ≥ 0 (K. D. Möller, *Optics*, 1988, as used by Mitsuba `fresnel_conductor`).
#[must_use]
pub fn fresnel_conductor(cos_theta_i: f32, eta: f32, k: f32) -> f32 {
    let cos2 = cos_theta_i * cos_theta_i;
    let sin2 = 1.0 - cos2;
    let sin4 = sin2 * sin2;
    let temp_1 = eta * eta - k * k - sin2;
    let a2_pb2 = safe_sqrt(temp_1 * temp_1 + 4.0 * k * k * eta * eta);
    let a = safe_sqrt(0.5 * (a2_pb2 + temp_1));
    let term_1 = a2_pb2 + cos2;
    let term_2 = 2.0 * cos_theta_i * a;
    let r_s = (term_1 - term_2) / (term_1 + term_2);
    let term_3 = a2_pb2 * cos2 + sin4;
    let term_4 = term_2 * sin2;
    let r_p = r_s * (term_3 - term_4) / (term_3 + term_4);
    0.5 * (r_s + r_p)
}

/// [`fresnel_conductor`] per wavelength.
#[must_use]
pub fn fresnel_conductor_spectrum(
    cos_theta_i: f32,
    eta: SampledSpectrum,
    k: SampledSpectrum,
) -> SampledSpectrum {
    SampledSpectrum(std::array::from_fn(|i| {
        fresnel_conductor(cos_theta_i, eta[i], k[i])
    }))
}

/// Diffuse Fresnel reflectance F_dr(η) = 2∫F(μ, η)μ dμ for light arriving from the side where
/// the relative IOR η_t/η_i is `eta`, by the fits Mitsuba uses (`fresnel_diffuse_reflectance`):
/// Egan & Hilgeman 1973 for η < 1, d'Eon & Irving 2011 for η ≥ 1.
#[must_use]
pub fn fresnel_diffuse_reflectance(eta: f32) -> f32 {
    if eta < 1.0 {
        -1.4399 * eta * eta + 0.7099 * eta + 0.6681 + 0.0636 / eta
    } else {
        let i = 1.0 / eta;
        let (i2, i3) = (i * i, i * i * i);
        0.919_317 - 3.4793 * i + 6.753_35 * i2 - 7.809_89 * i3 + 4.985_54 * i2 * i2
            - 1.368_81 * i2 * i3
    }
}

/// Mirror `w` about the local normal z (Mitsuba `reflect(wi)`).
#[must_use]
pub fn reflect_z(w: Vec3) -> Vec3 {
    Vec3::new(-w.x, -w.y, w.z)
}

/// Mirror `w` about the unit normal `m`.
#[must_use]
pub fn reflect_m(w: Vec3, m: Vec3) -> Vec3 {
    2.0 * w.dot(m) * m - w
}

/// Refract `w` through the microfacet `m` given [`FresnelDielectric`] data of `dot(w, m)`
/// (Mitsuba `refract(wi, m, cos_theta_t, eta_ti)`).
#[must_use]
pub fn refract_m(w: Vec3, m: Vec3, cos_theta_t: f32, eta_ti: f32) -> Vec3 {
    m * (w.dot(m) * eta_ti + cos_theta_t) - w * eta_ti
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_incidence_matches_closed_form() {
        for eta in [1.2_f32, 1.5, 2.4] {
            let r = fresnel_dielectric(1.0, eta).r;
            let expect = ((eta - 1.0) / (eta + 1.0)).powi(2);
            assert!((r - expect).abs() < 1e-6, "η={eta}: {r} vs {expect}");
            // Same from inside, by reciprocity of normal incidence.
            assert!((fresnel_dielectric(-1.0, eta).r - expect).abs() < 1e-6);
        }
    }

    #[test]
    fn brewster_angle_leaves_only_s_polarisation() {
        // At θB = atan η, R_p = 0, so the unpolarised R is R_s/2 with
        // R_s = ((cos θi − η cos θt)/(cos θi + η cos θt))², cos θt = sin θB (θi + θt = 90°).
        let eta = 1.5_f32;
        let theta_b = eta.atan();
        let (c, s) = (theta_b.cos(), theta_b.sin());
        let rs = ((c - eta * s) / (c + eta * s)).powi(2);
        let r = fresnel_dielectric(c, eta).r;
        assert!((r - 0.5 * rs).abs() < 1e-6, "{r} vs {}", 0.5 * rs);
    }

    #[test]
    fn total_internal_reflection() {
        let eta = 1.5_f32;
        let cos_crit = (1.0 - 1.0 / (eta * eta)).sqrt();
        assert_eq!(fresnel_dielectric(-(cos_crit - 0.01), eta).r, 1.0);
        assert!(fresnel_dielectric(-(cos_crit + 0.01), eta).r < 1.0);
    }

    #[test]
    fn conductor_limits() {
        // k = 0 reduces to the dielectric; η=0, k=1 is a perfect mirror (Mitsuba "none").
        for c in [1.0_f32, 0.7, 0.2] {
            let d = fresnel_dielectric(c, 1.7).r;
            assert!((fresnel_conductor(c, 1.7, 0.0) - d).abs() < 1e-5);
            assert!((fresnel_conductor(c, 0.0, 1.0) - 1.0).abs() < 1e-6);
        }
        // Normal incidence: ((η−1)² + k²)/((η+1)² + k²).
        let (eta, k) = (0.2_f32, 3.0_f32);
        let expect = ((eta - 1.0).powi(2) + k * k) / ((eta + 1.0).powi(2) + k * k);
        assert!((fresnel_conductor(1.0, eta, k) - expect).abs() < 1e-6);
    }

    #[test]
    fn diffuse_reflectance_fit_matches_quadrature() {
        // 2∫F(μ)μ dμ by the midpoint rule vs the fit (its stated accuracy: < 1 %); η < 1
        // includes total internal reflection.
        const N: usize = 20_000;
        for eta in [1.33_f32, 1.5, 1.0 / 1.5] {
            let s: f32 = (0..N)
                .map(|i| {
                    let mu = (i as f32 + 0.5) / N as f32;
                    2.0 * fresnel_dielectric(mu, eta).r * mu / N as f32
                })
                .sum();
            let fit = fresnel_diffuse_reflectance(eta);
            assert!(
                (s - fit).abs() < 0.01 * s.max(0.05),
                "η={eta}: {s} vs {fit}"
            );
        }
    }
}
