"""Generate the cumulus-like density grid of ``hetero_cloud.xml`` in Mitsuba's ``.vol`` format.

    .venv/bin/python scenes/media/make_cloud.py                      # writes scenes/media/cloud_64.vol
    .venv/bin/python scenes/media/make_cloud.py --res 256 --out /tmp/cloud_256.vol

Deterministic (fixed seed), numpy only. The density is a union of a dozen soft spheres (a
heaped cumulus shape with a flattened base), eroded by a Worley-cell fBm ("billowy" noise)
and a little value-noise fBm, then smoothly thresholded, so it has a dense core, cauliflower
puffs on top and a wispy, sharp-ish edge. Values are in [0, 1]; the scene's medium ``scale``
turns them into extinction. The grid covers the unit cube [0, 1]^3 in its own coordinates
(the file's bbox); the scene's ``gridvolume`` ``to_world`` maps it onto the container cube.

``.vol`` layout (mitsuba3 ``src/volumes/grid.cpp``): ``b'VOL'``, version byte 3, int32 encoding 1
(float32), int32 xres, yres, zres, int32 channels (1), 6 float32 bbox, then float32 data with x
fastest: ``data[(z*yres + y)*xres + x]``. Voxel values sit at cell centres
((i + 0.5) / res) when Mitsuba looks them up (its trilinear lookup, ``use_grid_bbox`` false).
"""

from __future__ import annotations

import argparse
import struct
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
SEED = 20240611

# (centre x, y, z, radius) of the blobs in the unit cube; y is up. A wide low body, a tower
# left of centre, puffs around it.
BLOBS = [
    (0.50, 0.40, 0.50, 0.26),
    (0.33, 0.38, 0.46, 0.20),
    (0.68, 0.37, 0.52, 0.19),
    (0.44, 0.56, 0.48, 0.19),
    (0.58, 0.52, 0.56, 0.16),
    (0.40, 0.70, 0.50, 0.13),
    (0.52, 0.67, 0.42, 0.12),
    (0.22, 0.34, 0.55, 0.13),
    (0.79, 0.35, 0.42, 0.12),
    (0.50, 0.36, 0.26, 0.15),
    (0.48, 0.36, 0.74, 0.15),
    (0.64, 0.62, 0.40, 0.10),
]
BASE_Y = 0.25  # flat cloud base


def worley(p: np.ndarray, feat: np.ndarray) -> np.ndarray:
    """F1 Worley distance (periodic, one feature point per cell of the freq^3 lattice ``feat``,
    shape (freq, freq, freq, 3)) at points p (N, 3) in [0,1]."""
    freq = feat.shape[0]
    q = p * freq
    cell = np.floor(q).astype(np.int64)
    best = np.full(p.shape[0], np.inf)
    for dx in (-1, 0, 1):
        for dy in (-1, 0, 1):
            for dz in (-1, 0, 1):
                c = cell + np.array([dx, dy, dz])
                cw = np.mod(c, freq)
                fp = c + feat[cw[:, 0], cw[:, 1], cw[:, 2]]
                d = np.sum((q - fp) ** 2, axis=1)
                best = np.minimum(best, d)
    return np.sqrt(best)  # in cell units, ~[0, 1]


def value_noise(p: np.ndarray, lat: np.ndarray) -> np.ndarray:
    """Periodic trilinear value noise (lattice ``lat``, (freq, freq, freq)) with smoothstep fade, in [0, 1]."""
    freq = lat.shape[0]
    q = p * freq
    i0 = np.floor(q).astype(np.int64)
    f = q - i0
    f = f * f * (3 - 2 * f)
    out = np.zeros(p.shape[0])
    for dx in (0, 1):
        for dy in (0, 1):
            for dz in (0, 1):
                idx = np.mod(i0 + np.array([dx, dy, dz]), freq)
                w = (f[:, 0] if dx else 1 - f[:, 0]) * (f[:, 1] if dy else 1 - f[:, 1]) * (f[:, 2] if dz else 1 - f[:, 2])
                out += w * lat[idx[:, 0], idx[:, 1], idx[:, 2]]
    return out


def smoothstep(e0: float, e1: float, x: np.ndarray) -> np.ndarray:
    t = np.clip((x - e0) / (e1 - e0), 0, 1)
    return t * t * (3 - 2 * t)


WORLEY_FREQS = (4, 8, 16)
VALUE_FREQS = (8, 16, 32)


def _density_at(p: np.ndarray, feats, lats) -> np.ndarray:
    # Shape: smooth union (soft max) of blob fields 1 - |p - c| / r.
    k = 12.0
    acc = np.zeros(p.shape[0])
    for cx, cy, cz, r in BLOBS:
        d = np.sqrt((p[:, 0] - cx) ** 2 + ((p[:, 1] - cy) * 1.15) ** 2 + (p[:, 2] - cz) ** 2)
        acc += np.exp(k * (1 - d / r))
    field = np.log(acc) / k  # > 0 inside the (softened) union

    # Billowy erosion: inverted Worley fBm (3 octaves) plus a little value-noise fBm.
    billow, amp, tot = 0.0, 1.0, 0.0
    for feat in feats:
        billow = billow + amp * (1 - worley(p, feat))
        tot += amp
        amp *= 0.5
    billow /= tot  # large near the cells' feature points
    vn, amp, tot = 0.0, 1.0, 0.0
    for lat in lats:
        vn = vn + amp * value_noise(p, lat)
        tot += amp
        amp *= 0.5
    vn /= tot

    shaped = field - 0.45 * (1 - billow) - 0.12 * (vn - 0.5)
    # Flat base: fade out below BASE_Y, sharper than the top.
    shaped -= 0.6 * np.clip(BASE_Y - p[:, 1], 0, None) / 0.05
    dens = smoothstep(0.0, 0.22, shaped)
    dens *= 0.75 + 0.25 * billow  # some interior variation
    return dens


def cloud_density(res: int) -> np.ndarray:
    """Density on a res^3 grid, array indexed [z, y, x], float32 in [0, 1]. The noise lattices
    do not depend on ``res``, so every resolution samples the same cloud."""
    rng = np.random.default_rng(SEED)
    feats = [rng.random((f, f, f, 3)) for f in WORLEY_FREQS]
    lats = [rng.random((f, f, f)) for f in VALUE_FREQS]
    c = (np.arange(res) + 0.5) / res
    out = np.empty((res, res, res), np.float32)
    for iz in range(res):  # one z slab at a time (bounded memory at 256^3)
        y, x = np.meshgrid(c, c, indexing="ij")
        p = np.stack([x.ravel(), y.ravel(), np.full(x.size, c[iz])], axis=1)
        d = _density_at(p, feats, lats)
        # Keep a margin of empty voxels at the faces (the clamped trilinear lookup would
        # otherwise smear face values up to the container's walls).
        edge = np.minimum(p, 1 - p).min(axis=1)
        d *= smoothstep(1.5 / res, 4.0 / res, edge)
        out[iz] = d.reshape(res, res)
    return out


def write_vol(path: Path, data_zyx: np.ndarray, bbox=((0.0, 0.0, 0.0), (1.0, 1.0, 1.0))) -> None:
    zres, yres, xres = data_zyx.shape
    header = b"VOL" + bytes([3]) + struct.pack("<iiiii", 1, xres, yres, zres, 1)
    header += struct.pack("<6f", *bbox[0], *bbox[1])
    assert len(header) == 48
    with open(path, "wb") as f:
        f.write(header)
        f.write(np.ascontiguousarray(data_zyx, dtype="<f4").tobytes())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--res", type=int, default=64)
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args()
    out = args.out or HERE / f"cloud_{args.res}.vol"
    d = cloud_density(args.res)
    write_vol(out, d)
    print(f"{out}: {args.res}^3, {out.stat().st_size} bytes, mean {d.mean():.4f}, max {d.max():.4f}, "
          f"occupied {np.mean(d > 0.01):.3f}")


if __name__ == "__main__":
    main()
