//! Medium, volume and phase-function descriptions → [`MediumInstance`].

use super::build::BuildContext;
use super::convert::{spectrum, transform};
use super::desc::{
    EmissionModelDesc, GridDataDesc, GridVolumeDesc, PluginDesc, SpectrumValue, TransformDesc,
    UpsamplingDesc,
};
use super::runtime::MediumInstance;
use crate::math::Bounds3;
use crate::math::Vec3;
use crate::medium::{
    Emission, EmissionModel, Filter, GridAlbedo, GridMedium, GridMediumDesc, GridSigmaT,
    HomogeneousMedium, Medium, RgbGrid, VolData, VoxelGrid, parse_vol, read_raw_f32,
};
use crate::phase::{HenyeyGreenstein, PhaseFunction};
use crate::spectrum::{RgbKind, Spectrum};

type R<T> = crate::Result<T>;

/// A volume-valued parameter: constant or a grid file.
enum Volume<'a> {
    /// A plain value: no placement (unbounded).
    Constant(Spectrum),
    /// A `constvolume`: the value inside `to_world`(unit cube), as Mitsuba places volumes.
    Placed(Spectrum, Option<&'a TransformDesc>),
    Grid(&'a GridVolumeDesc),
}

impl Volume<'_> {
    fn constant(&self) -> Option<&Spectrum> {
        match self {
            Self::Constant(s) | Self::Placed(s, _) => Some(s),
            Self::Grid(_) => None,
        }
    }
}

fn volume<'a>(
    cx: &dyn BuildContext,
    el: &str,
    v: &'a SpectrumValue,
    kind: RgbKind,
) -> R<Volume<'a>> {
    if let SpectrumValue::Plugin(p) = v {
        match p.as_ref() {
            PluginDesc::Gridvolume(g) => return Ok(Volume::Grid(g)),
            PluginDesc::Constvolume(c) => {
                return Ok(Volume::Placed(
                    spectrum(&c.value, kind).map_err(|m| cx.error(el, m))?,
                    c.to_world.as_ref(),
                ));
            }
            _ => {}
        }
    }
    Ok(Volume::Constant(
        spectrum(v, kind).map_err(|m| cx.error(el, m))?,
    ))
}

fn phase(cx: &dyn BuildContext, el: &str, p: Option<&PluginDesc>) -> R<PhaseFunction> {
    Ok(match p {
        None | Some(PluginDesc::Isotropic(_)) => PhaseFunction::Isotropic,
        Some(PluginDesc::Hg(h)) => PhaseFunction::HenyeyGreenstein(
            HenyeyGreenstein::new(h.g).map_err(|m| cx.error(&format!("{el} > phase"), m))?,
        ),
        Some(PluginDesc::Rayleigh(_)) => PhaseFunction::Rayleigh,
        Some(other) => {
            return Err(cx.error(
                &format!("{el} > phase"),
                format!(
                    "expected a phase function (isotropic, hg, rayleigh), got \"{}\"",
                    other.type_name()
                ),
            ));
        }
    })
}

fn check_scale(cx: &dyn BuildContext, el: &str, scale: f32) -> R<()> {
    if scale.is_finite() && scale >= 0.0 {
        Ok(())
    } else {
        Err(cx.error(
            &format!("{el}.scale"),
            format!("expected a finite number ≥ 0, got {scale}"),
        ))
    }
}

fn emission_model(d: Option<EmissionModelDesc>) -> EmissionModel {
    match d {
        None | Some(EmissionModelDesc::Absorption) => EmissionModel::Absorption,
        Some(EmissionModelDesc::Source) => EmissionModel::Source,
    }
}

/// `sigma_n`: a number or a `constvolume` (its value, taken as constant over the medium).
fn null_density(cx: &dyn BuildContext, el: &str, v: Option<&SpectrumValue>) -> R<f32> {
    let Some(v) = v else { return Ok(0.0) };
    let key = format!("{el}.sigma_n");
    let s = match volume(cx, &key, v, RgbKind::Unbounded)? {
        Volume::Constant(s) | Volume::Placed(s, _) => s,
        Volume::Grid(_) => {
            return Err(cx.error(
                &key,
                "expected a number or a constvolume; a sigma_n grid is not supported".into(),
            ));
        }
    };
    match s {
        Spectrum::Constant(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(cx.error(
            &key,
            "expected one finite number >= 0 (1/scene unit)".into(),
        )),
    }
}

/// Build a medium from its description.
pub(super) fn medium(cx: &dyn BuildContext, el: &str, p: &PluginDesc) -> R<MediumInstance> {
    match p {
        PluginDesc::Homogeneous(d) => {
            check_scale(cx, el, d.scale)?;
            let sigma_t = spectrum(&d.sigma_t, RgbKind::Extinction)
                .map_err(|m| cx.error(&format!("{el}.sigma_t"), m))?;
            let albedo = spectrum(&d.albedo, RgbKind::Albedo)
                .map_err(|m| cx.error(&format!("{el}.albedo"), m))?;
            let sigma_n = null_density(cx, el, d.sigma_n.as_ref())?;
            let mut m = HomogeneousMedium::from_sigma_t_albedo(sigma_t, albedo, d.scale)
                .and_then(|m| m.with_null_density(sigma_n))
                .map_err(|m| cx.error(el, m))?;
            if let Some(le) = &d.radiance {
                let le = spectrum(le, RgbKind::Illuminant)
                    .map_err(|m| cx.error(&format!("{el}.radiance"), m))?;
                m = m
                    .with_emission(le)
                    .map_err(|m| cx.error(&format!("{el}.radiance"), m))?;
            }
            Ok(MediumInstance {
                medium: Medium::Homogeneous(m),
                phase: phase(cx, el, d.phase.as_deref())?,
                emission_model: emission_model(d.emission_model),
            })
        }
        PluginDesc::Heterogeneous(d) => {
            check_scale(cx, el, d.scale)?;
            let ph = phase(cx, el, d.phase.as_deref())?;
            let sigma_t = volume(
                cx,
                &format!("{el}.sigma_t"),
                &d.sigma_t,
                RgbKind::Extinction,
            )?;
            let albedo = volume(cx, &format!("{el}.albedo"), &d.albedo, RgbKind::Albedo)?;
            let radiance = match &d.radiance {
                None => None,
                Some(v) => Some(volume(
                    cx,
                    &format!("{el}.radiance"),
                    v,
                    RgbKind::Illuminant,
                )?),
            };
            // A plain-valued σt: a homogeneous medium bounded only by its shapes.
            if let Volume::Constant(st) = &sigma_t {
                let Some(al) = albedo.constant() else {
                    return Err(cx.error(
                        &format!("{el}.albedo"),
                        "an albedo grid needs a placed sigma_t (a gridvolume or a constvolume with to_world)".into(),
                    ));
                };
                if matches!(radiance, Some(Volume::Grid(_))) {
                    return Err(cx.error(
                        &format!("{el}.radiance"),
                        "a radiance grid needs a placed sigma_t (a gridvolume or a constvolume with to_world)".into(),
                    ));
                }
                let sigma_n = null_density(cx, el, d.sigma_n.as_ref())?;
                let mut m = HomogeneousMedium::from_sigma_t_albedo(st.clone(), al.clone(), d.scale)
                    .and_then(|m| m.with_null_density(sigma_n))
                    .map_err(|m| cx.error(el, m))?;
                if let Some(le) = radiance.as_ref().and_then(Volume::constant) {
                    m = m
                        .with_emission(le.clone())
                        .map_err(|m| cx.error(&format!("{el}.radiance"), m))?;
                }
                return Ok(MediumInstance {
                    medium: Medium::Homogeneous(m),
                    phase: ph,
                    emission_model: emission_model(d.emission_model),
                });
            }
            let place =
                |g: &GridVolumeDesc, key: &str| -> R<(crate::math::Transform, Filter, bool)> {
                    let t = transform(g.to_world.as_ref())
                        .map_err(|m| cx.error(&format!("{el}.{key}.to_world"), m))?;
                    let f = match g.filter_type.as_str() {
                        "trilinear" => Filter::Trilinear,
                        "nearest" => Filter::Nearest,
                        other => {
                            return Err(cx.error(
                                &format!("{el}.{key}.filter_type"),
                                format!("expected \"trilinear\" or \"nearest\", got \"{other}\""),
                            ));
                        }
                    };
                    if g.wrap_mode != "clamp" {
                        return Err(cx.error(
                            &format!("{el}.{key}.wrap_mode"),
                            format!(
                                "only \"clamp\" is supported for grid volumes, got \"{}\"",
                                g.wrap_mode
                            ),
                        ));
                    }
                    Ok((t, f, g.use_grid_bbox))
                };
            // The medium lives in the σt volume's box (Mitsuba `intersect_aabb`); other grids
            // must share its placement.
            let (render_from_medium, filter, use_bbox) = match &sigma_t {
                Volume::Grid(g) => place(g, "sigma_t")?,
                Volume::Placed(_, t) => (
                    transform(*t).map_err(|m| cx.error(&format!("{el}.sigma_t.to_world"), m))?,
                    Filter::Trilinear,
                    false,
                ),
                Volume::Constant(_) => unreachable!("handled above"),
            };
            for (k, v) in [("albedo", Some(&albedo)), ("radiance", radiance.as_ref())] {
                if let Some(Volume::Grid(g)) = v {
                    let (t, f, b) = place(g, k)?;
                    if t != render_from_medium
                        || (matches!(sigma_t, Volume::Grid(_)) && (f != filter || b != use_bbox))
                    {
                        return Err(cx.error(
                            &format!("{el}.{k}"),
                            "grid volumes of one medium must share to_world, filter_type and use_grid_bbox with sigma_t"
                                .into(),
                        ));
                    }
                }
            }
            let no_upsampling = |g: &GridVolumeDesc, key: &str| -> R<()> {
                if g.upsampling.is_some() {
                    return Err(cx.error(
                        &format!("{el}.{key}.upsampling"),
                        "only a radiance grid takes \"upsampling\"".into(),
                    ));
                }
                Ok(())
            };
            let load = |g: &GridVolumeDesc, key: &str| load_grid(cx, &format!("{el}.{key}"), g);
            let mut bounds = Bounds3::new(Vec3::ZERO, Vec3::ONE);
            let sigma_t = match sigma_t {
                Volume::Grid(g) => {
                    no_upsampling(g, "sigma_t")?;
                    let (vol, name) = load(g, "sigma_t")?;
                    if use_bbox {
                        bounds = vol.bbox;
                    }
                    GridSigmaT::from_vol(&vol, Spectrum::Constant(1.0), &name)
                        .map_err(|m| cx.error(&format!("{el}.sigma_t"), m))?
                }
                Volume::Placed(s, _) | Volume::Constant(s) => GridSigmaT::Density {
                    density: VoxelGrid::new("sigma_t", [1, 1, 1], vec![1.0])
                        .map_err(|m| cx.error(el, m))?,
                    sigma_t: s,
                },
            };
            let albedo = match albedo {
                Volume::Grid(g) => {
                    no_upsampling(g, "albedo")?;
                    let (vol, name) = load(g, "albedo")?;
                    GridAlbedo::from_vol(&vol, &name)
                        .map_err(|m| cx.error(&format!("{el}.albedo"), m))?
                }
                Volume::Constant(s) | Volume::Placed(s, _) => GridAlbedo::Constant(s),
            };
            let emission = match radiance {
                None => Emission::None,
                Some(Volume::Constant(s) | Volume::Placed(s, _)) => {
                    Emission::constant(s).map_err(|m| cx.error(&format!("{el}.radiance"), m))?
                }
                Some(Volume::Grid(g)) => {
                    let (vol, name) = load(g, "radiance")?;
                    if vol.channels != 3 {
                        return Err(cx.error(
                            &format!("{el}.radiance"),
                            format!("a radiance grid needs 3 channels, got {}", vol.channels),
                        ));
                    }
                    let kind = match g.upsampling {
                        None | Some(UpsamplingDesc::Illuminant) => RgbKind::Illuminant,
                        Some(UpsamplingDesc::Unbounded) => RgbKind::Unbounded,
                    };
                    let grid = RgbGrid::from_rgb(&name, vol.res, &vol.data, kind)
                        .map_err(|m| cx.error(&format!("{el}.radiance"), m))?;
                    Emission::rgb_grid(grid, 1.0)
                        .map_err(|m| cx.error(&format!("{el}.radiance"), m))?
                }
            };
            let mut gd = GridMediumDesc::new(sigma_t, albedo);
            gd.scale = d.scale;
            gd.emission = emission;
            gd.filter = filter;
            gd.render_from_medium = render_from_medium;
            gd.bounds = bounds;
            gd.sigma_n = null_density(cx, el, d.sigma_n.as_ref())?;
            let m = GridMedium::new(gd).map_err(|m| cx.error(el, m))?;
            Ok(MediumInstance {
                medium: Medium::Grid(m),
                phase: ph,
                emission_model: emission_model(d.emission_model),
            })
        }
        PluginDesc::Procedural(d) => procedural(cx, el, d),
        other => Err(cx.error(
            el,
            format!(
                "expected a medium (homogeneous, heterogeneous, procedural), got \"{}\"",
                other.type_name()
            ),
        )),
    }
}

/// The most voxels of a grid whose size the scene states (a headerless file's `resolution`,
/// an array, inline lists): 2³⁰, 4 GiB of float32 per channel. A larger resolution is a typo
/// more often than a wish. (A `.vol` file states its own size and is not limited.)
pub const MAX_GRID_VOXELS: usize = 1 << 30;

/// A grid handed to the builder in memory (a numpy array from `turbida.load_dict`), in numpy's
/// axis order: `shape` is `[nz, ny, nx]` or `[nz, ny, nx, c]` and `data` is row-major (C
/// order). So `array[z, y, x, ch]` is `data[((z·ny + y)·nx + x)·c + ch]`: the layout of a
/// `.vol` file, x fastest, and voxel (x, y, z) covers
/// [x/nx, (x+1)/nx] × [y/ny, (y+1)/ny] × [z/nz, (z+1)/nz] of the unit cube.
#[derive(Clone, Debug, PartialEq)]
pub struct GridArray {
    /// numpy's shape: `[nz, ny, nx]` (one channel) or `[nz, ny, nx, c]`.
    pub shape: Vec<usize>,
    /// The values, row-major.
    pub data: Vec<f32>,
}

fn shape_str(shape: &[usize]) -> String {
    let s: Vec<String> = shape.iter().map(ToString::to_string).collect();
    format!(
        "({}{})",
        s.join(", "),
        if shape.len() == 1 { "," } else { "" }
    )
}

/// A grid in numpy order (`shape` as in [`GridArray`]) over the unit cube.
fn grid_from_shape(shape: &[usize], data: Vec<f32>) -> Result<VolData, String> {
    let channels = match shape.len() {
        3 => 1,
        4 if [1, 3].contains(&shape[3]) => shape[3],
        4 => {
            return Err(format!(
                "an array of shape {} has {} values per voxel on its last axis; expected 1 or 3 \
                 (shape (z, y, x) or (z, y, x, 3))",
                shape_str(shape),
                shape[3]
            ));
        }
        n => {
            return Err(format!(
                "expected an array of shape (z, y, x) or (z, y, x, 3), got shape {} ({n}-D)",
                shape_str(shape)
            ));
        }
    };
    if shape.contains(&0) {
        return Err(format!(
            "every axis must be at least 1 long, got shape {}",
            shape_str(shape)
        ));
    }
    let res = [shape[2], shape[1], shape[0]];
    check_voxel_count(res)?;
    if data.len() != res.iter().product::<usize>() * channels {
        return Err(format!(
            "an array of shape {} needs {} values, got {}",
            shape_str(shape),
            res.iter().product::<usize>() * channels,
            data.len()
        ));
    }
    Ok(VolData {
        res,
        channels,
        bbox: Bounds3::new(Vec3::ZERO, Vec3::ONE),
        data,
    })
}

/// Refuses grids of more than [`MAX_GRID_VOXELS`] voxels.
fn check_voxel_count(res: [usize; 3]) -> Result<(), String> {
    match res.iter().try_fold(1usize, |a, &d| a.checked_mul(d)) {
        Some(n) if n <= MAX_GRID_VOXELS => Ok(()),
        _ => Err(format!(
            "{}x{}x{} voxels is more than the limit of {MAX_GRID_VOXELS} (2^30)",
            res[0], res[1], res[2]
        )),
    }
}

/// Nested lists `[z][y][x]` or `[z][y][x][c]` of numbers → a grid. The shape is read along the
/// first entries; every other list must match it.
fn grid_from_nested(v: &serde_json::Value) -> Result<VolData, String> {
    use serde_json::Value;
    fn at(path: &[usize]) -> String {
        use std::fmt::Write;
        path.iter().fold(String::new(), |mut s, i| {
            let _ = write!(s, "[{i}]");
            s
        })
    }
    fn flatten(
        v: &Value,
        shape: &[usize],
        path: &mut Vec<usize>,
        out: &mut Vec<f32>,
    ) -> Result<(), String> {
        let depth = path.len();
        if depth == shape.len() {
            return match v.as_f64() {
                Some(x) => {
                    out.push(x as f32);
                    Ok(())
                }
                None => Err(format!("data{} is {v}; expected a number", at(path))),
            };
        }
        let Value::Array(a) = v else {
            return Err(format!(
                "data{} is {}; expected a list of {} (data{} has the shape {})",
                at(path),
                if v.is_number() {
                    "a number"
                } else {
                    "not a list"
                },
                shape[depth],
                "[0]".repeat(depth),
                shape_str(shape)
            ));
        };
        if a.len() != shape[depth] {
            return Err(format!(
                "data{} has {} entries; expected {}, as data{} (nested lists must form a box of \
                 shape {})",
                at(path),
                a.len(),
                shape[depth],
                "[0]".repeat(depth + 1),
                shape_str(shape)
            ));
        }
        for (i, x) in a.iter().enumerate() {
            path.push(i);
            flatten(x, shape, path, out)?;
            path.pop();
        }
        Ok(())
    }
    let mut shape = Vec::new();
    let mut cur = v;
    while let Value::Array(a) = cur {
        shape.push(a.len());
        match a.first() {
            Some(x) if shape.len() <= 4 => cur = x,
            _ => break,
        }
    }
    if shape.is_empty() {
        return Err(
            "\"data\" must be nested lists [z][y][x] or [z][y][x][c] of numbers, or \
             {\"array\": k} (an in-memory array)"
                .into(),
        );
    }
    if !(3..=4).contains(&shape.len()) || shape.contains(&0) {
        // Let the shape check word the message.
        return grid_from_shape(&shape, Vec::new());
    }
    check_voxel_count([shape[2], shape[1], shape[0]])?;
    let mut data = Vec::with_capacity(shape.iter().product());
    flatten(v, &shape, &mut Vec::new(), &mut data)?;
    grid_from_shape(&shape, data)
}

/// Reads a `.vol` file, saying how to load a headerless one when the header is missing.
fn read_vol_file(path: &std::path::Path) -> Result<VolData, String> {
    let bytes = std::fs::read(path)
        .map_err(|e| format!("{}: cannot read grid file: {e}", path.display()))?;
    if !bytes.starts_with(b"VOL") {
        return Err(format!(
            "{}: not a .vol file (it does not start with \"VOL\"); a headerless float32 file \
             needs \"resolution\": [x, y, z] (and \"channels\" unless 1)",
            path.display()
        ));
    }
    parse_vol(&bytes, &path.display().to_string())
}

/// The first value that is NaN, infinite or negative (no grid takes one), located by voxel and,
/// for data in numpy order, by array index.
fn check_grid_values(vol: &VolData, numpy: bool) -> Result<(), String> {
    let Some((i, v)) = vol
        .data
        .iter()
        .enumerate()
        .find(|(_, v)| !(v.is_finite() && **v >= 0.0))
    else {
        return Ok(());
    };
    let (c, [rx, ry, _]) = (vol.channels, vol.res);
    let (voxel, ch) = (i / c, i % c);
    let (x, y, z) = (voxel % rx, (voxel / rx) % ry, voxel / (rx * ry));
    let channel = if c > 1 {
        format!(" channel {ch}")
    } else {
        String::new()
    };
    let index = match (numpy, c > 1) {
        (false, _) => String::new(),
        (true, false) => format!(" (array index [{z}, {y}, {x}])"),
        (true, true) => format!(" (array index [{z}, {y}, {x}, {ch}])"),
    };
    Err(format!(
        "voxel (x {x}, y {y}, z {z}){channel}{index} is {v}; grid values must be finite and >= 0"
    ))
}

/// Loads one `gridvolume` at element `at`: from a `.vol` file, a headerless float32 file (with
/// `resolution`), an in-memory array or nested lists. Returns the grid and a name for messages.
fn load_grid(cx: &dyn BuildContext, at: &str, g: &GridVolumeDesc) -> R<(VolData, String)> {
    let headerless = g.resolution.is_some() || g.data.is_some();
    if g.use_grid_bbox && headerless {
        return Err(cx.error(
            &format!("{at}.use_grid_bbox"),
            format!(
                "only a .vol file stores a bounding box, not {}; place the grid with to_world",
                if g.data.is_some() {
                    "inline data"
                } else {
                    "a headerless float32 file"
                }
            ),
        ));
    }
    let (vol, name, numpy) = match (&g.filename, &g.data) {
        (Some(_), Some(_)) => {
            return Err(cx.error(
                at,
                "a gridvolume takes \"filename\" or \"data\", not both".into(),
            ));
        }
        (None, None) => {
            return Err(cx.error(
                at,
                "a gridvolume needs \"filename\" (a .vol file, or a headerless float32 file with \
                 \"resolution\") or \"data\" (an array)"
                    .into(),
            ));
        }
        (Some(f), None) => {
            let path = cx.resolve_file(&format!("{at}.filename"), f)?;
            let vol = match g.resolution {
                None => read_vol_file(&path).map_err(|m| cx.error(at, m))?,
                Some(r) => {
                    let res = r.map(|d| d as usize);
                    if res.contains(&0) {
                        return Err(cx.error(
                            &format!("{at}.resolution"),
                            format!("every voxel count must be >= 1, got {r:?}"),
                        ));
                    }
                    check_voxel_count(res).map_err(|m| cx.error(&format!("{at}.resolution"), m))?;
                    let c = g.channels.unwrap_or(1);
                    if ![1, 3, 6].contains(&c) {
                        return Err(cx.error(
                            &format!("{at}.channels"),
                            format!("expected 1, 3 or 6 values per voxel, got {c}"),
                        ));
                    }
                    read_raw_f32(&path, res, c as usize).map_err(|m| cx.error(at, m))?
                }
            };
            (vol, f.clone(), false)
        }
        (None, Some(d)) => {
            let (vol, name) = match d {
                GridDataDesc::Array { array } => {
                    let a = cx.grid_array(&format!("{at}.data"), *array)?;
                    (
                        grid_from_shape(&a.shape, a.data.clone()),
                        format!("array {array}"),
                    )
                }
                GridDataDesc::Nested(v) => (grid_from_nested(v), "data".to_string()),
            };
            let vol = vol.map_err(|m| cx.error(&format!("{at}.data"), m))?;
            if let Some(r) = g.resolution
                && r.map(|d| d as usize) != vol.res
            {
                return Err(cx.error(
                    &format!("{at}.resolution"),
                    format!(
                        "{r:?} does not match the data: shape (z, y, x) = ({}, {}, {}) is \
                         [x, y, z] = {:?} (numpy order: array[z, y, x])",
                        vol.res[2], vol.res[1], vol.res[0], vol.res
                    ),
                ));
            }
            (vol, name, true)
        }
    };
    if let Some(c) = g.channels
        && c as usize != vol.channels
    {
        return Err(cx.error(
            &format!("{at}.channels"),
            format!("{c} does not match {name}, which has {}", vol.channels),
        ));
    }
    check_grid_values(&vol, numpy).map_err(|m| cx.error(at, format!("{name}: {m}")))?;
    Ok((vol, name))
}

fn procedural(
    cx: &dyn BuildContext,
    el: &str,
    d: &super::desc::ProceduralDesc,
) -> R<MediumInstance> {
    use super::desc::DensityDesc as D;
    use crate::medium::{
        Cumulus, Density, FbmNoise, HeightFog, NoiseBasis, Plasma, ProceduralMedium,
    };
    check_scale(cx, el, d.scale)?;
    let de = |m: String| cx.error(&format!("{el}.density"), m);
    let density = match &d.density {
        D::Fbm {
            basis,
            frequency,
            octaves,
            lacunarity,
            gain,
            offset,
            seed,
        } => {
            let basis = match basis.as_str() {
                "perlin" => NoiseBasis::Perlin,
                "worley" => NoiseBasis::Worley,
                other => {
                    return Err(de(format!(
                        "basis: expected \"perlin\" or \"worley\", got \"{other}\""
                    )));
                }
            };
            Density::Noise(
                FbmNoise::new(
                    basis,
                    *frequency,
                    *octaves,
                    *lacunarity,
                    *gain,
                    *offset,
                    *seed,
                )
                .map_err(de)?,
            )
        }
        D::HeightFog { a, b, up } => {
            Density::HeightFog(HeightFog::new(*a, *b, Vec3::from_array(*up)).map_err(de)?)
        }
        D::Plasma {
            levels,
            roughness,
            seed,
        } => Density::Plasma(Plasma::new(*levels, *roughness, *seed).map_err(de)?),
        D::Cumulus {
            seed,
            puffs,
            amplitude,
            sharpness,
            frequency,
        } => Density::Cumulus(
            Cumulus::new(*seed, *puffs, *amplitude, *sharpness, *frequency).map_err(de)?,
        ),
    };
    // σs = albedo·σt and σa = (1 − albedo)·σt, formed in RGB and upsampled once (exact for
    // grey values; for colours a product of upsampled spectra would need a product type).
    let rgb_of = |v: &SpectrumValue, key: &str| -> R<[f32; 3]> {
        let rgb = match v {
            SpectrumValue::Value(x) => [*x; 3],
            SpectrumValue::Rgb(c) => *c,
            SpectrumValue::Plugin(p) => match p.as_ref() {
                PluginDesc::Rgb(r) => r.value,
                _ => {
                    return Err(cx.error(
                        &format!("{el}.{key}"),
                        "a procedural medium takes a number or an RGB triple here".into(),
                    ));
                }
            },
        };
        if rgb.iter().all(|x| x.is_finite() && *x >= 0.0) {
            Ok(rgb)
        } else {
            Err(cx.error(
                &format!("{el}.{key}"),
                format!("expected finite non-negative values, got {rgb:?}"),
            ))
        }
    };
    let st = rgb_of(&d.sigma_t, "sigma_t")?;
    let al = rgb_of(&d.albedo, "albedo")?;
    if al.iter().any(|&a| a > 1.0) {
        return Err(cx.error(
            &format!("{el}.albedo"),
            format!("an albedo must lie in [0, 1], got {al:?}"),
        ));
    }
    let to_spec = |c: [f32; 3]| {
        if c[0] == c[1] && c[1] == c[2] {
            Spectrum::Constant(c[0])
        } else {
            Spectrum::from_rgb(c, RgbKind::Unbounded)
        }
    };
    let sigma_s = to_spec(std::array::from_fn(|i| st[i] * al[i]));
    let sigma_a = to_spec(std::array::from_fn(|i| st[i] * (1.0 - al[i])));
    let bounds = Bounds3::new(Vec3::from_array(d.bounds[0]), Vec3::from_array(d.bounds[1]));
    let to_world =
        transform(d.to_world.as_ref()).map_err(|m| cx.error(&format!("{el}.to_world"), m))?;
    let res = d.majorant_res.map(|r| r as usize);
    if res.iter().any(|&r| r == 0 || r > 256) {
        return Err(cx.error(
            &format!("{el}.majorant_res"),
            format!("expected 1..=256 per axis, got {:?}", d.majorant_res),
        ));
    }
    if let Some(b) = d.bake_resolution {
        return bake(cx, el, d, &density, b, bounds, to_world, res);
    }
    let mut m = ProceduralMedium::new(density, sigma_a, sigma_s, d.scale, bounds, to_world, res)
        .map_err(|m| cx.error(el, m))?;
    if let Some(le) = &d.radiance {
        let le = spectrum(le, RgbKind::Illuminant)
            .map_err(|m| cx.error(&format!("{el}.radiance"), m))?;
        m = m
            .with_emission(le)
            .map_err(|m| cx.error(&format!("{el}.radiance"), m))?;
    }
    Ok(MediumInstance {
        medium: Medium::Procedural(m),
        phase: phase(cx, el, d.phase.as_deref())?,
        emission_model: emission_model(d.emission_model),
    })
}

/// Largest accepted voxel count of a baked procedural medium.
const MAX_BAKE_VOXELS: u64 = 1 << 27;

/// Sample a procedural density at voxel centres over `bounds` into a grid medium.
#[allow(clippy::too_many_arguments)]
fn bake(
    cx: &dyn BuildContext,
    el: &str,
    d: &super::desc::ProceduralDesc,
    density: &crate::medium::Density,
    bake_res: [u32; 3],
    bounds: Bounds3,
    to_world: crate::math::Transform,
    majorant_res: [usize; 3],
) -> R<MediumInstance> {
    use rayon::prelude::*;
    let voxels: u64 = bake_res.iter().map(|&r| u64::from(r)).product();
    if bake_res.iter().any(|&r| r == 0) || voxels > MAX_BAKE_VOXELS {
        return Err(cx.error(
            &format!("{el}.bake_resolution"),
            format!("expected 1.. voxels per axis and at most {MAX_BAKE_VOXELS} in all, got {bake_res:?}"),
        ));
    }
    let res = bake_res.map(|r| r as usize);
    let ext = bounds.diagonal();
    let data: Vec<f32> = (0..res[2])
        .into_par_iter()
        .flat_map_iter(|z| {
            (0..res[1]).flat_map(move |y| {
                (0..res[0]).map(move |x| {
                    let u = (Vec3::new(x as f32, y as f32, z as f32) + 0.5)
                        / Vec3::new(res[0] as f32, res[1] as f32, res[2] as f32);
                    density.eval(bounds.min + u * ext)
                })
            })
        })
        .collect();
    let grid = VoxelGrid::new("baked density", res, data).map_err(|m| cx.error(el, m))?;
    let sigma_t = spectrum(&d.sigma_t, RgbKind::Unbounded)
        .map_err(|m| cx.error(&format!("{el}.sigma_t"), m))?;
    let albedo =
        spectrum(&d.albedo, RgbKind::Albedo).map_err(|m| cx.error(&format!("{el}.albedo"), m))?;
    let mut gd = GridMediumDesc::new(
        GridSigmaT::Density {
            density: grid,
            sigma_t,
        },
        GridAlbedo::Constant(albedo),
    );
    gd.scale = d.scale;
    gd.render_from_medium = to_world;
    gd.bounds = bounds;
    gd.majorant_res = majorant_res;
    if let Some(le) = &d.radiance {
        let le = spectrum(le, RgbKind::Illuminant)
            .map_err(|m| cx.error(&format!("{el}.radiance"), m))?;
        gd.emission = Emission::constant(le).map_err(|m| cx.error(&format!("{el}.radiance"), m))?;
    }
    let m = GridMedium::new(gd).map_err(|m| cx.error(el, m))?;
    Ok(MediumInstance {
        medium: Medium::Grid(m),
        phase: phase(cx, el, d.phase.as_deref())?,
        emission_model: emission_model(d.emission_model),
    })
}
