//! Medium tests: majorants bound σt everywhere (fixed-seed property tests), DDA segments tile
//! the ray (or skip only empty space), `.vol` reading against the Mitsuba test data, validation errors, memory.

use super::*;
use crate::math::{Bounds3, Ray, Transform};
use crate::sampling::Pcg32;
use crate::spectrum::{RgbKind, SampledWavelengths, Spectrum};
use glam::Vec3;
use std::path::PathBuf;

/// Fixed seed of the property tests.
const SEED: u64 = 0x006d_6564_6961;
/// Random rays per property test.
const N_RAYS: usize = 300;
/// Random points per majorant segment.
const N_POINTS_PER_SEGMENT: usize = 4;
/// Relative tolerance of `.vol` statistics against the README's 4-digit values.
const VOL_MEAN_TOL: f32 = 1e-3;
/// Agreement with Mitsuba 3.9.1 `gridvolume` lookups (float32 rounding).
const MITSUBA_LOOKUP_TOL: f32 = 1e-4;

fn wl() -> SampledWavelengths {
    SampledWavelengths::fixed([400.0, 500.0, 600.0, 700.0])
}

fn data_dir() -> PathBuf {
    crate::peer_data_dir().join("tests/scenes/participating_media/textures")
}

/// Loads a Mitsuba test grid, or `None` with a skip message if the data is absent.
fn mitsuba_vol(name: &str) -> Option<VolData> {
    let p = data_dir().join(name);
    if !p.exists() {
        eprintln!("SKIP: Mitsuba test grid {} not found", p.display());
        return None;
    }
    Some(read_vol(&p).unwrap())
}

fn random_ray(rng: &mut Pcg32, lo: f32, hi: f32) -> Ray {
    let o = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * (hi - lo) + lo;
    let d = crate::sampling::sample_uniform_sphere(rng.uniform2());
    Ray::new(o, d)
}

/// Over random rays, the majorant segments must (a) come in order without overlap, (b) bound
/// σt at random points inside them, at every wavelength, and (c) leave out only parts of
/// `[0, t_max]` where σt = 0 (skipped empty cells, space outside the medium), checked at
/// random points of every gap.
fn check_majorants(name: &str, m: &Medium, lo: f32, hi: f32, t_max: f32) -> usize {
    let mut rng = Pcg32::new(SEED, 11);
    let mut checked = 0;
    for _ in 0..N_RAYS {
        let ray = random_ray(&mut rng, lo, hi);
        let mut prev_end = 0.0_f32;
        let check_gap = |rng: &mut Pcg32, t0: f32, t1: f32| {
            for _ in 0..N_POINTS_PER_SEGMENT {
                let t = t0 + rng.uniform() * (t1.min(1e3) - t0);
                let sigma_t = m.sample_point(ray.at(t), &wl()).sigma_t();
                assert!(
                    sigma_t.is_zero(),
                    "{name}: σt {sigma_t:?} > 0 at t {t}, in a gap [{t0}, {t1}] of the segments"
                );
            }
        };
        for seg in m.majorants(&ray, t_max, &wl()) {
            assert!(seg.t_min < seg.t_max, "{name}: empty segment {seg:?}");
            assert!(seg.t_max <= t_max, "{name}: segment past t_max {seg:?}");
            assert!(
                seg.t_min >= prev_end,
                "{name}: {seg:?} overlaps the previous segment (ending at {prev_end})"
            );
            // A gap: shrink it by a relative 1e-5 so that cell-edge rounding does not count.
            let pad = 1e-5 * seg.t_min.abs().max(1.0);
            if seg.t_min - prev_end > 2.0 * pad {
                check_gap(&mut rng, prev_end + pad, seg.t_min - pad);
            }
            for _ in 0..N_POINTS_PER_SEGMENT {
                let t = seg.t_min + rng.uniform() * (seg.t_max.min(1e3) - seg.t_min);
                let sigma_t = m.sample_point(ray.at(t), &wl()).sigma_t();
                for i in 0..4 {
                    assert!(
                        sigma_t[i] <= seg.sigma_maj[i] * (1.0 + 1e-5) + 1e-6,
                        "{name}: σt {} > σ_maj {} at t {t} λ{i} ({seg:?})",
                        sigma_t[i],
                        seg.sigma_maj[i]
                    );
                }
                checked += 1;
            }
            prev_end = seg.t_max;
        }
        if prev_end < t_max {
            let pad = 1e-5 * prev_end.abs().max(1.0);
            check_gap(&mut rng, prev_end + pad, t_max);
        }
    }
    assert!(
        checked > N_RAYS,
        "{name}: too few segments checked ({checked})"
    );
    checked
}

fn unit() -> Bounds3 {
    Bounds3::new(Vec3::ZERO, Vec3::ONE)
}

fn noise(basis: NoiseBasis) -> Medium {
    let n = FbmNoise::new(basis, 4.0, 5, 2.0, 0.5, 0.1, 42).unwrap();
    let m = ProceduralMedium::new(
        Density::Noise(n),
        Spectrum::Constant(1.0),
        Spectrum::Constant(2.0),
        1.0,
        unit(),
        Transform::translate(Vec3::new(0.2, -0.1, 0.0)),
        // 8³ rather than 16³ keeps the (dense-sampled) majorant build fast in tests.
        [8, 8, 8],
    )
    .unwrap();
    Medium::Procedural(m)
}

#[test]
fn majorants_bound_procedural_media() {
    for (name, m) in [
        ("perlin fbm", noise(NoiseBasis::Perlin)),
        ("worley fbm", noise(NoiseBasis::Worley)),
    ] {
        check_majorants(name, &m, -0.3, 1.3, 3.0);
    }
    let plasma = Plasma::new(5, 0.6, 9).unwrap();
    let m = ProceduralMedium::new(
        Density::Plasma(plasma),
        Spectrum::Constant(3.0),
        Spectrum::Constant(1.0),
        2.0,
        unit(),
        Transform::IDENTITY,
        [8, 12, 16],
    )
    .unwrap();
    check_majorants("plasma", &Medium::Procedural(m), -0.3, 1.3, 3.0);
    let fog = HeightFog::new(2.0, -1.5, Vec3::new(0.3, 1.0, 0.1)).unwrap();
    let b = Bounds3::new(Vec3::splat(-2.0), Vec3::splat(2.0));
    let m = ProceduralMedium::new(
        Density::HeightFog(fog),
        Spectrum::Constant(1.0),
        Spectrum::Constant(1.0),
        1.0,
        b,
        Transform::rotate(Vec3::X, 30.0),
        DEFAULT_MAJORANT_RES,
    )
    .unwrap();
    check_majorants("height fog", &Medium::Procedural(m), -2.5, 2.5, 6.0);
}

#[test]
fn procedural_majorants_are_not_vacuous() {
    // A bound that is always the global cap would be correct but useless: the Worley grid's
    // mean cell bound must sit well below its global maximum.
    let Medium::Procedural(m) = noise(NoiseBasis::Worley) else {
        unreachable!()
    };
    let g = m.majorant_grid();
    let [x, y, z] = g.res();
    let mean = (0..x * y * z)
        .map(|i| g.cell(i % x, (i / x) % y, i / (x * y)))
        .sum::<f32>()
        / (x * y * z) as f32;
    println!(
        "worley majorant: mean cell {mean}, global {}",
        g.global_max()
    );
    assert!(mean < 0.9 * g.global_max());
}

fn sigmat_medium(outside: OutsideBounds, filter: Filter) -> Option<Medium> {
    let vol = mitsuba_vol("sigmat.vol")?;
    let sigma_t = GridSigmaT::from_vol(&vol, Spectrum::Constant(1.0), "sigmat.vol").unwrap();
    let albedo = GridAlbedo::from_vol(&mitsuba_vol("albedo.vol")?, "albedo.vol").unwrap();
    let mut desc = GridMediumDesc::new(sigma_t, albedo);
    desc.scale = 5.0;
    desc.outside = outside;
    desc.filter = filter;
    // The Mitsuba scenes' to_world: scale 1.5 then translate −0.5.
    desc.render_from_medium =
        Transform::translate(Vec3::splat(-0.5)).compose(&Transform::scale(Vec3::splat(1.5)));
    Some(Medium::Grid(GridMedium::new(desc).unwrap()))
}

#[test]
fn majorants_bound_grid_media() {
    for outside in [OutsideBounds::Clamp, OutsideBounds::Vacuum] {
        for filter in [Filter::Trilinear, Filter::Nearest] {
            if let Some(m) = sigmat_medium(outside, filter) {
                check_majorants(
                    &format!("sigmat {outside:?} {filter:?}"),
                    &m,
                    -1.0,
                    1.5,
                    4.0,
                );
            }
        }
    }
    // Chromatic σt: an RGB σt grid (Mitsuba's hetero_spectral_sigmat) must bound every λ.
    if let Some(vol) = mitsuba_vol("albedo.vol") {
        let sigma_t = GridSigmaT::from_vol(&vol, Spectrum::Constant(1.0), "albedo.vol").unwrap();
        let mut desc = GridMediumDesc::new(sigma_t, GridAlbedo::Constant(Spectrum::Constant(0.99)));
        desc.scale = 2.0;
        desc.majorant_res = [5, 7, 9];
        let m = Medium::Grid(GridMedium::new(desc).unwrap());
        check_majorants("rgb sigma_t", &m, -0.5, 1.5, 3.0);
    }
}

#[test]
fn clamp_mode_tiles_whole_ray_and_ends_exactly() {
    let Some(m) = sigmat_medium(OutsideBounds::Clamp, Filter::Trilinear) else {
        return;
    };
    let mut rng = Pcg32::new(SEED, 5);
    for _ in 0..N_RAYS {
        let ray = random_ray(&mut rng, -2.0, 2.5);
        let segs: Vec<_> = m.majorants(&ray, f32::INFINITY, &wl()).collect();
        assert_eq!(segs[0].t_min, 0.0);
        assert_eq!(segs.last().unwrap().t_max, f32::INFINITY);
        // The infinite tail has the exact (constant) σt there, so it cannot loop forever on
        // null collisions: check it against a far point.
        let tail = segs.last().unwrap();
        let far = m.sample_point(ray.at(1e4), &wl()).sigma_t();
        assert!(
            (tail.sigma_maj[0] - far[0]).abs() <= 1e-4 * far[0].max(1.0),
            "{tail:?} vs {far:?}"
        );
    }
}

#[test]
fn dda_segments_tile_the_box_exactly_in_order() {
    let g = MajorantGrid::from_cell_bound(
        [7, 5, 16],
        Bounds3::new(Vec3::new(-1.0, 0.0, 2.0), Vec3::new(2.0, 1.0, 3.0)),
        |b| b.centroid().length(),
    )
    .unwrap();
    let mut rng = Pcg32::new(SEED, 9);
    let mut axis_aligned = 0;
    for k in 0..2000 {
        let mut ray = random_ray(&mut rng, -2.0, 4.0);
        if k % 10 == 0 {
            // Axis-aligned directions exercise the 1/0 = ∞ crossings.
            ray.d = [Vec3::X, -Vec3::Y, Vec3::Z][k % 3];
            axis_aligned += 1;
        }
        // The DDA runs in grid space, the box mapped to [0, 1]³ (t is the same there).
        let (b, unit) = (g.bounds(), Bounds3::new(Vec3::ZERO, Vec3::ONE));
        let d_g = ray.d / b.diagonal();
        let Some((t0, t1)) = unit.intersect((ray.o - b.min) / b.diagonal(), d_g.recip(), 10.0)
        else {
            assert_eq!(g.dda(&ray, 10.0, SampledSpectrum::ONE).count(), 0);
            continue;
        };
        let segs: Vec<_> = g.dda(&ray, 10.0, SampledSpectrum::ONE).collect();
        let t1 = t1.min(10.0);
        if t0 >= t1 {
            assert!(segs.is_empty());
            continue;
        }
        assert_eq!(segs[0].t_min, t0);
        assert_eq!(segs.last().unwrap().t_max, t1);
        assert!(
            segs.len() <= 7 + 5 + 16,
            "a ray crosses at most Σres cells, got {}",
            segs.len()
        );
        for w in segs.windows(2) {
            assert_eq!(w[0].t_max, w[1].t_min);
            assert!(w[0].t_min <= w[0].t_max);
        }
        // Each segment's majorant is the cell containing its midpoint (robust to edge ties).
        for s in &segs {
            let mid = ray.at(0.5 * (s.t_min + s.t_max));
            assert_eq!(s.sigma_maj[0], g.lookup(mid), "segment {s:?}");
        }
    }
    assert!(axis_aligned > 0);
}

#[test]
fn vol_reader_matches_mitsuba_test_data() {
    let Some(s) = mitsuba_vol("sigmat.vol") else {
        return;
    };
    assert_eq!((s.res, s.channels), ([16, 16, 16], 1));
    assert_eq!(s.bbox, unit());
    let mean = s.data.iter().sum::<f32>() / s.data.len() as f32;
    let (lo, hi) = s
        .data
        .iter()
        .fold((f32::MAX, f32::MIN), |(a, b), &x| (a.min(x), b.max(x)));
    assert!((mean - 0.6092).abs() < VOL_MEAN_TOL, "sigmat mean {mean}");
    assert!(
        lo >= 0.0 && (hi - 5.0).abs() < 1e-6,
        "sigmat range {lo}..{hi}"
    );
    let Some(a) = mitsuba_vol("albedo.vol") else {
        return;
    };
    assert_eq!((a.res, a.channels), ([16, 16, 16], 3));
    for (c, want) in [0.8039, 0.2486, 0.1535].iter().enumerate() {
        let ch = a.channel(c);
        let mean = ch.iter().sum::<f32>() / ch.len() as f32;
        assert!(
            (mean - want).abs() < VOL_MEAN_TOL,
            "albedo channel {c} mean {mean} vs {want}"
        );
    }
    // Round trip through the encoder.
    assert_eq!(parse_vol(&encode_vol(&a), "roundtrip").unwrap(), a);
}

#[test]
fn grid_lookup_matches_mitsuba_gridvolume() {
    // Reference: Mitsuba 3.9.1 scalar_rgb, gridvolume(sigmat.vol).eval_1 at these points
    // (trilinear, clamp, cell-centred: Mitsuba interpolates around u·res − ½).
    const REF: [([f32; 3], f32); 10] = [
        ([0.173, 0.280, 0.857], 0.001362),
        ([0.712, 0.369, 0.299], 0.016510),
        ([0.618, 0.124, 0.707], 0.103294),
        ([1.030, 0.198, 1.039], 0.068412),
        ([0.701, 0.015, 0.430], 0.0),
        ([0.964, 0.737, 0.292], 1.740035),
        ([0.781, 0.164, -0.002], 0.000193),
        ([0.092, 0.308, 0.458], 0.310810),
        ([0.03125, 0.03125, 0.03125], 0.420_735_5),
        ([0.31, 0.72, 0.49], 0.066_438_51),
    ];
    let Some(s) = mitsuba_vol("sigmat.vol") else {
        return;
    };
    let g = VoxelGrid::new("sigmat.vol", s.res, s.data).unwrap();
    for (p, want) in REF {
        let got = g.lookup(Vec3::from(p), Filter::Trilinear);
        assert!(
            (got - want).abs() < MITSUBA_LOOKUP_TOL,
            "at {p:?}: {got} vs Mitsuba {want}"
        );
    }
}

#[test]
fn sample_point_follows_mitsuba_semantics() {
    let Some(m) = sigmat_medium(OutsideBounds::Clamp, Filter::Trilinear) else {
        return;
    };
    let vol = mitsuba_vol("sigmat.vol").unwrap();
    let g = VoxelGrid::new("sigmat.vol", vol.res, vol.data).unwrap();
    // Render point p ↔ unit-cube u = (p + 0.5)/1.5; σt = 5·density; σs = albedo·σt.
    let p = Vec3::new(0.2, 0.4, -0.1);
    let u = (p + 0.5) / 1.5;
    let mp = m.sample_point(p, &wl());
    let want = 5.0 * g.lookup(u, Filter::Trilinear);
    assert!((mp.sigma_t()[0] - want).abs() < 1e-5 * want.max(1.0));
    assert!(mp.sigma_s[0] <= mp.sigma_t()[0] && mp.sigma_a[0] >= 0.0);
    // Clamp: below −0.5 the edge voxels extend (the Mitsuba container sticks out).
    let out = m.sample_point(Vec3::new(-0.7, 0.4, -0.1), &wl()).sigma_t()[0];
    let edge = 5.0 * g.lookup(Vec3::new(0.0, u.y, u.z), Filter::Trilinear);
    assert!((out - edge).abs() < 1e-5);
}

#[test]
fn loader_errors_are_clear() {
    let good = VolData {
        res: [2, 2, 2],
        channels: 1,
        bbox: unit(),
        data: vec![0.5; 8],
    };
    let bytes = encode_vol(&good);
    let e = parse_vol(&bytes[..bytes.len() - 4], "cut.vol").unwrap_err();
    assert!(e.contains("cut.vol") && e.contains("truncated"), "{e}");
    let e = parse_vol(&bytes[..20], "short.vol").unwrap_err();
    assert!(e.contains("truncated .vol header"), "{e}");
    let mut bad = bytes.clone();
    bad[0] = b'X';
    let e = parse_vol(&bad, "magic.vol").unwrap_err();
    assert!(e.contains("magic"), "{e}");
    let mut bad = bytes.clone();
    bad[20] = 2;
    assert!(parse_vol(&bad, "ch.vol").unwrap_err().contains("1, 3 or 6"));
    let e = read_vol(std::path::Path::new("/nonexistent/grid.vol")).unwrap_err();
    assert!(e.contains("/nonexistent/grid.vol"), "{e}");
    // Raw float32 with the wrong size.
    let dir = std::env::temp_dir().join(format!("turbida-media-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let raw = dir.join("g.raw");
    std::fs::write(&raw, vec![0u8; 4 * 7]).unwrap();
    assert!(
        read_raw_f32(&raw, [2, 2, 2], 1)
            .unwrap_err()
            .contains("needs 32 bytes")
    );
    std::fs::write(&raw, 1.5f32.to_le_bytes().repeat(8)).unwrap();
    assert_eq!(read_raw_f32(&raw, [2, 2, 2], 1).unwrap().data, vec![1.5; 8]);
    std::fs::remove_dir_all(&dir).ok();
    // Coefficients.
    let e =
        HomogeneousMedium::from_sigma_a_s(Spectrum::Constant(1.0), Spectrum::Constant(1.0), -2.0)
            .unwrap_err();
    assert!(e.contains("scale") && e.contains("-2"), "{e}");
    let e = HomogeneousMedium::from_sigma_t_albedo(
        Spectrum::Constant(f32::NAN),
        Spectrum::Constant(0.5),
        1.0,
    )
    .unwrap_err();
    assert!(e.contains("sigma_t") && e.contains("NaN"), "{e}");
    let e = VoxelGrid::new("density", [2, 2, 2], vec![1.0; 7]).unwrap_err();
    assert!(e.contains("needs 8 values, got 7"), "{e}");
    let mut d = vec![1.0; 8];
    d[3] = f32::NAN;
    assert!(
        VoxelGrid::new("density", [2, 2, 2], d)
            .unwrap_err()
            .contains("voxel 3")
    );
    assert!(
        VoxelGrid::new("density", [2, 2, 2], vec![-1.0; 8])
            .unwrap_err()
            .contains(">= 0")
    );
    assert!(RgbGrid::from_rgb("albedo", [1, 1, 1], &[0.5, -0.1, 0.2], RgbKind::Albedo).is_err());
    let grid = VoxelGrid::new("density", [2, 2, 2], vec![1.0; 8]).unwrap();
    let mut desc = GridMediumDesc::new(
        GridSigmaT::Density {
            density: grid,
            sigma_t: Spectrum::Constant(1.0),
        },
        GridAlbedo::Constant(Spectrum::Constant(0.5)),
    );
    desc.scale = f32::NAN;
    assert!(GridMedium::new(desc).unwrap_err().contains("scale"));
    let six = VolData {
        res: [1, 1, 1],
        channels: 6,
        bbox: unit(),
        data: vec![0.1; 6],
    };
    assert!(
        GridSigmaT::from_vol(&six, Spectrum::Constant(1.0), "six.vol")
            .unwrap_err()
            .contains("1 or 3")
    );
    assert!(FbmNoise::new(NoiseBasis::Perlin, 0.0, 4, 2.0, 0.5, 0.0, 1).is_err());
    assert!(HeightFog::new(1.0, 1.0, Vec3::ZERO).is_err());
    assert!(Plasma::new(9, 0.5, 1).is_err());
}

#[test]
fn emission_follows_pbrt_and_is_reported() {
    let temp = VoxelGrid::new("temperature", [1, 1, 1], vec![1500.0]).unwrap();
    let e = Emission::temperature(temp, 0.0, 1.0, 2.0).unwrap();
    assert!(e.is_emissive());
    let le = e.le(Vec3::splat(0.5), &wl(), Filter::Trilinear);
    assert_eq!(
        le,
        Spectrum::Blackbody {
            temperature: 1500.0,
            scale: 2.0
        }
        .sample(&wl())
    );
    let cold = Emission::temperature(
        VoxelGrid::new("t", [1, 1, 1], vec![50.0]).unwrap(),
        0.0,
        1.0,
        1.0,
    )
    .unwrap();
    assert!(!cold.is_emissive());
    assert!(cold.le(Vec3::ZERO, &wl(), Filter::Trilinear).is_zero());
    let h =
        HomogeneousMedium::from_sigma_a_s(Spectrum::Constant(1.0), Spectrum::Constant(0.0), 1.0)
            .unwrap();
    assert!(!Medium::Homogeneous(h.clone()).is_emissive());
    let h = h.with_emission(Spectrum::Constant(3.0)).unwrap();
    assert!(Medium::Homogeneous(h.clone()).is_emissive());
    assert_eq!(
        Medium::Homogeneous(h).sample_point(Vec3::ZERO, &wl()).le,
        SampledSpectrum::splat(3.0)
    );
}

/// Only a homogeneous medium without a null density has no null collisions (the volume
/// path tracer then bounds its surface query by the first collision): its majorant is σt at
/// every wavelength.
#[test]
fn null_collisions_only_where_the_majorant_exceeds_sigma_t() {
    const N_FLIGHTS: usize = 2_000;
    let h = HomogeneousMedium::from_sigma_t_albedo(
        Spectrum::from_rgb([1.0, 3.0, 0.5], crate::spectrum::RgbKind::Unbounded),
        Spectrum::Constant(0.8),
        2.0,
    )
    .unwrap();
    let plain = Medium::Homogeneous(h.clone());
    assert!(!plain.has_null_collisions());
    assert!(Medium::Homogeneous(h.with_null_density(0.5).unwrap()).has_null_collisions());
    assert!(noise(NoiseBasis::Perlin).has_null_collisions());
    let mut rng = Pcg32::new(SEED, 21);
    for _ in 0..N_FLIGHTS {
        let w = crate::spectrum::SampledWavelengths::sample_visible(rng.uniform());
        let ray = random_ray(&mut rng, -1.0, 1.0);
        for seg in plain.majorants(&ray, 10.0, &w) {
            let p = ray.at(0.5 * (seg.t_min + seg.t_max.min(10.0)));
            let sigma_t = plain.sample_point(p, &w).sigma_t();
            // Equal up to the rounding of σt·|d| (|d| = 1 ± 1 ulp).
            let (st, sm) = (sigma_t[0], seg.sigma_maj[0]);
            assert!(
                (st - sm).abs() <= 1e-5 * sm,
                "σt {st} < σ_maj {sm}: null collisions"
            );
        }
    }
}

#[test]
fn fire_is_red_not_blue() {
    let e = Emission::temperature(
        VoxelGrid::new("t", [1, 1, 1], vec![1500.0]).unwrap(),
        0.0,
        1.0,
        1.0,
    )
    .unwrap();
    let le = e.le(Vec3::ZERO, &wl(), Filter::Trilinear);
    // 1500 K peaks near 1.9 µm: radiance rises steeply through the visible.
    assert!(le[3] > 10.0 * le[0], "{le:?}");
}

#[test]
fn memory_of_a_256_cubed_grid_medium() {
    const RES: usize = 256;
    let density = VoxelGrid::from_fn("density", [RES; 3], |u| u.x * u.y).unwrap();
    let desc = GridMediumDesc::new(
        GridSigmaT::Density {
            density,
            sigma_t: Spectrum::Constant(1.0),
        },
        GridAlbedo::Constant(Spectrum::Constant(0.8)),
    );
    let m = GridMedium::new(desc).unwrap();
    let grid_bytes = RES * RES * RES * 4;
    let majorant_bytes = m.majorant_grid().heap_bytes();
    println!(
        "256³ grid medium: grid {grid_bytes} B ({} MiB) + majorant {majorant_bytes} B = {} B",
        grid_bytes >> 20,
        m.heap_bytes()
    );
    // 16³ f32 bounds plus their u8 empty-space distances.
    assert_eq!(majorant_bytes, 16 * 16 * 16 * (4 + 1));
    assert_eq!(m.heap_bytes(), grid_bytes + majorant_bytes);
}

/// Mitsuba 3.9.1 `scalar_spectral` `gridvolume` on `albedo.vol` (3 channels, raw = false):
/// voxel (x 5, y 7, z 3) = RGB (1, 0, 0.40399) evaluates to 1.8136 at 400 nm (unbounded
/// upsampling, scale 2·max), its +x neighbour (0.47539, 0, 0) to 0.0066021, and the point 0.3
/// of a voxel towards that neighbour to 1.07323 — the interpolated scale times the
/// interpolated unit spectrum, (0.7·2 + 0.3·0.95077)·(0.7·0.90680 + 0.3·0.0069438). Our
/// table is fitted independently, hence the tolerance.
#[test]
fn rgb_grid_interpolates_like_mitsuba_gridvolume() {
    let rgb = [1.0, 0.0, 0.403_985_5, 0.475_387_1, 0.0, 0.0];
    let g = RgbGrid::from_rgb("albedo", [2, 1, 1], &rgb, RgbKind::Unbounded).unwrap();
    let wl = SampledWavelengths::fixed([400.0, 450.0, 500.0, 550.0]);
    let at = |t: f32| g.lookup(Vec3::new((0.5 + t) / 2.0, 0.5, 0.5), &wl, Filter::Trilinear)[0];
    let close = |got: f32, want: f32, tol: f32| {
        assert!(
            (got / want - 1.0).abs() < tol,
            "got {got}, Mitsuba 3.9.1 gives {want}"
        );
    };
    close(at(0.0), 1.813_596, 0.03);
    close(at(0.3), 1.073_226, 0.03);
    close(at(0.5), 0.674_061, 0.03);
    // Interpolating the spectra instead would give 1.2715 at t = 0.3 (pbrt-v4), and upsampling
    // the interpolated RGB 1.4913: both far outside the tolerance.
    // The majorant bound holds everywhere, at every wavelength.
    let m = g.max_over(Bounds3::new(Vec3::ZERO, Vec3::ONE));
    let mut rng = Pcg32::new(7, 1);
    for _ in 0..2000 {
        let u = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform());
        let wl = SampledWavelengths::sample_visible(rng.uniform());
        let v = g.lookup(u, &wl, Filter::Trilinear);
        assert!(
            v.max_component() <= m * (1.0 + 1e-5),
            "{v:?} > majorant {m}"
        );
    }
}

/// Mitsuba's spectral `gridvolume` upsamples a 3-channel *albedo* grid as unbounded too, so a
/// voxel (1, 0, 0.404) has albedo 1.81 at 400 nm; σt must stay σa + σs (σa < 0 there).
#[test]
fn rgb_albedo_grid_is_unbounded_and_keeps_sigma_t() {
    let vol = VolData {
        res: [1, 1, 1],
        channels: 3,
        bbox: Bounds3::new(Vec3::ZERO, Vec3::ONE),
        data: vec![1.0, 0.0, 0.403_985_5],
    };
    let albedo = GridAlbedo::from_vol(&vol, "albedo").unwrap();
    let sigma_t = GridSigmaT::Density {
        density: VoxelGrid::new("d", [1, 1, 1], vec![2.0]).unwrap(),
        sigma_t: Spectrum::Constant(1.0),
    };
    let m = GridMedium::new(GridMediumDesc::new(sigma_t, albedo)).unwrap();
    let wl = SampledWavelengths::fixed([400.0, 450.0, 500.0, 550.0]);
    let mp = m.sample_point(Vec3::splat(0.5), &wl);
    let a = mp.sigma_s[0] / 2.0;
    assert!(
        (a / 1.813_596 - 1.0).abs() < 0.03,
        "albedo at 400 nm {a}, Mitsuba 1.8136"
    );
    for k in 0..4 {
        assert!((mp.sigma_t()[k] - 2.0).abs() < 1e-5, "{:?}", mp.sigma_t());
    }
}

/// A sparse majorant grid: cells are empty except a few blobs.
fn sparse_grid() -> MajorantGrid {
    MajorantGrid::from_cell_bound(
        [16, 12, 9],
        Bounds3::new(Vec3::new(-1.0, 0.0, 2.0), Vec3::new(2.0, 1.0, 3.0)),
        |b| {
            let c = b.centroid();
            let blob = |q: Vec3, r: f32| f32::from(u8::from((c - q).length() < r));
            blob(Vec3::new(0.0, 0.5, 2.5), 0.3) + 2.0 * blob(Vec3::new(1.5, 0.2, 2.2), 0.2)
        },
    )
    .unwrap()
}

#[test]
fn empty_distance_is_the_chebyshev_distance_to_the_nearest_non_empty_cell() {
    let g = sparse_grid();
    let [nx, ny, nz] = g.res();
    let full: Vec<[usize; 3]> = (0..nz)
        .flat_map(|z| (0..ny).flat_map(move |y| (0..nx).map(move |x| [x, y, z])))
        .filter(|&[x, y, z]| g.cell(x, y, z) > 0.0)
        .collect();
    assert!(!full.is_empty() && full.len() < nx * ny * nz / 4);
    for z in 0..nz {
        for y in 0..ny {
            for x in 0..nx {
                // Brute force over every non-empty cell.
                let want = full
                    .iter()
                    .map(|q| x.abs_diff(q[0]).max(y.abs_diff(q[1])).max(z.abs_diff(q[2])))
                    .min()
                    .unwrap();
                assert_eq!(
                    usize::from(g.empty_distance(x, y, z)),
                    want,
                    "cell {x} {y} {z}"
                );
            }
        }
    }
}

#[test]
fn dda_skipping_empty_cells_yields_exactly_the_non_empty_segments() {
    let g = sparse_grid();
    let mut rng = Pcg32::new(SEED, 13);
    let mut skipped_some = 0;
    for k in 0..3000 {
        let mut ray = random_ray(&mut rng, -2.0, 4.0);
        if k % 10 == 0 {
            ray.d = [Vec3::X, -Vec3::Y, Vec3::Z][k % 3];
        }
        let all: Vec<_> = g
            .dda(&ray, 10.0, SampledSpectrum::ONE)
            .keep_empty_cells()
            .filter(|s| !s.sigma_maj.is_zero())
            .collect();
        let skip: Vec<_> = g.dda(&ray, 10.0, SampledSpectrum::ONE).collect();
        assert_eq!(all.len(), skip.len(), "ray {ray:?}: {all:?} vs {skip:?}");
        for (a, b) in all.iter().zip(&skip) {
            // The same cells; the jump computes crossing times by multiplication rather than
            // by repeated addition, so the edges agree to rounding.
            let tol = 1e-5 * a.t_max.abs().max(1.0);
            assert_eq!(a.sigma_maj, b.sigma_maj, "ray {ray:?}");
            assert!((a.t_min - b.t_min).abs() <= tol, "{a:?} vs {b:?}");
            assert!((a.t_max - b.t_max).abs() <= tol, "{a:?} vs {b:?}");
        }
        skipped_some += usize::from(
            g.dda(&ray, 10.0, SampledSpectrum::ONE)
                .keep_empty_cells()
                .count()
                > skip.len(),
        );
    }
    assert!(
        skipped_some > 100,
        "too few rays crossed empty cells: {skipped_some}"
    );
}

#[test]
fn a_null_density_keeps_the_empty_cells_of_a_grid_medium() {
    // One voxel of density in a 16³ grid: with sigma_n the majorant is > 0 everywhere inside
    // the box, so the segments must tile it (emission is estimated at null collisions too).
    let mut data = vec![0.0; 16 * 16 * 16];
    data[(8 * 16 + 8) * 16 + 8] = 1.0;
    let density = VoxelGrid::new("one voxel", [16; 3], data).unwrap();
    let sigma_t = GridSigmaT::Density {
        density,
        sigma_t: Spectrum::Constant(1.0),
    };
    let mut desc = GridMediumDesc::new(sigma_t, GridAlbedo::Constant(Spectrum::Constant(0.5)));
    let sparse = Medium::Grid(GridMedium::new(desc.clone()).unwrap());
    desc.sigma_n = 0.25;
    let padded = Medium::Grid(GridMedium::new(desc).unwrap());
    let ray = Ray::new(
        Vec3::new(-1.0, 0.1, 0.2),
        Vec3::new(1.0, 0.05, 0.02).normalize(),
    );
    let (t0, t1) = unit().intersect(ray.o, ray.d.recip(), 10.0).unwrap();
    let segs: Vec<_> = padded.majorants(&ray, 10.0, &wl()).collect();
    assert!((segs[0].t_min - t0).abs() < 1e-6 && (segs.last().unwrap().t_max - t1).abs() < 1e-5);
    for w in segs.windows(2) {
        assert_eq!(w[0].t_max, w[1].t_min);
    }
    assert!(
        segs.iter().all(|s| s.sigma_maj[0] >= 0.25 * (1.0 - 1e-6)),
        "{segs:?}"
    );
    // Without sigma_n this ray (far from the voxel) crosses only empty cells.
    assert_eq!(sparse.majorants(&ray, 10.0, &wl()).count(), 0);
}

/// Points per medium at which `sigma_t_point` is compared with `sample_point`.
const SIGMA_T_POINTS: usize = 2000;

#[test]
fn sigma_t_point_is_the_sigma_t_of_sample_point() {
    let mut media = vec![
        noise(NoiseBasis::Perlin),
        Medium::Homogeneous(
            HomogeneousMedium::from_sigma_t_albedo(
                Spectrum::from_rgb([0.9, 0.4, 0.1], RgbKind::Unbounded),
                Spectrum::from_rgb([0.8, 0.5, 0.3], RgbKind::Albedo),
                3.0,
            )
            .unwrap(),
        ),
    ];
    // With the Mitsuba test data: a σt grid with an albedo grid, outside = vacuum.
    media.extend(sigmat_medium(OutsideBounds::Vacuum, Filter::Trilinear));
    let wl = wl();
    let mut rng = Pcg32::new(0x5167, 4);
    for (k, m) in media.iter().enumerate() {
        let mut nonzero = 0;
        for _ in 0..SIGMA_T_POINTS {
            let p = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 2.0 - 0.5;
            let want = m.sample_point(p, &wl).sigma_t();
            let got = m.sigma_t_point(p, &wl);
            for i in 0..4 {
                // σa + σs rounds once more than σt itself.
                assert!(
                    (got[i] - want[i]).abs() <= 1e-6 * want[i].abs().max(1e-3),
                    "medium {k} at {p}: {got:?} vs {want:?}"
                );
            }
            nonzero += usize::from(!got.is_zero());
        }
        println!("medium {k}: {nonzero} of {SIGMA_T_POINTS} points with σt > 0");
        assert!(
            nonzero > SIGMA_T_POINTS / 100,
            "medium {k}: too few non-zero points"
        );
    }
}
