//! The scene description: one serde schema that is the JSON file format, the Python dict of
//! `turbida.load_dict`, and the target of the Mitsuba XML importer.
//!
//! Shape: a Mitsuba-3-style dict. The top level is `{"type": "scene", "<name>": {plugin}, …}`;
//! every plugin is an object with a `"type"` key naming it (Mitsuba's plugin ids), and nested
//! objects at fixed keys (`bsdf`, `emitter`, `film`, `sampler`, `rfilter`, …). Top-level
//! BSDFs, textures and media are definitions referenced by `{"type": "ref", "id": "<name>"}`.
//! Unknown keys are errors (`deny_unknown_fields`) and the loader suggests the closest key.

use indexmap::IndexMap;
use serde::{Deserialize, Serialize};

/// A whole scene.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SceneDesc {
    /// The named top-level objects, in file order.
    pub objects: IndexMap<String, PluginDesc>,
}

/// Three floats.
pub type Vec3Desc = [f32; 3];

/// A spectral or textured quantity: a number, an RGB triple, or a nested plugin
/// (`rgb`, `spectrum`, `blackbody`, `checkerboard`, `bitmap`, `ref`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum SpectrumValue {
    /// The same value at every wavelength.
    Value(f32),
    /// Linear Rec.709 RGB.
    Rgb(Vec3Desc),
    /// A nested plugin.
    Plugin(Box<PluginDesc>),
}

/// Values of a `spectrum` plugin.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum SpectrumList {
    /// A uniform spectrum.
    Uniform(f32),
    /// `[[λ_nm, value], …]`, piecewise linear, zero outside.
    Pairs(Vec<[f32; 2]>),
}

/// An index of refraction: a number or one of Mitsuba's named materials ("bk7", "water", …).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum IorValue {
    /// A number.
    Value(f32),
    /// A named material.
    Name(String),
}

/// A scale factor: one number or one per axis.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ScaleValue {
    /// Uniform.
    Uniform(f32),
    /// Per axis.
    PerAxis(Vec3Desc),
}

/// One step of a transform, applied in list order (the first listed is applied first, as in
/// Mitsuba's XML).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum TransformOp {
    /// Translation.
    Translate(Vec3Desc),
    /// Scale.
    Scale(ScaleValue),
    /// Rotation by `angle` degrees about `axis`.
    Rotate {
        /// Axis.
        axis: Vec3Desc,
        /// Degrees, right-handed.
        angle: f32,
    },
    /// Camera-style look-at (Mitsuba's `lookat`).
    Lookat {
        /// Eye position.
        origin: Vec3Desc,
        /// Point looked at.
        target: Vec3Desc,
        /// Up vector.
        #[serde(default = "default_up")]
        up: Vec3Desc,
    },
    /// A row-major 4×4 matrix.
    Matrix([f32; 16]),
}

fn default_up() -> Vec3Desc {
    [0.0, 1.0, 0.0]
}

/// A transform: a row-major 4×4 matrix or a list of steps.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum TransformDesc {
    /// A row-major 4×4 matrix.
    Matrix([f32; 16]),
    /// Steps applied in order.
    Ops(Vec<TransformOp>),
}

macro_rules! default_fns {
    ($($name:ident: $t:ty = $v:expr;)*) => { $(fn $name() -> $t { $v })* };
}
default_fns! {
    d_neg1: i32 = -1;
    d_rr_depth: i32 = 5;
    d_false: bool = false;
    d_true: bool = true;
    d_one: f32 = 1.0;
    d_half: SpectrumValue = SpectrumValue::Value(0.5);
    d_one_spec: SpectrumValue = SpectrumValue::Value(1.0);
    d_width: u32 = 768;
    d_height: u32 = 576;
    d_spp: u32 = 4;
    d_seed: u32 = 0;
    d_fov_axis: String = "x".into();
    d_focal: String = "50mm".into();
    d_near: f32 = 1e-2;
    d_far: f32 = 1e4;
    d_fisheye_fov: f32 = 180.0;
    d_stddev: f32 = 0.5;
    d_int_ior: IorValue = IorValue::Name("bk7".into());
    d_ext_ior: IorValue = IorValue::Name("air".into());
    d_plastic_ior: IorValue = IorValue::Name("polypropylene".into());
    d_distribution: String = "beckmann".into();
    d_alpha: f32 = 0.1;
    d_material: String = "none".into();
    d_color0: SpectrumValue = SpectrumValue::Value(0.4);
    d_color1: SpectrumValue = SpectrumValue::Value(0.2);
    d_filter_type: String = "bilinear".into();
    d_wrap_mode: String = "repeat".into();
    d_cutoff: f32 = 20.0;
    d_direction: Vec3Desc = [0.0, 0.0, 1.0];
    d_zero3: Vec3Desc = [0.0, 0.0, 0.0];
    d_albedo: SpectrumValue = SpectrumValue::Value(0.75);
    d_g: f32 = 0.8;
    d_trilinear: String = "trilinear".into();
    d_clamp: String = "clamp".into();
    d_unit_bounds: [Vec3Desc; 2] = [[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]];
    d_majorant_res: [u32; 3] = [16, 16, 16];
    d_perlin: String = "perlin".into();
    d_frequency: f32 = 4.0;
    d_octaves: u32 = 4;
    d_lacunarity: f32 = 2.0;
    d_gain: f32 = 0.5;
    d_levels: u32 = 5;
    d_half_f: f32 = 0.5;
    d_puffs: u32 = 8;
    d_amplitude: f32 = 0.6;
    d_sharpness: f32 = 4.0;
    d_cloud_freq: f32 = 2.5;
    d_pixel_format: String = "rgb".into();
    d_component_format: String = "float32".into();
}

/// Every plugin, tagged by its `"type"` (Mitsuba 3's plugin ids where Mitsuba has one).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "lowercase")]
pub enum PluginDesc {
    // --- references and spectra -------------------------------------------------------
    /// Reference to a named top-level object.
    Ref(RefDesc),
    /// RGB value.
    Rgb(RgbDesc),
    /// Spectrum from `[λ, value]` pairs or a uniform value.
    Spectrum(SpectrumDesc),
    /// Blackbody emitter spectrum.
    Blackbody(BlackbodyDesc),
    // --- integrators ------------------------------------------------------------------
    /// Unidirectional path tracer with NEE and MIS.
    Path(PathDesc),
    /// Mitsuba's `moment` wrapper: renders the nested integrator.
    Moment(MomentDesc),
    /// Volumetric path tracer (null-scattering, NEE + MIS).
    Volpath(PathDesc),
    /// Mitsuba's spectral-MIS volumetric path tracer (mapped to `volpath`).
    Volpathmis(PathDesc),
    // --- sensors, films, filters, samplers -------------------------------------------
    /// Pinhole perspective camera.
    Perspective(PerspectiveDesc),
    /// Orthographic camera.
    Orthographic(OrthographicDesc),
    /// Equidistant fisheye camera.
    Fisheye(FisheyeDesc),
    /// 360°×180° lat-long camera.
    Equirectangular(EquirectangularDesc),
    /// High dynamic range film.
    Hdrfilm(FilmDesc),
    /// Box reconstruction filter (radius ½ pixel).
    Box(EmptyDesc),
    /// Tent reconstruction filter (radius 1 pixel).
    Tent(EmptyDesc),
    /// Gaussian reconstruction filter.
    Gaussian(GaussianDesc),
    /// Independent uniform random samples.
    Independent(SamplerDesc),
    /// Mitsuba `stratified` (rendered with Owen-scrambled Sobol).
    Stratified(SamplerDesc),
    /// Mitsuba `multijitter` (rendered with Owen-scrambled Sobol).
    Multijitter(SamplerDesc),
    /// Mitsuba `ldsampler` (rendered with Owen-scrambled Sobol).
    Ldsampler(SamplerDesc),
    /// Owen-scrambled Sobol (Burley 2020).
    Sobol(SamplerDesc),
    // --- shapes -----------------------------------------------------------------------
    /// Sphere.
    Sphere(SphereDesc),
    /// Rectangle [-1,1]² in z = 0.
    Rectangle(ShapeCommon),
    /// Unit disk in z = 0.
    Disk(ShapeCommon),
    /// Cube [-1,1]³.
    Cube(ShapeCommon),
    /// Wavefront OBJ mesh.
    Obj(MeshFileDesc),
    /// PLY mesh.
    Ply(MeshFileDesc),
    /// Inline triangle mesh.
    Mesh(InlineMeshDesc),
    // --- BSDFs ------------------------------------------------------------------------
    /// Lambertian.
    Diffuse(DiffuseDesc),
    /// Smooth dielectric.
    Dielectric(DielectricDesc),
    /// Thin dielectric sheet.
    Thindielectric(DielectricDesc),
    /// Rough dielectric (microfacet).
    Roughdielectric(RoughDielectricDesc),
    /// Smooth conductor.
    Conductor(ConductorDesc),
    /// Rough conductor (microfacet).
    Roughconductor(RoughConductorDesc),
    /// Smooth plastic.
    Plastic(PlasticDesc),
    /// Rough plastic.
    Roughplastic(RoughPlasticDesc),
    /// Invisible boundary (index-matched media interface).
    Null(EmptyDesc),
    /// Use the nested BSDF on both sides.
    Twosided(TwoSidedDesc),
    // --- textures ---------------------------------------------------------------------
    /// Checkerboard texture.
    Checkerboard(CheckerboardDesc),
    /// Image texture.
    Bitmap(BitmapDesc),
    // --- emitters ---------------------------------------------------------------------
    /// Point light.
    Point(PointDesc),
    /// Spot light.
    Spot(SpotDesc),
    /// Directional light (optionally a sun disk).
    Directional(DirectionalDesc),
    /// Constant environment.
    Constant(ConstantDesc),
    /// Environment map.
    Envmap(EnvmapDesc),
    /// Diffuse area emitter (nested in a shape).
    Area(AreaDesc),
    // --- media, volumes, phase functions ----------------------------------------------
    /// Homogeneous medium.
    Homogeneous(HomogeneousDesc),
    /// Heterogeneous medium from volumes.
    Heterogeneous(HeterogeneousDesc),
    /// Medium whose density is a procedural function (noise, fog, plasma, cumulus).
    Procedural(ProceduralDesc),
    /// Dense voxel grid volume.
    Gridvolume(GridVolumeDesc),
    /// Constant volume.
    Constvolume(ConstVolumeDesc),
    /// Isotropic phase function.
    Isotropic(EmptyDesc),
    /// Henyey–Greenstein phase function.
    Hg(HgDesc),
    /// Rayleigh phase function.
    Rayleigh(EmptyDesc),
}

/// How a medium's `radiance` enters the RTE (`crate::medium::EmissionModel`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EmissionModelDesc {
    /// Source term σa·Le (pbrt-v4).
    Absorption,
    /// Source term Le (Mitsuba PR 678 `volumelight`).
    Source,
}

/// Mitsuba PR 678's `medium_sampling_mode` (accepted, no effect on the expected image).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SamplingModeDesc {
    /// Real/null events by the hero wavelength's σt.
    Analogue,
    /// By the mean over wavelengths.
    Mean,
    /// By the maximum over wavelengths.
    Maximum,
}

/// `homogeneous` medium (Mitsuba: σt = scale·sigma_t, σs = albedo·σt).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HomogeneousDesc {
    /// Extinction (1/scene unit), before `scale`.
    #[serde(default = "d_one_spec")]
    pub sigma_t: SpectrumValue,
    /// Single-scattering albedo.
    #[serde(default = "d_albedo")]
    pub albedo: SpectrumValue,
    /// Multiplier of `sigma_t`.
    #[serde(default = "d_one")]
    pub scale: f32,
    /// Phase function (default isotropic).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phase: Option<Box<PluginDesc>>,
    /// Emitted radiance (default none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radiance: Option<SpectrumValue>,
    /// How `radiance` enters the RTE: `"absorption"` (default, source term σa·Le, pbrt-v4) or
    /// `"source"` (source term Le itself, Mitsuba PR 678 `volumelight`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub emission_model: Option<EmissionModelDesc>,
    /// Extra null density added to the majorant (a number, or a `constvolume`): tentative
    /// collisions where σt has none, which emission in a σt = 0 region needs (Mitsuba PR 678).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma_n: Option<SpectrumValue>,
    /// Mitsuba PR 678 option (`analogue`, `mean`, `maximum`; accepted: all three have the same
    /// expected image, and turbida samples the hero wavelength with spectral MIS).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub medium_sampling_mode: Option<SamplingModeDesc>,
    /// Mitsuba option (accepted; turbida always tracks all wavelengths with spectral MIS).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub has_spectral_extinction: Option<bool>,
    /// Mitsuba option (accepted; turbida always samples emitters).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sample_emitters: Option<bool>,
}

/// `heterogeneous` medium.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeterogeneousDesc {
    /// Extinction volume (a `gridvolume`/`constvolume`, or a number/RGB).
    #[serde(default = "d_one_spec")]
    pub sigma_t: SpectrumValue,
    /// Albedo volume (or a number/RGB).
    #[serde(default = "d_albedo")]
    pub albedo: SpectrumValue,
    /// Multiplier of `sigma_t`.
    #[serde(default = "d_one")]
    pub scale: f32,
    /// Phase function (default isotropic).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phase: Option<Box<PluginDesc>>,
    /// Emitted radiance volume (default none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radiance: Option<SpectrumValue>,
    /// How `radiance` enters the RTE: `"absorption"` (default, source term σa·Le, pbrt-v4) or
    /// `"source"` (source term Le itself, Mitsuba PR 678 `volumelight`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub emission_model: Option<EmissionModelDesc>,
    /// Extra null density added to the majorant (a number, or a `constvolume`): tentative
    /// collisions where σt has none, which emission in a σt = 0 region needs (Mitsuba PR 678).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma_n: Option<SpectrumValue>,
    /// Mitsuba PR 678 option (`analogue`, `mean`, `maximum`; accepted: all three have the same
    /// expected image, and turbida samples the hero wavelength with spectral MIS).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub medium_sampling_mode: Option<SamplingModeDesc>,
    /// Mitsuba option (accepted).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub has_spectral_extinction: Option<bool>,
    /// Mitsuba option (accepted).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sample_emitters: Option<bool>,
}

/// `procedural` medium: σt = scale·density(p)·sigma_t, σs = albedo·σt, inside `bounds`
/// (medium space) placed by `to_world`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProceduralDesc {
    /// The density function.
    pub density: DensityDesc,
    /// Extinction per unit density (1/scene unit), before `scale`.
    #[serde(default = "d_one_spec")]
    pub sigma_t: SpectrumValue,
    /// Single-scattering albedo.
    #[serde(default = "d_albedo")]
    pub albedo: SpectrumValue,
    /// Multiplier of the density.
    #[serde(default = "d_one")]
    pub scale: f32,
    /// Medium-space box outside which the density is 0 (`[[min], [max]]`).
    #[serde(default = "d_unit_bounds")]
    pub bounds: [Vec3Desc; 2],
    /// Medium-to-world.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to_world: Option<TransformDesc>,
    /// Resolution of the majorant grid.
    #[serde(default = "d_majorant_res")]
    pub majorant_res: [u32; 3],
    /// Sample the density once into a voxel grid of this resolution over `bounds` and render
    /// the grid (trilinear): much faster for expensive noise, with tight majorants; the
    /// result is the procedural field filtered at the voxel size. Absent: evaluate exactly.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bake_resolution: Option<[u32; 3]>,
    /// Phase function (default isotropic).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phase: Option<Box<PluginDesc>>,
    /// Emitted radiance (default none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radiance: Option<SpectrumValue>,
    /// How `radiance` enters the RTE: `"absorption"` (default, σa·Le) or `"source"` (Le).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub emission_model: Option<EmissionModelDesc>,
}

/// Density functions of a `procedural` medium.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum DensityDesc {
    /// max(0, offset + Σ gainⁱ·noise(p·frequency·lacunarityⁱ)).
    Fbm {
        /// `perlin` or `worley`.
        #[serde(default = "d_perlin")]
        basis: String,
        /// Lattice cells per medium unit.
        #[serde(default = "d_frequency")]
        frequency: f32,
        /// Octaves (1..=16).
        #[serde(default = "d_octaves")]
        octaves: u32,
        /// Frequency ratio of successive octaves.
        #[serde(default = "d_lacunarity")]
        lacunarity: f32,
        /// Amplitude ratio of successive octaves.
        #[serde(default = "d_gain")]
        gain: f32,
        /// Added before clamping at 0.
        #[serde(default)]
        offset: f32,
        /// Seed.
        #[serde(default)]
        seed: u64,
    },
    /// Exponential height fog a·e^(−b·h), h measured along `up`.
    HeightFog {
        /// Density at h = 0.
        #[serde(default = "d_one")]
        a: f32,
        /// Falloff per medium unit.
        #[serde(default = "d_one")]
        b: f32,
        /// Up direction.
        #[serde(default = "default_up")]
        up: Vec3Desc,
    },
    /// Diamond–square plasma fractal on a (2ⁿ+1)³ lattice over \[0,1\]³.
    Plasma {
        /// n, 1..=7.
        #[serde(default = "d_levels")]
        levels: u32,
        /// Amplitude ratio per level, (0, 1].
        #[serde(default = "d_half_f")]
        roughness: f32,
        /// Seed.
        #[serde(default)]
        seed: u64,
    },
    /// A cumulus cloud spanning about [−1,1]×[0,1.2]×[−1,1].
    Cumulus {
        /// Seed of the puff layout and the noise.
        #[serde(default)]
        seed: u64,
        /// Number of turrets around the central dome (1..=32).
        #[serde(default = "d_puffs")]
        puffs: u32,
        /// Noise displacement amplitude.
        #[serde(default = "d_amplitude")]
        amplitude: f32,
        /// Edge sharpness.
        #[serde(default = "d_sharpness")]
        sharpness: f32,
        /// Noise frequency.
        #[serde(default = "d_cloud_freq")]
        frequency: f32,
    },
}

/// `gridvolume`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridVolumeDesc {
    /// A Mitsuba `.vol` file, or with `resolution` a headerless little-endian float32 file;
    /// relative to the scene file. Exactly one of `filename` and `data`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub filename: Option<String>,
    /// The voxel values themselves instead of a file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub data: Option<GridDataDesc>,
    /// `x, y, z` voxel counts of a headerless float32 file (required for one, and what marks
    /// a file as headerless). With `data`, if given, it must match the data's shape.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resolution: Option<[u32; 3]>,
    /// Values per voxel of a headerless file (absent: 1; 3 for RGB). A `.vol` file or `data`
    /// carries its own count, which this must match if given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub channels: Option<u32>,
    /// `trilinear` or `nearest`.
    #[serde(default = "d_trilinear")]
    pub filter_type: String,
    /// `clamp`, `repeat` or `mirror`.
    #[serde(default = "d_clamp")]
    pub wrap_mode: String,
    /// Place the grid at the bounding box stored in the file (else the unit cube).
    #[serde(default = "d_false")]
    pub use_grid_bbox: bool,
    /// Use values as stored (no spectral upsampling of 3-channel data).
    #[serde(default = "d_false")]
    pub raw: bool,
    /// How a 3-channel radiance grid becomes spectra (Jakob & Hanika 2019): `"illuminant"`
    /// (default: the RGB under D65 white, like every RGB emitter) or `"unbounded"` (the plain
    /// sigmoid spectrum, as Mitsuba's `gridvolume` upsamples any grid, e.g. the radiance grid
    /// of a PR 678 `volumelight`). Only for `radiance` grids.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub upsampling: Option<UpsamplingDesc>,
    /// Grid-to-world.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to_world: Option<TransformDesc>,
}

/// Voxel values given inline in a `gridvolume`, in numpy's axis order (`[z][y][x]`, or
/// `[z][y][x][c]` with channels last), so that x varies fastest as in a `.vol` file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum GridDataDesc {
    /// `{"array": k}`: the `k`-th array handed to the builder beside the description
    /// (`scene::build_with_arrays`). `turbida.load_dict` passes numpy arrays this way rather
    /// than printing them as JSON.
    Array {
        /// Index into the arrays.
        array: usize,
    },
    /// Nested lists of numbers, `[z][y][x]` or `[z][y][x][c]`; checked by the builder.
    Nested(serde_json::Value),
}

/// Spectral upsampling of RGB grid data.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum UpsamplingDesc {
    /// Emission: RGB relative to D65 white (`RgbKind::Illuminant`).
    Illuminant,
    /// The scaled sigmoid spectrum alone (`RgbKind::Unbounded`).
    Unbounded,
}

/// `constvolume`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConstVolumeDesc {
    /// The value.
    #[serde(default = "d_one_spec")]
    pub value: SpectrumValue,
    /// Placement: the value fills to_world(unit cube), as Mitsuba places volumes; a
    /// heterogeneous medium exists only inside its σt volume.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to_world: Option<TransformDesc>,
}

/// `hg`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HgDesc {
    /// Mean cosine, in (−1, 1).
    #[serde(default = "d_g")]
    pub g: f32,
}

/// No parameters.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EmptyDesc {}

/// `ref`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RefDesc {
    /// Name of the referenced top-level object.
    pub id: String,
}

/// `rgb`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RgbDesc {
    /// Linear Rec.709 RGB.
    pub value: Vec3Desc,
}

/// `spectrum`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpectrumDesc {
    /// Uniform value or `[λ, value]` pairs.
    pub value: SpectrumList,
}

/// `blackbody`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlackbodyDesc {
    /// Kelvin.
    pub temperature: f32,
    /// Multiplier of the peak-normalised Planck spectrum.
    #[serde(default = "d_one")]
    pub scale: f32,
}

/// `path`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathDesc {
    /// Longest path (vertices after the camera); −1 = unbounded (Mitsuba's convention).
    #[serde(default = "d_neg1")]
    pub max_depth: i32,
    /// Depth from which Russian roulette starts.
    #[serde(default = "d_rr_depth")]
    pub rr_depth: i32,
    /// Hide directly visible emitters.
    #[serde(default = "d_false")]
    pub hide_emitters: bool,
    /// Light selection for next-event estimation: `"spatial"` (default), `"power"` or
    /// `"uniform"` (Mitsuba's); see `light::LightSampler`.
    #[serde(default)]
    pub light_sampler: crate::light::LightSamplerKind,
    /// Follow both lobes of the first dielectric, thindielectric or plastic a camera path
    /// meets.
    #[serde(default = "d_true")]
    pub split_specular: bool,
    /// `volpath`: in homogeneous media lit only through a refracting boundary, track flights
    /// by σs and carry absorption as a weight.
    #[serde(default = "d_true")]
    pub absorption_as_weight: bool,
    /// `volpath`: in media without null collisions, score the emitter a flight would reach
    /// unscattered with the probability of reaching it.
    #[serde(default = "d_true")]
    pub expected_emission: bool,
    /// `volpath`: from a medium vertex inside a glass sphere (or a mesh close to one) with
    /// vacuum outside, sample the environment through the refraction.
    #[serde(default = "d_true")]
    pub escape_sampling: bool,
}

/// `moment`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MomentDesc {
    /// The integrator to render.
    pub integrator: Box<PluginDesc>,
}

/// Parameters shared by sensors.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PerspectiveDesc {
    /// Field of view in degrees along `fov_axis`; if absent, `focal_length` is used.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fov: Option<f32>,
    /// `x`, `y`, `diagonal`, `smaller` or `larger`.
    #[serde(default = "d_fov_axis")]
    pub fov_axis: String,
    /// 35 mm-equivalent focal length ("50mm"), used when `fov` is absent.
    #[serde(default = "d_focal")]
    pub focal_length: String,
    /// Near clip distance.
    #[serde(default = "d_near")]
    pub near_clip: f32,
    /// Far clip distance.
    #[serde(default = "d_far")]
    pub far_clip: f32,
    /// Camera-to-world.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to_world: Option<TransformDesc>,
    /// Film.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub film: Option<Box<PluginDesc>>,
    /// Sampler.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sampler: Option<Box<PluginDesc>>,
    /// Medium the camera sits in (a `ref`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub medium: Option<Box<PluginDesc>>,
}

/// `orthographic`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OrthographicDesc {
    /// Near clip distance.
    #[serde(default = "d_near")]
    pub near_clip: f32,
    /// Far clip distance.
    #[serde(default = "d_far")]
    pub far_clip: f32,
    /// Camera-to-world (its scale sets the extent of the view).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to_world: Option<TransformDesc>,
    /// Film.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub film: Option<Box<PluginDesc>>,
    /// Sampler.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sampler: Option<Box<PluginDesc>>,
    /// Medium the camera sits in (a `ref`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub medium: Option<Box<PluginDesc>>,
}

/// `fisheye` (equidistant).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FisheyeDesc {
    /// Full field of view of the image circle in degrees.
    #[serde(default = "d_fisheye_fov")]
    pub fov: f32,
    /// Near clip distance.
    #[serde(default = "d_near")]
    pub near_clip: f32,
    /// Far clip distance.
    #[serde(default = "d_far")]
    pub far_clip: f32,
    /// Camera-to-world.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to_world: Option<TransformDesc>,
    /// Film.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub film: Option<Box<PluginDesc>>,
    /// Sampler.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sampler: Option<Box<PluginDesc>>,
    /// Medium the camera sits in (a `ref`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub medium: Option<Box<PluginDesc>>,
}

/// `equirectangular`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EquirectangularDesc {
    /// Near clip distance.
    #[serde(default = "d_near")]
    pub near_clip: f32,
    /// Far clip distance.
    #[serde(default = "d_far")]
    pub far_clip: f32,
    /// Camera-to-world.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to_world: Option<TransformDesc>,
    /// Film.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub film: Option<Box<PluginDesc>>,
    /// Sampler.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sampler: Option<Box<PluginDesc>>,
    /// Medium the camera sits in (a `ref`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub medium: Option<Box<PluginDesc>>,
}

/// `hdrfilm`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FilmDesc {
    /// Pixels across.
    #[serde(default = "d_width")]
    pub width: u32,
    /// Pixels down.
    #[serde(default = "d_height")]
    pub height: u32,
    /// Reconstruction filter (`box`, `tent`, `gaussian`; default gaussian as Mitsuba).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rfilter: Option<Box<PluginDesc>>,
    /// Only `rgb` is written (accepted for Mitsuba compatibility).
    #[serde(default = "d_pixel_format")]
    pub pixel_format: String,
    /// `float32` or `float16` (EXR output is float32 either way).
    #[serde(default = "d_component_format")]
    pub component_format: String,
}

/// `gaussian`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaussianDesc {
    /// Standard deviation in pixels (radius = 4σ, as Mitsuba).
    #[serde(default = "d_stddev")]
    pub stddev: f32,
}

/// Samplers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SamplerDesc {
    /// Samples per pixel.
    #[serde(default = "d_spp")]
    pub sample_count: u32,
    /// Seed.
    #[serde(default = "d_seed")]
    pub seed: u32,
    /// Mitsuba `stratified`/`multijitter` option (accepted, ignored: Sobol is always jittered).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub jitter: Option<bool>,
    /// Mitsuba `ldsampler` option (accepted, ignored).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dimension: Option<u32>,
}

/// Keys every shape accepts.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShapeCommon {
    /// Object-to-world.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to_world: Option<TransformDesc>,
    /// Flip the outward normal.
    #[serde(default = "d_false")]
    pub flip_normals: bool,
    /// Surface scattering (default: diffuse 0.5, as Mitsuba).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bsdf: Option<Box<PluginDesc>>,
    /// Area emitter.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub emitter: Option<Box<PluginDesc>>,
    /// Medium inside (a `ref` or inline medium).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interior: Option<Box<PluginDesc>>,
    /// Medium outside.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub exterior: Option<Box<PluginDesc>>,
}

/// `sphere`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SphereDesc {
    /// Centre.
    #[serde(default = "d_zero3")]
    pub center: Vec3Desc,
    /// Radius.
    #[serde(default = "d_one")]
    pub radius: f32,
    /// Object-to-world.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to_world: Option<TransformDesc>,
    /// Flip the outward normal.
    #[serde(default = "d_false")]
    pub flip_normals: bool,
    /// Surface scattering.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bsdf: Option<Box<PluginDesc>>,
    /// Area emitter.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub emitter: Option<Box<PluginDesc>>,
    /// Medium inside.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interior: Option<Box<PluginDesc>>,
    /// Medium outside.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub exterior: Option<Box<PluginDesc>>,
}

/// `obj` / `ply`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshFileDesc {
    /// Path, relative to the scene file.
    pub filename: String,
    /// Use flat triangle normals.
    #[serde(default = "d_false")]
    pub face_normals: bool,
    /// Object-to-world.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to_world: Option<TransformDesc>,
    /// Flip the outward normal.
    #[serde(default = "d_false")]
    pub flip_normals: bool,
    /// Surface scattering.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bsdf: Option<Box<PluginDesc>>,
    /// Area emitter.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub emitter: Option<Box<PluginDesc>>,
    /// Medium inside.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interior: Option<Box<PluginDesc>>,
    /// Medium outside.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub exterior: Option<Box<PluginDesc>>,
}

/// `mesh`: vertices and triangles given inline.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InlineMeshDesc {
    /// Vertex positions.
    pub vertices: Vec<Vec3Desc>,
    /// Triangles as vertex index triples.
    pub indices: Vec<[u32; 3]>,
    /// Optional per-vertex normals.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub normals: Option<Vec<Vec3Desc>>,
    /// Optional per-vertex uv.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub uvs: Option<Vec<[f32; 2]>>,
    /// Use flat triangle normals.
    #[serde(default = "d_false")]
    pub face_normals: bool,
    /// Object-to-world.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to_world: Option<TransformDesc>,
    /// Flip the outward normal.
    #[serde(default = "d_false")]
    pub flip_normals: bool,
    /// Surface scattering.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bsdf: Option<Box<PluginDesc>>,
    /// Area emitter.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub emitter: Option<Box<PluginDesc>>,
    /// Medium inside.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interior: Option<Box<PluginDesc>>,
    /// Medium outside.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub exterior: Option<Box<PluginDesc>>,
}

/// `diffuse`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiffuseDesc {
    /// Albedo.
    #[serde(default = "d_half")]
    pub reflectance: SpectrumValue,
}

/// `dielectric` / `thindielectric`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DielectricDesc {
    /// Interior IOR.
    #[serde(default = "d_int_ior")]
    pub int_ior: IorValue,
    /// Exterior IOR.
    #[serde(default = "d_ext_ior")]
    pub ext_ior: IorValue,
    /// Reflection multiplier (non-physical).
    #[serde(default = "d_one_spec")]
    pub specular_reflectance: SpectrumValue,
    /// Transmission multiplier (non-physical).
    #[serde(default = "d_one_spec")]
    pub specular_transmittance: SpectrumValue,
}

/// `roughdielectric`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoughDielectricDesc {
    /// `beckmann` or `ggx`.
    #[serde(default = "d_distribution")]
    pub distribution: String,
    /// Roughness (isotropic).
    #[serde(default = "d_alpha")]
    pub alpha: f32,
    /// Roughness along u (anisotropic; overrides `alpha`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha_u: Option<f32>,
    /// Roughness along v.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha_v: Option<f32>,
    /// Interior IOR.
    #[serde(default = "d_int_ior")]
    pub int_ior: IorValue,
    /// Exterior IOR.
    #[serde(default = "d_ext_ior")]
    pub ext_ior: IorValue,
    /// Sample visible normals.
    #[serde(default = "d_true")]
    pub sample_visible: bool,
    /// Reflection multiplier.
    #[serde(default = "d_one_spec")]
    pub specular_reflectance: SpectrumValue,
    /// Transmission multiplier.
    #[serde(default = "d_one_spec")]
    pub specular_transmittance: SpectrumValue,
}

/// `conductor`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConductorDesc {
    /// Named material ("Au", "Cu", …; "none" = perfect mirror).
    #[serde(default = "d_material")]
    pub material: String,
    /// Real part of the IOR (overrides `material`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub eta: Option<SpectrumValue>,
    /// Imaginary part of the IOR.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k: Option<SpectrumValue>,
    /// Reflection multiplier.
    #[serde(default = "d_one_spec")]
    pub specular_reflectance: SpectrumValue,
}

/// `roughconductor`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoughConductorDesc {
    /// `beckmann` or `ggx`.
    #[serde(default = "d_distribution")]
    pub distribution: String,
    /// Roughness.
    #[serde(default = "d_alpha")]
    pub alpha: f32,
    /// Roughness along u.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha_u: Option<f32>,
    /// Roughness along v.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha_v: Option<f32>,
    /// Named material.
    #[serde(default = "d_material")]
    pub material: String,
    /// Real part of the IOR.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub eta: Option<SpectrumValue>,
    /// Imaginary part of the IOR.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k: Option<SpectrumValue>,
    /// Sample visible normals.
    #[serde(default = "d_true")]
    pub sample_visible: bool,
    /// Reflection multiplier.
    #[serde(default = "d_one_spec")]
    pub specular_reflectance: SpectrumValue,
}

/// `plastic`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlasticDesc {
    /// Albedo of the diffuse base.
    #[serde(default = "d_half")]
    pub diffuse_reflectance: SpectrumValue,
    /// Specular multiplier.
    #[serde(default = "d_one_spec")]
    pub specular_reflectance: SpectrumValue,
    /// Interior IOR.
    #[serde(default = "d_plastic_ior")]
    pub int_ior: IorValue,
    /// Exterior IOR.
    #[serde(default = "d_ext_ior")]
    pub ext_ior: IorValue,
    /// Mitsuba's non-linear colour shift from internal scattering.
    #[serde(default = "d_false")]
    pub nonlinear: bool,
}

/// `roughplastic`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoughPlasticDesc {
    /// `beckmann` or `ggx`.
    #[serde(default = "d_distribution")]
    pub distribution: String,
    /// Roughness.
    #[serde(default = "d_alpha")]
    pub alpha: f32,
    /// Albedo of the diffuse base.
    #[serde(default = "d_half")]
    pub diffuse_reflectance: SpectrumValue,
    /// Specular multiplier.
    #[serde(default = "d_one_spec")]
    pub specular_reflectance: SpectrumValue,
    /// Interior IOR.
    #[serde(default = "d_plastic_ior")]
    pub int_ior: IorValue,
    /// Exterior IOR.
    #[serde(default = "d_ext_ior")]
    pub ext_ior: IorValue,
    /// Non-linear colour shift.
    #[serde(default = "d_false")]
    pub nonlinear: bool,
    /// Sample visible normals.
    #[serde(default = "d_true")]
    pub sample_visible: bool,
}

/// `twosided`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TwoSidedDesc {
    /// The BSDF used on both sides.
    #[serde(alias = "material")]
    pub bsdf: Box<PluginDesc>,
}

/// `checkerboard`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckerboardDesc {
    /// First colour.
    #[serde(default = "d_color0")]
    pub color0: SpectrumValue,
    /// Second colour.
    #[serde(default = "d_color1")]
    pub color1: SpectrumValue,
    /// uv transform.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to_uv: Option<TransformDesc>,
}

/// `bitmap`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BitmapDesc {
    /// Image file, relative to the scene file.
    pub filename: String,
    /// `bilinear` or `nearest`.
    #[serde(default = "d_filter_type")]
    pub filter_type: String,
    /// `repeat`, `mirror` or `clamp`.
    #[serde(default = "d_wrap_mode")]
    pub wrap_mode: String,
    /// Use the values as stored (no sRGB decoding, no spectral upsampling bound).
    #[serde(default = "d_false")]
    pub raw: bool,
    /// uv transform.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to_uv: Option<TransformDesc>,
}

/// `point`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointDesc {
    /// Position (or use `to_world`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position: Option<Vec3Desc>,
    /// Radiant intensity.
    #[serde(default = "d_one_spec")]
    pub intensity: SpectrumValue,
    /// Light-to-world.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to_world: Option<TransformDesc>,
}

/// `spot`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpotDesc {
    /// Radiant intensity at the centre.
    #[serde(default = "d_one_spec")]
    pub intensity: SpectrumValue,
    /// Half-angle of the cone, degrees.
    #[serde(default = "d_cutoff")]
    pub cutoff_angle: f32,
    /// Half-angle where the falloff begins (default ¾ of `cutoff_angle`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beam_width: Option<f32>,
    /// Light-to-world (the spot shines along local +z).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to_world: Option<TransformDesc>,
}

/// `directional`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DirectionalDesc {
    /// Direction of propagation (light travels along it).
    #[serde(default = "d_direction")]
    pub direction: Vec3Desc,
    /// Irradiance on a surface facing the light.
    #[serde(default = "d_one_spec")]
    pub irradiance: SpectrumValue,
    /// Angular radius of the source disk in degrees (0 = a delta light).
    #[serde(default)]
    pub angle: f32,
    /// Light-to-world.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to_world: Option<TransformDesc>,
}

/// `constant`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConstantDesc {
    /// Radiance from every direction.
    #[serde(default = "d_one_spec")]
    pub radiance: SpectrumValue,
}

/// `envmap`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvmapDesc {
    /// Lat-long image (EXR, HDR, PFM), relative to the scene file.
    pub filename: String,
    /// Multiplier.
    #[serde(default = "d_one")]
    pub scale: f32,
    /// Environment-to-world.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to_world: Option<TransformDesc>,
}

/// `area`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AreaDesc {
    /// Emitted radiance.
    #[serde(default = "d_one_spec")]
    pub radiance: SpectrumValue,
}

impl PluginDesc {
    /// The plugin's `"type"` id as written in files.
    #[must_use]
    pub fn type_name(&self) -> String {
        match serde_json::to_value(self) {
            Ok(serde_json::Value::Object(m)) => m
                .get("type")
                .and_then(|t| t.as_str())
                .unwrap_or("?")
                .to_string(),
            _ => "?".into(),
        }
    }
}
