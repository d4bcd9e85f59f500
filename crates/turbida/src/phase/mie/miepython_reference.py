"""Dev-only: reference values for the Lorenz-Mie tests in `solver.rs` and `size_distribution.rs`.

Run with miepython 3.3.0:  python miepython_reference.py
miepython writes m = n - ik; our solver uses Bohren & Huffman's m = n + ik, so m = 1.5+0.1i here
is miepython's 1.5-0.1j. S1/S2 use norm='wiscombe' (unnormalised, Bohren & Huffman's S1, S2).
"""
import numpy as np
import miepython

print("miepython", miepython.__version__)
MUS = [1.0, 0.5, 0.0, -0.5, -1.0]
for m, x in [(1.33, 0.1), (1.33, 1.0), (1.33, 10.0), (1.33, 100.0), (1.33, 1000.0), (1.5 - 0.1j, 5.0)]:
    qext, qsca, qback, g = miepython.efficiencies_mx(m, x)
    s1, s2 = miepython.S1_S2(m, x, np.array(MUS), norm="wiscombe")
    print(f"m={m} x={x}: qext={qext:.9e} qsca={qsca:.9e} qback={qback:.9e} g={g:.9e}")
    print("  |S1|^2 =", ", ".join(f"{v:.9e}" for v in np.abs(s1) ** 2))
    print("  |S2|^2 =", ", ".join(f"{v:.9e}" for v in np.abs(s2) ** 2))

# Fog-like lognormal: median radius 4 um, geometric std dev 1.5, water m = 1.33, lambda 550 nm.
# Per-particle averages <C_sca>, <C_abs> (um^2) and g, by the trapezoid rule in ln r over
# +-6 ln(sigma_g) with 4001 nodes (independent of the Rust quadrature).
r_g, s_g, lam = 4.0, 1.5, 0.55
for m in [1.33, 1.33 - 0.01j]:
    ln_r = np.linspace(np.log(r_g) - 6 * np.log(s_g), np.log(r_g) + 6 * np.log(s_g), 4001)
    r = np.exp(ln_r)
    w = np.exp(-((ln_r - np.log(r_g)) ** 2) / (2 * np.log(s_g) ** 2)) / (np.sqrt(2 * np.pi) * np.log(s_g))
    x = 2 * np.pi * r / lam
    qext, qsca, qback, g = miepython.efficiencies_mx(np.full_like(x, m, dtype=complex), x)
    area = np.pi * r**2
    c_sca = np.trapezoid(w * qsca * area, ln_r)
    c_ext = np.trapezoid(w * qext * area, ln_r)
    g_avg = np.trapezoid(w * qsca * area * g, ln_r) / c_sca
    print(f"lognormal m={m}: <C_sca>={c_sca:.9e} um^2 <C_abs>={c_ext - c_sca:.9e} um^2 g={g_avg:.9e}")
