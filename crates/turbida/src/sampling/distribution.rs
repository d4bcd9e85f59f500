//! Tabulated distributions: piecewise-constant densities on \[0,1\] and \[0,1\]², sampled by
//! inverting their CDFs (pbrt-v4 `PiecewiseConstant1D` / `PiecewiseConstant2D`, §A.4).

use crate::math::Vec2;

/// A piecewise-constant density on [0, 1] proportional to `|func|`, with `func.len()`
/// equal-width cells.
#[derive(Clone, Debug, PartialEq)]
pub struct PiecewiseConstant1D {
    /// Non-negative cell values (|func|, NaN → 0).
    func: Vec<f32>,
    /// CDF at the cell boundaries, `func.len() + 1` entries, `cdf[0] = 0`, `cdf[n] = 1`.
    cdf: Vec<f32>,
    /// ∫₀¹ |func(x)| dx.
    func_int: f32,
    /// Guide table (Chen & Asau 1974, "On generating random variates from an empirical
    /// distribution"): `guide[k]` is the cell that u = k/n falls in, where the search for
    /// any u in [k/n, (k+1)/n) starts. It visits about two cells on average, where the
    /// binary search over `cdf` took log₂ n unpredictable branches and as many cache lines:
    /// sampling a 1024 × 512 environment map was 9 % of `homo_null_envmap`.
    guide: Vec<u32>,
}

impl PiecewiseConstant1D {
    /// Tabulate `func` (one value per cell). An empty slice is treated as one zero cell.
    /// A function that is zero everywhere gets a uniform CDF, so sampling still returns
    /// valid points (with pdf 1), as pbrt-v4 does; [`Self::integral`] is then 0.
    #[must_use]
    pub fn new(func: &[f32]) -> Self {
        let mut func: Vec<f32> = func
            .iter()
            .map(|f| if f.is_finite() { f.abs() } else { 0.0 })
            .collect();
        if func.is_empty() {
            func.push(0.0);
        }
        let n = func.len();
        // Accumulate in f64 so long tables keep an accurate, monotone CDF.
        let mut acc = vec![0.0f64; n + 1];
        for i in 0..n {
            acc[i + 1] = acc[i] + f64::from(func[i]) / n as f64;
        }
        let total = acc[n];
        let cdf: Vec<f32> = if total > 0.0 {
            acc.iter().map(|&c| (c / total) as f32).collect()
        } else {
            (0..=n).map(|i| i as f32 / n as f32).collect()
        };
        let mut o = 0;
        let guide = (0..n)
            .map(|k| {
                let u = k as f32 / n as f32;
                while o + 1 < n && cdf[o + 1] <= u {
                    o += 1;
                }
                o as u32
            })
            .collect();
        Self {
            func,
            cdf,
            func_int: total as f32,
            guide,
        }
    }

    /// The cell [`Self::sample_continuous`] maps `u` to: the largest o with cdf[o] ≤ u, in
    /// [0, n − 1] (what a binary search over the CDF gives), searched from the guide table's
    /// entry in both directions, so that rounding of k/n cannot make the result differ.
    #[inline]
    fn find_cell(&self, u: f32) -> usize {
        let n = self.size();
        let k = ((u * n as f32) as usize).min(n - 1);
        let mut o = self.guide[k] as usize;
        while o > 0 && self.cdf[o] > u {
            o -= 1;
        }
        while o + 1 < n && self.cdf[o + 1] <= u {
            o += 1;
        }
        o
    }

    /// Number of cells.
    #[must_use]
    pub fn size(&self) -> usize {
        self.func.len()
    }

    /// ∫₀¹ |func|.
    #[must_use]
    pub fn integral(&self) -> f32 {
        self.func_int
    }

    /// Cell of `x` (clamped to the table).
    fn cell(&self, x: f32) -> usize {
        ((x * self.size() as f32) as usize).min(self.size() - 1)
    }

    /// Draw x ∈ [0, 1) with density `pdf`; `offset` is the index of the cell it lies in.
    #[must_use]
    pub fn sample_continuous(&self, u: f32) -> (f32, f32, usize) {
        let n = self.size();
        let o = self.find_cell(u);
        let width = self.cdf[o + 1] - self.cdf[o];
        let du = if width > 0.0 {
            ((u - self.cdf[o]) / width).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let x = ((o as f32 + du) / n as f32).min(1.0 - f32::EPSILON / 2.0);
        (x, self.pdf_cell(o), o)
    }

    fn pdf_cell(&self, o: usize) -> f32 {
        if self.func_int > 0.0 {
            self.func[o] / self.func_int
        } else {
            1.0
        }
    }

    /// Density of [`Self::sample_continuous`] at `x` (0 outside [0, 1]).
    #[must_use]
    pub fn pdf(&self, x: f32) -> f32 {
        if !(0.0..=1.0).contains(&x) {
            return 0.0;
        }
        self.pdf_cell(self.cell(x))
    }

    /// The `u` that [`Self::sample_continuous`] maps to `x` (the CDF at `x`).
    #[must_use]
    pub fn invert(&self, x: f32) -> Option<f32> {
        if !(0.0..=1.0).contains(&x) {
            return None;
        }
        let o = self.cell(x);
        let t = x * self.size() as f32 - o as f32;
        Some(self.cdf[o] + t * (self.cdf[o + 1] - self.cdf[o]))
    }
}

/// A piecewise-constant density on [0, 1]² proportional to `|func|` on an `nu × nv` grid,
/// sampled as a marginal in v and a conditional in u (pbrt-v4 `PiecewiseConstant2D`).
#[derive(Clone, Debug, PartialEq)]
pub struct PiecewiseConstant2D {
    /// One conditional distribution in u per row v.
    conditional: Vec<PiecewiseConstant1D>,
    /// Marginal distribution of the rows.
    marginal: PiecewiseConstant1D,
}

impl PiecewiseConstant2D {
    /// Tabulate `func`, stored row by row: `func[v * nu + u]`, with `nu, nv > 0` and
    /// `func.len() == nu * nv`.
    pub fn new(func: &[f32], nu: usize, nv: usize) -> Result<Self, String> {
        if nu == 0 || nv == 0 {
            return Err(format!(
                "PiecewiseConstant2D: nu and nv must be > 0, got {nu} × {nv}"
            ));
        }
        if func.len() != nu * nv {
            return Err(format!(
                "PiecewiseConstant2D: func has {} values, expected nu·nv = {}",
                func.len(),
                nu * nv
            ));
        }
        let conditional: Vec<_> = func.chunks(nu).map(PiecewiseConstant1D::new).collect();
        let row_int: Vec<f32> = conditional
            .iter()
            .map(PiecewiseConstant1D::integral)
            .collect();
        Ok(Self {
            conditional,
            marginal: PiecewiseConstant1D::new(&row_int),
        })
    }

    /// ∫∫ |func| over [0, 1]².
    #[must_use]
    pub fn integral(&self) -> f32 {
        self.marginal.integral()
    }

    /// Draw a point of [0, 1)² and its density.
    #[must_use]
    pub fn sample_continuous(&self, u: Vec2) -> (Vec2, f32) {
        let (v, pdf_v, row) = self.marginal.sample_continuous(u.y);
        let (x, pdf_u, _) = self.conditional[row].sample_continuous(u.x);
        (Vec2::new(x, v), pdf_v * pdf_u)
    }

    /// Density of [`Self::sample_continuous`] at `p` (0 outside [0, 1]²).
    #[must_use]
    pub fn pdf(&self, p: Vec2) -> f32 {
        if !(0.0..=1.0).contains(&p.y) || !(0.0..=1.0).contains(&p.x) {
            return 0.0;
        }
        let row = self.marginal.cell(p.y);
        self.marginal.pdf(p.y) * self.conditional[row].pdf(p.x)
    }

    /// The `u` that [`Self::sample_continuous`] maps to `p`.
    #[must_use]
    pub fn invert(&self, p: Vec2) -> Option<Vec2> {
        let uy = self.marginal.invert(p.y)?;
        let ux = self.conditional[self.marginal.cell(p.y)].invert(p.x)?;
        Some(Vec2::new(ux, uy))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Pcg32;
    use crate::sampling::chi2::{chi2_upper_tail, pooled_chi2};

    /// Samples per χ² test.
    const N_SAMPLES: usize = 200_000;
    /// Significance level of each χ² test.
    const ALPHA: f64 = 0.01;
    /// Fixed seed.
    const SEED: u64 = 7;
    /// Histogram bins per cell (finer than the table, so within-cell uniformity is tested).
    const SUB: usize = 3;

    const FUNC_1D: [f32; 7] = [0.0, 1.0, 5.0, 0.5, 0.0, 2.0, 3.0];

    #[test]
    fn pdf_1d_integrates_to_one_and_matches_sample() {
        let d = PiecewiseConstant1D::new(&FUNC_1D);
        assert!((d.integral() - FUNC_1D.iter().sum::<f32>() / 7.0).abs() < 1e-6);
        let n = 10_000;
        let int: f32 = (0..n)
            .map(|i| d.pdf((i as f32 + 0.5) / n as f32))
            .sum::<f32>()
            / n as f32;
        assert!((int - 1.0).abs() < 1e-3, "∫pdf = {int}");
        let mut rng = Pcg32::new(SEED, 1);
        for _ in 0..1000 {
            let (x, pdf, o) = d.sample_continuous(rng.uniform());
            assert!((0.0..1.0).contains(&x));
            assert_eq!(o, (x * 7.0) as usize);
            assert!(FUNC_1D[o] > 0.0, "sampled a zero cell");
            assert!((pdf - d.pdf(x)).abs() < 1e-6);
        }
    }

    /// The guide-table search gives the binary search's cell for every u, for tables with
    /// zero cells, a spike that takes most of the probability, and long runs of tiny cells.
    #[test]
    fn guide_table_search_equals_binary_search() {
        let mut rng = Pcg32::new(SEED, 9);
        let mut spike = vec![1e-6f32; 1000];
        spike[500] = 1e4;
        let tables = [
            FUNC_1D.to_vec(),
            vec![0.0, 0.0, 3.0, 0.0, 0.0],
            spike,
            (0..777)
                .map(|i| ((i as f32) * 0.1).sin().abs().powi(8))
                .collect(),
            vec![1.0],
        ];
        for f in &tables {
            let d = PiecewiseConstant1D::new(f);
            let n = d.size();
            let binary = |u: f32| (d.cdf.partition_point(|&c| c <= u).max(1) - 1).min(n - 1);
            // Each CDF value and its f32 neighbours (the CDF is ≥ 0; `next_up` needs 1.86).
            let near = |c: f32, k: i32| f32::from_bits(c.to_bits().saturating_add_signed(k));
            let edges = d.cdf.iter().flat_map(|&c| [c, near(c, -1), near(c, 1)]);
            let grid = (0..=4 * n).map(|k| k as f32 / (4 * n) as f32);
            let random = (0..20_000).map(|_| rng.uniform());
            for u in edges
                .chain(grid)
                .chain(random)
                .filter(|u| (0.0..1.0).contains(u))
            {
                assert_eq!(d.find_cell(u), binary(u), "u = {u}, n = {n}");
            }
        }
    }

    #[test]
    fn chi2_1d_against_function() {
        let d = PiecewiseConstant1D::new(&FUNC_1D);
        let nb = FUNC_1D.len() * SUB;
        let mut obs = vec![0.0f64; nb];
        let mut rng = Pcg32::new(SEED, 2);
        for _ in 0..N_SAMPLES {
            let (x, _, _) = d.sample_continuous(rng.uniform());
            obs[((x * nb as f32) as usize).min(nb - 1)] += 1.0;
        }
        let total: f32 = FUNC_1D.iter().sum();
        let exp: Vec<f64> = (0..nb)
            .map(|b| f64::from(FUNC_1D[b / SUB] / total) / SUB as f64 * N_SAMPLES as f64)
            .collect();
        let (stat, dof) = pooled_chi2(&obs, &exp);
        let p = chi2_upper_tail(stat, dof);
        assert!(p > ALPHA, "χ² = {stat}, dof = {dof}, p = {p}");
    }

    #[test]
    fn sample_invert_round_trip_1d() {
        let d = PiecewiseConstant1D::new(&FUNC_1D);
        let mut rng = Pcg32::new(SEED, 3);
        for _ in 0..1000 {
            let u = rng.uniform();
            let (x, _, _) = d.sample_continuous(u);
            let u2 = d.invert(x).unwrap();
            assert!((u - u2).abs() < 1e-5, "u = {u}, invert(sample(u)) = {u2}");
        }
    }

    #[test]
    fn zero_function_is_uniform() {
        let d = PiecewiseConstant1D::new(&[0.0; 4]);
        assert_eq!(d.integral(), 0.0);
        let (x, pdf, o) = d.sample_continuous(0.6);
        assert!((x - 0.6).abs() < 1e-6 && pdf == 1.0 && o == 2);
        let e = PiecewiseConstant1D::new(&[]);
        assert_eq!(e.sample_continuous(0.3).1, 1.0);
        let d2 = PiecewiseConstant2D::new(&[0.0; 6], 3, 2).unwrap();
        let (p, pdf) = d2.sample_continuous(Vec2::new(0.2, 0.7));
        assert!((p - Vec2::new(0.2, 0.7)).length() < 1e-6 && pdf == 1.0);
    }

    #[test]
    fn rejects_bad_2d_sizes() {
        assert!(
            PiecewiseConstant2D::new(&[1.0; 5], 3, 2)
                .unwrap_err()
                .contains("nu·nv")
        );
        assert!(PiecewiseConstant2D::new(&[], 0, 2).is_err());
    }

    fn func_2d(nu: usize, nv: usize) -> Vec<f32> {
        (0..nu * nv)
            .map(|k| ((k % nu) as f32 * 0.7 + (k / nu) as f32).sin().abs() * (k % 5) as f32)
            .collect()
    }

    #[test]
    fn chi2_2d_against_function_and_pdf() {
        let (nu, nv) = (5, 4);
        let f = func_2d(nu, nv);
        let d = PiecewiseConstant2D::new(&f, nu, nv).unwrap();
        let total: f32 = f.iter().sum();
        let (bu, bv) = (nu * SUB, nv * SUB);
        let mut obs = vec![0.0f64; bu * bv];
        let mut rng = Pcg32::new(SEED, 4);
        for _ in 0..N_SAMPLES {
            let (p, pdf) = d.sample_continuous(rng.uniform2());
            assert!((pdf - d.pdf(p)).abs() <= 1e-5 * pdf, "pdf mismatch at {p}");
            let (i, j) = (
                ((p.x * bu as f32) as usize).min(bu - 1),
                ((p.y * bv as f32) as usize).min(bv - 1),
            );
            obs[j * bu + i] += 1.0;
        }
        let exp: Vec<f64> = (0..bu * bv)
            .map(|b| {
                let (i, j) = (b % bu / SUB, b / bu / SUB);
                f64::from(f[j * nu + i] / total) / (SUB * SUB) as f64 * N_SAMPLES as f64
            })
            .collect();
        let (stat, dof) = pooled_chi2(&obs, &exp);
        let pv = chi2_upper_tail(stat, dof);
        assert!(pv > ALPHA, "χ² = {stat}, dof = {dof}, p = {pv}");
        // ∫ pdf = 1 by the midpoint rule on the histogram grid (exact for piecewise constants).
        let int: f32 = (0..bu * bv)
            .map(|b| {
                d.pdf(Vec2::new(
                    ((b % bu) as f32 + 0.5) / bu as f32,
                    ((b / bu) as f32 + 0.5) / bv as f32,
                ))
            })
            .sum::<f32>()
            / (bu * bv) as f32;
        assert!((int - 1.0).abs() < 1e-4, "∫pdf = {int}");
    }

    #[test]
    fn sample_invert_round_trip_2d() {
        let d = PiecewiseConstant2D::new(&func_2d(5, 4), 5, 4).unwrap();
        let mut rng = Pcg32::new(SEED, 5);
        for _ in 0..1000 {
            let u = rng.uniform2();
            let (p, _) = d.sample_continuous(u);
            let u2 = d.invert(p).unwrap();
            assert!(
                (u - u2).length() < 1e-4,
                "u = {u}, invert(sample(u)) = {u2}"
            );
        }
    }
}
