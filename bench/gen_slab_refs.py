"""Adding-doubling references for the slab test (issue #3 item 7): ``tests/refs/slab_adding_doubling.json``.

    .venv/bin/python bench/gen_slab_refs.py            # writes the JSON (a few seconds)
    .venv/bin/python bench/gen_slab_refs.py --check    # recompute and compare with the stored file

For each case (single-scattering albedo a, optical thickness tau, Henyey-Greenstein g) of a
plane-parallel slab with index-matched boundaries (n = 1 in the slab, above and below, no
slides), iadpython (Prahl's adding-doubling, ``iadpython.Sample(...).rt()``) gives

* ``R`` = UR1: total reflectance for collimated light at normal incidence (``nu_0 = 1``),
  integrated over the whole upper hemisphere;
* ``T`` = UT1: total transmittance for the same illumination, over the whole lower hemisphere,
  **including** the unscattered beam exp(-tau) (UT1 is ``T[-1, :]`` weighted, and the adding-
  doubling T matrix carries the unscattered part on its nu = 1 diagonal entry; checked below
  with a = 0, where UT1 must equal exp(-tau)).

(``rt()`` also returns URU/UTU, the diffuse-incidence totals; the test does not use them.)

Accuracy. iadpython's Radau rule (``iadpython.quadrature.radau``: brentq on Legendre
polynomials) loses accuracy above ~24 points (moment errors 5e-5 at 32, 1e-1 at 40), while
the delta-M phase-function truncation (chi_k = (g^k - g^n)/(1 - g^n)) needs many points for
g = 0.9: with the stock rule at 16 points the thin g = 0.9 reflectances are off by up to 1 %
(R = 0.00501 vs 0.00496 for a=0.5, tau=1, g=0.9). So this script replaces that one function
by the same Radau rule computed with Gauss-Jacobi (``scipy.special.roots_jacobi``; the Radau
interior nodes are the zeros of P_{n-1}^{(0,1)}, weights w_i/(1+x_i), end weight 2/n^2), which
is exact to 1e-14 at any n; it checks that it reproduces iadpython's rule to 1e-7 for n <= 24
(4e-8 at 24, 1e-13 at 16), then computes every case at QUAD_PTS (64) and at 48 and stores
|R64 - R48|, |T64 - T48| as the reference's own error estimate (<= 3e-7 absolute, <= 6e-5
relative, for all cases here).

Verification that R and T are the quantities the test measures (stored under ``checks``):

* a = 0: R = 0 and T = exp(-tau) to 1e-7 relative (unscattered included in UT1).
* a = 1e-3: R/a and T_scattered/a equal the closed-form single-scattering integrals (HG with
  g > 0 forward, normal collimated incidence, n = 1)
      R1 = a 2pi int_0^1 p(-mu) mu/(1+mu) (1 - exp(-tau (1 + 1/mu))) dmu
      T1 = a 2pi int_0^1 p(+mu) mu (exp(-tau) - exp(-tau/mu)) / (1 - mu) dmu
  to O(a) (relative difference < 2e-3); with g = 0.9 this also pins iadpython's g > 0 as
  forward scattering, the same convention as turbida's (crates/turbida/src/conventions.rs).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np
import scipy.integrate
import scipy.special

REPO = Path(__file__).resolve().parent.parent
OUT = REPO / "tests" / "refs" / "slab_adding_doubling.json"

QUAD_PTS = 64
QUAD_PTS_CHECK = 48

# (albedo, optical thickness, g). Spans albedo 0.5-0.999, tau 0.1-16, g 0 / 0.5 / 0.75 / 0.9.
CASES = [
    (0.5, 0.1, 0.0),
    (0.9, 1.0, 0.0),
    (0.99, 4.0, 0.0),
    (0.999, 8.0, 0.0),
    (0.5, 4.0, 0.0),
    (0.9, 0.1, 0.5),
    (0.9, 1.0, 0.5),
    (0.7, 2.0, 0.5),
    (0.99, 16.0, 0.5),
    (0.5, 1.0, 0.9),
    (0.9, 4.0, 0.9),
    (0.999, 16.0, 0.9),
    (0.99, 0.5, 0.9),
    (0.95, 8.0, 0.75),
]


def radau_jacobi(n, a=-1, b=1):
    """iadpython.quadrature.radau's rule (n points on [a, b], the end point b included, nodes
    ascending), computed stably: interior nodes/weights from Gauss-Jacobi with weight (1+x)."""
    xi, wi = scipy.special.roots_jacobi(n - 1, 0.0, 1.0)
    x = np.concatenate([[-1.0], xi])
    w = np.concatenate([[2.0 / n**2], wi / (1.0 + xi)])
    x = x * 0.5 * (a - b) + 0.5 * (b + a)
    w = w * 0.5 * (b - a)
    return np.flip(x), np.flip(w)


def install_quadrature():
    """Check radau_jacobi against iadpython's own rule where that is accurate, then use it."""
    import iadpython.quadrature as q

    stock = q.radau
    worst = 0.0
    for n in (4, 8, 12, 16, 20, 24):
        x0, w0 = stock(n, a=0, b=1)
        x1, w1 = radau_jacobi(n, a=0, b=1)
        worst = max(worst, float(np.max(np.abs(x0 - x1))), float(np.max(np.abs(w0 - w1))))
    if worst > 1e-7:  # iadpython's own rule is accurate to ~5e-8 at n = 24
        raise RuntimeError(f"radau_jacobi differs from iadpython's radau by {worst:g}")
    q.radau = radau_jacobi
    return worst


def ad_rt(a, tau, g, quad_pts):
    """(UR1, UT1) of iadpython for an index-matched slab, normal collimated incidence."""
    import iadpython as iad

    s = iad.Sample(a=a, b=tau, g=g, d=1.0, n=1.0, n_above=1.0, n_below=1.0, quad_pts=quad_pts)
    s.nu_0 = 1.0
    ur1, ut1, _uru, _utu = s.rt()
    return float(ur1), float(ut1)


def hg(cos_theta, g):
    """Henyey-Greenstein, normalised over the sphere; g > 0 peaks at cos_theta = +1 (forward)."""
    return (1 - g * g) / (4 * math.pi * (1 + g * g - 2 * g * cos_theta) ** 1.5)


def single_scatter(a, tau, g):
    """Exact single-scattering (R1, T1_scattered) of a slab under normal collimated unit flux.

    The beam travels along -z; scattering at optical depth t with density a e^{-t} dt; escaping
    upward with cosine mu (scattering cosine -mu) through optical path t/mu, or downward
    (scattering cosine +mu) through (tau - t)/mu; the flux per solid angle is p dOmega."""

    def r_int(mu):
        return 2 * math.pi * hg(-mu, g) * mu / (1 + mu) * -math.expm1(-tau * (1 + 1 / mu))

    def t_int(mu):
        # int_0^tau e^{-t} e^{-(tau-t)/mu} dt
        if abs(1 - mu) < 1e-9:
            inner = tau * math.exp(-tau)
        else:
            inner = mu * (math.exp(-tau) - math.exp(-tau / mu)) / (1 - mu) if mu > 0 else 0.0
        return 2 * math.pi * hg(mu, g) * inner

    r1 = scipy.integrate.quad(r_int, 0, 1, epsabs=0, epsrel=1e-11, limit=200)[0]
    t1 = scipy.integrate.quad(t_int, 0, 1, epsabs=0, epsrel=1e-11, limit=200, points=[0.9, 0.99])[0]
    return a * r1, a * t1


def compute():
    import iadpython

    worst_q = install_quadrature()
    cases = []
    for a, tau, g in CASES:
        r, t = ad_rt(a, tau, g, QUAD_PTS)
        r2, t2 = ad_rt(a, tau, g, QUAD_PTS_CHECK)
        cases.append(
            {
                "albedo": a,
                "tau": tau,
                "g": g,
                "R": r,
                "T": t,
                "T_unscattered": math.exp(-tau),
                "R_err": abs(r - r2),
                "T_err": abs(t - t2),
            }
        )
        print(f"a={a:<6} tau={tau:<5} g={g:<5} R={r:.7f}  T={t:.7f}  (dR {abs(r - r2):.1e}, dT {abs(t - t2):.1e})")

    checks = {"radau_max_abs_diff_vs_iadpython_n_le_24": worst_q, "no_scattering": [], "single_scattering": []}
    for tau in (0.1, 1.0, 4.0, 16.0):
        r, t = ad_rt(0.0, tau, 0.0, QUAD_PTS)
        checks["no_scattering"].append({"tau": tau, "R": r, "T": t, "exp_minus_tau": math.exp(-tau)})
        assert abs(r) < 1e-12 and abs(t / math.exp(-tau) - 1) < 1e-7, (tau, r, t)
    a_small = 1e-3
    for tau, g in ((0.1, 0.0), (1.0, 0.0), (1.0, 0.5), (0.5, 0.9), (4.0, 0.9)):
        r, t = ad_rt(a_small, tau, g, QUAD_PTS)
        r1, t1 = single_scatter(a_small, tau, g)
        ts = t - math.exp(-tau)
        checks["single_scattering"].append(
            {"albedo": a_small, "tau": tau, "g": g, "R_ad": r, "R1": r1, "T_ad_scattered": ts, "T1": t1}
        )
        print(
            f"single scattering a={a_small} tau={tau} g={g}: "
            f"R {r:.6e} vs {r1:.6e}, T-e^-tau {ts:.6e} vs {t1:.6e}"
        )
        assert abs(r / r1 - 1) < 2e-3 and abs(ts / t1 - 1) < 2e-3, (tau, g, r, r1, ts, t1)

    return {
        "description": (
            "Total reflectance R (UR1) and total transmittance T (UT1, unscattered exp(-tau) included) "
            "of a plane-parallel slab, collimated normal incidence, index-matched (n=1 everywhere), "
            "Henyey-Greenstein phase function; iadpython adding-doubling. "
            "Generated by bench/gen_slab_refs.py."
        ),
        "iadpython_version": iadpython.__version__,
        "quad_pts": QUAD_PTS,
        "quadrature": (
            "iadpython.quadrature.radau replaced by the same Radau rule via scipy roots_jacobi (see generator)"
        ),
        "err_estimate": f"R_err, T_err = |value(quad_pts={QUAD_PTS}) - value(quad_pts={QUAD_PTS_CHECK})|",
        "cases": cases,
        "checks": checks,
    }


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true", help="compare with the stored file instead of writing it")
    args = ap.parse_args(argv)
    data = compute()
    if args.check:
        old = json.loads(OUT.read_text())
        bad = 0
        for c_new, c_old in zip(data["cases"], old["cases"]):
            for k in ("albedo", "tau", "g", "R", "T"):
                if not math.isclose(c_new[k], c_old[k], rel_tol=1e-9, abs_tol=1e-12):
                    print(f"MISMATCH {k}: {c_old} vs {c_new}")
                    bad += 1
        if len(data["cases"]) != len(old["cases"]):
            print("MISMATCH: number of cases")
            bad += 1
        print("stored file matches" if not bad else f"{bad} mismatches")
        return 1 if bad else 0
    OUT.write_text(json.dumps(data, indent=1) + "\n")
    print(f"wrote {OUT}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
