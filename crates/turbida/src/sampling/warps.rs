//! Warps of uniform samples, each with its pdf (and inverse where it is used).

use crate::math::{INV_2PI, INV_4PI, INV_PI, PI, Vec2, Vec3, safe_sqrt};

/// Uniform point on the unit disk, Shirley–Chiu concentric mapping (pbrt-v4
/// `SampleUniformDiskConcentric`). Density 1/π.
#[must_use]
pub fn sample_uniform_disk_concentric(u: Vec2) -> Vec2 {
    let o = 2.0 * u - Vec2::ONE;
    if o.x == 0.0 && o.y == 0.0 {
        return Vec2::ZERO;
    }
    let (r, theta) = if o.x.abs() > o.y.abs() {
        (o.x, PI / 4.0 * (o.y / o.x))
    } else {
        (o.y, PI / 2.0 - PI / 4.0 * (o.x / o.y))
    };
    r * Vec2::new(theta.cos(), theta.sin())
}

/// Cosine-weighted direction on the +z hemisphere (Malley's method).
#[must_use]
pub fn sample_cosine_hemisphere(u: Vec2) -> Vec3 {
    let d = sample_uniform_disk_concentric(u);
    Vec3::new(d.x, d.y, safe_sqrt(1.0 - d.x * d.x - d.y * d.y))
}

/// Density of [`sample_cosine_hemisphere`] per steradian: cos θ/π.
#[must_use]
pub fn cosine_hemisphere_pdf(cos_theta: f32) -> f32 {
    cos_theta.max(0.0) * INV_PI
}

/// Uniform direction on the unit sphere.
#[must_use]
pub fn sample_uniform_sphere(u: Vec2) -> Vec3 {
    let z = 1.0 - 2.0 * u.x;
    let r = safe_sqrt(1.0 - z * z);
    let phi = 2.0 * PI * u.y;
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

/// Density of [`sample_uniform_sphere`]: 1/(4π).
#[must_use]
pub fn uniform_sphere_pdf() -> f32 {
    INV_4PI
}

/// Uniform direction on the +z hemisphere.
#[must_use]
pub fn sample_uniform_hemisphere(u: Vec2) -> Vec3 {
    let z = u.x;
    let r = safe_sqrt(1.0 - z * z);
    let phi = 2.0 * PI * u.y;
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

/// Density of [`sample_uniform_hemisphere`]: 1/(2π).
#[must_use]
pub fn uniform_hemisphere_pdf() -> f32 {
    INV_2PI
}

/// Uniform direction in the cone around +z with cos of the half-angle `cos_max`.
#[must_use]
pub fn sample_uniform_cone(u: Vec2, cos_max: f32) -> Vec3 {
    let cos_t = (1.0 - u.x) + u.x * cos_max;
    let sin_t = safe_sqrt(1.0 - cos_t * cos_t);
    let phi = 2.0 * PI * u.y;
    Vec3::new(sin_t * phi.cos(), sin_t * phi.sin(), cos_t)
}

/// Density of [`sample_uniform_cone`]: 1/(2π(1 − cos_max)).
#[must_use]
pub fn uniform_cone_pdf(cos_max: f32) -> f32 {
    1.0 / (2.0 * PI * (1.0 - cos_max))
}

/// Uniform barycentrics (b0, b1, b2) on a triangle (Heitz 2019, "A Low-Distortion Map
/// Between Triangle and Square"; pbrt-v4 `SampleUniformTriangle`).
#[must_use]
pub fn sample_uniform_triangle(u: Vec2) -> [f32; 3] {
    let (b0, b1);
    if u.x < u.y {
        b0 = u.x / 2.0;
        b1 = u.y - b0;
    } else {
        b1 = u.y / 2.0;
        b0 = u.x - b1;
    }
    [b0, b1, 1.0 - b0 - b1]
}

/// Exponential distance with rate `a`: t = −ln(1 − u)/a.
#[must_use]
pub fn sample_exponential(u: f32, a: f32) -> f32 {
    -(1.0 - u).ln() / a
}

/// Density of [`sample_exponential`]: a·e^(−a t).
#[must_use]
pub fn exponential_pdf(t: f32, a: f32) -> f32 {
    a * (-a * t).exp()
}

/// Inverse of [`sample_exponential`]: u = 1 − e^(−a t).
#[must_use]
pub fn invert_exponential_sample(t: f32, a: f32) -> f32 {
    1.0 - (-a * t).exp()
}

/// Power heuristic with β = 2 (Veach 1997, eq. 9.13) for one sample from each strategy.
#[must_use]
pub fn power_heuristic(f_pdf: f32, g_pdf: f32) -> f32 {
    let f2 = f_pdf * f_pdf;
    let g2 = g_pdf * g_pdf;
    if f2.is_infinite() {
        return 1.0;
    }
    if f2 + g2 == 0.0 { 0.0 } else { f2 / (f2 + g2) }
}

/// Pick among `n` items with a single uniform number; returns the index and the remapped
/// uniform number for reuse.
#[must_use]
pub fn sample_discrete_uniform(u: f32, n: usize) -> (usize, f32) {
    let x = u * n as f32;
    let i = (x as usize).min(n - 1);
    (i, (x - i as f32).min(1.0 - f32::EPSILON / 2.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::chi2::{Chi2Test, SphericalDomain};

    /// χ² histogram resolution (θ × φ); odd, as Mitsuba's, so no sharp edge lies on a bin edge.
    const RES: (usize, usize) = (21, 41);
    /// Samples per χ² test.
    const N_SAMPLES: usize = 400_000;
    /// Significance level of each χ² test.
    const ALPHA: f64 = 0.01;
    /// Fixed seed.
    const SEED: u64 = 12345;

    #[test]
    fn chi2_cosine_hemisphere() {
        let t = Chi2Test::new(SphericalDomain, RES, N_SAMPLES, SEED);
        let r = t.run(
            |u| Some(sample_cosine_hemisphere(u)),
            |w| cosine_hemisphere_pdf(w.z),
        );
        r.assert_pass(ALPHA, "cosine hemisphere");
    }

    #[test]
    fn chi2_uniform_sphere() {
        let t = Chi2Test::new(SphericalDomain, RES, N_SAMPLES, SEED);
        let r = t.run(|u| Some(sample_uniform_sphere(u)), |_| uniform_sphere_pdf());
        r.assert_pass(ALPHA, "uniform sphere");
    }

    #[test]
    fn chi2_uniform_cone() {
        // A discontinuous pdf: put its edge on a cos θ bin edge (−1 + 2k/21) so the midpoint
        // integration of the expected counts is exact there.
        let cos_max = 1.0 - 2.0 * 3.0 / RES.0 as f32;
        let t = Chi2Test::new(SphericalDomain, RES, N_SAMPLES, SEED);
        let r = t.run(
            |u| Some(sample_uniform_cone(u, cos_max)),
            |w| {
                if w.z >= cos_max {
                    uniform_cone_pdf(cos_max)
                } else {
                    0.0
                }
            },
        );
        r.assert_pass(ALPHA, "uniform cone");
    }

    #[test]
    fn triangle_barycentrics_uniform() {
        // Mean of uniform barycentrics is (1/3, 1/3, 1/3); all in range.
        let n = 100_000;
        let mut m = [0.0f64; 3];
        for i in 0..n {
            let u = Vec2::new(
                (i as f32 + 0.5) / n as f32,
                ((i * 7919) % n) as f32 / n as f32,
            );
            let b = sample_uniform_triangle(u);
            for k in 0..3 {
                assert!((-1e-6..=1.0 + 1e-6).contains(&b[k]));
                m[k] += f64::from(b[k]) / n as f64;
            }
        }
        for v in m {
            assert!((v - 1.0 / 3.0).abs() < 3e-3, "{m:?}");
        }
    }

    #[test]
    fn exponential_round_trip() {
        for &u in &[0.0, 0.1, 0.5, 0.9, 0.999] {
            let t = sample_exponential(u, 2.5);
            assert!((invert_exponential_sample(t, 2.5) - u).abs() < 1e-5);
        }
    }
}
