//! Isotropic scattering: p = 1/(4π) in every direction.

use crate::math::INV_4PI;

/// The value 1/(4π).
pub(super) fn p() -> f32 {
    INV_4PI
}

/// cos Θ uniform on [−1, 1] gives a uniform direction (Archimedes' hat-box theorem).
pub(super) fn sample_cos_theta(u: f32) -> f64 {
    1.0 - 2.0 * f64::from(u)
}

#[cfg(test)]
mod tests {
    use super::super::{PhaseFunction, test_util::*};

    #[test]
    fn isotropic_phase() {
        let f = PhaseFunction::Isotropic;
        check_quadrature(&f, Some(0.0), "isotropic");
        check_chi2(&f, RES_SMOOTH, "isotropic");
        check_value_equals_pdf(&f, "isotropic");
        check_reciprocity(&f, "isotropic");
        assert_eq!(f.mean_cosine(), 0.0);
    }
}
