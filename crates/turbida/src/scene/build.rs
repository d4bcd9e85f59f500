//! Building the runtime [`Scene`] from a [`SceneDesc`]: validation, file loading, and the
//! conversion of every plugin. Every error names the file, the element and what was expected.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::convert::{spectrum, transform};
use super::desc::{PluginDesc, SceneDesc, SpectrumValue};
use super::media::GridArray;
use super::runtime::{
    FilmSettings, MAX_EMITTER_BOUNDS, SamplerKind, SamplerSettings, Scene, ShapeInfo,
};
use crate::accel::Aggregate;
use crate::camera::{
    Camera, CameraBase, EquirectangularCamera, FisheyeCamera, FovAxis, OrthographicCamera,
    PerspectiveCamera, fov_from_focal_length,
};
use crate::error::{Error, closest};
use crate::film::Filter;
use crate::integrator::{IntegratorKind, IntegratorSettings};
use crate::light::{
    AreaLight, ConstantLight, DirectionalLight, EnvMap, Light, PointLight, SpotLight,
};
use crate::material::Material;
use crate::math::{Transform, Vec3};
use crate::shape::{Cube, Disk, Rectangle, Shape, Sphere, TriangleMesh};
use crate::spectrum::RgbKind;
use crate::texture::Texture;

/// Largest accepted image side, in pixels.
pub const MAX_RESOLUTION: u32 = 16_384;
/// Largest accepted pixel count.
pub const MAX_PIXELS: u64 = 1 << 27;

/// Build a scene. `base_dir` resolves relative file names; `file` is named in errors.
pub fn build(
    desc: &SceneDesc,
    base_dir: Option<&Path>,
    file: Option<&Path>,
) -> crate::Result<Scene> {
    build_with_arrays(desc, base_dir, file, &[])
}

/// [`build`], with in-memory grids: a `gridvolume` whose `data` is `{"array": k}` takes
/// `arrays[k]` (how `turbida.load_dict` hands over numpy arrays).
pub fn build_with_arrays(
    desc: &SceneDesc,
    base_dir: Option<&Path>,
    file: Option<&Path>,
    arrays: &[GridArray],
) -> crate::Result<Scene> {
    let mut b = Builder {
        desc,
        arrays,
        base_dir: base_dir
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from(".")),
        file: file.map(Path::to_path_buf),
        materials: Vec::new(),
        material_ids: HashMap::new(),
        default_material: None,
        media: Vec::new(),
        medium_ids: HashMap::new(),
    };
    b.build()
}

struct Builder<'a> {
    desc: &'a SceneDesc,
    arrays: &'a [GridArray],
    base_dir: PathBuf,
    file: Option<PathBuf>,
    materials: Vec<Material>,
    material_ids: HashMap<String, u32>,
    default_material: Option<u32>,
    media: Vec<super::runtime::MediumInstance>,
    medium_ids: HashMap<String, u32>,
}

/// The `interior`/`exterior` entries of a shape description.
fn shape_media(p: &PluginDesc) -> (Option<&PluginDesc>, Option<&PluginDesc>) {
    use PluginDesc as P;
    match p {
        P::Sphere(d) => (d.interior.as_deref(), d.exterior.as_deref()),
        P::Rectangle(d) | P::Disk(d) | P::Cube(d) => (d.interior.as_deref(), d.exterior.as_deref()),
        P::Obj(d) | P::Ply(d) => (d.interior.as_deref(), d.exterior.as_deref()),
        P::Mesh(d) => (d.interior.as_deref(), d.exterior.as_deref()),
        _ => (None, None),
    }
}

/// Category of a top-level plugin.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Integrator,
    Sensor,
    Shape,
    Bsdf,
    Texture,
    Emitter,
    Medium,
    Other,
}

fn kind(p: &PluginDesc) -> Kind {
    use PluginDesc as P;
    match p {
        P::Path(_) | P::Moment(_) | P::Volpath(_) | P::Volpathmis(_) => Kind::Integrator,
        P::Perspective(_) | P::Orthographic(_) | P::Fisheye(_) | P::Equirectangular(_) => {
            Kind::Sensor
        }
        P::Sphere(_)
        | P::Rectangle(_)
        | P::Disk(_)
        | P::Cube(_)
        | P::Obj(_)
        | P::Ply(_)
        | P::Mesh(_) => Kind::Shape,
        P::Diffuse(_)
        | P::Dielectric(_)
        | P::Thindielectric(_)
        | P::Roughdielectric(_)
        | P::Conductor(_)
        | P::Roughconductor(_)
        | P::Plastic(_)
        | P::Roughplastic(_)
        | P::Null(_)
        | P::Twosided(_) => Kind::Bsdf,
        P::Checkerboard(_) | P::Bitmap(_) => Kind::Texture,
        P::Point(_) | P::Spot(_) | P::Directional(_) | P::Constant(_) | P::Envmap(_) => {
            Kind::Emitter
        }
        P::Homogeneous(_) | P::Heterogeneous(_) | P::Procedural(_) => Kind::Medium,
        _ => Kind::Other,
    }
}

impl Builder<'_> {
    fn err(&self, element: impl Into<String>, message: impl Into<String>) -> Error {
        Error::scene(self.file.as_deref(), element, message)
    }

    /// Resolve a file name relative to the scene; error if missing.
    fn resolve(&self, element: &str, name: &str) -> crate::Result<PathBuf> {
        let p = Path::new(name);
        let full = if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.base_dir.join(p)
        };
        if full.is_file() {
            Ok(full)
        } else {
            Err(self.err(
                element,
                format!("file not found: {} (looked for {})", name, full.display()),
            ))
        }
    }

    fn build(&mut self) -> crate::Result<Scene> {
        let desc = self.desc;
        let mut integrator = None;
        let mut sensor = None;
        for (key, p) in &desc.objects {
            match kind(p) {
                Kind::Integrator => {
                    if integrator.is_some() {
                        return Err(
                            self.err(format!("\"{key}\""), "a scene may have only one integrator")
                        );
                    }
                    integrator = Some((key.as_str(), p));
                }
                Kind::Sensor => {
                    if sensor.is_some() {
                        return Err(
                            self.err(format!("\"{key}\""), "a scene may have only one sensor")
                        );
                    }
                    sensor = Some((key.as_str(), p));
                }
                Kind::Other => {
                    return Err(self.err(
                        format!("\"{key}\""),
                        format!(
                            "a \"{}\" cannot stand at the top level; expected an integrator, sensor, shape, \
                             emitter, bsdf, texture or medium",
                            p.type_name()
                        ),
                    ));
                }
                _ => {}
            }
        }
        let integrator = match integrator {
            Some((key, p)) => self.integrator(key, p)?,
            None => IntegratorSettings::default(),
        };
        let (camera, film, sampler) = self.sensor(sensor)?;
        let camera_medium = match sensor.map(|(_, p)| p) {
            Some(PluginDesc::Perspective(d)) => d.medium.as_deref(),
            Some(PluginDesc::Orthographic(d)) => d.medium.as_deref(),
            Some(PluginDesc::Fisheye(d)) => d.medium.as_deref(),
            Some(PluginDesc::Equirectangular(d)) => d.medium.as_deref(),
            _ => None,
        };
        let camera_medium = match camera_medium {
            Some(m) => Some(self.medium_for(
                &format!("sensor \"{}\" > medium", sensor.map_or("", |s| s.0)),
                m,
            )?),
            None => None,
        };

        let mut shapes: Vec<Arc<Shape>> = Vec::new();
        let mut shape_info = Vec::new();
        let mut lights = Vec::new();
        for (key, p) in &desc.objects {
            let el = format!("{} \"{key}\"", p.type_name());
            match kind(p) {
                Kind::Shape => {
                    let (shape, bsdf, emitter) = self.shape(&el, p)?;
                    let shape = Arc::new(shape);
                    let material = self.material_for(&el, bsdf)?;
                    let light = match emitter {
                        None => None,
                        Some(e) => {
                            let PluginDesc::Area(a) = e.as_ref() else {
                                return Err(self.err(
                                    format!("{el} > emitter"),
                                    format!(
                                        "a shape can only carry an \"area\" emitter, got \"{}\"",
                                        e.type_name()
                                    ),
                                ));
                            };
                            let radiance = spectrum(&a.radiance, RgbKind::Illuminant)
                                .map_err(|m| self.err(format!("{el} > emitter > radiance"), m))?;
                            lights.push(Light::Area(AreaLight::new(shape.clone(), radiance)));
                            Some((lights.len() - 1) as u32)
                        }
                    };
                    let (int_desc, ext_desc) = shape_media(p);
                    let interior = match int_desc {
                        Some(m) => Some(self.medium_for(&format!("{el} > interior"), m)?),
                        None => None,
                    };
                    let exterior = match ext_desc {
                        Some(m) => Some(self.medium_for(&format!("{el} > exterior"), m)?),
                        None => None,
                    };
                    if shape.primitive_count() == 0 {
                        continue;
                    }
                    shapes.push(shape);
                    shape_info.push(ShapeInfo {
                        material,
                        light,
                        interior,
                        exterior,
                    });
                }
                Kind::Emitter => lights.push(self.emitter(&el, p)?),
                _ => {}
            }
        }
        // Validate definitions that nothing referenced, so errors never hide.
        for (key, p) in &desc.objects {
            if kind(p) == Kind::Bsdf && !self.material_ids.contains_key(key) {
                let el = format!("{} \"{key}\"", p.type_name());
                self.material(&el, p)?;
            }
            if kind(p) == Kind::Medium && !self.medium_ids.contains_key(key) {
                let el = format!("{} \"{key}\"", p.type_name());
                super::media::medium(self, &el, p)?;
            }
        }
        let aggregate = Aggregate::new(&shapes);
        let bounds = aggregate.bounds();
        for l in &mut lights {
            l.preprocess(&bounds);
        }
        let light_sampler = crate::light::LightSampler::new(
            integrator.light_sampler,
            &lights,
            crate::light::scene_radius(&bounds),
        );
        let infinite_lights = lights
            .iter()
            .enumerate()
            .filter(|(_, l)| l.is_infinite())
            .map(|(i, _)| i as u32)
            .collect();
        let nee_blocked = super::visibility::nee_blocked_media(
            self.media.len(),
            camera_medium,
            &shapes,
            &shape_info,
            &self.materials,
            &lights,
        );
        let escape_media = super::visibility::escape_media(
            self.media.len(),
            &shape_info,
            &self.materials,
            &lights,
        );
        let escape_proxies =
            super::visibility::escape_proxies(&shapes, &shape_info, &self.materials, &escape_media);
        let escape_min_radiance = super::runtime::ESCAPE_CONTRAST
            * lights
                .iter()
                .map(crate::light::Light::mean_escape_luminance)
                .sum::<f32>();
        let shadow_stops = shape_info
            .iter()
            .map(|i| !self.materials[i.material as usize].transmits_shadow_rays())
            .collect();
        let mut emitter_bounds: Vec<crate::math::Bounds3> = shapes
            .iter()
            .zip(&shape_info)
            .filter(|(_, i)| i.light.is_some())
            .map(|(s, _)| s.bounds())
            .collect();
        if emitter_bounds.len() > MAX_EMITTER_BOUNDS {
            emitter_bounds = vec![
                emitter_bounds
                    .iter()
                    .fold(crate::math::Bounds3::EMPTY, |a, &b| a.union(b)),
            ];
        }
        Ok(Scene {
            camera,
            film,
            sampler,
            integrator,
            shapes,
            shape_info,
            materials: std::mem::take(&mut self.materials),
            lights,
            light_sampler,
            infinite_lights,
            aggregate,
            media: std::mem::take(&mut self.media),
            camera_medium,
            nee_blocked,
            shadow_stops,
            emitter_bounds,
            escape_media,
            escape_min_radiance,
            escape_proxies,
        })
    }

    fn integrator(&self, key: &str, p: &PluginDesc) -> crate::Result<IntegratorSettings> {
        let el = format!("integrator \"{key}\"");
        let (kind, d) = match p {
            PluginDesc::Path(d) => (IntegratorKind::Path, d),
            PluginDesc::Volpath(d) | PluginDesc::Volpathmis(d) => (IntegratorKind::Volpath, d),
            PluginDesc::Moment(m) => return self.integrator(key, &m.integrator),
            _ => unreachable!("kind() admitted only integrators"),
        };
        let max_depth = match d.max_depth {
            -1 => u32::MAX,
            n if n >= 0 => n as u32,
            n => {
                return Err(self.err(
                    format!("{el}.max_depth"),
                    format!("expected −1 (unbounded) or ≥ 0, got {n}"),
                ));
            }
        };
        if d.rr_depth < 1 {
            return Err(self.err(
                format!("{el}.rr_depth"),
                format!("expected ≥ 1, got {}", d.rr_depth),
            ));
        }
        Ok(IntegratorSettings {
            kind,
            max_depth,
            rr_depth: d.rr_depth as u32,
            hide_emitters: d.hide_emitters,
            light_sampler: d.light_sampler,
            split_specular: d.split_specular,
            absorption_as_weight: d.absorption_as_weight,
            expected_emission: d.expected_emission,
            escape_sampling: d.escape_sampling,
        })
    }

    fn sensor(
        &self,
        sensor: Option<(&str, &PluginDesc)>,
    ) -> crate::Result<(Camera, FilmSettings, SamplerSettings)> {
        use PluginDesc as P;
        let Some((key, p)) = sensor else {
            return Err(self.err(
                "",
                "the scene has no sensor; add e.g. {\"type\": \"perspective\", \"fov\": 45}",
            ));
        };
        let el = format!("{} \"{key}\"", p.type_name());
        let (to_world, near, far, film, sampler) = match p {
            P::Perspective(d) => (&d.to_world, d.near_clip, d.far_clip, &d.film, &d.sampler),
            P::Orthographic(d) => (&d.to_world, d.near_clip, d.far_clip, &d.film, &d.sampler),
            P::Fisheye(d) => (&d.to_world, d.near_clip, d.far_clip, &d.film, &d.sampler),
            P::Equirectangular(d) => (&d.to_world, d.near_clip, d.far_clip, &d.film, &d.sampler),
            _ => unreachable!("kind() admitted only sensors"),
        };
        let film = self.film(&el, film.as_deref())?;
        let sampler = self.sampler(&el, sampler.as_deref())?;
        let to_world =
            transform(to_world.as_ref()).map_err(|m| self.err(format!("{el}.to_world"), m))?;
        if !(near.is_finite() && far.is_finite() && near > 0.0 && far > near) {
            return Err(self.err(
                &el,
                format!("expected 0 < near_clip < far_clip, got {near} and {far}"),
            ));
        }
        let base = CameraBase::new(to_world, film.width, film.height, near, far)
            .map_err(|m| self.err(&el, m))?;
        let camera = match p {
            P::Perspective(d) => {
                let (fov, axis) = match d.fov {
                    Some(f) => {
                        let axis = match d.fov_axis.as_str() {
                            "x" => FovAxis::X,
                            "y" => FovAxis::Y,
                            "diagonal" => FovAxis::Diagonal,
                            "smaller" => FovAxis::Smaller,
                            "larger" => FovAxis::Larger,
                            other => {
                                return Err(self.err(
                                    format!("{el}.fov_axis"),
                                    format!("expected x, y, diagonal, smaller or larger, got \"{other}\""),
                                ));
                            }
                        };
                        (f, axis)
                    }
                    None => {
                        let mm = d
                            .focal_length
                            .trim()
                            .trim_end_matches("mm")
                            .trim()
                            .parse::<f32>()
                            .ok()
                            .filter(|v| v.is_finite() && *v > 0.0)
                            .ok_or_else(|| {
                                self.err(
                                    format!("{el}.focal_length"),
                                    format!(
                                        "expected a length such as \"50mm\", got \"{}\"",
                                        d.focal_length
                                    ),
                                )
                            })?;
                        (
                            fov_from_focal_length(mm, film.width as f32 / film.height as f32),
                            FovAxis::X,
                        )
                    }
                };
                Camera::Perspective(
                    PerspectiveCamera::new(base, fov, axis).map_err(|m| self.err(&el, m))?,
                )
            }
            P::Orthographic(_) => Camera::Orthographic(OrthographicCamera::new(base)),
            P::Fisheye(d) => {
                Camera::Fisheye(FisheyeCamera::new(base, d.fov).map_err(|m| self.err(&el, m))?)
            }
            P::Equirectangular(_) => Camera::Equirectangular(EquirectangularCamera::new(base)),
            _ => unreachable!(),
        };
        Ok((camera, film, sampler))
    }

    fn film(&self, el: &str, film: Option<&PluginDesc>) -> crate::Result<FilmSettings> {
        let default;
        let d = match film {
            None => {
                default = serde_json::from_value::<super::desc::FilmDesc>(serde_json::json!({}))
                    .expect("film defaults deserialise");
                &default
            }
            Some(PluginDesc::Hdrfilm(d)) => d,
            Some(other) => {
                return Err(self.err(
                    format!("{el} > film"),
                    format!("expected an \"hdrfilm\", got \"{}\"", other.type_name()),
                ));
            }
        };
        let el = format!("{el} > film");
        if d.width == 0 || d.height == 0 || d.width > MAX_RESOLUTION || d.height > MAX_RESOLUTION {
            return Err(self.err(
                &el,
                format!(
                    "resolution {}x{} is out of range; each side must be 1..={MAX_RESOLUTION}",
                    d.width, d.height
                ),
            ));
        }
        if u64::from(d.width) * u64::from(d.height) > MAX_PIXELS {
            return Err(self.err(
                &el,
                format!(
                    "resolution {}x{} exceeds {MAX_PIXELS} pixels",
                    d.width, d.height
                ),
            ));
        }
        if d.pixel_format != "rgb" && d.pixel_format != "rgba" {
            return Err(self.err(
                format!("{el}.pixel_format"),
                format!("expected \"rgb\", got \"{}\"", d.pixel_format),
            ));
        }
        if !matches!(d.component_format.as_str(), "float32" | "float16") {
            return Err(self.err(
                format!("{el}.component_format"),
                format!(
                    "expected \"float32\" or \"float16\", got \"{}\"",
                    d.component_format
                ),
            ));
        }
        let filter = match d.rfilter.as_deref() {
            None => Filter::gaussian(0.5).map_err(|m| self.err(&el, m))?,
            Some(PluginDesc::Box(_)) => Filter::Box,
            Some(PluginDesc::Tent(_)) => Filter::Tent,
            Some(PluginDesc::Gaussian(g)) => {
                Filter::gaussian(g.stddev).map_err(|m| self.err(format!("{el} > rfilter"), m))?
            }
            Some(other) => {
                return Err(self.err(
                    format!("{el} > rfilter"),
                    format!(
                        "expected box, tent or gaussian, got \"{}\"",
                        other.type_name()
                    ),
                ));
            }
        };
        Ok(FilmSettings {
            width: d.width,
            height: d.height,
            filter,
        })
    }

    fn sampler(&self, el: &str, s: Option<&PluginDesc>) -> crate::Result<SamplerSettings> {
        let (kind, d) = match s {
            None => {
                return Ok(SamplerSettings {
                    kind: SamplerKind::Independent,
                    spp: 4,
                    seed: 0,
                });
            }
            Some(PluginDesc::Independent(d)) => (SamplerKind::Independent, d),
            Some(
                PluginDesc::Sobol(d)
                | PluginDesc::Stratified(d)
                | PluginDesc::Multijitter(d)
                | PluginDesc::Ldsampler(d),
            ) => (SamplerKind::Sobol, d),
            Some(other) => {
                return Err(self.err(
                    format!("{el} > sampler"),
                    format!(
                        "expected independent, sobol, stratified, multijitter or ldsampler, got \"{}\"",
                        other.type_name()
                    ),
                ));
            }
        };
        if d.sample_count == 0 {
            return Err(self.err(
                format!("{el} > sampler.sample_count"),
                "expected at least 1 sample per pixel",
            ));
        }
        Ok(SamplerSettings {
            kind,
            spp: d.sample_count,
            seed: d.seed,
        })
    }

    /// A shape and its nested bsdf/emitter descriptions.
    #[allow(clippy::type_complexity)]
    fn shape<'p>(
        &self,
        el: &str,
        p: &'p PluginDesc,
    ) -> crate::Result<(Shape, Option<&'p PluginDesc>, Option<&'p Box<PluginDesc>>)> {
        use PluginDesc as P;
        let e = |m: String| self.err(el, m);
        let tw = |t| transform(t).map_err(|m| self.err(format!("{el}.to_world"), m));
        Ok(match p {
            P::Sphere(d) => (
                Shape::Sphere(
                    Sphere::new(
                        Vec3::from_array(d.center),
                        d.radius,
                        tw(d.to_world.as_ref())?,
                        d.flip_normals,
                    )
                    .map_err(e)?,
                ),
                d.bsdf.as_deref(),
                d.emitter.as_ref(),
            ),
            P::Rectangle(d) => (
                Shape::Rectangle(
                    Rectangle::new(tw(d.to_world.as_ref())?, d.flip_normals).map_err(e)?,
                ),
                d.bsdf.as_deref(),
                d.emitter.as_ref(),
            ),
            P::Disk(d) => (
                Shape::Disk(Disk::new(tw(d.to_world.as_ref())?, d.flip_normals).map_err(e)?),
                d.bsdf.as_deref(),
                d.emitter.as_ref(),
            ),
            P::Cube(d) => (
                Shape::Cube(Cube::new(tw(d.to_world.as_ref())?, d.flip_normals).map_err(e)?),
                d.bsdf.as_deref(),
                d.emitter.as_ref(),
            ),
            P::Obj(d) | P::Ply(d) => {
                let path = self.resolve(&format!("{el}.filename"), &d.filename)?;
                let t = tw(d.to_world.as_ref())?;
                let mesh = if matches!(p, P::Obj(_)) {
                    TriangleMesh::load_obj(&path, t, d.flip_normals, d.face_normals)
                } else {
                    TriangleMesh::load_ply(&path, t, d.flip_normals, d.face_normals)
                }
                .map_err(e)?;
                (Shape::Mesh(mesh), d.bsdf.as_deref(), d.emitter.as_ref())
            }
            P::Mesh(d) => {
                let mesh = TriangleMesh::new(
                    d.vertices.iter().map(|v| Vec3::from_array(*v)).collect(),
                    d.normals
                        .as_ref()
                        .map(|n| n.iter().map(|v| Vec3::from_array(*v)).collect()),
                    d.uvs.as_ref().map(|n| {
                        n.iter()
                            .map(|v| crate::math::Vec2::from_array(*v))
                            .collect()
                    }),
                    d.indices.clone(),
                    tw(d.to_world.as_ref())?,
                    d.flip_normals,
                    d.face_normals,
                )
                .map_err(e)?;
                (Shape::Mesh(mesh), d.bsdf.as_deref(), d.emitter.as_ref())
            }
            _ => unreachable!("kind() admitted only shapes"),
        })
    }

    /// The material index for a shape's `bsdf` (inline, a reference, or the default).
    fn material_for(&mut self, el: &str, bsdf: Option<&PluginDesc>) -> crate::Result<u32> {
        match bsdf {
            None => {
                if let Some(i) = self.default_material {
                    return Ok(i);
                }
                let m =
                    Material::diffuse(Texture::from(0.5)).expect("the default diffuse is valid");
                self.materials.push(m);
                let i = (self.materials.len() - 1) as u32;
                self.default_material = Some(i);
                Ok(i)
            }
            Some(PluginDesc::Ref(r)) => {
                if let Some(&i) = self.material_ids.get(&r.id) {
                    return Ok(i);
                }
                let target = self.lookup(&format!("{el} > bsdf"), &r.id, Kind::Bsdf)?;
                let m = self.material(&format!("bsdf \"{}\"", r.id), target)?;
                self.materials.push(m);
                let i = (self.materials.len() - 1) as u32;
                self.material_ids.insert(r.id.clone(), i);
                Ok(i)
            }
            Some(p) => {
                let m = self.material(&format!("{el} > bsdf"), p)?;
                self.materials.push(m);
                Ok((self.materials.len() - 1) as u32)
            }
        }
    }

    /// A top-level object of the given kind, by id.
    fn lookup(&self, el: &str, id: &str, want: Kind) -> crate::Result<&PluginDesc> {
        match self.desc.objects.get(id) {
            Some(p) if kind(p) == want => Ok(p),
            Some(p) => Err(self.err(
                el,
                format!(
                    "\"{id}\" is a \"{}\", which cannot be used here",
                    p.type_name()
                ),
            )),
            None => {
                let names = self
                    .desc
                    .objects
                    .iter()
                    .filter(|(_, p)| kind(p) == want)
                    .map(|(k, _)| k.as_str());
                let hint = closest(id, names)
                    .map(|c| format!(" (did you mean \"{c}\"?)"))
                    .unwrap_or_default();
                Err(self.err(el, format!("no object with id \"{id}\"{hint}")))
            }
        }
    }

    fn emitter(&self, el: &str, p: &PluginDesc) -> crate::Result<Light> {
        use PluginDesc as P;
        let e = |m: String| self.err(el, m);
        let tw = |t| transform(t).map_err(|m| self.err(format!("{el}.to_world"), m));
        let spec = |v: &SpectrumValue, what: &str| {
            spectrum(v, RgbKind::Illuminant).map_err(|m| self.err(format!("{el}.{what}"), m))
        };
        Ok(match p {
            P::Point(d) => {
                let t = tw(d.to_world.as_ref())?;
                let pos = t.point(d.position.map_or(Vec3::ZERO, Vec3::from_array));
                Light::Point(PointLight::new(pos, spec(&d.intensity, "intensity")?).map_err(e)?)
            }
            P::Spot(d) => Light::Spot(
                SpotLight::new(
                    tw(d.to_world.as_ref())?,
                    spec(&d.intensity, "intensity")?,
                    d.cutoff_angle,
                    d.beam_width,
                )
                .map_err(e)?,
            ),
            P::Directional(d) => {
                let t = tw(d.to_world.as_ref())?;
                Light::Directional(
                    DirectionalLight::new(
                        t.vector(Vec3::from_array(d.direction)),
                        spec(&d.irradiance, "irradiance")?,
                        d.angle,
                    )
                    .map_err(e)?,
                )
            }
            P::Constant(d) => Light::Constant(ConstantLight::new(spec(&d.radiance, "radiance")?)),
            P::Envmap(d) => {
                let path = self.resolve(&format!("{el}.filename"), &d.filename)?;
                let img = crate::io::image::Image::read(&path).map_err(e)?;
                if !(d.scale.is_finite() && d.scale >= 0.0) {
                    return Err(self.err(
                        format!("{el}.scale"),
                        format!("expected a finite number ≥ 0, got {}", d.scale),
                    ));
                }
                Light::EnvMap(
                    EnvMap::new(
                        img.width,
                        img.height,
                        img.data,
                        d.scale,
                        tw(d.to_world.as_ref())?,
                    )
                    .map_err(e)?,
                )
            }
            _ => unreachable!("kind() admitted only emitters"),
        })
    }

    /// The medium index for an `interior`/`exterior`/sensor `medium` entry (a reference to a
    /// top-level medium, built once, or an inline medium).
    fn medium_for(&mut self, el: &str, p: &PluginDesc) -> crate::Result<u32> {
        if let PluginDesc::Ref(r) = p {
            if let Some(&i) = self.medium_ids.get(&r.id) {
                return Ok(i);
            }
            let target = self.lookup(el, &r.id, Kind::Medium)?;
            let m = super::media::medium(self, &format!("medium \"{}\"", r.id), target)?;
            self.media.push(m);
            let i = (self.media.len() - 1) as u32;
            self.medium_ids.insert(r.id.clone(), i);
            return Ok(i);
        }
        let m = super::media::medium(self, el, p)?;
        self.media.push(m);
        Ok((self.media.len() - 1) as u32)
    }

    fn material(&self, el: &str, p: &PluginDesc) -> crate::Result<Material> {
        super::materials::material(self, el, p)
    }
}

/// What the material conversion needs from the builder.
pub(super) trait BuildContext {
    /// Error at `element`.
    fn error(&self, element: &str, message: String) -> Error;
    /// Resolve a file name.
    fn resolve_file(&self, element: &str, name: &str) -> crate::Result<PathBuf>;
    /// A top-level texture definition.
    fn texture_def(&self, element: &str, id: &str) -> crate::Result<&PluginDesc>;
    /// A top-level BSDF definition.
    fn bsdf_def(&self, element: &str, id: &str) -> crate::Result<&PluginDesc>;
    /// The in-memory grid `{"array": index}`.
    fn grid_array(&self, element: &str, index: usize) -> crate::Result<&GridArray>;
}

impl BuildContext for Builder<'_> {
    fn error(&self, element: &str, message: String) -> Error {
        self.err(element, message)
    }
    fn resolve_file(&self, element: &str, name: &str) -> crate::Result<PathBuf> {
        self.resolve(element, name)
    }
    fn texture_def(&self, element: &str, id: &str) -> crate::Result<&PluginDesc> {
        self.lookup(element, id, Kind::Texture)
    }
    fn bsdf_def(&self, element: &str, id: &str) -> crate::Result<&PluginDesc> {
        self.lookup(element, id, Kind::Bsdf)
    }
    fn grid_array(&self, element: &str, index: usize) -> crate::Result<&GridArray> {
        self.arrays.get(index).ok_or_else(|| {
            self.err(
                element,
                match self.arrays.len() {
                    0 => format!(
                        "{{\"array\": {index}}} names an in-memory array, but none were given \
                         (only turbida.load_dict passes arrays; in a JSON file use nested lists)"
                    ),
                    n => format!(
                        "{{\"array\": {index}}} names an in-memory array, but only {n} were given"
                    ),
                },
            )
        })
    }
}

/// Unused import guard for `Transform` in some configurations.
#[allow(dead_code)]
fn _t(_: Transform) {}
