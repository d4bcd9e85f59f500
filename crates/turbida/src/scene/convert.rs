//! Conversions of description values (transforms, spectra, IORs) into runtime types.

use crate::math::{Transform, Vec3, mat4_from_row_major};
use crate::spectrum::{RgbKind, Spectrum};

use super::desc::{
    PluginDesc, ScaleValue, SpectrumList, SpectrumValue, TransformDesc, TransformOp,
};

/// A transform description → `Transform`; steps apply in list order (first listed first).
pub fn transform(t: Option<&TransformDesc>) -> Result<Transform, String> {
    let Some(t) = t else {
        return Ok(Transform::IDENTITY);
    };
    match t {
        TransformDesc::Matrix(m) => matrix(m),
        TransformDesc::Ops(ops) => {
            let mut acc = Transform::IDENTITY;
            for (i, op) in ops.iter().enumerate() {
                let step =
                    transform_op(op).map_err(|e| format!("step {i} of the transform: {e}"))?;
                acc = step.compose(&acc);
            }
            Ok(acc)
        }
    }
}

fn finite3(v: &[f32; 3], what: &str) -> Result<Vec3, String> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(Vec3::from_array(*v))
    } else {
        Err(format!("{what} must be finite numbers, got {v:?}"))
    }
}

fn matrix(m: &[f32; 16]) -> Result<Transform, String> {
    if !m.iter().all(|x| x.is_finite()) {
        return Err("a matrix must hold 16 finite numbers".into());
    }
    Transform::from_matrix(mat4_from_row_major(m))
        .ok_or_else(|| "the matrix is singular (not invertible)".into())
}

fn transform_op(op: &TransformOp) -> Result<Transform, String> {
    match op {
        TransformOp::Translate(v) => Ok(Transform::translate(finite3(v, "translate")?)),
        TransformOp::Scale(s) => {
            let v = match s {
                ScaleValue::Uniform(s) => Vec3::splat(*s),
                ScaleValue::PerAxis(v) => finite3(v, "scale")?,
            };
            if !v.is_finite() || v.x == 0.0 || v.y == 0.0 || v.z == 0.0 {
                return Err(format!(
                    "scale factors must be finite and non-zero, got {v}"
                ));
            }
            Ok(Transform::scale(v))
        }
        TransformOp::Rotate { axis, angle } => {
            let a = finite3(axis, "rotate axis")?;
            if a.length() == 0.0 || !angle.is_finite() {
                return Err("rotate needs a non-zero axis and a finite angle in degrees".into());
            }
            Ok(Transform::rotate(a, *angle))
        }
        TransformOp::Lookat { origin, target, up } => Transform::look_at(
            finite3(origin, "lookat origin")?,
            finite3(target, "lookat target")?,
            finite3(up, "lookat up")?,
        )
        .ok_or_else(|| {
            "lookat needs origin ≠ target and an up vector not parallel to the view direction"
                .into()
        }),
        TransformOp::Matrix(m) => matrix(m),
    }
}

/// A spectral value → `Spectrum`, with `kind` saying how RGB is interpreted. Textures and
/// references are not accepted here (see the texture conversion in `build`).
pub fn spectrum(v: &SpectrumValue, kind: RgbKind) -> Result<Spectrum, String> {
    let check = |x: f32| {
        if !(x.is_finite() && x >= 0.0) {
            Err(format!("expected a finite non-negative number, got {x}"))
        } else if kind == RgbKind::Albedo && x > 1.0 {
            Err(format!("a reflectance/albedo must lie in [0, 1], got {x}"))
        } else {
            Ok(x)
        }
    };
    match v {
        SpectrumValue::Value(x) => Ok(Spectrum::Constant(check(*x)?)),
        SpectrumValue::Rgb(rgb) => rgb_spectrum(*rgb, kind),
        SpectrumValue::Plugin(p) => match p.as_ref() {
            PluginDesc::Rgb(r) => rgb_spectrum(r.value, kind),
            PluginDesc::Spectrum(s) => match &s.value {
                SpectrumList::Uniform(x) => Ok(Spectrum::Constant(check(*x)?)),
                SpectrumList::Pairs(pairs) => {
                    if pairs.is_empty() {
                        return Err("a spectrum needs at least one [wavelength, value] pair".into());
                    }
                    let mut lambda = Vec::with_capacity(pairs.len());
                    let mut value = Vec::with_capacity(pairs.len());
                    for [l, x] in pairs {
                        if !(l.is_finite() && *l > 0.0) {
                            return Err(format!("wavelengths must be positive (nm), got {l}"));
                        }
                        if lambda.last().is_some_and(|&p: &f32| *l <= p) {
                            return Err("spectrum wavelengths must increase".into());
                        }
                        lambda.push(*l);
                        value.push(check(*x)?);
                    }
                    Ok(Spectrum::PiecewiseLinear { lambda, value })
                }
            },
            PluginDesc::Blackbody(b) => {
                if !(b.temperature.is_finite() && b.temperature > 0.0) {
                    return Err(format!(
                        "blackbody temperature must be positive (K), got {}",
                        b.temperature
                    ));
                }
                Ok(Spectrum::Blackbody {
                    temperature: b.temperature,
                    scale: check(b.scale)?,
                })
            }
            other => Err(format!(
                "expected a number, an RGB triple, or an rgb/spectrum/blackbody value, got a \"{}\"",
                other.type_name()
            )),
        },
    }
}

fn rgb_spectrum(rgb: [f32; 3], kind: RgbKind) -> Result<Spectrum, String> {
    if !rgb.iter().all(|x| x.is_finite() && *x >= 0.0) {
        return Err(format!(
            "RGB values must be finite and non-negative, got {rgb:?}"
        ));
    }
    if kind == RgbKind::Albedo && rgb.iter().any(|&x| x > 1.0) {
        return Err(format!(
            "a reflectance/albedo must lie in [0, 1], got {rgb:?}"
        ));
    }
    Ok(Spectrum::from_rgb(rgb, kind))
}
