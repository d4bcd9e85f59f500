//! Mitsuba 3 `area`: a shape emitting constant radiance from the side its normal points to
//! (Mitsuba's area lights are one-sided: `cos_theta(si.wi) > 0`). Textured radiance
//! (evaluated at the hit's uv) is future work; `uv` is already plumbed through `l`.

use std::sync::Arc;

use super::{LightLiSample, LightSampleContext};
use crate::math::{Vec2, Vec3};
use crate::shape::Shape;
use crate::spectrum::{SampledSpectrum, SampledWavelengths, Spectrum};

/// Area light on a shape.
#[derive(Clone, Debug)]
pub struct AreaLight {
    /// The emitting shape (shared with the scene geometry).
    pub shape: Arc<Shape>,
    /// Emitted radiance (give RGB as `RgbKind::Illuminant`).
    pub radiance: Spectrum,
}

impl AreaLight {
    /// An area light emitting `radiance` from `shape`.
    #[must_use]
    pub fn new(shape: Arc<Shape>, radiance: Spectrum) -> Self {
        Self { shape, radiance }
    }

    /// Radiance leaving `p` (normal `n`) in direction `w`: zero behind the surface.
    #[must_use]
    pub fn l(
        &self,
        _p: Vec3,
        n: Vec3,
        _uv: Vec2,
        w: Vec3,
        wl: &SampledWavelengths,
    ) -> SampledSpectrum {
        if n.dot(w) <= 0.0 {
            SampledSpectrum::ZERO
        } else {
            self.radiance.sample(wl)
        }
    }

    pub(super) fn sample_li(
        &self,
        ctx: &LightSampleContext,
        u: Vec2,
        uc: f32,
        wl: &SampledWavelengths,
    ) -> Option<LightLiSample> {
        let ss = self.shape.sample_solid_angle(ctx.p, u, uc)?;
        if ss.pdf.is_nan() || ss.pdf <= 0.0 {
            return None;
        }
        let wi = (ss.p - ctx.p).try_normalize()?;
        let l = self.l(ss.p, ss.n, ss.uv, -wi, wl);
        // No radiance (back side): skip the shadow ray, as pbrt-v4 `DiffuseAreaLight::SampleLi`.
        if l.is_zero() {
            return None;
        }
        Some(LightLiSample {
            l,
            wi,
            pdf: ss.pdf,
            p_light: ss.p,
            is_delta: false,
        })
    }

    pub(super) fn pdf_li(&self, ctx: &LightSampleContext, p_hit: Vec3, n_hit: Vec3) -> f32 {
        self.shape.pdf_solid_angle(ctx.p, p_hit, n_hit)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::light::test_util::wl;
    use crate::sampling::chi2::{Chi2Test, SphericalDomain};

    /// χ² histogram resolution (cos θ × φ).
    const RES: (usize, usize) = (21, 41);
    /// Samples per χ² test.
    const N_SAMPLES: usize = 200_000;
    /// Centre of the unit test sphere: on the equator of the χ² parameterisation, where its
    /// cone of directions spans several bins in both cos θ and φ.
    const SPHERE_C: Vec3 = Vec3::new(3.0, 0.0, 0.0);
    /// Midpoint grid per χ² cell: the sphere's silhouette cuts through cells.
    const SILHOUETTE_SUB: usize = 64;
    /// Significance level.
    const ALPHA: f64 = 0.01;
    /// Fixed seed.
    const SEED: u64 = 5;

    #[test]
    fn emits_on_the_normal_side_only() {
        let l = AreaLight::new(Arc::new(test_sphere()), Spectrum::Constant(2.0));
        let (p, n, uv) = (Vec3::ZERO, Vec3::Z, Vec2::ZERO);
        assert_eq!(
            l.l(p, n, uv, Vec3::new(0.0, 0.6, 0.8), &wl()),
            SampledSpectrum::splat(2.0)
        );
        assert!(l.l(p, n, uv, Vec3::new(0.0, 0.6, -0.8), &wl()).is_zero());
        assert!(l.l(p, n, uv, Vec3::X, &wl()).is_zero());
    }

    /// The shape for the χ² test: a unit sphere at (0, 0, 3) seen from the origin, so every
    /// sampled point faces the reference point.
    fn test_sphere() -> Shape {
        Shape::Sphere(
            crate::shape::Sphere::new(SPHERE_C, 1.0, crate::math::Transform::IDENTITY, false)
                .unwrap(),
        )
    }

    #[test]
    fn chi2_sample_li_vs_pdf_li() {
        let l = AreaLight::new(Arc::new(test_sphere()), Spectrum::Constant(1.0));
        let ctx = LightSampleContext {
            p: Vec3::ZERO,
            n: Vec3::ZERO,
        };
        let n_ok = std::cell::Cell::new(0usize);
        let t =
            Chi2Test::new(SphericalDomain, RES, N_SAMPLES, SEED).with_subdivisions(SILHOUETTE_SUB);
        let r = t.run(
            |u| {
                let s = l.sample_li(&ctx, u, 0.5, &wl())?;
                n_ok.set(n_ok.get() + 1);
                // The pdf reported must equal pdf_li at the sampled point.
                let pdf = l.pdf_li(&ctx, s.p_light, (s.p_light - SPHERE_C).normalize());
                assert!(
                    (pdf - s.pdf).abs() <= 1e-3 * s.pdf,
                    "pdf {} vs pdf_li {pdf}",
                    s.pdf
                );
                Some(s.wi)
            },
            |w| {
                // Where the ray from the origin along w first hits the sphere (|p − c| = 1).
                let c = SPHERE_C;
                let b = w.dot(c);
                let disc = b * b - (c.length_squared() - 1.0);
                // No hit, or the sphere lies behind the origin along w.
                if disc < 0.0 || b - disc.sqrt() <= 0.0 {
                    return 0.0;
                }
                let p = w * (b - disc.sqrt());
                l.pdf_li(&ctx, p, (p - c).normalize())
            },
        );
        assert!(n_ok.get() > N_SAMPLES / 2, "only {} samples", n_ok.get());
        r.assert_pass(ALPHA, "area light (sphere)");
    }
}
