//! Vectors, rays, frames, bounds and affine transforms.
//!
//! Vectors are `glam::Vec3` (f32). Transforms are named `x_from_y` as in pbrt-v4
//! (`render_from_object`): `render_from_object.point(p_object)` gives a render-space point.

pub use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};

/// π as f32.
pub const PI: f32 = std::f32::consts::PI;
/// 1/π.
pub const INV_PI: f32 = std::f32::consts::FRAC_1_PI;
/// 1/(2π).
pub const INV_2PI: f32 = 0.5 * std::f32::consts::FRAC_1_PI;
/// 1/(4π).
pub const INV_4PI: f32 = 0.25 * std::f32::consts::FRAC_1_PI;

/// A ray `o + t·d`. `d` need not be normalised, but every caller in the renderer passes a unit vector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Origin.
    pub o: Vec3,
    /// Direction.
    pub d: Vec3,
}

impl Ray {
    /// A new ray.
    #[must_use]
    pub fn new(o: Vec3, d: Vec3) -> Self {
        Self { o, d }
    }
    /// The point at parameter `t`.
    #[must_use]
    pub fn at(&self, t: f32) -> Vec3 {
        self.o + t * self.d
    }
}

/// ⌊x⌋ without a call: the x86-64 baseline has no rounding instruction (SSE4.1), so
/// `f32::floor` is a call into `floorf`, which was 1–2 % of a cloud render (three per
/// trilinear density lookup). Truncation through i32 is exact below 2²³, where every larger
/// float is already an integer; NaN and ±∞ come back unchanged. The one difference from
/// `f32::floor`: −0 gives +0.
#[must_use]
#[inline]
pub fn floor(x: f32) -> f32 {
    if !(x.abs() < 8_388_608.0) {
        return x;
    }
    let t = x as i32 as f32;
    if t > x { t - 1.0 } else { t }
}

/// [`floor`] per component.
#[must_use]
#[inline]
pub fn floor3(v: Vec3) -> Vec3 {
    Vec3::new(floor(v.x), floor(v.y), floor(v.z))
}

/// How far [`offset_ray_origin`] moves a point off its surface, along the normal.
#[must_use]
#[inline]
pub fn origin_offset(p: Vec3) -> f32 {
    1e-4 * (1.0 + p.abs().max_element())
}

/// Offset a ray origin off a surface along the geometric normal, on the side of `w`,
/// so that the new ray does not re-hit the surface it leaves (pbrt-v4 `OffsetRayOrigin`,
/// simplified to a relative epsilon).
#[must_use]
pub fn offset_ray_origin(p: Vec3, n: Vec3, w: Vec3) -> Vec3 {
    let eps = origin_offset(p);
    let off = n * eps;
    if w.dot(n) < 0.0 { p - off } else { p + off }
}

/// Orthonormal frame with `n` as the local z axis (Duff et al. 2017, "Building an
/// Orthonormal Basis, Revisited").
#[derive(Clone, Copy, Debug)]
pub struct Frame {
    /// Local x.
    pub s: Vec3,
    /// Local y.
    pub t: Vec3,
    /// Local z (the normal).
    pub n: Vec3,
}

impl Frame {
    /// Frame around unit vector `n`.
    #[must_use]
    pub fn from_z(n: Vec3) -> Self {
        let sign = 1.0_f32.copysign(n.z);
        let a = -1.0 / (sign + n.z);
        let b = n.x * n.y * a;
        let s = Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
        let t = Vec3::new(b, sign + n.y * n.y * a, -n.y);
        Self { s, t, n }
    }
    /// Frame with given z axis and a preferred x direction (Gram–Schmidt of `s` against `n`).
    #[must_use]
    pub fn from_zx(n: Vec3, s: Vec3) -> Self {
        let s = (s - n * n.dot(s)).try_normalize();
        match s {
            Some(s) => Self {
                s,
                t: n.cross(s),
                n,
            },
            None => Self::from_z(n),
        }
    }
    /// World → local.
    #[must_use]
    pub fn to_local(&self, v: Vec3) -> Vec3 {
        Vec3::new(v.dot(self.s), v.dot(self.t), v.dot(self.n))
    }
    /// Local → world.
    #[must_use]
    pub fn to_world(&self, v: Vec3) -> Vec3 {
        self.s * v.x + self.t * v.y + self.n * v.z
    }
}

/// Axis-aligned bounding box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds3 {
    /// Minimum corner.
    pub min: Vec3,
    /// Maximum corner.
    pub max: Vec3,
}

impl Default for Bounds3 {
    fn default() -> Self {
        Self::EMPTY
    }
}

impl Bounds3 {
    /// The empty box (union identity).
    pub const EMPTY: Self = Self {
        min: Vec3::splat(f32::INFINITY),
        max: Vec3::splat(f32::NEG_INFINITY),
    };
    /// Box from two corners.
    #[must_use]
    pub fn new(a: Vec3, b: Vec3) -> Self {
        Self {
            min: a.min(b),
            max: a.max(b),
        }
    }
    /// Union with a point.
    #[must_use]
    pub fn with_point(self, p: Vec3) -> Self {
        Self {
            min: self.min.min(p),
            max: self.max.max(p),
        }
    }
    /// Union with a box.
    #[must_use]
    pub fn union(self, b: Self) -> Self {
        Self {
            min: self.min.min(b.min),
            max: self.max.max(b.max),
        }
    }
    /// Extent.
    #[must_use]
    pub fn diagonal(&self) -> Vec3 {
        self.max - self.min
    }
    /// Centre.
    #[must_use]
    pub fn centroid(&self) -> Vec3 {
        0.5 * (self.min + self.max)
    }
    /// Surface area (0 for an empty box).
    #[must_use]
    pub fn surface_area(&self) -> f32 {
        let d = self.diagonal();
        if d.x < 0.0 {
            0.0
        } else {
            2.0 * (d.x * d.y + d.y * d.z + d.z * d.x)
        }
    }
    /// Whether the box is empty.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.min.x > self.max.x || self.min.y > self.max.y || self.min.z > self.max.z
    }
    /// Index of the longest axis.
    #[must_use]
    pub fn max_axis(&self) -> usize {
        let d = self.diagonal();
        if d.x >= d.y && d.x >= d.z {
            0
        } else if d.y >= d.z {
            1
        } else {
            2
        }
    }
    /// Whether `p` lies inside (closed box).
    #[must_use]
    pub fn contains(&self, p: Vec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }
    /// Slab test: the parametric interval `[t0, t1]` of the ray inside the box, clipped to
    /// `[0, t_max]`, or `None`. `inv_d` is `1/ray.d`.
    #[must_use]
    pub fn intersect(&self, o: Vec3, inv_d: Vec3, t_max: f32) -> Option<(f32, f32)> {
        let t_a = (self.min - o) * inv_d;
        let t_b = (self.max - o) * inv_d;
        let t0 = t_a.min(t_b).max_element().max(0.0);
        // Robust against NaN from 0·inf: `min`/`max` of glam propagate the non-NaN operand.
        let t1 = t_a.max(t_b).min_element().min(t_max) * (1.0 + 2.0 * gamma(3));
        (t0 <= t1).then_some((t0, t1))
    }
}

/// pbrt's γ(n) = nε/(1 − nε), the bound on rounding error of n floating-point operations.
#[must_use]
pub fn gamma(n: i32) -> f32 {
    let e = f32::EPSILON * 0.5 * n as f32;
    e / (1.0 - e)
}

/// An affine transform and its inverse.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// The matrix (column-vector convention: p' = m·p).
    pub m: Mat4,
    /// Its inverse.
    pub m_inv: Mat4,
}

impl Default for Transform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Transform {
    /// Identity.
    pub const IDENTITY: Self = Self {
        m: Mat4::IDENTITY,
        m_inv: Mat4::IDENTITY,
    };
    /// From a matrix; `None` if singular.
    #[must_use]
    pub fn from_matrix(m: Mat4) -> Option<Self> {
        let det = m.determinant();
        (det.is_finite() && det.abs() > 1e-12).then(|| Self {
            m,
            m_inv: m.inverse(),
        })
    }
    /// Translation.
    #[must_use]
    pub fn translate(v: Vec3) -> Self {
        Self {
            m: Mat4::from_translation(v),
            m_inv: Mat4::from_translation(-v),
        }
    }
    /// Non-uniform scale (components must be non-zero).
    #[must_use]
    pub fn scale(s: Vec3) -> Self {
        Self {
            m: Mat4::from_scale(s),
            m_inv: Mat4::from_scale(s.recip()),
        }
    }
    /// Rotation by `angle_deg` degrees about `axis` (right-handed, as Mitsuba and pbrt).
    #[must_use]
    pub fn rotate(axis: Vec3, angle_deg: f32) -> Self {
        let m = Mat4::from_axis_angle(axis.normalize(), angle_deg.to_radians());
        Self {
            m,
            m_inv: m.transpose(),
        }
    }
    /// Camera-to-world "look at" transform as Mitsuba defines it: local +z looks from
    /// `origin` towards `target`, local +y is `up` (orthogonalised), local +x = up × dir.
    #[must_use]
    pub fn look_at(origin: Vec3, target: Vec3, up: Vec3) -> Option<Self> {
        let dir = (target - origin).try_normalize()?;
        let left = up.normalize_or_zero().cross(dir).try_normalize()?;
        let new_up = dir.cross(left);
        let m = Mat4::from_cols(
            left.extend(0.0),
            new_up.extend(0.0),
            dir.extend(0.0),
            origin.extend(1.0),
        );
        Self::from_matrix(m)
    }
    /// `self ∘ other`: apply `other` first.
    #[must_use]
    pub fn compose(&self, other: &Self) -> Self {
        Self {
            m: self.m * other.m,
            m_inv: other.m_inv * self.m_inv,
        }
    }
    /// The inverse transform.
    #[must_use]
    pub fn inverse(&self) -> Self {
        Self {
            m: self.m_inv,
            m_inv: self.m,
        }
    }
    /// Transform a point.
    #[must_use]
    pub fn point(&self, p: Vec3) -> Vec3 {
        self.m.transform_point3(p)
    }
    /// Transform a vector.
    #[must_use]
    pub fn vector(&self, v: Vec3) -> Vec3 {
        self.m.transform_vector3(v)
    }
    /// Transform a normal (by the inverse transpose); not renormalised.
    #[must_use]
    pub fn normal(&self, n: Vec3) -> Vec3 {
        self.m_inv.transpose().transform_vector3(n)
    }
    /// Transform a bounding box (all 8 corners).
    #[must_use]
    pub fn bounds(&self, b: &Bounds3) -> Bounds3 {
        let mut out = Bounds3::EMPTY;
        for i in 0..8 {
            let c = Vec3::new(
                if i & 1 == 0 { b.min.x } else { b.max.x },
                if i & 2 == 0 { b.min.y } else { b.max.y },
                if i & 4 == 0 { b.min.z } else { b.max.z },
            );
            out = out.with_point(self.point(c));
        }
        out
    }
    /// Whether the transform flips handedness.
    #[must_use]
    pub fn swaps_handedness(&self) -> bool {
        Mat3::from_mat4(self.m).determinant() < 0.0
    }
}

/// Row-major 4×4 matrix as written in scene files → `Mat4`.
#[must_use]
pub fn mat4_from_row_major(v: &[f32; 16]) -> Mat4 {
    Mat4::from_cols_array(v).transpose()
}

/// Reflect `wo` about `n` (both pointing away from the surface).
#[must_use]
pub fn reflect(wo: Vec3, n: Vec3) -> Vec3 {
    -wo + 2.0 * wo.dot(n) * n
}

/// Refract `wi` (pointing away from the surface) through an interface with relative IOR
/// `eta` = η_transmitted/η_incident w.r.t. normal `n` on the side of `wi`. Returns the
/// transmitted direction (pointing away on the other side) and the relative IOR actually used,
/// or `None` on total internal reflection (pbrt-v4 `Refract`).
#[must_use]
pub fn refract(wi: Vec3, mut n: Vec3, mut eta: f32) -> Option<(Vec3, f32)> {
    let mut cos_i = n.dot(wi);
    if cos_i < 0.0 {
        eta = 1.0 / eta;
        cos_i = -cos_i;
        n = -n;
    }
    let sin2_i = (1.0 - cos_i * cos_i).max(0.0);
    let sin2_t = sin2_i / (eta * eta);
    if sin2_t >= 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some((-wi / eta + (cos_i / eta - cos_t) * n, eta))
}

/// Safe square root (clamps negatives from rounding to 0).
#[must_use]
pub fn safe_sqrt(x: f32) -> f32 {
    x.max(0.0).sqrt()
}

/// Spherical direction from (sinθ, cosθ, φ), z up.
#[must_use]
pub fn spherical_direction(sin_theta: f32, cos_theta: f32, phi: f32) -> Vec3 {
    Vec3::new(
        sin_theta.clamp(-1.0, 1.0) * phi.cos(),
        sin_theta.clamp(-1.0, 1.0) * phi.sin(),
        cos_theta.clamp(-1.0, 1.0),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_is_orthonormal() {
        for n in [
            Vec3::Z,
            -Vec3::Z,
            Vec3::X,
            Vec3::new(0.3, -0.4, 0.866).normalize(),
        ] {
            let f = Frame::from_z(n);
            assert!(f.s.dot(f.t).abs() < 1e-6 && f.s.dot(f.n).abs() < 1e-6);
            assert!((f.s.length() - 1.0).abs() < 1e-6);
            let v = Vec3::new(0.1, 0.2, 0.3);
            assert!((f.to_world(f.to_local(v)) - v).length() < 1e-6);
        }
    }

    #[test]
    fn look_at_points_z_at_target() {
        let t = Transform::look_at(Vec3::new(0.0, 0.5, 4.0), Vec3::new(0.0, -0.5, 0.0), Vec3::Y)
            .unwrap();
        let d = t.vector(Vec3::Z);
        let expect = (Vec3::new(0.0, -0.5, 0.0) - Vec3::new(0.0, 0.5, 4.0)).normalize();
        assert!((d - expect).length() < 1e-6);
        // Mitsuba: +x = up × dir, i.e. camera left for a camera looking down −z.
        assert!((t.vector(Vec3::X) - Vec3::new(-1.0, 0.0, 0.0)).length() < 1e-6);
    }

    #[test]
    fn refract_snell() {
        let wi = Vec3::new(0.6, 0.0, 0.8);
        let (wt, _) = refract(wi, Vec3::Z, 1.5).unwrap();
        let sin_t = (1.0 - wt.z * wt.z).sqrt();
        assert!((0.6 - 1.5 * sin_t).abs() < 1e-5);
        assert!(wt.z < 0.0);
    }
}

#[cfg(test)]
mod floor_tests {
    use super::floor;

    /// `floor` equals `f32::floor` (up to the sign of zero) on every kind of input.
    #[test]
    fn floor_equals_std_floor() {
        /// Random finite floats tried, over every exponent.
        const N_RANDOM: usize = 200_000;
        let check = |x: f32| {
            let (a, b) = (floor(x), x.floor());
            assert!(
                a == b || (a.is_nan() && b.is_nan()),
                "floor({x:e}) = {a:e}, want {b:e}"
            );
        };
        for x in [
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            1.5,
            -1.5,
            2.0e-45,
            -2.0e-45,
            8_388_607.5,
            -8_388_607.5,
            8_388_608.0,
            -8_388_609.0,
            3.0e9,
            -3.0e9,
            f32::MAX,
            f32::MIN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
        ] {
            check(x);
        }
        let mut rng = crate::sampling::Pcg32::new(11, 0);
        for _ in 0..N_RANDOM {
            let bits = (rng.uniform() * 4_294_967_296.0) as u32;
            check(f32::from_bits(bits));
        }
    }
}
