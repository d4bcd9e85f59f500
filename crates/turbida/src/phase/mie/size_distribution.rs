//! Particle size distributions and the bulk optical properties of a medium of Mie spheres:
//! per-volume σs, σa, g and the phase function at each wavelength, by quadrature over radius
//! of the single-sphere solutions (Bohren & Huffman 1983 §4.4.4; Hansen & Travis 1974,
//! "Light scattering in planetary atmospheres", §2.3 for the distributions).
//!
//! Units: radii in µm, wavelengths in nm (in the host medium), number density in particles per
//! m³, σs and σa in 1/m — the caller converts to 1/scene-unit.

use super::complex::Complex64;
use super::solver::solve;
use crate::phase::{PhaseFunction, Tabulated, tabulated::scattering_cosine_grid};
use std::sync::Arc;

/// Width of the ln r quadrature range for the lognormal, in units of ln σ_g each side
/// (the neglected tail mass is 2·10⁻⁹).
const LOGNORMAL_HALF_WIDTH: f64 = 6.0;

/// A distribution of sphere radii (number density per unit radius, normalised to 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SizeDistribution {
    /// All spheres have `radius_um`.
    Monodisperse {
        /// Radius (µm), > 0.
        radius_um: f64,
    },
    /// n(r) = exp(−(ln r − ln r_g)²/(2 ln²σ_g)) / (√(2π) r ln σ_g).
    LogNormal {
        /// Median radius r_g (µm), > 0.
        median_radius_um: f64,
        /// Geometric standard deviation σ_g, > 1.
        sigma_g: f64,
    },
    /// Hansen & Travis 1974 eq. 2.56: n(r) ∝ r^{(1−3b)/b} e^{−r/(ab)} with effective radius
    /// a = ∫r³n/∫r²n and effective variance b.
    Gamma {
        /// Effective radius a (µm), > 0.
        r_eff_um: f64,
        /// Effective variance b ∈ (0, 0.5).
        v_eff: f64,
    },
}

impl SizeDistribution {
    /// Check the parameters.
    pub fn validate(&self) -> Result<(), String> {
        let pos = |v: f64, what: &str| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("{what} must be finite and > 0, got {v}"))
            }
        };
        match *self {
            Self::Monodisperse { radius_um } => pos(radius_um, "monodisperse radius_um"),
            Self::LogNormal {
                median_radius_um,
                sigma_g,
            } => {
                pos(median_radius_um, "lognormal median_radius_um")?;
                if sigma_g.is_finite() && sigma_g > 1.0 {
                    Ok(())
                } else {
                    Err(format!(
                        "lognormal sigma_g (geometric standard deviation) must be > 1, got {sigma_g}"
                    ))
                }
            }
            Self::Gamma { r_eff_um, v_eff } => {
                pos(r_eff_um, "gamma r_eff_um")?;
                if v_eff > 0.0 && v_eff < 0.5 {
                    Ok(())
                } else {
                    Err(format!(
                        "gamma v_eff (effective variance) must be in (0, 0.5), got {v_eff}"
                    ))
                }
            }
        }
    }

    /// Quadrature nodes (radius µm, weight), weights summing to 1: the trapezoid rule in ln r
    /// with `n` nodes (spectrally accurate for these smooth, rapidly decaying densities).
    pub fn quadrature(&self, n: usize) -> Result<Vec<(f64, f64)>, String> {
        self.validate()?;
        // (ln r range, log of the density per unit ln r, up to a constant)
        let (lo, hi, log_w): (f64, f64, Box<dyn Fn(f64) -> f64>) = match *self {
            Self::Monodisperse { radius_um } => return Ok(vec![(radius_um, 1.0)]),
            Self::LogNormal {
                median_radius_um,
                sigma_g,
            } => {
                let (mu, s) = (median_radius_um.ln(), sigma_g.ln());
                let h = LOGNORMAL_HALF_WIDTH * s;
                (
                    mu - h,
                    mu + h,
                    Box::new(move |l: f64| -(l - mu) * (l - mu) / (2.0 * s * s)),
                )
            }
            Self::Gamma {
                r_eff_um: a,
                v_eff: b,
            } => {
                // r·n(r) ∝ r^{(1−2b)/b} e^{−r/(ab)} peaks at r* = a(1 − 2b); ln r has standard
                // deviation ≈ √(b/(1 − 2b)) and a longer tail towards small r.
                let k = (1.0 - 2.0 * b) / b;
                let (l_star, s) = ((a * (1.0 - 2.0 * b)).ln(), k.recip().sqrt());
                (
                    l_star - 14.0 * s,
                    l_star + 8.0 * s,
                    Box::new(move |l: f64| k * l - l.exp() / (a * b)),
                )
            }
        };
        if n < 2 {
            return Err(format!(
                "size distribution quadrature needs >= 2 radii, got {n}"
            ));
        }
        let ln_r: Vec<f64> = (0..n)
            .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
            .collect();
        let lw: Vec<f64> = ln_r.iter().map(|&l| log_w(l)).collect();
        let max = lw.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let mut nodes: Vec<(f64, f64)> = ln_r
            .iter()
            .zip(&lw)
            .enumerate()
            .map(|(i, (&l, &w))| {
                (
                    l.exp(),
                    (w - max).exp() * if i == 0 || i == n - 1 { 0.5 } else { 1.0 },
                )
            })
            .collect();
        let total: f64 = nodes.iter().map(|n| n.1).sum();
        for node in &mut nodes {
            node.1 /= total;
        }
        Ok(nodes)
    }
}

/// Bulk optical properties of a Mie medium at several wavelengths.
#[derive(Clone, Debug)]
pub struct BulkMie {
    /// Wavelengths (nm, in the host medium).
    pub lambda_nm: Vec<f32>,
    /// Scattering coefficient σs (1/m) at each wavelength.
    pub sigma_s: Vec<f64>,
    /// Absorption coefficient σa (1/m).
    pub sigma_a: Vec<f64>,
    /// Mean cosine g of the size-averaged phase function (from the series, not the table).
    pub g: Vec<f64>,
    /// Size-averaged scattering cross section ⟨C_sca⟩ per particle (µm²).
    pub c_sca_um2: Vec<f64>,
    /// The size-averaged phase function, one table per wavelength, in cos Θ.
    pub phase: Arc<Tabulated>,
}

impl BulkMie {
    /// The phase function, ready for a medium.
    #[must_use]
    pub fn phase_function(&self) -> PhaseFunction {
        PhaseFunction::Tabulated(Arc::clone(&self.phase))
    }
}

/// Integrate Mie spheres of relative index `m[i]` at wavelength `lambda_nm[i]` (ascending)
/// over `distribution` with `n_radii` quadrature nodes, for `number_density` particles per m³;
/// the phase function is tabulated on `n_angles` + 1 nodes of cos Θ. Non-absorbing spheres
/// have sharp ripple structure in Q_sca(x): choose `n_radii` so that neighbouring nodes differ
/// by Δx ≲ 0.1 (a fog lognormal r_g = 4 µm, σ_g = 1.5 at 550 nm needs ~2000), else σs and g
/// are off by ~0.1 %.
pub fn bulk_mie(
    distribution: &SizeDistribution,
    m: &[Complex64],
    lambda_nm: &[f32],
    number_density: f64,
    n_radii: usize,
    n_angles: usize,
) -> Result<BulkMie, String> {
    if m.len() != lambda_nm.len() || m.is_empty() {
        return Err(format!(
            "Mie medium needs one refractive index per wavelength: {} indices, {} wavelengths",
            m.len(),
            lambda_nm.len()
        ));
    }
    if !(number_density.is_finite() && number_density >= 0.0) {
        return Err(format!(
            "Mie number_density (1/m^3) must be finite and >= 0, got {number_density}"
        ));
    }
    if n_angles < 16 {
        return Err(format!(
            "Mie phase table needs n_angles >= 16, got {n_angles}"
        ));
    }
    let nodes = distribution.quadrature(n_radii)?;
    let mu = scattering_cosine_grid(n_angles);
    let (mut sigma_s, mut sigma_a, mut g, mut c_sca_um2, mut tables) =
        (vec![], vec![], vec![], vec![], vec![]);
    for (&l, &m) in lambda_nm.iter().zip(m) {
        if !(l.is_finite() && l > 0.0) {
            return Err(format!("Mie wavelength must be finite and > 0 nm, got {l}"));
        }
        let k = 2.0 * std::f64::consts::PI / (f64::from(l) * 1e-3); // 1/µm
        let (mut c_sca, mut c_ext, mut c_sca_g) = (0.0, 0.0, 0.0);
        let mut table = vec![0.0; mu.len()];
        for &(r, w) in &nodes {
            let sol = solve(m, k * r)?;
            let e = sol.efficiencies();
            let area = std::f64::consts::PI * r * r;
            c_sca += w * e.q_sca * area;
            c_ext += w * e.q_ext * area;
            c_sca_g += w * e.q_sca * area * e.g;
            // dC_sca/dΩ = (|S₁|² + |S₂|²)/(2k²) (BH eq. 3.16 with 4.74); the table is
            // normalised by `Tabulated` itself.
            for (t, &mu_i) in table.iter_mut().zip(&mu) {
                *t += w * sol.intensity(mu_i) / (k * k);
            }
        }
        sigma_s.push(number_density * c_sca * 1e-12);
        sigma_a.push(number_density * (c_ext - c_sca).max(0.0) * 1e-12);
        g.push(if c_sca > 0.0 { c_sca_g / c_sca } else { 0.0 });
        c_sca_um2.push(c_sca);
        tables.push(table);
    }
    let phase = Arc::new(Tabulated::new_spectral(lambda_nm, &mu, &tables)?);
    Ok(BulkMie {
        lambda_nm: lambda_nm.to_vec(),
        sigma_s,
        sigma_a,
        g,
        c_sca_um2,
        phase,
    })
}

#[cfg(test)]
mod tests {
    use super::super::super::test_util::*;
    use super::*;

    /// Relative tolerance against the miepython quadrature: the brief asks 0.5 %; we agree to
    /// 3e-5 (non-absorbing, where both quadratures only sample the ripple structure) and 2e-9
    /// (absorbing), so the bound is tighter.
    const REL_TOL: f64 = 1e-4;
    /// Radii in the quadrature of the fog tests: non-absorbing spheres need Δx ≲ 0.1 between
    /// nodes to average the ripple structure of Q_sca(x) (300 nodes are off by 0.2 % in g).
    const N_RADII: usize = 2000;
    /// Angular nodes of the phase tables in the tests.
    const N_ANGLES: usize = 1024;
    /// Fog-like number density (1/m³): 100 droplets per cm³.
    const FOG_DENSITY: f64 = 1e8;

    fn fog() -> SizeDistribution {
        SizeDistribution::LogNormal {
            median_radius_um: 4.0,
            sigma_g: 1.5,
        }
    }

    #[test]
    fn lognormal_fog_matches_miepython_quadrature() {
        // `miepython_reference.py` (miepython 3.3.0, `efficiencies_mx` on 4001 trapezoid nodes
        // in ln r over ±6 ln σ_g): r_g = 4 µm, σ_g = 1.5, λ = 550 nm.
        // (m, ⟨C_sca⟩ µm², ⟨C_abs⟩ µm², g)
        let refs = [
            (Complex64::real(1.33), 1.488510163e+02, 0.0, 8.535581643e-01),
            (
                Complex64::new(1.33, 0.01),
                8.711271840e+01,
                6.167133304e+01,
                9.473463453e-01,
            ),
        ];
        for (m, c_sca, c_abs, g) in refs {
            let b = bulk_mie(&fog(), &[m], &[550.0], FOG_DENSITY, N_RADII, 64).unwrap();
            let c_abs_got = b.sigma_a[0] / FOG_DENSITY * 1e12;
            assert!(
                (b.c_sca_um2[0] / c_sca - 1.0).abs() < REL_TOL,
                "{m:?}: C_sca {} vs {c_sca}",
                b.c_sca_um2[0]
            );
            assert!((b.sigma_s[0] - FOG_DENSITY * c_sca * 1e-12).abs() < REL_TOL * b.sigma_s[0]);
            assert!(
                (c_abs_got - c_abs).abs() <= REL_TOL * c_abs.max(1e-3),
                "{m:?}: C_abs {c_abs_got} vs {c_abs}"
            );
            assert!(
                (b.g[0] / g - 1.0).abs() < REL_TOL,
                "{m:?}: g {} vs {g}",
                b.g[0]
            );
        }
    }

    #[test]
    fn fog_phase_table_is_forward_with_the_series_g() {
        let b = bulk_mie(
            &fog(),
            &[Complex64::real(1.33)],
            &[550.0],
            FOG_DENSITY,
            N_RADII,
            N_ANGLES,
        )
        .unwrap();
        let f = b.phase_function();
        // The tabulated function's g agrees with the series' g = 0.8536 to the table's accuracy.
        let g_table = f64::from(f.mean_cosine());
        assert!(
            (g_table - b.g[0]).abs() < 3e-3,
            "table g {g_table} vs series {}",
            b.g[0]
        );
        check_quadrature(&f, Some(g_table), "Mie fog table");
        check_value_equals_pdf(&f, "Mie fog table");
        check_reciprocity(&f, "Mie fog table");
        let fwd = forward_fraction(&f);
        assert!(fwd > 0.9, "Mie fog forward fraction {fwd}");
    }

    #[test]
    fn spectral_mie_table_chi2_and_orientation() {
        // Monodisperse r = 0.4 µm absorbing spheres: x ≈ 5.6 at 450 nm, 3.9 at 650 nm: broad
        // enough lobes for the χ² grid. Hero 550 nm interpolates 450 and 650 nm tables.
        let m = Complex64::new(1.5, 0.1);
        let b = bulk_mie(
            &SizeDistribution::Monodisperse { radius_um: 0.4 },
            &[m, m],
            &[450.0, 650.0],
            1.0,
            1,
            N_ANGLES,
        )
        .unwrap();
        let f = b.phase_function();
        check_chi2(&f, RES_PEAKED, "Mie r=0.4 spectral");
        check_value_equals_pdf(&f, "Mie r=0.4 spectral");
        check_quadrature(&f, None, "Mie r=0.4 spectral");
        assert!(forward_fraction(&f) > 0.8, "Mie forward peak");
        // Monodisperse σs is exactly N π r² Q_sca.
        let q = solve(m, 2.0 * std::f64::consts::PI * 0.4 / 0.45)
            .unwrap()
            .efficiencies();
        assert!(
            (b.sigma_s[0] / (std::f64::consts::PI * 0.16 * q.q_sca * 1e-12) - 1.0).abs() < 1e-12
        );
        assert!((b.g[0] - q.g).abs() < 1e-12);
    }

    #[test]
    fn distributions_have_their_defining_moments() {
        // Lognormal: median r_g and geometric standard deviation σ_g.
        let nodes = fog().quadrature(N_RADII).unwrap();
        let mean_ln: f64 = nodes.iter().map(|(r, w)| w * r.ln()).sum();
        let var_ln: f64 = nodes
            .iter()
            .map(|(r, w)| w * (r.ln() - mean_ln).powi(2))
            .sum();
        assert!((mean_ln - 4f64.ln()).abs() < 1e-9 && (var_ln.sqrt() - 1.5f64.ln()).abs() < 1e-6);
        // Gamma: effective radius ∫r³n/∫r²n = a and effective variance b (H&T eqs. 2.53–2.54).
        let (a, b) = (6.0, 0.1);
        let nodes = SizeDistribution::Gamma {
            r_eff_um: a,
            v_eff: b,
        }
        .quadrature(N_RADII)
        .unwrap();
        let mom = |p: i32| nodes.iter().map(|(r, w)| w * r.powi(p)).sum::<f64>();
        let r_eff = mom(3) / mom(2);
        let v_eff = nodes
            .iter()
            .map(|(r, w)| w * (r - r_eff).powi(2) * r * r)
            .sum::<f64>()
            / (mom(2) * r_eff * r_eff);
        assert!((r_eff - a).abs() < 1e-6 * a, "r_eff {r_eff}");
        assert!((v_eff - b).abs() < 1e-6, "v_eff {v_eff}");
        let s: f64 = nodes.iter().map(|n| n.1).sum();
        assert!((s - 1.0).abs() < 1e-12);
    }

    #[test]
    fn bulk_mie_rejects_bad_input() {
        let w = Complex64::real(1.33);
        assert!(
            SizeDistribution::Monodisperse { radius_um: 0.0 }
                .validate()
                .is_err()
        );
        assert!(
            SizeDistribution::LogNormal {
                median_radius_um: 1.0,
                sigma_g: 1.0
            }
            .validate()
            .unwrap_err()
            .contains("sigma_g")
        );
        assert!(
            SizeDistribution::Gamma {
                r_eff_um: 1.0,
                v_eff: 0.5
            }
            .validate()
            .unwrap_err()
            .contains("v_eff")
        );
        assert!(bulk_mie(&fog(), &[w], &[550.0, 600.0], 1.0, 10, 64).is_err());
        assert!(bulk_mie(&fog(), &[w], &[550.0], -1.0, 10, 64).is_err());
        assert!(bulk_mie(&fog(), &[w], &[550.0], 1.0, 10, 4).is_err());
        assert!(bulk_mie(&fog(), &[Complex64::new(1.33, -0.1)], &[550.0], 1.0, 10, 64).is_err());
    }
}
