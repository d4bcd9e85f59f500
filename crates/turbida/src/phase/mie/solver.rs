//! Lorenz–Mie scattering by a homogeneous sphere.
//!
//! The Mie coefficients aₙ, bₙ follow Bohren & Huffman 1983 (BH), §4.8 and appendix A
//! (`BHMIE`): the logarithmic derivative Dₙ(mx) by *downward* recurrence (BH eq. 4.89;
//! Wiscombe 1980, "Improved Mie scattering algorithms", §3 explains why upward recurrence is
//! unstable once |Im(mx)| is not small), the Riccati–Bessel functions ψₙ, χₙ of the real
//! argument x by upward recurrence, and the series truncated after
//! n_stop = x + 4.05 x^⅓ + 2 terms (Wiscombe 1980, eq. 1). Everything is in f64.
//!
//! Conventions: `m` is the complex refractive index of the sphere *relative to the host
//! medium*, with BH's sign, m = n + iκ, κ ≥ 0 absorbing (miepython writes n − iκ); the size
//! parameter is x = 2πr/λ with λ the wavelength in the host medium. S₁, S₂ are BH's
//! unnormalised amplitudes (miepython's `norm="wiscombe"`), functions of μ = cos Θ, the cosine
//! of the scattering angle between the incident and scattered propagation directions (μ = 1 is
//! forward).

use super::complex::Complex64;

/// Largest size parameter accepted: beyond it the series needs ~10⁵ terms and the renderer's
/// f32 tables could not resolve the forward peak anyway.
pub const MAX_SIZE_PARAMETER: f64 = 20_000.0;

/// Mie efficiencies of one sphere (dimensionless cross sections per geometric area πr²).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MieEfficiencies {
    /// Extinction efficiency Q_ext.
    pub q_ext: f64,
    /// Scattering efficiency Q_sca.
    pub q_sca: f64,
    /// Backscattering efficiency Q_back = |S₁(−1)|²·4/x² (BH eq. 4.82 and §4.6).
    pub q_back: f64,
    /// Asymmetry parameter g = ⟨cos Θ⟩ (BH eq. 4.74).
    pub g: f64,
}

/// The solved Mie series for one sphere: the coefficients aₙ, bₙ, n = 1..=n_stop.
#[derive(Clone, Debug)]
pub struct MieSolution {
    /// Size parameter x.
    pub x: f64,
    /// Relative refractive index m.
    pub m: Complex64,
    /// Electric coefficients a₁, a₂, … (index 0 holds a₁).
    pub a: Vec<Complex64>,
    /// Magnetic coefficients b₁, b₂, ….
    pub b: Vec<Complex64>,
}

/// Solve the Mie series for relative index `m` (BH sign, Im m ≥ 0) and size parameter `x`.
// The series index n is the order in every formula; iterating `d` instead would hide it.
#[allow(clippy::needless_range_loop)]
pub fn solve(m: Complex64, x: f64) -> Result<MieSolution, String> {
    if !(x.is_finite() && x > 0.0 && x <= MAX_SIZE_PARAMETER) {
        return Err(format!(
            "Mie size parameter x must be in (0, {MAX_SIZE_PARAMETER}], got {x}"
        ));
    }
    if !(m.is_finite() && m.re > 0.0 && m.im >= 0.0) {
        return Err(format!(
            "Mie relative refractive index m must be finite with Re m > 0 and Im m >= 0 \
             (absorption is +i, as in Bohren & Huffman), got {} + {}i",
            m.re, m.im
        ));
    }
    let n_stop = (x + 4.05 * x.cbrt() + 2.0) as usize;
    let mx = m * x;
    // Start the downward recurrence above both n_stop and |mx|. BHMIE's margin of 15 is
    // not enough for weakly absorbing spheres at large x: for m = 1.33, x = 100 it leaves
    // 1.5 % errors in Dₙ (and 0.3 % in Q_back), at x = 1000 it is useless, because below
    // n ≈ |mx| the recurrence does not damp the error of the starting value D = 0. A margin
    // growing like |mx|^⅓ (the width of the transition region of the Bessel functions)
    // converges Dₙ to rounding for x up to 5000 (checked against a start 400 terms higher).
    let n_mx = (n_stop as f64).max(mx.abs()) as usize + 15 + (8.0 * mx.abs().cbrt()) as usize;
    let mut d = vec![Complex64::default(); n_mx + 1];
    let mut d_n = Complex64::default();
    for (k, d_k) in d[..n_mx].iter_mut().enumerate().rev() {
        // Dₙ₋₁ = n/(mx) − 1/(Dₙ + n/(mx))  (BH eq. 4.89), with n = k + 1; D at n_mx is 0.
        let n_over_mx = (k + 1) as f64 / mx;
        d_n = n_over_mx - 1.0 / (d_n + n_over_mx);
        *d_k = d_n;
    }
    // ψ₋₁ = cos x, ψ₀ = sin x, χ₋₁ = −sin x, χ₀ = cos x; ξₙ = ψₙ − iχₙ (BH appendix A).
    let (mut psi0, mut psi1) = (x.cos(), x.sin());
    let (mut chi0, mut chi1) = (-x.sin(), x.cos());
    let mut xi1 = Complex64::new(psi1, -chi1);
    let mut a = Vec::with_capacity(n_stop);
    let mut b = Vec::with_capacity(n_stop);
    for n in 1..=n_stop {
        let nf = n as f64;
        let psi = (2.0 * nf - 1.0) / x * psi1 - psi0;
        let chi = (2.0 * nf - 1.0) / x * chi1 - chi0;
        let xi = Complex64::new(psi, -chi);
        // BH eq. 4.88, written with Dₙ(mx).
        let da = d[n] / m + nf / x;
        let db = d[n] * m + nf / x;
        a.push((da * psi - Complex64::real(psi1)) / (da * xi - xi1));
        b.push((db * psi - Complex64::real(psi1)) / (db * xi - xi1));
        (psi0, psi1) = (psi1, psi);
        (chi0, chi1) = (chi1, chi);
        xi1 = xi;
    }
    Ok(MieSolution { x, m, a, b })
}

impl MieSolution {
    /// Q_ext, Q_sca, Q_back and g (BH eqs. 4.61, 4.62, 4.74, and §4.6 for Q_back).
    #[must_use]
    pub fn efficiencies(&self) -> MieEfficiencies {
        let (mut s_ext, mut s_sca, mut s_g) = (0.0, 0.0, 0.0);
        let mut back = Complex64::default();
        let n_terms = self.a.len();
        for i in 0..n_terms {
            let n = (i + 1) as f64;
            let (an, bn) = (self.a[i], self.b[i]);
            s_ext += (2.0 * n + 1.0) * (an.re + bn.re);
            s_sca += (2.0 * n + 1.0) * (an.norm_sqr() + bn.norm_sqr());
            s_g += (2.0 * n + 1.0) / (n * (n + 1.0)) * (an * bn.conj()).re;
            if i + 1 < n_terms {
                let (a1, b1) = (self.a[i + 1], self.b[i + 1]);
                s_g += n * (n + 2.0) / (n + 1.0) * (an * a1.conj() + bn * b1.conj()).re;
            }
            let sign = if i % 2 == 0 { -1.0 } else { 1.0 }; // (−1)ⁿ
            back = back + (an - bn) * ((2.0 * n + 1.0) * sign);
        }
        let x2 = self.x * self.x;
        let q_sca = 2.0 / x2 * s_sca;
        MieEfficiencies {
            q_ext: 2.0 / x2 * s_ext,
            q_sca,
            q_back: back.norm_sqr() / x2,
            g: if q_sca > 0.0 {
                4.0 / x2 * s_g / q_sca
            } else {
                0.0
            },
        }
    }

    /// The amplitudes (S₁(μ), S₂(μ)) at μ = cos Θ (BH eq. 4.74 and the πₙ, τₙ recurrences of
    /// BH eq. 4.47).
    #[must_use]
    pub fn amplitudes(&self, mu: f64) -> (Complex64, Complex64) {
        let (mut pi0, mut pi1) = (0.0, 1.0);
        let (mut s1, mut s2) = (Complex64::default(), Complex64::default());
        for i in 0..self.a.len() {
            let n = (i + 1) as f64;
            let tau = n * mu * pi1 - (n + 1.0) * pi0;
            let f = (2.0 * n + 1.0) / (n * (n + 1.0));
            s1 = s1 + (self.a[i] * pi1 + self.b[i] * tau) * f;
            s2 = s2 + (self.a[i] * tau + self.b[i] * pi1) * f;
            let pi = ((2.0 * n + 1.0) * mu * pi1 - (n + 1.0) * pi0) / n;
            (pi0, pi1) = (pi1, pi);
        }
        (s1, s2)
    }

    /// The unpolarised intensity (|S₁|² + |S₂|²)/2 at μ; divided by k² it is the
    /// differential scattering cross section dC_sca/dΩ (BH eq. 4.75, §3.4).
    #[must_use]
    pub fn intensity(&self, mu: f64) -> f64 {
        let (s1, s2) = self.amplitudes(mu);
        0.5 * (s1.norm_sqr() + s2.norm_sqr())
    }

    /// The normalised phase function p(μ) per steradian, ∫ p dΩ = 1:
    /// (|S₁|² + |S₂|²) / (2π x² Q_sca), since ∫ ½(|S₁|² + |S₂|²) dΩ = π x² Q_sca.
    #[must_use]
    pub fn phase(&self, mu: f64) -> f64 {
        let q_sca = self.efficiencies().q_sca;
        self.intensity(mu) / (std::f64::consts::PI * self.x * self.x * q_sca)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Relative tolerance against miepython: the brief asks for 0.5 %; we agree to ~3e-10
    /// (the references carry 10 digits), so a much tighter bound guards regressions.
    const REL_TOL: f64 = 1e-7;
    /// The angles at which S₁, S₂ are compared, as μ = cos Θ.
    const MUS: [f64; 5] = [1.0, 0.5, 0.0, -0.5, -1.0];

    /// One miepython reference case.
    struct Reference {
        m: Complex64,
        x: f64,
        /// (Q_ext, Q_sca, Q_back, g)
        q: [f64; 4],
        s1_sq: [f64; 5],
        s2_sq: [f64; 5],
    }

    /// From `miepython_reference.py` with miepython 3.3.0: `miepython.efficiencies_mx(m, x)` and
    /// `miepython.S1_S2(m, x, mu, norm="wiscombe")` (|S|² printed); miepython's m = n − iκ is
    /// our n + iκ.
    const WATER: Complex64 = Complex64::new(1.33, 0.0);
    fn references() -> [Reference; 6] {
        [
            Reference {
                m: WATER,
                x: 0.1,
                q: [
                    1.109062536e-05,
                    1.109062536e-05,
                    1.656228560e-05,
                    1.831958821e-03,
                ],
                s1_sq: [
                    4.177436681e-08,
                    4.168194764e-08,
                    4.158969928e-08,
                    4.149762149e-08,
                    4.140571400e-08,
                ],
                // |S2(0)|² is ~1e-15, a zero up to O(x²) corrections: compared absolutely.
                s2_sq: [
                    4.177436681e-08,
                    1.042973019e-08,
                    3.638760822e-15,
                    1.036519588e-08,
                    4.140571400e-08,
                ],
            },
            Reference {
                m: WATER,
                x: 1.0,
                q: [
                    9.392400121e-02,
                    9.392400121e-02,
                    8.462526476e-02,
                    1.845166740e-01,
                ],
                s1_sq: [
                    5.261378330e-02,
                    4.243414922e-02,
                    3.395605167e-02,
                    2.693472158e-02,
                    2.115631619e-02,
                ],
                s2_sq: [
                    5.261378330e-02,
                    1.171697056e-02,
                    4.500316104e-05,
                    5.970890036e-03,
                    2.115631619e-02,
                ],
            },
            Reference {
                m: WATER,
                x: 10.0,
                q: [
                    2.206548710e+00,
                    2.206548710e+00,
                    5.611794296e-01,
                    7.124592697e-01,
                ],
                s1_sq: [
                    3.573964256e+03,
                    3.813939606e+01,
                    2.442286397e+00,
                    7.289284661e+00,
                    1.402948574e+01,
                ],
                s2_sq: [
                    3.573964256e+03,
                    3.653095393e+01,
                    1.432227828e+01,
                    7.027136328e+00,
                    1.402948574e+01,
                ],
            },
            Reference {
                m: WATER,
                x: 100.0,
                q: [
                    2.101089554e+00,
                    2.101089554e+00,
                    2.240900656e+00,
                    8.683148559e-01,
                ],
                s1_sq: [
                    2.760726217e+07,
                    5.277819658e+02,
                    9.019699813e+01,
                    6.517448469e+00,
                    5.602251640e+03,
                ],
                s2_sq: [
                    2.760726217e+07,
                    1.105588360e+03,
                    6.473216571e+01,
                    1.738234787e+02,
                    5.602251640e+03,
                ],
            },
            Reference {
                // Regression for the start of the Dₙ recurrence (BHMIE's margin fails here).
                m: WATER,
                x: 1000.0,
                q: [
                    2.016578313e+00,
                    2.016578313e+00,
                    6.761353087e-01,
                    8.830931644e-01,
                ],
                s1_sq: [
                    2.542421034e+11,
                    6.307652471e+04,
                    8.143791324e+03,
                    4.887290166e+03,
                    1.690338272e+05,
                ],
                s2_sq: [
                    2.542421034e+11,
                    1.106126971e+05,
                    1.415384045e+03,
                    1.426235512e+04,
                    1.690338272e+05,
                ],
            },
            Reference {
                m: Complex64::new(1.5, 0.1),
                x: 5.0,
                q: [
                    3.153693531e+00,
                    1.963468157e+00,
                    1.398490450e-01,
                    8.361543451e-01,
                ],
                s1_sq: [
                    3.898205550e+02,
                    7.292076633e+00,
                    2.251373384e+00,
                    9.828263184e-02,
                    8.740565312e-01,
                ],
                s2_sq: [
                    3.898205550e+02,
                    6.329720186e+00,
                    1.055316441e+00,
                    1.523933492e+00,
                    8.740565312e-01,
                ],
            },
        ]
    }

    fn check(what: &str, got: f64, want: f64) {
        let ok = if want.abs() < 1e-12 {
            got.abs() < 1e-12
        } else {
            (got / want - 1.0).abs() < REL_TOL
        };
        assert!(ok, "{what}: got {got:.9e}, miepython {want:.9e}");
    }

    #[test]
    fn mie_matches_miepython() {
        for r in references() {
            let sol = solve(r.m, r.x).unwrap();
            let e = sol.efficiencies();
            let tag = format!("m={:?} x={}", r.m, r.x);
            check(&format!("{tag} Q_ext"), e.q_ext, r.q[0]);
            check(&format!("{tag} Q_sca"), e.q_sca, r.q[1]);
            check(&format!("{tag} Q_back"), e.q_back, r.q[2]);
            check(&format!("{tag} g"), e.g, r.q[3]);
            for (k, &mu) in MUS.iter().enumerate() {
                let (s1, s2) = sol.amplitudes(mu);
                check(&format!("{tag} |S1({mu})|²"), s1.norm_sqr(), r.s1_sq[k]);
                check(&format!("{tag} |S2({mu})|²"), s2.norm_sqr(), r.s2_sq[k]);
            }
        }
    }

    #[test]
    fn mie_phase_is_normalised_and_has_mean_cosine_g() {
        // ∫ p dΩ = 1 and ∫ μ p dΩ = g, by the midpoint rule in μ (2π from the azimuth).
        const N_MU: usize = 20_000;
        for (m, x) in [(WATER, 10.0), (Complex64::new(1.5, 0.1), 5.0)] {
            let sol = solve(m, x).unwrap();
            let g = sol.efficiencies().g;
            let (mut norm, mut mean) = (0.0, 0.0);
            for i in 0..N_MU {
                let mu = -1.0 + (i as f64 + 0.5) * 2.0 / N_MU as f64;
                let p = sol.phase(mu) * 2.0 * std::f64::consts::PI * 2.0 / N_MU as f64;
                norm += p;
                mean += mu * p;
            }
            assert!((norm - 1.0).abs() < 1e-4, "x={x}: ∫p = {norm}");
            assert!((mean - g).abs() < 1e-4, "x={x}: ∫μp = {mean}, g = {g}");
        }
    }

    #[test]
    fn mie_rejects_bad_input() {
        assert!(solve(WATER, 0.0).is_err());
        assert!(solve(WATER, f64::NAN).is_err());
        assert!(solve(Complex64::new(1.5, -0.1), 1.0).is_err());
        assert!(solve(Complex64::new(0.0, 0.0), 1.0).is_err());
    }
}
