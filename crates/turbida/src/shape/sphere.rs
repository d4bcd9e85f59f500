//! Mitsuba `sphere`: center, radius and a similarity `to_world`.

use super::{PrimitiveHit, ShapeSample, SurfaceHit, area_pdf_to_solid_angle, check_transform};
use crate::math::{
    Bounds3, Frame, Mat3, PI, Ray, Transform, Vec2, Vec3, safe_sqrt, spherical_direction,
};
use crate::sampling::sample_uniform_sphere;

/// A sphere. As in Mitsuba, the object space is the unit sphere and
/// `render_from_object = to_world · translate(center) · scale(radius)`, which must be a
/// similarity (uniform scale); uv = (φ/2π, θ/π) in object space.
#[derive(Clone, Debug)]
pub struct Sphere {
    render_from_object: Transform,
    center: Vec3,
    radius: f32,
    flip_normals: bool,
}

impl Sphere {
    /// A sphere; errors for a non-positive radius or a `to_world` that is not a similarity.
    pub fn new(
        center: Vec3,
        radius: f32,
        to_world: Transform,
        flip_normals: bool,
    ) -> Result<Self, String> {
        if !(radius.is_finite() && radius > 0.0) {
            return Err(format!(
                "sphere: 'radius' must be a finite number > 0, got {radius}"
            ));
        }
        if !center.is_finite() {
            return Err(format!("sphere: 'center' must be finite, got {center}"));
        }
        check_transform(&to_world, "sphere")?;
        let object = Transform::translate(center).compose(&Transform::scale(Vec3::splat(radius)));
        let render_from_object = to_world.compose(&object);
        // Similarity test: the linear part's columns are orthogonal and of equal length.
        let m = Mat3::from_mat4(render_from_object.m);
        let (c0, c1, c2) = (m.x_axis, m.y_axis, m.z_axis);
        let r = c0.length();
        let tol = 1e-4 * r;
        let ok = (c1.length() - r).abs() <= tol
            && (c2.length() - r).abs() <= tol
            && c0.dot(c1).abs() <= tol * r
            && c0.dot(c2).abs() <= tol * r
            && c1.dot(c2).abs() <= tol * r;
        if !ok {
            return Err(
                "sphere: 'to_world' must be a similarity (rotation, translation, \
                        uniform scale); non-uniform scale and shear are not supported"
                    .into(),
            );
        }
        Ok(Self {
            center: render_from_object.point(Vec3::ZERO),
            radius: r,
            render_from_object,
            flip_normals,
        })
    }

    /// Render-space centre.
    #[must_use]
    pub fn center(&self) -> Vec3 {
        self.center
    }

    /// Render-space radius.
    #[must_use]
    pub fn radius(&self) -> f32 {
        self.radius
    }

    /// Render-space bounds.
    #[must_use]
    pub fn bounds(&self) -> Bounds3 {
        Bounds3::new(
            self.center - Vec3::splat(self.radius),
            self.center + Vec3::splat(self.radius),
        )
    }

    /// Surface area 4πr².
    #[must_use]
    pub fn area(&self) -> f32 {
        4.0 * PI * self.radius * self.radius
    }

    /// Outward normal at a surface point `p`, after `flip_normals`.
    fn normal_at(&self, p: Vec3) -> Vec3 {
        let n = (p - self.center) / self.radius;
        if self.flip_normals { -n } else { n }
    }

    /// uv = (φ/2π, θ/π) and ∂p/∂u in object space, as Mitsuba `Sphere::compute_surface_interaction`.
    fn uv_dpdu(&self, p: Vec3) -> (Vec2, Vec3) {
        let local = self.render_from_object.inverse().point(p);
        let mut phi = local.y.atan2(local.x);
        if phi < 0.0 {
            phi += 2.0 * PI;
        }
        let theta = local.z.clamp(-1.0, 1.0).acos();
        let dpdu =
            self.render_from_object
                .vector(Vec3::new(-2.0 * PI * local.y, 2.0 * PI * local.x, 0.0));
        (Vec2::new(phi / (2.0 * PI), theta / PI), dpdu)
    }

    /// Closest intersection with t in (0, `t_max`): t alone.
    #[must_use]
    #[inline]
    pub fn intersect_t(&self, ray: &Ray, t_max: f32) -> Option<PrimitiveHit> {
        // Quadratic with pbrt-v4's stable discriminant (pbrt-v4 §6.8.4):
        // b² − ac = a(r − |f|)(r + |f|), f = oc − (oc·d/a) d, avoiding cancellation.
        let oc = ray.o - self.center;
        let a = ray.d.length_squared();
        let b = oc.dot(ray.d);
        let c = oc.length_squared() - self.radius * self.radius;
        let f = oc - (b / a) * ray.d;
        let fl = f.length();
        let disc = a * (self.radius - fl) * (self.radius + fl);
        if !(disc >= 0.0) {
            return None;
        }
        let root = disc.sqrt();
        let q = if b < 0.0 { -b + root } else { -b - root };
        let (mut t0, mut t1) = (q / a, c / q);
        if t0 > t1 {
            std::mem::swap(&mut t0, &mut t1);
        }
        let t = if t0 > 0.0 && t0 < t_max {
            t0
        } else if t1 > 0.0 && t1 < t_max {
            t1
        } else {
            return None;
        };
        Some(PrimitiveHit { t, st: Vec2::ZERO })
    }

    /// The surface hit for a [`Sphere::intersect_t`] result of `ray`.
    #[must_use]
    pub fn surface_hit(&self, ray: &Ray, h: PrimitiveHit) -> SurfaceHit {
        // Re-project onto the surface to remove the error of ray.at(t).
        let p = self.center + self.radius * (ray.at(h.t) - self.center).normalize();
        let ng = self.normal_at(p);
        let (uv, dpdu) = self.uv_dpdu(p);
        SurfaceHit {
            t: h.t,
            p,
            ng,
            ns: ng,
            uv,
            dpdu,
            prim: 0,
        }
    }

    /// Closest intersection with t in (0, `t_max`).
    #[must_use]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<SurfaceHit> {
        let h = self.intersect_t(ray, t_max)?;
        Some(self.surface_hit(ray, h))
    }

    /// Uniform point on the sphere.
    #[must_use]
    pub fn sample_area(&self, u: Vec2) -> ShapeSample {
        let p = self.center + self.radius * sample_uniform_sphere(u);
        let (uv, _) = self.uv_dpdu(p);
        ShapeSample {
            p,
            n: self.normal_at(p),
            uv,
            pdf: 1.0 / self.area(),
        }
    }

    fn ref_inside(&self, ref_p: Vec3) -> bool {
        ref_p.distance_squared(self.center) <= self.radius * self.radius
    }

    /// From outside, sample the cone of directions the sphere subtends uniformly and return
    /// the visible point it reaches (pbrt-v4 `Sphere::Sample(ctx, u)`); from inside, an area
    /// sample converted to solid angle.
    #[must_use]
    pub fn sample_solid_angle(&self, ref_p: Vec3, u: Vec2) -> Option<ShapeSample> {
        if self.ref_inside(ref_p) {
            return super::area_to_solid_angle(ref_p, self.sample_area(u));
        }
        let dc = ref_p.distance(self.center);
        let sin2_max = self.radius * self.radius / (dc * dc);
        let sin_max = safe_sqrt(sin2_max);
        let cos_max = safe_sqrt(1.0 - sin2_max);
        let mut one_minus_cos_max = 1.0 - cos_max;
        // Cone angle θ about the centre direction (pbrt-v4: Taylor expansion for tiny cones,
        // where 1 − cos θ_max loses all precision in f32).
        let mut cos_t = (cos_max - 1.0) * u.x + 1.0;
        let mut sin2_t = 1.0 - cos_t * cos_t;
        if sin2_max < 0.000_685_23 {
            sin2_t = sin2_max * u.x;
            cos_t = (1.0 - sin2_t).sqrt();
            one_minus_cos_max = sin2_max / 2.0;
        }
        // Angle α from the sphere centre to the point the cone direction hits first
        // (pbrt-v4 eq. 6.x: law of sines / cosines in the triangle ref–centre–point).
        let cos_alpha = sin2_t / sin_max + cos_t * safe_sqrt(1.0 - sin2_t / (sin_max * sin_max));
        let sin_alpha = safe_sqrt(1.0 - cos_alpha * cos_alpha);
        let phi = 2.0 * PI * u.y;
        let w = spherical_direction(sin_alpha, cos_alpha, phi);
        let frame = Frame::from_z((self.center - ref_p) / dc);
        let n_out = frame.to_world(-w);
        let p = self.center + self.radius * n_out;
        let (uv, _) = self.uv_dpdu(p);
        let pdf = 1.0 / (2.0 * PI * one_minus_cos_max);
        let n = if self.flip_normals { -n_out } else { n_out };
        (pdf.is_finite() && pdf > 0.0).then_some(ShapeSample { p, n, uv, pdf })
    }

    /// Density of [`Sphere::sample_solid_angle`]: uniform over the subtended cone from outside.
    #[must_use]
    pub fn pdf_solid_angle(&self, ref_p: Vec3, p_hit: Vec3, n_hit: Vec3) -> f32 {
        if self.ref_inside(ref_p) {
            return area_pdf_to_solid_angle(ref_p, p_hit, n_hit, self.area());
        }
        let sin2_max = self.radius * self.radius / ref_p.distance_squared(self.center);
        let one_minus_cos_max = if sin2_max < 0.000_685_23 {
            sin2_max / 2.0
        } else {
            1.0 - safe_sqrt(1.0 - sin2_max)
        };
        1.0 / (2.0 * PI * one_minus_cos_max)
    }
}
