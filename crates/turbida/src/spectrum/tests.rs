//! Tests pinning the colour conventions: Y normalisation, D65 white, RGB round trips and the
//! unbiasedness of the Monte Carlo `to_xyz`.

use super::cie::{CIE_Y_INTEGRAL, N_CIE};
use super::rgb2spec_fit::{FitContext, cell_rgb, fit_column};
use super::*;
use crate::sampling::Pcg32;
use glam::Vec3;

/// XYZ of `f` by the 1 nm rule over the CIE tables: ∫ f {x̄,ȳ,z̄} dλ / ∫ ȳ dλ.
fn quad_xyz(f: impl Fn(f32) -> f32) -> Vec3 {
    let mut xyz = Vec3::ZERO;
    for i in 0..N_CIE {
        let lambda = LAMBDA_MIN + i as f32;
        xyz += cie_xyz_bar(lambda) * f(lambda);
    }
    xyz / CIE_Y_INTEGRAL
}

/// Linear sRGB of `s` seen directly (an emitter).
fn emitted_srgb(s: &Spectrum) -> Vec3 {
    xyz_to_linear_srgb(quad_xyz(|l| s.eval(l)))
}

/// Linear sRGB of reflectance `s` under the normalised D65 illuminant.
fn reflected_srgb(s: &Spectrum) -> Vec3 {
    xyz_to_linear_srgb(quad_xyz(|l| s.eval(l) * d65_normalised(l)))
}

fn max_abs(a: Vec3, b: Vec3) -> f32 {
    (a - b).abs().max_element()
}

#[test]
fn constant_one_has_unit_luminance_and_equal_energy_srgb() {
    let xyz = quad_xyz(|_| 1.0);
    assert!((xyz.y - 1.0).abs() < 1e-5, "Y = {}", xyz.y);
    // Equal-energy white in linear sRGB, as Mitsuba 3 reports it.
    let rgb = xyz_to_linear_srgb(xyz);
    let expected = Vec3::new(1.2048, 0.9483, 0.9089);
    assert!(max_abs(rgb, expected) < 1e-3, "rgb = {rgb}");
}

#[test]
fn srgb_matrices_invert_and_map_white_to_d65() {
    for rgb in [Vec3::X, Vec3::Y, Vec3::Z, Vec3::new(0.3, 2.0, 0.7)] {
        let back = xyz_to_linear_srgb(linear_srgb_to_xyz(rgb));
        assert!(max_abs(back, rgb) < 1e-5, "{rgb} -> {back}");
    }
    // RGB white is the D65 white point (x, y) = (0.3127, 0.3290) with Y = 1.
    let w = linear_srgb_to_xyz(Vec3::ONE);
    let s = w.x + w.y + w.z;
    assert!((w.y - 1.0).abs() < 1e-5 && (w.x / s - 0.3127).abs() < 1e-4);
    assert!((w.y / s - 0.3290).abs() < 1e-4, "white = {w}");
}

#[test]
fn d65_is_normalised_to_unit_luminance_and_is_white() {
    let xyz = quad_xyz(d65_normalised);
    assert!((xyz.y - 1.0).abs() < 1e-5, "Y = {}", xyz.y);
    let rgb = xyz_to_linear_srgb(xyz);
    // The tabulated D65 is not exactly the (0.3127, 0.3290) chromaticity of sRGB's white.
    assert!(max_abs(rgb, Vec3::ONE) < 2e-3, "rgb = {rgb}");
}

#[test]
fn srgb_transfer_curves_invert() {
    for i in 0..=100 {
        let v = i as f32 / 100.0;
        assert!((srgb_eotf(srgb_oetf(v)) - v).abs() < 1e-6, "{v}");
    }
    assert!((srgb_oetf(0.5) - 0.735_356_6).abs() < 1e-5);
}

#[test]
fn sigmoid_is_bounded_and_handles_infinities() {
    assert_eq!(sigmoid(0.0), 0.5);
    assert_eq!(sigmoid(f32::INFINITY), 1.0);
    assert_eq!(sigmoid(f32::NEG_INFINITY), 0.0);
    assert!((sigmoid(1e30) - 1.0).abs() < 1e-6 && sigmoid(-1e30).abs() < 1e-6);
    assert!((sigmoid(1.0) - (0.5 + 0.5 / 2f32.sqrt())).abs() < 1e-7);
}

/// Grid steps per axis of the in-gamut round-trip test ((N+1)³ colours).
const ROUND_TRIP_STEPS: usize = 16;
/// Largest allowed |rgb − round trip| per channel over the grid (measured at res 64: max 8.0e-4, mean 1.5e-4).
const ROUND_TRIP_MAX_ERR: f32 = 1.5e-3;
/// Largest allowed mean |rgb − round trip| per channel over the grid.
const ROUND_TRIP_MEAN_ERR: f32 = 3e-4;

#[test]
fn albedo_round_trips_over_the_gamut() {
    let mut max_err = 0.0_f32;
    let mut sum_err = 0.0_f64;
    let mut worst = Vec3::ZERO;
    let n = ROUND_TRIP_STEPS;
    for r in 0..=n {
        for g in 0..=n {
            for b in 0..=n {
                let rgb = Vec3::new(r as f32, g as f32, b as f32) / n as f32;
                let back = reflected_srgb(&Spectrum::from_rgb(rgb.to_array(), RgbKind::Albedo));
                let e = max_abs(back, rgb);
                sum_err += f64::from(e);
                if e > max_err {
                    max_err = e;
                    worst = rgb;
                }
            }
        }
    }
    let mean = (sum_err / ((n + 1) * (n + 1) * (n + 1)) as f64) as f32;
    println!("round trip: max {max_err} at {worst}, mean {mean}");
    assert!(max_err <= ROUND_TRIP_MAX_ERR, "max {max_err} at {worst}");
    assert!(mean <= ROUND_TRIP_MEAN_ERR, "mean {mean}");
}

/// Stride through the table's cells for the ΔE test (every cell would take too long).
const DELTA_E_STRIDE: usize = 7;
/// Largest allowed CIE 1976 ΔE of a table node against its target colour (measured: 2.59, at
/// a near-black pure blue (0, 0, 0.00095), which a sigmoid cannot reach exactly).
const DELTA_E_MAX: f64 = 3.0;
/// Largest allowed mean ΔE over the visited nodes (measured: 0.0039).
const DELTA_E_MEAN: f64 = 0.01;

#[test]
fn table_nodes_fit_their_colours_in_cielab() {
    let table = RgbToSpectrumTable::srgb();
    let ctx = FitContext::srgb();
    let res = table.res;
    let (mut max_de, mut sum_de, mut count) = (0.0_f64, 0.0_f64, 0usize);
    let mut worst = [0.0; 3];
    for cell in (0..3 * res * res * res).step_by(DELTA_E_STRIDE) {
        let (i, j, k, l) = (
            cell % res,
            cell / res % res,
            cell / (res * res) % res,
            cell / (res * res * res),
        );
        let rgb = cell_rgb(l, k, j, i, res);
        let s = Spectrum::Rgb {
            scale: 1.0,
            coeffs: table.coeffs[cell],
            illuminant: false,
        };
        let fit = reflected_srgb(&s);
        let de = {
            let a = ctx.lab(rgb);
            let b = ctx.lab([fit.x, fit.y, fit.z].map(f64::from));
            ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
        };
        sum_de += de;
        count += 1;
        if de > max_de {
            max_de = de;
            worst = rgb;
        }
    }
    let mean = sum_de / count as f64;
    println!("table nodes: max ΔE {max_de} at {worst:?}, mean {mean} over {count}");
    assert!(
        max_de <= DELTA_E_MAX && mean <= DELTA_E_MEAN,
        "max {max_de} at {worst:?}, mean {mean}"
    );
}

#[test]
fn rgb_illuminant_white_is_srgb_white_and_albedo_half_reflects_half() {
    let light = Spectrum::from_rgb([1.0; 3], RgbKind::Illuminant);
    let rgb = emitted_srgb(&light);
    assert!(max_abs(rgb, Vec3::ONE) < 0.01, "white light: {rgb}");
    let albedo = Spectrum::from_rgb([0.5; 3], RgbKind::Albedo);
    let reflected = xyz_to_linear_srgb(quad_xyz(|l| albedo.eval(l) * light.eval(l)));
    assert!(
        max_abs(reflected, Vec3::splat(0.5)) < 0.005,
        "albedo 0.5: {reflected}"
    );
}

#[test]
fn unbounded_and_illuminant_values_above_one_round_trip() {
    for rgb in [
        Vec3::new(5.0, 2.0, 0.5),
        Vec3::new(0.1, 30.0, 4.0),
        Vec3::new(1.5, 1.5, 1.5),
    ] {
        let s = Spectrum::from_rgb(rgb.to_array(), RgbKind::Unbounded);
        let back = reflected_srgb(&s);
        assert!(
            max_abs(back, rgb) < 2e-3 * rgb.max_element(),
            "unbounded {rgb} -> {back}"
        );
        let e = Spectrum::from_rgb(rgb.to_array(), RgbKind::Illuminant);
        let back = emitted_srgb(&e);
        assert!(
            max_abs(back, rgb) < 2e-3 * rgb.max_element(),
            "illuminant {rgb} -> {back}"
        );
    }
    // Albedos clamp, negatives and NaN are 0 in `from_rgb` and errors in `try_from_rgb`.
    let clamped = reflected_srgb(&Spectrum::from_rgb([2.0, f32::NAN, -1.0], RgbKind::Albedo));
    assert!(max_abs(clamped, Vec3::X) < 2e-3, "{clamped}");
    assert!(Spectrum::try_from_rgb([0.5, -1.0, 0.0], RgbKind::Unbounded).is_err());
    assert!(Spectrum::try_from_rgb([1.5, 0.0, 0.0], RgbKind::Albedo).is_err());
    assert!(Spectrum::try_from_rgb([1.5, 0.0, 0.0], RgbKind::Unbounded).is_ok());
    assert_eq!(
        Spectrum::from_rgb([0.0; 3], RgbKind::Illuminant).max_value(),
        0.0
    );
}

/// Camera samples of the Monte Carlo `to_xyz` unbiasedness test.
const MC_SAMPLES: usize = 200_000;
/// Allowed deviation of the Monte Carlo mean from quadrature, in standard errors.
const MC_SIGMAS: f32 = 5.0;

#[test]
fn monte_carlo_to_xyz_is_unbiased() {
    let spectra = [
        Spectrum::Constant(1.0),
        Spectrum::from_rgb([0.8, 0.3, 0.1], RgbKind::Albedo),
        Spectrum::from_rgb([0.1, 0.2, 3.0], RgbKind::Illuminant),
        Spectrum::blackbody(3000.0, 2.0).unwrap(),
    ];
    for (n, s) in spectra.iter().enumerate() {
        let reference = quad_xyz(|l| s.eval(l));
        for terminate in [false, true] {
            let mut rng = Pcg32::new(7 + n as u64, u64::from(terminate));
            let (mut sum, mut sum2) = (glam::DVec3::ZERO, glam::DVec3::ZERO);
            for _ in 0..MC_SAMPLES {
                let mut wl = SampledWavelengths::sample_visible(rng.uniform());
                if terminate {
                    wl.terminate_secondary();
                }
                let x = to_xyz(&s.sample(&wl), &wl).as_dvec3();
                sum += x;
                sum2 += x * x;
            }
            let mean = sum / MC_SAMPLES as f64;
            let var = sum2 / MC_SAMPLES as f64 - mean * mean;
            let sigma = (var / MC_SAMPLES as f64).as_vec3().map(f32::sqrt);
            let dev = (mean.as_vec3() - reference).abs();
            assert!(
                sigma.max_element() > 0.0 && sigma.max_element() < 0.01 * reference.max_element()
            );
            assert!(
                dev.cmple(MC_SIGMAS * sigma).all(),
                "{s:?} terminate={terminate}: MC {mean} vs quadrature {reference} (σ {sigma})"
            );
        }
    }
}

/// Wavelength steps of the dense scans that check `max_value`.
const MAX_SCAN_STEPS: usize = 4700;

fn scanned_max(s: &Spectrum) -> f32 {
    (0..=MAX_SCAN_STEPS)
        .map(|i| s.eval(LAMBDA_MIN + (LAMBDA_MAX - LAMBDA_MIN) * i as f32 / MAX_SCAN_STEPS as f32))
        .fold(0.0, f32::max)
}

#[test]
fn max_value_is_a_tight_upper_bound() {
    let mut rng = Pcg32::new(3, 0);
    let mut spectra = vec![
        Spectrum::blackbody(1000.0, 1.0).unwrap(),
        Spectrum::blackbody(5000.0, 3.0).unwrap(),
        Spectrum::blackbody(20000.0, 1.0).unwrap(),
        Spectrum::Constant(0.3),
    ];
    for kind in [RgbKind::Albedo, RgbKind::Unbounded, RgbKind::Illuminant] {
        for _ in 0..50 {
            let rgb = [rng.uniform(), rng.uniform(), rng.uniform()].map(|v| v * v);
            spectra.push(Spectrum::from_rgb(rgb, kind));
        }
    }
    for s in &spectra {
        let (bound, scan) = (s.max_value(), scanned_max(s));
        assert!(scan <= bound, "{s:?}: scanned {scan} > bound {bound}");
        // The illuminant's bound multiplies two maxima, so it is looser.
        let slack = if matches!(
            s,
            Spectrum::Rgb {
                illuminant: true,
                ..
            }
        ) {
            2.0
        } else {
            1.001
        };
        assert!(
            bound <= scan * slack + 1e-6,
            "{s:?}: bound {bound} ≫ scanned {scan}"
        );
    }
}

#[test]
fn blackbody_follows_planck_and_peaks_at_one() {
    // Wien: λ_max = 2.8978e-3 / 5000 m = 579.6 nm, inside the range.
    let s = Spectrum::blackbody(5000.0, 1.0).unwrap();
    assert!((scanned_max(&s) - 1.0).abs() < 1e-5);
    assert!((s.eval(579.55) - 1.0).abs() < 1e-6);
    // Planck's ratio B(450)/B(700) at 5000 K, in double precision from h, c, k.
    let (h, c, k) = (6.626_070_15e-34_f64, 2.997_924_58e8_f64, 1.380_649e-23_f64);
    let planck = |l: f64| 1.0 / (l.powi(5) * ((h * c / (l * k * 5000.0)).exp() - 1.0));
    let expected = planck(450e-9) / planck(700e-9);
    let got = f64::from(s.eval(450.0) / s.eval(700.0));
    assert!((got / expected - 1.0).abs() < 1e-5, "{got} vs {expected}");
    assert!(Spectrum::blackbody(0.0, 1.0).is_err());
    assert!(Spectrum::blackbody(5000.0, f32::NAN).is_err());
}

#[test]
fn piecewise_linear_interpolates_and_is_zero_outside() {
    let s = Spectrum::piecewise_linear(vec![400.0, 500.0, 600.0], vec![1.0, 3.0, 2.0]).unwrap();
    assert_eq!(s.eval(450.0), 2.0);
    assert_eq!(s.eval(600.0), 2.0);
    assert_eq!(s.eval(399.0), 0.0);
    assert_eq!(s.eval(601.0), 0.0);
    assert_eq!(s.max_value(), 3.0);
    assert!(Spectrum::piecewise_linear(vec![500.0, 400.0], vec![1.0, 1.0]).is_err());
    assert!(Spectrum::piecewise_linear(vec![400.0], vec![1.0, 1.0]).is_err());
}

#[test]
fn table_bytes_round_trip_and_reject_corruption() {
    let table = RgbToSpectrumTable::srgb();
    assert_eq!(table.res, 64);
    let bytes = table.to_bytes();
    assert_eq!(&RgbToSpectrumTable::from_bytes(&bytes).unwrap(), table);
    assert!(RgbToSpectrumTable::from_bytes(&bytes[..bytes.len() - 4]).is_err());
    assert!(RgbToSpectrumTable::from_bytes(b"nope").is_err());
}

#[test]
fn committed_table_is_what_our_fitter_produces() {
    // Refit a few columns with the same warm-start order: the committed table must match.
    let table = RgbToSpectrumTable::srgb();
    let ctx = FitContext::srgb();
    let res = table.res;
    for (l, j, i) in [(0, 0, 0), (1, 17, 40), (2, 63, 5), (0, 31, 63)] {
        let column = fit_column(&ctx, l, j, i, res);
        for (k, c) in column.iter().enumerate() {
            assert_eq!(
                *c,
                table.coeffs[((l * res + k) * res + j) * res + i],
                "cell {l} {k} {j} {i}"
            );
        }
    }
}

/// Mitsuba 3.9.1 `scalar_spectral`: a `homogeneous` medium's `<rgb name="sigma_t" value="0.102,
/// 0.993, 0.103"/>` (test_homo_roughdielectric_spot) is a *bounded* srgb spectrum (Mitsuba
/// rejects channels above 1 there): σt(400) = 0.0041403, σt(500) = 0.86798, σt(550) = 0.93238,
/// σt(650) = 0.011669. The unbounded 2·max fit gives 0.0216 / 0.690 / 1.037 / 0.054 — that
/// difference made the scene's G channel 6.4 % too bright.
#[test]
fn extinction_rgb_is_bounded_like_mitsuba_homogeneous() {
    let s = Spectrum::from_rgb([0.102, 0.993, 0.103], RgbKind::Extinction);
    for (wl, want) in [
        (400.0, 0.004_140_3),
        (500.0, 0.867_98),
        (550.0, 0.932_38),
        (650.0, 0.011_669),
    ] {
        let got = s.eval(wl);
        assert!(
            (got / want - 1.0).abs() < 0.03,
            "σt({wl}) = {got}, Mitsuba 3.9.1 gives {want}"
        );
    }
    // Above 1 it falls back to the unbounded fit (Mitsuba would refuse the value).
    let u = Spectrum::from_rgb([10.0, 2.0, 10.0], RgbKind::Extinction);
    assert_eq!(u, Spectrum::from_rgb([10.0, 2.0, 10.0], RgbKind::Unbounded));
}

/// The four-lane sigmoid gives the scalar one's bits in every lane: random coefficients of
/// every magnitude the fits produce, the infinite grey fits, a NaN, at random wavelengths.
#[test]
fn sigmoid_polynomial4_equals_the_scalar_bit_for_bit() {
    const N_CASES: usize = 20_000;
    let mut rng = Pcg32::new(23, 0);
    let mut cases = vec![
        [0.0, 0.0, f32::INFINITY],
        [0.0, 0.0, f32::NEG_INFINITY],
        [0.0, 0.0, f32::NAN],
        [-0.0, 0.0, 0.3],
    ];
    // The table's fits (unsaturated sigmoids: |x| of a few units over the visible range).
    for _ in 0..N_CASES / 4 {
        let rgb = [rng.uniform(), rng.uniform(), rng.uniform()];
        if let Spectrum::Rgb { coeffs, .. } = Spectrum::from_rgb(rgb, RgbKind::Albedo) {
            cases.push(coeffs);
        }
    }
    for _ in 0..N_CASES {
        let c0 = (rng.uniform() - 0.5) * 2e-3;
        let c1 = (rng.uniform() - 0.5) * 2.0;
        let c2 = (rng.uniform() - 0.5) * 400.0;
        cases.push([c0, c1, c2]);
    }
    for c in cases {
        let l = [0; 4].map(|_| 360.0 + 470.0 * rng.uniform());
        let v = sigmoid_polynomial4(c, l);
        for k in 0..4 {
            let s = sigmoid_polynomial(c, l[k]);
            assert!(
                v[k].to_bits() == s.to_bits() || (v[k].is_nan() && s.is_nan()),
                "{c:?} at {} nm: {} vs {s}",
                l[k],
                v[k]
            );
        }
    }
}

/// `sample` (with its fast paths: grey sigmoids, vector loops, the illuminant's D65 factor
/// applied after the sigmoids) gives `eval`'s bits at every wavelength, for every RGB kind,
/// grey and coloured, and for the other variants.
#[test]
fn sample_equals_eval_bit_for_bit() {
    const N_SPECTRA: usize = 300;
    const N_WAVELENGTH_SETS: usize = 20;
    let mut rng = Pcg32::new(17, 0);
    let mut spectra = vec![
        Spectrum::Constant(0.7),
        Spectrum::Blackbody {
            temperature: 3000.0,
            scale: 2.0,
        },
    ];
    for k in 0..N_SPECTRA {
        let kind = [
            RgbKind::Albedo,
            RgbKind::Unbounded,
            RgbKind::Illuminant,
            RgbKind::Extinction,
        ][k % 4];
        let grey = rng.uniform() * 3.0;
        let rgb = if k % 3 == 0 {
            [grey; 3]
        } else {
            [rng.uniform(), rng.uniform(), rng.uniform()].map(|v| v * 3.0)
        };
        spectra.push(Spectrum::from_rgb(rgb, kind));
    }
    let mut illuminant_seen = false;
    for s in &spectra {
        illuminant_seen |= matches!(
            s,
            Spectrum::Rgb {
                illuminant: true,
                ..
            }
        );
        for _ in 0..N_WAVELENGTH_SETS {
            let wl = SampledWavelengths::sample_visible(rng.uniform());
            let v = s.sample(&wl);
            for (i, &l) in wl.lambda.iter().enumerate() {
                assert_eq!(v[i].to_bits(), s.eval(l).to_bits(), "{s:?} at {l} nm");
            }
        }
    }
    assert!(illuminant_seen);
}
