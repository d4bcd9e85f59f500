//! Sampling the environment seen through a glass sphere from a point inside it: the direction
//! from the point whose refraction out of the sphere leaves towards a direction drawn from
//! the environment's own distribution. It is next-event estimation through one smooth
//! refraction (Walter et al. 2009, "Single Scattering in Refractive Media with Triangle
//! Mesh Boundaries", who solve for the refraction point on each triangle of a mesh; Hanika
//! et al. 2015, "Manifold Next Event Estimation"), made cheap by solving it on a sphere that
//! stands in for the shape (a *proxy*): the ray that is then traced is the real one, through
//! the real mesh and its shading normals, and the proxy only gives the density by which its
//! direction was drawn. Any proxy gives an unbiased estimate; a proxy close to the shape
//! gives a good one.
//!
//! # Conventions
//! Points are taken in the proxy's unit frame, q = (p − c)/R. A ray from q (|q| < 1) along
//! the unit direction w_in meets the sphere at x, whose outward normal is x itself, and
//! refracts out along the *exit direction* w_out (Snell's law with η = η_inside/η_outside),
//! or is totally reflected (no exit direction). The map w_in ↦ w_out is
//! [`SphereProxy::exit_jacobian`]; its inverse on the branch the solver finds is
//! [`SphereProxy::entry`].
//!
//! # The density
//! Drawing w_out with density p_out (per steradian) and taking w_in = entry(w_out) gives w_in
//! the density p(w_in) = p_out(exit(w_in)) · |dω_out/dω_in| wherever entry(exit(w_in)) =
//! w_in, and 0 elsewhere: entry is injective, since exit is a function. Behind the caustic of
//! the sphere's back (a point near the far side, exits near grazing) two entry directions
//! leave along the same w_out; the solver finds one of them (Newton from the straight line,
//! which in a study of 5,000 points always reached the root on which the map keeps its
//! orientation), and
//! [`SphereProxy::pdf`] checks the round trip, so that the other one gets density 0, as it
//! should.
//!
//! # The exit map in closed form
//! The configuration is symmetric about the axis through the centre and q, a = q/|q|. With α
//! the angle of w_in from a and ρ = |q|, the ray's distance from the centre is ρ·sin α, so
//! the angle of incidence is θ_i = asin(ρ sin α) and the refracted one θ_o = asin(η ρ sin α);
//! the normal at x lies at α − θ_i from the axis, and w_out, in the plane of a and w_in, at
//!
//! β(α) = α − θ_i + θ_o,
//!
//! with the same azimuth about the axis. So dω = sin α dα dφ maps to sin β dβ dφ, and
//!
//! |dω_out/dω_in| = |sin β · β′(α) / sin α|,  β′(α) = 1 − ρ cos α / cos θ_i + η ρ cos α / cos θ_o
//!
//! (β′(α)² on the axis). [`SphereProxy::exit_jacobian`] evaluates both with three square
//! roots; the tests hold them to the ray–sphere intersection and Snell's law, and to central
//! differences of that map, which took five intersecting exits per density before
//! (homo_dielectric_envmap: those exits were 3 % of the render's cycles, the Newton solve of
//! `entry` is 6 %).
use crate::math::Vec3;
use glam::DVec3;

/// Newton iterations of [`SphereProxy::entry`] at most (in a study of 5,000 points, η 1.333,
/// it converged in 3.3 on average and 9 at most).
const NEWTON_ITERATIONS: usize = 32;
/// Step of the central differences of the tests' reference Jacobian (radians): the exit
/// map's f64 rounding (1e-16) over it is 1e-9, its truncation h² 1e-14 times the map's third
/// derivative, which grows without bound towards total reflection (at J = 112, 4e-7 of J).
#[cfg(test)]
const JACOBIAN_STEP: f64 = 1e-7;
/// The largest angle (radians) between w_in and entry(exit(w_in)) that [`SphereProxy::pdf`]
/// counts as the round trip's own direction: f32 directions hold 6e-8.
const ROUND_TRIP_TOLERANCE: f64 = 1e-5;
/// A mesh stands in for a sphere where every vertex lies within this fraction of the mean
/// radius from the centre of its bounds ([`SphereProxy::fit`]). The proxy only shapes the
/// density, so the bound is about efficiency: a tessellated sphere fits within 1e-6, a disc
/// or a box does not fit at all.
pub const MAX_SPHERE_DEVIATION: f32 = 0.02;

/// A sphere that stands in for a refracting shape (module documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SphereProxy {
    center: DVec3,
    radius: f64,
    /// η_inside / η_outside.
    eta: f64,
}

/// A direction drawn by [`SphereProxy::sample`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProxySample {
    /// Unit direction from the point.
    pub wi: Vec3,
    /// Its density per steradian.
    pub pdf: f32,
}

impl SphereProxy {
    /// The sphere of `center` and `radius` with relative IOR `eta` (inside over outside);
    /// `None` unless all three are finite and positive.
    #[must_use]
    pub fn new(center: Vec3, radius: f32, eta: f32) -> Option<Self> {
        (center.is_finite() && radius.is_finite() && radius > 0.0 && eta.is_finite() && eta > 0.0)
            .then(|| Self {
                center: center.as_dvec3(),
                radius: f64::from(radius),
                eta: f64::from(eta),
            })
    }

    /// The sphere about the centre of `positions`' bounds through their mean distance from
    /// it, if every point lies within [`MAX_SPHERE_DEVIATION`] of it.
    #[must_use]
    pub fn fit(positions: &[Vec3], eta: f32) -> Option<Self> {
        let (lo, hi) = positions.iter().fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(lo, hi), &v| (lo.min(v), hi.max(v)),
        );
        if positions.len() < 4 || !lo.is_finite() || !hi.is_finite() {
            return None;
        }
        let c = ((lo + hi) * 0.5).as_dvec3();
        let dist = |v: &Vec3| (v.as_dvec3() - c).length();
        let r = positions.iter().map(dist).sum::<f64>() / positions.len() as f64;
        let dev = positions
            .iter()
            .map(|v| (dist(v) - r).abs())
            .fold(0.0, f64::max);
        if !(r > 0.0) || dev > f64::from(MAX_SPHERE_DEVIATION) * r {
            return None;
        }
        Self::new(c.as_vec3(), r as f32, eta)
    }

    /// Whether `p` lies strictly inside the sphere.
    #[must_use]
    pub fn contains(&self, p: Vec3) -> bool {
        self.local(p).length_squared() < 1.0
    }

    fn local(&self, p: Vec3) -> DVec3 {
        (p.as_dvec3() - self.center) / self.radius
    }

    /// The exit direction of the ray from unit-frame point `q` (inside) along unit `w` and
    /// |dω_out/dω_in| there, in closed form (module documentation), or `None` where it is
    /// totally reflected.
    fn exit_jacobian(&self, q: DVec3, w: DVec3) -> Option<(DVec3, f64)> {
        let rho = q.length();
        if rho < 1e-12 {
            // From the centre every ray meets the sphere along its normal.
            return Some((w, 1.0));
        }
        let eta = self.eta;
        let a = q / rho;
        let cos_a = w.dot(a).clamp(-1.0, 1.0);
        let sin_a = a.cross(w).length();
        let sin_i = rho * sin_a;
        let sin_o = eta * sin_i;
        if !(sin_o < 1.0) {
            return None;
        }
        let cos_i = (1.0 - sin_i * sin_i).sqrt();
        let cos_o = (1.0 - sin_o * sin_o).sqrt();
        let d_beta = 1.0 - rho * cos_a / cos_i + eta * rho * cos_a / cos_o;
        if sin_a < 1e-9 {
            // Along the axis: no turn, and β ≈ β′·α (or π − β′·(π − α)).
            return Some((w, d_beta * d_beta));
        }
        // w turns by δ = θ_o − θ_i towards increasing α, along ∂w/∂α = (w cos α − a)/sin α.
        let sin_d = sin_o * cos_i - cos_o * sin_i;
        let cos_d = cos_o * cos_i + sin_o * sin_i;
        let e = (w * cos_a - a) / sin_a;
        let w_out = (w * cos_d + e * sin_d).normalize();
        let sin_b = sin_a * cos_d + cos_a * sin_d;
        let j = (sin_b * d_beta / sin_a).abs();
        j.is_finite().then_some((w_out, j))
    }

    /// The exit direction of the ray from unit-frame point `q` (inside) along unit `w`, or
    /// `None` where it is totally reflected, by intersecting the sphere and refracting there:
    /// the tests' reference for [`Self::exit_jacobian`].
    #[cfg(test)]
    fn exit(&self, q: DVec3, w: DVec3) -> Option<DVec3> {
        let b = q.dot(w);
        let disc = b * b - (q.length_squared() - 1.0);
        if !(disc >= 0.0) {
            return None;
        }
        let x = q + w * (-b + disc.sqrt());
        let n = x.normalize();
        let cos_i = w.dot(n);
        let sin2_o = self.eta * self.eta * (1.0 - cos_i * cos_i).max(0.0);
        if !(cos_i > 0.0) || sin2_o >= 1.0 {
            return None;
        }
        let cos_o = (1.0 - sin2_o).sqrt();
        Some(((w - n * cos_i) * self.eta + n * cos_o).normalize())
    }

    /// The exit direction of the ray from `p` (inside) along unit `wi` (module
    /// documentation), or `None` where it is totally reflected or `p` is outside.
    #[cfg(test)]
    #[must_use]
    pub fn exit_direction(&self, p: Vec3, wi: Vec3) -> Option<Vec3> {
        let q = self.local(p);
        if q.length_squared() >= 1.0 {
            return None;
        }
        self.exit_jacobian(q, wi.as_dvec3().normalize())
            .map(|(w, _)| w.as_vec3())
    }

    /// The direction from unit-frame point `q` whose refraction leaves along unit `w_out`.
    /// By symmetry the refraction point lies in the plane of the centre, `q` and `w_out`; in
    /// it, with w_out = (0, 1) and q = (a, b), a ≥ 0, the point x = (sin φ, cos φ) is the
    /// root of g(φ) = (x − q) × d(φ), where d is the inside direction that leaves along
    /// w_out at x: d = t/η + √(1 − |t|²/η²)·x with t = w_out − (w_out·x)·x.
    fn entry(&self, q: DVec3, w_out: DVec3) -> Option<DVec3> {
        let b = q.dot(w_out);
        let perp = q - w_out * b;
        let a = perp.length();
        let e = if a > 1e-12 {
            perp / a
        } else {
            w_out.any_orthonormal_vector()
        };
        let eta = self.eta;
        // d, x − q, g and dg/dφ at φ = atan(τ): the tangent of φ is the unknown, so that an
        // iteration needs a square root instead of a sine and a cosine.
        let eval = |tau: f64| {
            let c = (1.0 + tau * tau).sqrt().recip();
            let s = tau * c;
            let root = 1.0 - s * s / (eta * eta);
            if root <= 0.0 {
                return None;
            }
            let k = root.sqrt();
            let d = (-c * s / eta + k * s, s * s / eta + k * c);
            let r = (s - a, c - b);
            let g = r.0 * d.1 - r.1 * d.0;
            let dk = -s * c / (eta * eta * k);
            let dd = (
                -(c * c - s * s) / eta + dk * s + k * c,
                2.0 * s * c / eta + dk * c - k * s,
            );
            let dr = (c, -s);
            let dg = dr.0 * d.1 + r.0 * dd.1 - dr.1 * d.0 - r.1 * dd.0;
            Some((d, r, g, dg))
        };
        // Start from the straight line: sin φ = a.
        let mut tau = if a < 1.0 {
            a / (1.0 - a * a).sqrt()
        } else {
            1e6
        };
        let mut converged = false;
        for _ in 0..NEWTON_ITERATIONS {
            let (_, _, g, dg) = eval(tau)?;
            // dτ/dφ = 1 + τ².
            let dg_dtau = dg / (1.0 + tau * tau);
            if !(dg_dtau.abs() > 0.0) {
                return None;
            }
            let step = g / dg_dtau;
            tau -= step;
            if !(tau.abs() < 1e6) {
                return None;
            }
            if step.abs() < 1e-13 * (1.0 + tau * tau) {
                converged = true;
                break;
            }
        }
        let (d, r, g, _) = eval(tau)?;
        // A root ahead of q (φ = atan τ lies on the side of the sphere that faces w_out).
        if !converged || g.abs() > 1e-9 || r.0 * d.0 + r.1 * d.1 <= 0.0 {
            return None;
        }
        Some((e * d.0 + w_out * d.1).normalize())
    }

    /// The direction from `p` (inside) whose refraction leaves along unit `w_out`, if the
    /// solver finds one.
    #[cfg(test)]
    #[must_use]
    pub fn entry_direction(&self, p: Vec3, w_out: Vec3) -> Option<Vec3> {
        let q = self.local(p);
        if q.length_squared() >= 1.0 {
            return None;
        }
        self.entry(q, w_out.as_dvec3().normalize())
            .map(DVec3::as_vec3)
    }

    /// |dω_out/dω_in| of the intersecting exit map at (q, w), by central differences: the
    /// tests' reference for [`Self::exit_jacobian`].
    #[cfg(test)]
    fn jacobian(&self, q: DVec3, w: DVec3, w_out: DVec3) -> Option<f64> {
        let (u, v) = w.any_orthonormal_pair();
        let h = JACOBIAN_STEP;
        let f = |d: DVec3| self.exit(q, (w + d * h).normalize());
        let du = f(u)? - f(-u)?;
        let dv = f(v)? - f(-v)?;
        // normalize(w ± h·u) turns w by atan(h) = h(1 − h²/3): the error is below 1e-12.
        let j = du.cross(dv).dot(w_out).abs() / (4.0 * h * h);
        j.is_finite().then_some(j)
    }

    /// Density per steradian of [`Self::sample`] for direction `wi` from `p`, where `pdf_out`
    /// is the density of the exit directions it was given.
    #[must_use]
    pub fn pdf(&self, p: Vec3, wi: Vec3, pdf_out: impl Fn(Vec3) -> f32) -> f32 {
        let q = self.local(p);
        if q.length_squared() >= 1.0 {
            return 0.0;
        }
        let w = wi.as_dvec3().normalize();
        let Some((w_out, j)) = self.exit_jacobian(q, w) else {
            return 0.0;
        };
        // The solver's own root only (module documentation).
        match self.entry(q, w_out) {
            Some(back) if back.dot(w) > (1.0 - 0.5 * ROUND_TRIP_TOLERANCE.powi(2)) => {}
            _ => return 0.0,
        }
        (f64::from(pdf_out(w_out.as_vec3())) * j) as f32
    }

    /// The direction from `p` (inside) whose refraction leaves along `w_out`, drawn from a
    /// distribution of density `pdf_out`, and its density ([`Self::pdf`]); `None` where the
    /// solver finds no such direction or it is one that [`Self::pdf`] gives density 0.
    #[must_use]
    pub fn sample(
        &self,
        p: Vec3,
        w_out: Vec3,
        pdf_out: impl Fn(Vec3) -> f32,
    ) -> Option<ProxySample> {
        let q = self.local(p);
        if q.length_squared() >= 1.0 {
            return None;
        }
        let w = self.entry(q, w_out.as_dvec3().normalize())?;
        let wi = w.as_vec3();
        // The density of the direction as [`Self::pdf`] gives it, without its round trip:
        // the solver's root passes it by construction.
        let w = wi.as_dvec3().normalize();
        let (exit, j) = self.exit_jacobian(q, w)?;
        let pdf = (f64::from(pdf_out(exit.as_vec3())) * j) as f32;
        (pdf > 0.0 && pdf.is_finite()).then_some(ProxySample { wi, pdf })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec2;
    use crate::sampling::chi2::{Chi2Test, SphericalDomain};
    use crate::sampling::{Pcg32, sample_uniform_sphere, uniform_sphere_pdf};

    /// Water in air, the case of Mitsuba's homo_dielectric_envmap.
    const ETA: f32 = 1.333;
    /// Points per test drawn inside the sphere.
    const N_POINTS: usize = 2000;
    /// Samples of the χ² tests.
    const CHI2_SAMPLES: usize = 200_000;
    /// Significance level of the χ² tests.
    const CHI2_ALPHA: f64 = 1e-3;
    /// Samples of the Jacobian test, and its tolerance in binomial σ.
    const JACOBIAN_SAMPLES: usize = 1_000_000;
    const JACOBIAN_SIGMAS: f64 = 4.0;

    fn proxy() -> SphereProxy {
        SphereProxy::new(Vec3::new(0.3, -0.2, 0.1), 0.75, ETA).unwrap()
    }

    fn inside(rng: &mut Pcg32, s: &SphereProxy) -> Vec3 {
        loop {
            let u = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 2.0 - 1.0;
            if u.length_squared() < 0.98 {
                return (s.center + u.as_dvec3() * s.radius).as_vec3();
            }
        }
    }

    /// The exit direction is Snell's law at the sphere: tangential components scale by η,
    /// and it leaves outwards.
    #[test]
    fn exit_obeys_snell() {
        let s = proxy();
        let mut rng = Pcg32::new(1, 2);
        let mut exits = 0;
        for _ in 0..N_POINTS {
            let p = inside(&mut rng, &s);
            let wi = sample_uniform_sphere(rng.uniform2());
            let Some(wo) = s.exit_direction(p, wi) else {
                continue;
            };
            exits += 1;
            let q = s.local(p);
            let w = wi.as_dvec3();
            let b = q.dot(w);
            let x = q + w * (-b + (b * b - q.length_squared() + 1.0).sqrt());
            let n = x.normalize();
            let wo = wo.as_dvec3();
            let sin_i = w.cross(n).length();
            let sin_o = wo.cross(n).length();
            assert!((sin_o - s.eta * sin_i).abs() < 1e-5, "{sin_o} vs η·{sin_i}");
            assert!(wo.dot(n) > 0.0);
            // In the plane of incidence.
            assert!(w.cross(n).dot(wo).abs() < 1e-5);
        }
        assert!(exits > N_POINTS / 2, "only {exits} exits");
    }

    /// The closed-form exit map is the ray–sphere intersection refracted by Snell's law, and
    /// its Jacobian the central differences of that map, at random points and directions
    /// (the points' distance from the centre spread over (0, 1), the centre itself too).
    #[test]
    fn closed_form_exit_matches_intersection() {
        let s = proxy();
        let mut rng = Pcg32::new(5, 6);
        let (mut exits, mut reflected) = (0, 0);
        for k in 0..N_POINTS {
            let q = if k == 0 {
                DVec3::ZERO
            } else {
                (inside(&mut rng, &s).as_dvec3() - s.center) / s.radius
            };
            let w = sample_uniform_sphere(rng.uniform2()).as_dvec3().normalize();
            let closed = s.exit_jacobian(q, w);
            let reference = s.exit(q, w);
            match (closed, reference) {
                (Some((w_out, j)), Some(r)) => {
                    exits += 1;
                    assert!((w_out - r).length() < 1e-9, "q {q}, w {w}: {w_out} vs {r}");
                    // Central differences lose accuracy next to total reflection, where the
                    // map's derivatives grow without bound: the tolerance grows with J.
                    if let Some(j_ref) = s.jacobian(q, w, r) {
                        assert!(
                            (j - j_ref).abs() <= 1e-7 * j_ref.max(1.0).powi(2),
                            "q {q}, w {w}: J {j} vs {j_ref}"
                        );
                    }
                }
                (None, None) => reflected += 1,
                (c, r) => {
                    // Only at the edge of total reflection may the two disagree.
                    let sin_o = s.eta * q.cross(w).length();
                    assert!((sin_o - 1.0).abs() < 1e-9, "q {q}, w {w}: {c:?} vs {r:?}");
                }
            }
        }
        assert!(
            exits > N_POINTS / 2 && reflected > 0,
            "{exits} exits, {reflected} reflected"
        );
    }

    /// entry inverts exit: the solved direction leaves along the asked one.
    #[test]
    fn entry_inverts_exit() {
        let s = proxy();
        let mut rng = Pcg32::new(3, 4);
        let mut found = 0;
        for _ in 0..N_POINTS {
            let p = inside(&mut rng, &s);
            let w_out = sample_uniform_sphere(rng.uniform2());
            let Some(wi) = s.entry_direction(p, w_out) else {
                continue;
            };
            found += 1;
            let back = s.exit_direction(p, wi).expect("the solved direction exits");
            assert!(back.dot(w_out) > 1.0 - 1e-6, "{back} vs {w_out} from {p}");
        }
        // From most points most of the sky is seen through the sphere.
        assert!(found > N_POINTS * 3 / 4, "only {found} solved");
    }

    /// Every point sees some sky through the sphere, and the sampler draws the direction by
    /// the density it claims: χ² against [`SphereProxy::pdf`] and its integral equal to the
    /// share of exit directions it solves, for a uniform and for a peaked exit density, at
    /// the centre and two points off it, one towards the far side.
    #[test]
    fn sample_matches_pdf_chi2() {
        let s = proxy();
        // A lobe about an oblique axis, density ∝ (1 + μ)^4 with μ the cosine to it:
        // ∫ (1 + μ)^4 dμ dφ over [−1, 1] × [0, 2π) = 2π · 32/5.
        let axis = Vec3::new(0.3, 0.8, -0.5).normalize();
        let lobe_pdf = move |w: Vec3| (1.0 + w.dot(axis)).powi(4) / (2.0 * crate::math::PI * 6.4);
        // Inverse CDF in μ = cos: F(μ) = (1 + μ)^5 / 32.
        let lobe_sample = move |u: Vec2| {
            let mu = (32.0 * u.x).powf(0.2) - 1.0;
            let r = (1.0 - mu * mu).max(0.0).sqrt();
            let phi = 2.0 * crate::math::PI * u.y;
            let frame = crate::math::Frame::from_z(axis);
            frame.to_world(Vec3::new(r * phi.cos(), r * phi.sin(), mu))
        };
        for (k, offset) in [
            Vec3::ZERO,
            Vec3::new(0.3, 0.2, 0.0),
            Vec3::new(0.0, -0.5, 0.2),
        ]
        .into_iter()
        .enumerate()
        {
            let p = (s.center.as_vec3()) + offset;
            assert!(s.contains(p));
            for (name, w_of_u, pdf_out) in [
                (
                    "uniform",
                    &(|u: Vec2| sample_uniform_sphere(u)) as &dyn Fn(Vec2) -> Vec3,
                    &(|_: Vec3| uniform_sphere_pdf()) as &dyn Fn(Vec3) -> f32,
                ),
                ("lobe", &lobe_sample, &lobe_pdf),
            ] {
                let accepted = std::cell::Cell::new(0usize);
                // Coarse cells integrated finely: the density is largest next to its edge,
                // the directions that leave at grazing, and ends there.
                let test = Chi2Test::new(SphericalDomain, (10, 20), CHI2_SAMPLES, 7 + k as u64)
                    .with_subdivisions(64);
                let r = test.run(
                    |u| {
                        let smp = s.sample(p, w_of_u(u), pdf_out)?;
                        accepted.set(accepted.get() + 1);
                        Some(smp.wi)
                    },
                    |w| s.pdf(p, w, pdf_out),
                );
                r.assert_pass(
                    CHI2_ALPHA,
                    &format!("proxy sample, {name} exit density, point {k}"),
                );
                let share = accepted.get() as f64 / CHI2_SAMPLES as f64;
                // The binomial share's σ is below 1e-3; the midpoint rule's error near the
                // density's edges (total reflection) is of the same order.
                assert!(
                    (r.pdf_integral - share).abs() < 5e-3,
                    "{name}, point {k}: ∫pdf = {} but {share} of the samples were accepted",
                    r.pdf_integral
                );
            }
        }
    }

    /// The Jacobian is the ratio of solid angles: of the entry directions drawn uniformly in
    /// a cone about a solved direction, the share whose exits fall in a small cone about the
    /// exit direction is Ω_out / (J·Ω_in), within [`JACOBIAN_SIGMAS`] binomial σ.
    #[test]
    fn jacobian_is_the_ratio_of_solid_angles() {
        let s = proxy();
        let mut rng = Pcg32::new(11, 12);
        for (offset, w_out) in [
            (DVec3::new(0.2, 0.35, -0.1), Vec3::new(0.2, 0.9, 0.3)),
            (DVec3::new(-0.5, -0.4, 0.2), Vec3::new(0.7, 0.1, -0.6)),
            (DVec3::new(0.0, 0.0, 0.0), Vec3::new(0.0, 0.0, 1.0)),
        ] {
            let p = (s.center + offset * s.radius).as_vec3();
            let w_out = w_out.normalize();
            let wi = s.entry_direction(p, w_out).expect("a solved direction");
            let q = s.local(p);
            // The closed form's J, counted against the intersecting exit map.
            let (_, j) = s.exit_jacobian(q, wi.as_dvec3().normalize()).unwrap();
            let (cone_in, cone_out) = (0.05f64, 0.01f64);
            let frame = crate::math::Frame::from_z(wi);
            let mut hits = 0usize;
            for _ in 0..JACOBIAN_SAMPLES {
                let u = rng.uniform2();
                let mu = 1.0 - f64::from(u.x) * (1.0 - cone_in.cos());
                let r = (1.0 - mu * mu).sqrt();
                let phi = 2.0 * std::f64::consts::PI * f64::from(u.y);
                let d = frame.to_world(Vec3::new(
                    (r * phi.cos()) as f32,
                    (r * phi.sin()) as f32,
                    mu as f32,
                ));
                if let Some(e) = s.exit(q, d.as_dvec3().normalize())
                    && e.dot(w_out.as_dvec3()) > cone_out.cos()
                {
                    hits += 1;
                }
            }
            let expected = (1.0 - cone_out.cos()) / (j * (1.0 - cone_in.cos()));
            assert!(
                expected < 0.5,
                "the cone in must hold the cone out's preimage"
            );
            let n = JACOBIAN_SAMPLES as f64;
            let share = hits as f64 / n;
            let sigma = (expected * (1.0 - expected) / n).sqrt();
            assert!(
                (share - expected).abs() < JACOBIAN_SIGMAS * sigma,
                "J = {j}: share {share}, expected {expected} ± {sigma}"
            );
        }
    }
}
