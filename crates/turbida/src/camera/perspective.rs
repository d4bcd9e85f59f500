//! Mitsuba 3 `perspective`: a pinhole camera with horizontal field of view `x_fov`
//! (given as `fov` + `fov_axis`, or as a 35 mm-equivalent `focal_length`).

use super::{CameraBase, CameraRay};
use crate::math::{Vec2, Vec3};

/// Which image extent Mitsuba's `fov` refers to (`fov_axis`, default `x`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum FovAxis {
    /// Horizontal.
    #[default]
    X,
    /// Vertical.
    Y,
    /// Diagonal.
    Diagonal,
    /// The smaller of the two image extents.
    Smaller,
    /// The larger of the two image extents.
    Larger,
}

impl std::str::FromStr for FovAxis {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "x" => Ok(Self::X),
            "y" => Ok(Self::Y),
            "diagonal" => Ok(Self::Diagonal),
            "smaller" => Ok(Self::Smaller),
            "larger" => Ok(Self::Larger),
            _ => Err(format!(
                "perspective: `fov_axis` must be one of x, y, diagonal, smaller, larger; got {s:?}"
            )),
        }
    }
}

/// Horizontal field of view (degrees) of a `fov` measured along `axis` for an image of
/// `aspect` = width/height (Mitsuba 3 `sensor.cpp` `parse_fov`).
#[must_use]
pub fn x_fov_from_axis(fov_deg: f32, axis: FovAxis, aspect: f32) -> f32 {
    let axis = match axis {
        FovAxis::Smaller if aspect > 1.0 => FovAxis::Y,
        FovAxis::Larger if aspect <= 1.0 => FovAxis::Y,
        FovAxis::Smaller | FovAxis::Larger => FovAxis::X,
        a => a,
    };
    let half_tan = (0.5 * fov_deg.to_radians()).tan();
    match axis {
        FovAxis::Y => (2.0 * (half_tan * aspect).atan()).to_degrees(),
        FovAxis::Diagonal => {
            // Diagonal length 2·tan(fov/2) split into width and height with ratio `aspect`.
            let width = 2.0 * half_tan / (1.0 + 1.0 / (aspect * aspect)).sqrt();
            (2.0 * (0.5 * width).atan()).to_degrees()
        }
        _ => fov_deg,
    }
}

/// Horizontal field of view (degrees) of a 35 mm-equivalent focal length `mm`: the
/// diagonal fov of a 36 × 24 mm film, converted as a diagonal fov for `aspect` (Mitsuba 3).
#[must_use]
pub fn fov_from_focal_length(mm: f32, aspect: f32) -> f32 {
    let diag_fov = (2.0 * ((36.0f32 * 36.0 + 24.0 * 24.0).sqrt() / (2.0 * mm)).atan()).to_degrees();
    x_fov_from_axis(diag_fov, FovAxis::Diagonal, aspect)
}

/// Pinhole perspective camera.
#[derive(Clone, Debug)]
pub struct PerspectiveCamera {
    /// Placement, resolution, clip planes.
    pub base: CameraBase,
    /// tan(`x_fov` / 2).
    tan_half_x: f32,
}

impl PerspectiveCamera {
    /// Mitsuba's default focal length (mm), used when neither `fov` nor `focal_length` is set.
    pub const DEFAULT_FOCAL_LENGTH_MM: f32 = 50.0;

    /// A camera with field of view `fov_deg` along `axis`; both it and the resulting
    /// horizontal fov must lie in (0, 180) degrees.
    pub fn new(base: CameraBase, fov_deg: f32, axis: FovAxis) -> Result<Self, String> {
        if !(fov_deg > 0.0 && fov_deg < 180.0) {
            return Err(format!(
                "perspective: `fov` must be in (0, 180) degrees, got {fov_deg}"
            ));
        }
        Self::from_x_fov(base, x_fov_from_axis(fov_deg, axis, base.aspect()))
    }

    /// A camera with a 35 mm-equivalent focal length in mm (> 0).
    pub fn with_focal_length(base: CameraBase, mm: f32) -> Result<Self, String> {
        if !(mm > 0.0 && mm.is_finite()) {
            return Err(format!(
                "perspective: `focal_length` must be > 0 mm, got {mm}"
            ));
        }
        Self::from_x_fov(base, fov_from_focal_length(mm, base.aspect()))
    }

    fn from_x_fov(base: CameraBase, x_fov: f32) -> Result<Self, String> {
        if !(x_fov > 0.0 && x_fov < 180.0) {
            return Err(format!(
                "perspective: horizontal field of view must be in (0, 180) degrees, got {x_fov}"
            ));
        }
        Ok(Self {
            base,
            tan_half_x: (0.5 * x_fov.to_radians()).tan(),
        })
    }

    /// Horizontal field of view in degrees (Mitsuba's `x_fov`).
    #[must_use]
    pub fn x_fov(&self) -> f32 {
        (2.0 * self.tan_half_x.atan()).to_degrees()
    }

    pub(super) fn generate_ray(&self, p: Vec2) -> Option<CameraRay> {
        // +x is image-left and +y image-up in Mitsuba's camera space, hence 1 − 2p.
        let d = Vec3::new(
            (1.0 - 2.0 * p.x) * self.tan_half_x,
            (1.0 - 2.0 * p.y) * self.tan_half_x / self.base.aspect(),
            1.0,
        )
        .normalize();
        // Mitsuba clips at near/cos θ and far/cos θ along the unit ray (planes, not spheres).
        let mut r = self.base.ray_from_origin(d)?;
        r.t_min = self.base.near_clip / d.z;
        r.t_max = self.base.far_clip / d.z;
        Some(r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::Camera;
    use crate::math::Transform;

    /// Tolerance on directions and distances compared with Mitsuba.
    const EPS: f32 = 1e-4;

    fn look_at() -> Transform {
        Transform::look_at(Vec3::new(0.0, 0.5, 4.0), Vec3::new(0.0, -0.5, 0.0), Vec3::Y).unwrap()
    }

    fn cam(fov: f32, axis: FovAxis) -> Camera {
        let base = CameraBase::new(look_at(), 64, 32, 0.01, 1e4).unwrap();
        Camera::Perspective(PerspectiveCamera::new(base, fov, axis).unwrap())
    }

    /// Mitsuba 3.9.1 `scalar_rgb`, perspective fov 40 on a 64×32 film, `to_world` =
    /// `look_at`(origin (0,0.5,4), target (0,−0.5,0), up +y): `sample_ray(position)` → `ray.d`.
    const MITSUBA_X: [([f32; 2], [f32; 3]); 5] = [
        ([0.5, 0.5], [0.0, -0.242536, -0.970143]),
        ([0.0, 0.0], [-0.337126, -0.0611176, -0.939474]),
        ([1.0, 0.0], [0.337126, -0.0611176, -0.939474]),
        ([0.0, 1.0], [-0.337126, -0.388178, -0.857709]),
        ([0.25, 0.75], [-0.178331, -0.324169, -0.929038]),
    ];
    const MITSUBA_Y: [([f32; 2], [f32; 3]); 3] = [
        ([0.0, 0.0], [-0.564588, 0.0857557, -0.820906]),
        ([0.0, 1.0], [-0.564588, -0.461975, -0.683973]),
        ([0.25, 0.75], [-0.337126, -0.388178, -0.857709]),
    ];
    const MITSUBA_DIAGONAL: [([f32; 2], [f32; 3]); 3] = [
        ([0.0, 0.0], [-0.305912, -0.0795198, -0.948733]),
        ([1.0, 0.0], [0.305912, -0.0795198, -0.948733]),
        ([0.25, 0.75], [-0.160142, -0.316297, -0.935046]),
    ];

    fn check(c: &Camera, table: &[([f32; 2], [f32; 3])], what: &str) {
        for (p, d) in table {
            let r = c.generate_ray(Vec2::from(*p), Vec2::ZERO).unwrap();
            let diff = (r.ray.d - Vec3::from(*d)).length();
            assert!(diff < EPS, "{what} {p:?}: {} vs Mitsuba {d:?}", r.ray.d);
            assert!((r.ray.o - Vec3::new(0.0, 0.5, 4.0)).length() < 1e-6);
        }
    }

    #[test]
    fn rays_match_mitsuba_for_each_fov_axis() {
        check(&cam(40.0, FovAxis::X), &MITSUBA_X, "x");
        check(&cam(40.0, FovAxis::Y), &MITSUBA_Y, "y");
        check(&cam(40.0, FovAxis::Diagonal), &MITSUBA_DIAGONAL, "diagonal");
        // Mitsuba: for aspect 2, `smaller` is y and `larger` is x.
        check(&cam(40.0, FovAxis::Smaller), &MITSUBA_Y, "smaller");
        check(&cam(40.0, FovAxis::Larger), &MITSUBA_X, "larger");
    }

    #[test]
    fn central_ray_looks_at_target_and_top_left_is_image_left_up() {
        let r = cam(40.0, FovAxis::X)
            .generate_ray(Vec2::splat(0.5), Vec2::ZERO)
            .unwrap();
        let expect = (Vec3::new(0.0, -0.5, 0.0) - Vec3::new(0.0, 0.5, 4.0)).normalize();
        assert!((r.ray.d - expect).length() < 1e-6);
        // Camera looks down −z with +y up: the top-left pixel sees world −x (left) and up.
        let tl = cam(40.0, FovAxis::X)
            .generate_ray(Vec2::ZERO, Vec2::ZERO)
            .unwrap();
        assert!(tl.ray.d.x < 0.0 && tl.ray.d.y > r.ray.d.y);
    }

    #[test]
    fn focal_length_matches_mitsuba() {
        // Mitsuba 3.9.1: default focal_length "50mm" on a 48×48 film → x_fov 34.022057;
        // "35mm" on 64×32 → x_fov 57.871193.
        assert!((fov_from_focal_length(50.0, 1.0) - 34.022_057).abs() < 1e-3);
        assert!((fov_from_focal_length(35.0, 2.0) - 57.871_193).abs() < 1e-3);
        let base = CameraBase::new(Transform::IDENTITY, 48, 48, 0.01, 1e4).unwrap();
        let c =
            PerspectiveCamera::with_focal_length(base, PerspectiveCamera::DEFAULT_FOCAL_LENGTH_MM);
        assert!((c.unwrap().x_fov() - 34.022_057).abs() < 1e-3);
    }

    #[test]
    fn clip_planes_match_mitsuba() {
        // Mitsuba 3.9.1: fov 40, 64×32, near 0.5, far 100, identity: position (0,0) →
        // d = (0.337126, 0.168563, 0.926246), origin on the near plane, maxt 107.42282.
        let base = CameraBase::new(Transform::IDENTITY, 64, 32, 0.5, 100.0).unwrap();
        let c = PerspectiveCamera::new(base, 40.0, FovAxis::X).unwrap();
        let r = c.generate_ray(Vec2::ZERO).unwrap();
        assert!((r.ray.d - Vec3::new(0.337_126, 0.168_563, 0.926_246)).length() < EPS);
        assert!((r.ray.at(r.t_min).z - 0.5).abs() < 1e-5);
        assert!((r.t_max - r.t_min - 107.422_82).abs() < 1e-2);
    }

    #[test]
    fn rejects_bad_fov() {
        let base = CameraBase::new(Transform::IDENTITY, 64, 32, 0.01, 1e4).unwrap();
        assert!(
            PerspectiveCamera::new(base, 0.0, FovAxis::X)
                .unwrap_err()
                .contains("fov")
        );
        assert!(PerspectiveCamera::new(base, 180.0, FovAxis::X).is_err());
        assert!(PerspectiveCamera::new(base, f32::NAN, FovAxis::Y).is_err());
        assert!(PerspectiveCamera::with_focal_length(base, -1.0).is_err());
        assert!("diagonal".parse::<FovAxis>() == Ok(FovAxis::Diagonal));
        assert!("z".parse::<FovAxis>().unwrap_err().contains("fov_axis"));
    }
}
