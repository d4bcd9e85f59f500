//! Grid medium: σt from a density grid (times a σt spectrum) or from an RGB σt grid, albedo
//! constant or from a grid, optional emission (Mitsuba 3 `heterogeneous` + `gridvolume`,
//! pbrt-v4 `uniformgrid` / `rgbgrid`).
//!
//! Parameters ([`GridMediumDesc`]):
//! * `sigma_t`: [`GridSigmaT::Density`] σt = `scale·density(p)·sigma_t(λ)`, or
//!   [`GridSigmaT::Rgb`] σt = `scale·upsample_unbounded(rgb(p))(λ)` — Mitsuba's
//!   `hetero_spectral_sigmat` (a 3-channel `.vol` used as σt);
//! * `albedo`: constant spectrum, grey grid, or RGB grid (upsampled per voxel with
//!   `RgbKind::Albedo`); σs = albedo·σt, σa = σt − σs;
//! * `scale` (default 1), `filter` (trilinear), `emission`, `outside` (clamp, as Mitsuba);
//! * `render_from_medium` (Mitsuba `to_world`) and `bounds`: the medium-space box mapped to
//!   the grids' unit cube — [0,1]³ by default, the file's bbox with Mitsuba's `use_grid_bbox`;
//! * `majorant_res` (16³).
//!
//! All grids of one medium share the unit-cube domain but may differ in resolution.

use super::emission::Emission;
use super::grid::{Filter, RgbGrid, VoxelGrid};
use super::majorant::{DEFAULT_MAJORANT_RES, MajorantGrid};
use super::vol_file::VolData;
use super::{
    MajorantIter, MajorantSegment, MediumProperties, validate_non_negative, validate_spectrum,
};
use crate::math::{Bounds3, Ray, Transform};
use crate::spectrum::{RgbKind, SampledSpectrum, SampledWavelengths, Spectrum};
use glam::Vec3;

/// Where σt comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum GridSigmaT {
    /// σt = `scale·density·sigma_t(λ)`.
    Density {
        /// The density grid.
        density: VoxelGrid,
        /// σt per unit density.
        sigma_t: Spectrum,
    },
    /// σt = scale·(RGB per voxel, upsampled with `RgbKind::Unbounded`).
    Rgb(RgbGrid),
}

impl GridSigmaT {
    /// From a `.vol` grid: 1 channel → density times `sigma_t`; 3 channels → RGB σt
    /// (`sigma_t` ignored, as Mitsuba's spectral variants). `name` names the file in errors.
    pub fn from_vol(vol: &VolData, sigma_t: Spectrum, name: &str) -> Result<Self, String> {
        match vol.channels {
            1 => Ok(Self::Density {
                density: VoxelGrid::new(name, vol.res, vol.data.clone())?,
                sigma_t,
            }),
            3 => Ok(Self::Rgb(RgbGrid::from_rgb(
                name,
                vol.res,
                &vol.data,
                RgbKind::Unbounded,
            )?)),
            c => Err(format!(
                "{name}: a sigma_t grid needs 1 or 3 channels, got {c}"
            )),
        }
    }
}

/// Where the single-scattering albedo comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum GridAlbedo {
    /// The same albedo everywhere.
    Constant(Spectrum),
    /// Grey albedo per voxel, values in [0, 1].
    Scalar(VoxelGrid),
    /// RGB albedo per voxel, upsampled with `RgbKind::Unbounded` as Mitsuba 3 does (values
    /// can exceed 1 at some wavelengths).
    Rgb(RgbGrid),
}

impl GridAlbedo {
    /// From a `.vol` grid: 1 channel → grey, 3 channels → RGB.
    pub fn from_vol(vol: &VolData, name: &str) -> Result<Self, String> {
        match vol.channels {
            1 => Ok(Self::Scalar(VoxelGrid::new(
                name,
                vol.res,
                vol.data.clone(),
            )?)),
            // Mitsuba 3's spectral `gridvolume` upsamples every non-raw 3-channel grid as an
            // *unbounded* spectrum, albedo included: scale = 2·max(rgb), sigmoid of rgb/scale.
            // So a voxel (1, 0, 0.404) has albedo 1.81 at 400 nm (Mitsuba 3.9.1,
            // scalar_spectral), which we reproduce; see `GridMedium::sample_point`.
            3 => Ok(Self::Rgb(RgbGrid::from_rgb(
                name,
                vol.res,
                &vol.data,
                RgbKind::Unbounded,
            )?)),
            c => Err(format!(
                "{name}: an albedo grid needs 1 or 3 channels, got {c}"
            )),
        }
    }
}

/// What a grid medium is outside its `bounds`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum OutsideBounds {
    /// The edge voxels extend to infinity.
    Clamp,
    /// σt = 0 outside (pbrt-v4, and Mitsuba 3, whose heterogeneous medium only exists inside
    /// the bounding box of its σt volume: `intersect_aabb` clips every ray to it).
    #[default]
    Vacuum,
}

/// Everything needed to build a [`GridMedium`].
#[derive(Clone, Debug, PartialEq)]
pub struct GridMediumDesc {
    /// σt source.
    pub sigma_t: GridSigmaT,
    /// Albedo source.
    pub albedo: GridAlbedo,
    /// Multiplies σt (Mitsuba `scale`).
    pub scale: f32,
    /// Emitted radiance.
    pub emission: Emission,
    /// Reconstruction filter of every grid.
    pub filter: Filter,
    /// Behaviour outside `bounds`.
    pub outside: OutsideBounds,
    /// Medium space → render space (Mitsuba `to_world`).
    pub render_from_medium: Transform,
    /// Medium-space box mapped to the grids' unit cube.
    pub bounds: Bounds3,
    /// Resolution of the majorant grid.
    pub majorant_res: [usize; 3],
    /// Extra null density added to the majorant inside the medium (1/scene-unit; Mitsuba PR
    /// 678 `sigma_n`): tentative collisions where σt has none, for emission there.
    pub sigma_n: f32,
}

impl GridMediumDesc {
    /// Defaults: scale 1, no emission, trilinear, vacuum outside, identity, unit cube, 16³ majorants.
    #[must_use]
    pub fn new(sigma_t: GridSigmaT, albedo: GridAlbedo) -> Self {
        Self {
            sigma_t,
            albedo,
            scale: 1.0,
            emission: Emission::None,
            filter: Filter::Trilinear,
            outside: OutsideBounds::Vacuum,
            render_from_medium: Transform::IDENTITY,
            bounds: Bounds3::new(Vec3::ZERO, Vec3::ONE),
            majorant_res: DEFAULT_MAJORANT_RES,
            sigma_n: 0.0,
        }
    }
}

/// A heterogeneous medium defined by voxel grids.
#[derive(Clone, Debug, PartialEq)]
pub struct GridMedium {
    desc: GridMediumDesc,
    /// Render space to the unit cube of the grids, (p_medium − min)/diagonal, as one matrix:
    /// every lookup and every flight's DDA maps a point or ray with it.
    unit_from_render: Transform,
    majorant: MajorantGrid,
    /// σt per unit density and the constant albedo, where they are the same at every
    /// wavelength ([`Spectrum::is_grey`]): read at every tentative collision, they are then
    /// not sampled from their spectra (the same bits).
    grey_sigma_t_unit: Option<f32>,
    grey_albedo: Option<f32>,
}

impl GridMedium {
    /// Validates `desc` and builds the majorant grid.
    pub fn new(desc: GridMediumDesc) -> Result<Self, String> {
        validate_non_negative("grid medium scale", desc.scale)?;
        validate_non_negative("grid medium sigma_n", desc.sigma_n)?;
        if !super::majorant::has_positive_extent(&desc.bounds) {
            return Err(format!(
                "grid medium bounds: expected a box of positive extent, got {:?}",
                desc.bounds
            ));
        }
        match &desc.sigma_t {
            GridSigmaT::Density { sigma_t, .. } => {
                validate_spectrum("grid medium sigma_t", sigma_t)?;
            }
            GridSigmaT::Rgb(_) => {}
        }
        match &desc.albedo {
            GridAlbedo::Constant(a) => {
                validate_spectrum("grid medium albedo", a)?;
                if a.max_value() > 1.0 + 1e-4 {
                    return Err(format!(
                        "grid medium albedo: expected values in [0, 1], max {}",
                        a.max_value()
                    ));
                }
            }
            GridAlbedo::Scalar(g) => {
                if g.max_value() > 1.0 + 1e-4 {
                    return Err(format!(
                        "grid medium albedo grid: expected values in [0, 1], max {}",
                        g.max_value()
                    ));
                }
            }
            GridAlbedo::Rgb(_) => {}
        }
        let majorant = match &desc.sigma_t {
            GridSigmaT::Density { density, .. } => {
                MajorantGrid::from_voxels(density, desc.majorant_res)?
            }
            // Bound every wavelength: max scale × max unit spectrum over each cell's voxels.
            GridSigmaT::Rgb(rgb) => MajorantGrid::from_cell_bound(
                desc.majorant_res,
                Bounds3::new(Vec3::ZERO, Vec3::ONE),
                |b| rgb.max_over(b),
            )?,
        };
        let b = desc.bounds;
        let unit_from_render = Transform::scale(b.diagonal().recip())
            .compose(&Transform::translate(-b.min))
            .compose(&desc.render_from_medium.inverse());
        let any_wl = SampledWavelengths::fixed([550.0; 4]);
        let grey_sigma_t_unit = match &desc.sigma_t {
            GridSigmaT::Density { sigma_t, .. } if sigma_t.is_grey() => {
                Some(desc.scale * sigma_t.sample(&any_wl)[0])
            }
            _ => None,
        };
        let grey_albedo = match &desc.albedo {
            GridAlbedo::Constant(a) if a.is_grey() => Some(a.sample(&any_wl)[0]),
            _ => None,
        };
        Ok(Self {
            desc,
            unit_from_render,
            majorant,
            grey_sigma_t_unit,
            grey_albedo,
        })
    }
    /// The description it was built from.
    #[must_use]
    pub fn desc(&self) -> &GridMediumDesc {
        &self.desc
    }
    /// The majorant grid (in units of density, or of the RGB σt's spectral maximum).
    #[must_use]
    pub fn majorant_grid(&self) -> &MajorantGrid {
        &self.majorant
    }
    /// Whether the medium emits.
    #[must_use]
    pub fn is_emissive(&self) -> bool {
        self.desc.emission.is_emissive()
    }
    /// Heap bytes of all grids plus the majorant grid.
    #[must_use]
    pub fn heap_bytes(&self) -> usize {
        let s = match &self.desc.sigma_t {
            GridSigmaT::Density { density, .. } => density.heap_bytes(),
            GridSigmaT::Rgb(g) => g.heap_bytes(),
        };
        let a = match &self.desc.albedo {
            GridAlbedo::Constant(_) => 0,
            GridAlbedo::Scalar(g) => g.heap_bytes(),
            GridAlbedo::Rgb(g) => g.heap_bytes(),
        };
        s + a + self.desc.emission.heap_bytes() + self.majorant.heap_bytes()
    }
    /// σt per unit density, or 1 for an RGB σt grid (whose values already carry the colour).
    fn sigma_t_unit(&self, wl: &SampledWavelengths) -> SampledSpectrum {
        if let Some(s) = self.grey_sigma_t_unit {
            return SampledSpectrum::splat(s);
        }
        match &self.desc.sigma_t {
            GridSigmaT::Density { sigma_t, .. } => self.desc.scale * sigma_t.sample(wl),
            GridSigmaT::Rgb(_) => SampledSpectrum::splat(self.desc.scale),
        }
    }
    /// σt at unit-cube point `u`.
    fn sigma_t_at(&self, u: Vec3, wl: &SampledWavelengths) -> SampledSpectrum {
        let f = self.desc.filter;
        match &self.desc.sigma_t {
            GridSigmaT::Density { density, .. } => density.lookup(u, f) * self.sigma_t_unit(wl),
            GridSigmaT::Rgb(g) => self.desc.scale * g.lookup(u, wl, f),
        }
    }
    /// Render-space point → unit cube of the grids, and whether the medium is there at all
    /// (outside the box a [`OutsideBounds::Vacuum`] medium is empty).
    fn to_unit(&self, p: Vec3) -> Option<Vec3> {
        let u = self.unit_from_render.point(p);
        let inside = u.cmpge(Vec3::ZERO).all() && u.cmple(Vec3::ONE).all();
        (inside || self.desc.outside != OutsideBounds::Vacuum).then_some(u)
    }
    /// σt at render-space point `p` (as [`Self::sample_point`]'s σa + σs).
    #[must_use]
    pub fn sigma_t_point(&self, p: Vec3, wl: &SampledWavelengths) -> SampledSpectrum {
        match self.to_unit(p) {
            Some(u) => self.sigma_t_at(u, wl),
            None => SampledSpectrum::ZERO,
        }
    }
    /// The coefficients at render-space point `p`.
    #[must_use]
    pub fn sample_point(&self, p: Vec3, wl: &SampledWavelengths) -> MediumProperties {
        let Some(u) = self.to_unit(p) else {
            return MediumProperties::default();
        };
        let f = self.desc.filter;
        let sigma_t = self.sigma_t_at(u, wl);
        let albedo = match (&self.desc.albedo, self.grey_albedo) {
            (_, Some(a)) => SampledSpectrum::splat(a),
            (GridAlbedo::Constant(a), None) => a.sample(wl),
            (GridAlbedo::Scalar(g), None) => SampledSpectrum::splat(g.lookup(u, f)),
            (GridAlbedo::Rgb(g), None) => g.lookup(u, wl, f),
        };
        let sigma_s = albedo * sigma_t;
        // Not clamped: where an RGB albedo grid's spectrum exceeds 1 (Mitsuba's unbounded
        // upsampling), σa < 0 keeps σt = σa + σs exact and σs = albedo·σt, as in Mitsuba.
        let sigma_a = sigma_t - sigma_s;
        MediumProperties {
            sigma_a,
            sigma_s,
            le: self.desc.emission.le(u, wl, f),
        }
    }
    /// DDA segments inside `bounds`; with [`OutsideBounds::Clamp`] also segments outside.
    #[must_use]
    pub fn majorants(&self, ray: &Ray, t_max: f32, wl: &SampledWavelengths) -> MajorantIter<'_> {
        // The majorant grid lives on the unit cube; map the ray there (t is unchanged).
        let ray_u = Ray::new(
            self.unit_from_render.point(ray.o),
            self.unit_from_render.vector(ray.d),
        );
        // Majorants per unit of t: per scene unit times |d| in render space.
        let len = ray.d.length();
        let unit = self.sigma_t_unit(wl) * len;
        let dda = self.majorant.dda_grid_space(&ray_u, t_max, unit);
        let sigma_n = SampledSpectrum::splat(self.desc.sigma_n * len);
        if self.desc.outside == OutsideBounds::Vacuum {
            return MajorantIter::dda(dda).with_null_density(sigma_n);
        }
        let (t0, t1) = dda.dda_range();
        let inside = t0 < t1;
        // Outside the box a clamped lookup reads boundary voxels, bounded by the global max.
        // Once every moving coordinate has left through its far side (t ≥ t_star) the
        // clamped point is fixed, so σt is constant and its exact value is the majorant
        // there: no endless null collisions on an infinite ray.
        let mut t_star = 0.0_f32;
        let mut u_star = ray_u.at(0.0);
        for a in 0..3 {
            if ray_u.d[a] != 0.0 {
                let far = if ray_u.d[a] > 0.0 { 1.0 } else { 0.0 };
                t_star = t_star.max((far - ray_u.o[a]) / ray_u.d[a]);
                u_star[a] = far;
            }
        }
        let global = self.majorant.global_max() * unit;
        let seg = |t_min: f32, t_max: f32, sigma_maj| {
            (t_min < t_max).then_some(MajorantSegment {
                t_min,
                t_max,
                sigma_maj,
            })
        };
        let head = if inside { seg(0.0, t0, global) } else { None };
        let t_far = if inside { t1 } else { 0.0 };
        let t_const = t_star.max(t_far).min(t_max);
        // Pad by a relative 1e-5: the interpolation weights along the ray differ by ulps.
        let exact = self.sigma_t_at(u_star, wl) * ray.d.length() * (1.0 + 1e-5);
        let tail = [seg(t_far, t_const, global), seg(t_const, t_max, exact)];
        MajorantIter::dda(dda.with_outside(head, tail)).with_null_density(sigma_n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Pcg32;

    /// The precomputed grey σt unit and albedo give the bits the spectra give, at random
    /// points and wavelengths; coloured spectra are not taken for grey.
    #[test]
    fn grey_coefficients_equal_the_sampled_spectra() {
        const N_POINTS: usize = 2000;
        let density = VoxelGrid::from_fn("blob", [8, 8, 8], |u| (u - 0.5).length()).unwrap();
        let grey = |v: f32, kind| Spectrum::from_rgb([v; 3], kind);
        let cases = [
            (Spectrum::Constant(1.0), grey(0.99, RgbKind::Albedo), true),
            (grey(2.5, RgbKind::Unbounded), Spectrum::Constant(0.7), true),
            (
                Spectrum::from_rgb([1.0, 2.0, 3.0], RgbKind::Unbounded),
                Spectrum::from_rgb([0.9, 0.5, 0.2], RgbKind::Albedo),
                false,
            ),
        ];
        let mut rng = Pcg32::new(31, 0);
        for (k, (sigma_t, albedo, is_grey)) in cases.into_iter().enumerate() {
            let mut desc = GridMediumDesc::new(
                GridSigmaT::Density {
                    density: density.clone(),
                    sigma_t,
                },
                GridAlbedo::Constant(albedo),
            );
            desc.scale = 3.0;
            let m = GridMedium::new(desc).unwrap();
            assert_eq!(m.grey_sigma_t_unit.is_some(), is_grey, "case {k}");
            assert_eq!(m.grey_albedo.is_some(), is_grey, "case {k}");
            let slow = GridMedium {
                grey_sigma_t_unit: None,
                grey_albedo: None,
                ..m.clone()
            };
            for _ in 0..N_POINTS {
                let p = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform());
                let wl = SampledWavelengths::sample_visible(rng.uniform());
                let (a, b) = (m.sample_point(p, &wl), slow.sample_point(p, &wl));
                for i in 0..4 {
                    assert_eq!(a.sigma_a[i].to_bits(), b.sigma_a[i].to_bits(), "case {k}");
                    assert_eq!(a.sigma_s[i].to_bits(), b.sigma_s[i].to_bits(), "case {k}");
                }
            }
        }
    }
}
