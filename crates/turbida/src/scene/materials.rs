//! BSDF and texture descriptions → [`Material`] / [`Texture`].

use super::build::BuildContext;
use super::convert::{spectrum, transform};
use super::desc::{IorValue, PluginDesc, SpectrumValue};
use crate::bsdf::{MicrofacetType, ior::lookup_ior, lookup_conductor};
use crate::material::{ConductorParams, DielectricParams, Material, PlasticParams, Roughness};
use crate::spectrum::{RgbKind, Spectrum};
use crate::texture::{Bitmap, Checkerboard, Texture, WrapMode};

type R<T> = crate::Result<T>;

/// A material from a BSDF plugin (or a `ref` to one).
pub(super) fn material(cx: &dyn BuildContext, el: &str, p: &PluginDesc) -> R<Material> {
    use PluginDesc as P;
    let e = |m: String| cx.error(el, m);
    let tex =
        |v: &SpectrumValue, key: &str| texture(cx, &format!("{el}.{key}"), v, RgbKind::Albedo);
    let ior = |v: &IorValue, key: &str| match v {
        IorValue::Value(x) => Ok(*x),
        IorValue::Name(n) => lookup_ior(n).map_err(|m| cx.error(&format!("{el}.{key}"), m)),
    };
    let rough =
        |dist: &str, alpha: f32, au: Option<f32>, av: Option<f32>, sv: bool| -> R<Roughness> {
            let distribution = MicrofacetType::from_name(dist)
                .map_err(|m| cx.error(&format!("{el}.distribution"), m))?;
            Ok(Roughness {
                distribution,
                alpha_u: au.unwrap_or(alpha),
                alpha_v: av.unwrap_or(au.unwrap_or(alpha)),
                sample_visible: sv,
            })
        };
    Ok(match p {
        P::Ref(r) => {
            let target = cx.bsdf_def(el, &r.id)?;
            return material(cx, &format!("bsdf \"{}\"", r.id), target);
        }
        P::Diffuse(d) => Material::diffuse(tex(&d.reflectance, "reflectance")?).map_err(e)?,
        P::Dielectric(d) | P::Thindielectric(d) => {
            let params = DielectricParams {
                int_ior: ior(&d.int_ior, "int_ior")?,
                ext_ior: ior(&d.ext_ior, "ext_ior")?,
                specular_reflectance: tex(&d.specular_reflectance, "specular_reflectance")?,
                specular_transmittance: tex(&d.specular_transmittance, "specular_transmittance")?,
            };
            if matches!(p, P::Dielectric(_)) {
                Material::dielectric(params)
            } else {
                Material::thin_dielectric(params)
            }
            .map_err(e)?
        }
        P::Roughdielectric(d) => Material::rough_dielectric(
            DielectricParams {
                int_ior: ior(&d.int_ior, "int_ior")?,
                ext_ior: ior(&d.ext_ior, "ext_ior")?,
                specular_reflectance: tex(&d.specular_reflectance, "specular_reflectance")?,
                specular_transmittance: tex(&d.specular_transmittance, "specular_transmittance")?,
            },
            rough(
                &d.distribution,
                d.alpha,
                d.alpha_u,
                d.alpha_v,
                d.sample_visible,
            )?,
        )
        .map_err(e)?,
        P::Conductor(d) => Material::conductor(conductor_params(
            cx,
            el,
            &d.material,
            d.eta.as_ref(),
            d.k.as_ref(),
            tex(&d.specular_reflectance, "specular_reflectance")?,
        )?)
        .map_err(e)?,
        P::Roughconductor(d) => Material::rough_conductor(
            conductor_params(
                cx,
                el,
                &d.material,
                d.eta.as_ref(),
                d.k.as_ref(),
                tex(&d.specular_reflectance, "specular_reflectance")?,
            )?,
            rough(
                &d.distribution,
                d.alpha,
                d.alpha_u,
                d.alpha_v,
                d.sample_visible,
            )?,
        )
        .map_err(e)?,
        P::Plastic(d) => Material::plastic(PlasticParams {
            diffuse_reflectance: tex(&d.diffuse_reflectance, "diffuse_reflectance")?,
            specular_reflectance: tex(&d.specular_reflectance, "specular_reflectance")?,
            int_ior: ior(&d.int_ior, "int_ior")?,
            ext_ior: ior(&d.ext_ior, "ext_ior")?,
            nonlinear: d.nonlinear,
        })
        .map_err(e)?,
        P::Roughplastic(d) => Material::rough_plastic(
            PlasticParams {
                diffuse_reflectance: tex(&d.diffuse_reflectance, "diffuse_reflectance")?,
                specular_reflectance: tex(&d.specular_reflectance, "specular_reflectance")?,
                int_ior: ior(&d.int_ior, "int_ior")?,
                ext_ior: ior(&d.ext_ior, "ext_ior")?,
                nonlinear: d.nonlinear,
            },
            rough(&d.distribution, d.alpha, None, None, d.sample_visible)?,
        )
        .map_err(e)?,
        P::Null(_) => Material::Null,
        P::Twosided(d) => {
            let inner = material(cx, &format!("{el} > bsdf"), &d.bsdf)?;
            if matches!(inner, Material::TwoSided(_) | Material::Null) {
                return Err(cx.error(el, "twosided cannot wrap a twosided or null BSDF".into()));
            }
            Material::TwoSided(Box::new(inner))
        }
        other => {
            return Err(cx.error(
                el,
                format!(
                    "expected a BSDF (diffuse, dielectric, thindielectric, roughdielectric, conductor, roughconductor, \
                     plastic, roughplastic, null, twosided), got \"{}\"",
                    other.type_name()
                ),
            ));
        }
    })
}

fn conductor_params(
    cx: &dyn BuildContext,
    el: &str,
    name: &str,
    eta: Option<&SpectrumValue>,
    k: Option<&SpectrumValue>,
    specular_reflectance: Texture,
) -> R<ConductorParams> {
    let (eta, k) = match (eta, k) {
        (Some(eta), Some(k)) => (
            spectrum(eta, RgbKind::Unbounded).map_err(|m| cx.error(&format!("{el}.eta"), m))?,
            spectrum(k, RgbKind::Unbounded).map_err(|m| cx.error(&format!("{el}.k"), m))?,
        ),
        (None, None) => {
            lookup_conductor(name).map_err(|m| cx.error(&format!("{el}.material"), m))?
        }
        _ => {
            return Err(cx.error(
                el,
                "give both eta and k, or neither (then `material` names the metal)".into(),
            ));
        }
    };
    Ok(ConductorParams {
        eta,
        k,
        specular_reflectance,
    })
}

/// A texture from a spectral value (constant) or a texture plugin / reference.
pub(super) fn texture(
    cx: &dyn BuildContext,
    el: &str,
    v: &SpectrumValue,
    kind: RgbKind,
) -> R<Texture> {
    let SpectrumValue::Plugin(p) = v else {
        return Ok(Texture::Constant(
            spectrum(v, kind).map_err(|m| cx.error(el, m))?,
        ));
    };
    match p.as_ref() {
        PluginDesc::Ref(r) => {
            let target = cx.texture_def(el, &r.id)?;
            texture(
                cx,
                &format!("texture \"{}\"", r.id),
                &SpectrumValue::Plugin(Box::new(target.clone())),
                kind,
            )
        }
        PluginDesc::Checkerboard(c) => {
            let color = |v: &SpectrumValue, key: &str| -> R<Spectrum> {
                spectrum(v, kind).map_err(|m| cx.error(&format!("{el}.{key}"), m))
            };
            Ok(Texture::Checkerboard(Checkerboard {
                color0: color(&c.color0, "color0")?,
                color1: color(&c.color1, "color1")?,
                to_uv: transform(c.to_uv.as_ref())
                    .map_err(|m| cx.error(&format!("{el}.to_uv"), m))?,
            }))
        }
        PluginDesc::Bitmap(b) => {
            let path = cx.resolve_file(&format!("{el}.filename"), &b.filename)?;
            let ldr = path
                .extension()
                .and_then(|x| x.to_str())
                .is_some_and(|x| matches!(x.to_ascii_lowercase().as_str(), "png" | "jpg" | "jpeg"));
            // 8-bit images are sRGB-encoded unless `raw`; float images are linear.
            let img = if ldr {
                crate::io::image::Image::read_ldr(&path, !b.raw)
            } else {
                crate::io::image::Image::read(&path)
            }
            .map_err(|m| cx.error(el, m))?;
            let bilinear = match b.filter_type.as_str() {
                "bilinear" => true,
                "nearest" => false,
                other => {
                    return Err(cx.error(
                        &format!("{el}.filter_type"),
                        format!("expected \"bilinear\" or \"nearest\", got \"{other}\""),
                    ));
                }
            };
            let wrap = WrapMode::from_name(&b.wrap_mode)
                .map_err(|m| cx.error(&format!("{el}.wrap_mode"), m))?;
            let to_uv =
                transform(b.to_uv.as_ref()).map_err(|m| cx.error(&format!("{el}.to_uv"), m))?;
            let kind = if b.raw { RgbKind::Unbounded } else { kind };
            Ok(Texture::Bitmap(
                Bitmap::new(img.width, img.height, img.data, kind, bilinear, wrap, to_uv)
                    .map_err(|m| cx.error(el, m))?,
            ))
        }
        _ => Ok(Texture::Constant(
            spectrum(v, kind).map_err(|m| cx.error(el, m))?,
        )),
    }
}
