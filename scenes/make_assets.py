"""Regenerate the procedural assets of the canonical scenes (deterministic, no inputs).

    .venv/bin/python scenes/make_assets.py

* ``meshes/torus.obj``: torus in the xz plane, major radius 0.6, minor radius 0.25,
  48 x 24 quads = 2304 triangles, with ``vt`` (u around the ring, v around the tube) and ``vn``.
* ``textures/sky_64x32.exr``: 64 x 32 float32 RGB lat-long sky in Mitsuba's convention
  (row 0 = +Y; u = atan2(d.x, -d.z) / 2pi, v = acos(d.y) / pi): blue gradient above the
  horizon, dim brown ground below, and a Gaussian "sun" (peak ~200, sigma 4 deg) at 35 deg
  elevation. Written with Mitsuba's Bitmap (dev dependency only).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent

TORUS_R, TORUS_r, TORUS_NU, TORUS_NV = 0.6, 0.25, 48, 24
SKY_W, SKY_H = 64, 32
SUN_ELEVATION_DEG, SUN_U, SUN_SIGMA_DEG, SUN_PEAK = 35.0, 0.35, 4.0, 200.0


def write_torus(path: Path) -> int:
    lines = [f"# torus R={TORUS_R} r={TORUS_r}, {TORUS_NU}x{TORUS_NV} quads, written by make_assets.py"]
    nu, nv = TORUS_NU, TORUS_NV
    for i in range(nu + 1):
        a = 2 * math.pi * i / nu
        for j in range(nv + 1):
            b = 2 * math.pi * j / nv
            # Outward normal of the tube; ring in the xz plane.
            n = (math.cos(b) * math.cos(a), math.sin(b), -math.cos(b) * math.sin(a))
            c = (TORUS_R * math.cos(a), 0.0, -TORUS_R * math.sin(a))
            p = tuple(c[k] + TORUS_r * n[k] for k in range(3))
            lines.append("v %.6f %.6f %.6f" % p)
    for i in range(nu + 1):
        for j in range(nv + 1):
            lines.append("vt %.6f %.6f" % (i / nu, j / nv))
    for i in range(nu + 1):
        a = 2 * math.pi * i / nu
        for j in range(nv + 1):
            b = 2 * math.pi * j / nv
            lines.append("vn %.6f %.6f %.6f" % (math.cos(b) * math.cos(a), math.sin(b), -math.cos(b) * math.sin(a)))
    ntri = 0
    idx = lambda i, j: i * (nv + 1) + j + 1  # noqa: E731  (OBJ is 1-based)
    for i in range(nu):
        for j in range(nv):
            a, b, c, d = idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)
            # Counter-clockwise seen from outside (checked below against the normals).
            for tri in ((a, b, c), (a, c, d)):
                lines.append("f " + " ".join(f"{k}/{k}/{k}" for k in tri))
                ntri += 1
    path.write_text("\n".join(lines) + "\n")
    return ntri


def check_torus_winding(path: Path) -> None:
    v, vn, faces = [], [], []
    for line in path.read_text().splitlines():
        t = line.split()
        if not t:
            continue
        if t[0] == "v":
            v.append([float(x) for x in t[1:4]])
        elif t[0] == "vn":
            vn.append([float(x) for x in t[1:4]])
        elif t[0] == "f":
            faces.append([int(x.split("/")[0]) - 1 for x in t[1:4]])
    v, vn, f = np.array(v), np.array(vn), np.array(faces)
    ng = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    assert np.all(np.einsum("ij,ij->i", ng, vn[f].mean(axis=1)) > 0), "torus winding disagrees with vn"


def sky_image() -> np.ndarray:
    img = np.zeros((SKY_H, SKY_W, 3), np.float64)
    el = math.radians(SUN_ELEVATION_DEG)
    phi_s = 2 * math.pi * SUN_U
    sun = np.array([math.cos(el) * math.sin(phi_s), math.sin(el), -math.cos(el) * math.cos(phi_s)])
    zenith, horizon, ground = np.array([0.12, 0.3, 0.9]), np.array([0.85, 0.9, 1.0]), np.array([0.25, 0.2, 0.15])
    for r in range(SKY_H):
        theta = math.pi * (r + 0.5) / SKY_H
        for c in range(SKY_W):
            phi = 2 * math.pi * (c + 0.5) / SKY_W
            d = np.array([math.sin(theta) * math.sin(phi), math.cos(theta), -math.sin(theta) * math.cos(phi)])
            if d[1] >= 0:
                t = d[1] ** 0.5
                col = (1 - t) * horizon + t * zenith
            else:
                col = ground * 0.6
            ang = math.degrees(math.acos(max(-1.0, min(1.0, float(d @ sun)))))
            col = col + SUN_PEAK * math.exp(-0.5 * (ang / SUN_SIGMA_DEG) ** 2) * np.array([1.0, 0.95, 0.85])
            img[r, c] = col
    return img.astype(np.float32)


def main() -> None:
    (HERE / "meshes").mkdir(exist_ok=True)
    (HERE / "textures").mkdir(exist_ok=True)
    obj = HERE / "meshes" / "torus.obj"
    ntri = write_torus(obj)
    check_torus_winding(obj)
    print(f"wrote {obj} ({ntri} triangles, {obj.stat().st_size} bytes)")

    import mitsuba as mi

    mi.set_variant("scalar_rgb")
    sky = sky_image()
    out = HERE / "textures" / "sky_64x32.exr"
    mi.Bitmap(sky, mi.Bitmap.PixelFormat.RGB).write(str(out))
    print(f"wrote {out} (mean RGB {sky.reshape(-1, 3).mean(0)}, max {sky.max():.1f})")


if __name__ == "__main__":
    main()
