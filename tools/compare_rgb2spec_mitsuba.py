#!/usr/bin/env python3
"""Compare our Jakob–Hanika table (crates/turbida/data/rgb2spec_srgb.bin) with Mitsuba 3's.

Dev-only. Usage: .venv/bin/python tools/compare_rgb2spec_mitsuba.py
Prints, per colour, the largest |ours − Mitsuba| of the albedo spectrum over 360–830 nm.
"""
import os
import struct

import mitsuba as mi
import numpy as np

PATH = os.path.join(os.path.dirname(__file__), "..", "crates", "turbida", "data", "rgb2spec_srgb.bin")


def load():
    b = open(PATH, "rb").read()
    assert b[:4] == b"TJH1"
    res = struct.unpack("<I", b[4:8])[0]
    f = np.frombuffer(b[8:], dtype="<f4")
    return res, f[:res], f[res:].reshape(3, res, res, res, 3)


def lookup(table, rgb):
    """Trilinear lookup as RgbToSpectrumTable::lookup (pbrt-v4 layout)."""
    res, z_nodes, c = table
    rgb = np.clip(np.asarray(rgb, float), 0, 1)
    if rgb[0] == rgb[1] == rgb[2]:
        r = rgb[0]
        return np.array([0, 0, (r - 0.5) / np.sqrt(r * (1 - r))])
    l = int(np.argmax(rgb))
    z = rgb[l]
    x, y = rgb[(l + 1) % 3] * (res - 1) / z, rgb[(l + 2) % 3] * (res - 1) / z
    xi, yi = min(int(x), res - 2), min(int(y), res - 2)
    zi = min(max(np.searchsorted(z_nodes, z, side="right") - 1, 0), res - 2)
    dx, dy, dz = x - xi, y - yi, (z - z_nodes[zi]) / (z_nodes[zi + 1] - z_nodes[zi])
    out = 0
    for a, wz in ((0, 1 - dz), (1, dz)):
        for bb, wy in ((0, 1 - dy), (1, dy)):
            for cc, wx in ((0, 1 - dx), (1, dx)):
                out = out + wz * wy * wx * c[l, zi + a, yi + bb, xi + cc].astype(float)
    return out


def main():
    mi.set_variant("scalar_spectral")
    table = load()
    lam = np.arange(360.0, 831.0, 1.0)
    si = mi.SurfaceInteraction3f()
    for rgb in [(0.8, 0.3, 0.1), (0.1, 0.5, 0.9), (0.2, 0.8, 0.2), (0.9, 0.9, 0.1), (0.5, 0.5, 0.5),
                (0.05, 0.02, 0.6)]:
        c = lookup(table, rgb)
        x = (c[0] * lam + c[1]) * lam + c[2]
        ours = 0.5 + x / (2 * np.sqrt(1 + x * x))
        tex = mi.load_dict({"type": "srgb", "color": list(rgb)})
        theirs = []
        for i in range(0, len(lam), 4):
            w = list(lam[i : i + 4]) + [lam[-1]] * (4 - len(lam[i : i + 4]))
            si.wavelengths = mi.Color4f(*w) if hasattr(mi, "Color4f") else w
            v = tex.eval(si)
            theirs += [float(v[k]) for k in range(4)][: len(lam[i : i + 4])]
        theirs = np.array(theirs)
        d = np.abs(ours - theirs)
        print(f"rgb {rgb}: max |Δ| {d.max():.4f} at {lam[d.argmax()]:.0f} nm, mean {d.mean():.4f}")


if __name__ == "__main__":
    main()
