"""Benchmark: turbida vs Mitsuba 3 on scenes/cornell_box.xml (not a test).

    .venv/bin/python bench/bench_cornell.py [--spp 64] [--res 256] [--max-depth 8] [--ref-spp 2048]
        [--turbida-cli]

Both renderers load the same XML (res, spp and max_depth set through its <default>s), render at
the same spp and max depth on all cores, and are timed warm: after one warm-up render (Mitsuba's
JIT compilation), the fastest of --repeats (3) timed renders counts. Each image's RMSE (linear RGB, all pixels and
channels) is measured against a high-spp Mitsuba reference rendered once and cached in
bench/results/ (git-ignored). Printed per renderer: time, samples/s, RMSE, and the efficiency
ratio (RMSE_m^2 * t_m) / (RMSE_t^2 * t_t): > 1 means turbida reaches a given error faster.
The reference's own noise adds about spp/ref_spp to both RMSE^2 (reported, not subtracted).
turbida is timed through its Python module, or with --turbida-cli through the CLI binary
($TURBIDA_BIN or this repository's target/release/turbida), taking the render time the CLI
prints (loading and writing excluded), as bench_media.py does. Use the CLI when the installed
module is older than the binary.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import subprocess
import sys
import time
from pathlib import Path

from _common import mitsuba_variants, turbida_bin

import numpy as np

REPO = Path(__file__).resolve().parent.parent
SCENE = REPO / "scenes" / "cornell_box.xml"
RESULTS = REPO / "bench" / "results"
REF_SEED = 12345
BENCH_SEED = 1


def rmse(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.sqrt(np.mean((np.asarray(a, np.float64) - np.asarray(b, np.float64)) ** 2)))


def mitsuba_render(
    variant: str, res: int, spp: int, max_depth: int, seed: int, pass_spp: int | None = None, repeats: int = 1
):
    """Returns (RGB image, seconds): after a warm-up render, the fastest of ``repeats`` timed
    renders (same seed, so the image is the same)."""
    import mitsuba as mi

    mi.set_variant(variant)
    scene = mi.load_file(str(SCENE), res=res, spp=spp, max_depth=max_depth)
    if pass_spp:  # reference: accumulate passes (bounded memory in the JIT variants)
        acc = np.zeros((res, res, 3))
        n = max(1, spp // pass_spp)
        t0 = time.perf_counter()
        for k in range(n):
            acc += np.array(mi.render(scene, spp=pass_spp, seed=seed + k), dtype=np.float64)[..., :3]
        return acc / n, time.perf_counter() - t0
    np.array(mi.render(scene, spp=spp, seed=seed + 1000))  # warm-up (JIT compile, caches)
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        img = np.array(mi.render(scene, spp=spp, seed=seed), dtype=np.float64)[..., :3]
        best = min(best, time.perf_counter() - t0)
    return img, best


def reference(res: int, ref_spp: int, max_depth: int, variant: str) -> np.ndarray:
    RESULTS.mkdir(parents=True, exist_ok=True)
    path = RESULTS / f"cornell_ref_{res}px_{ref_spp}spp_d{max_depth}.npy"
    if path.exists():
        return np.load(path)
    print(f"rendering the reference ({res}x{res}, {ref_spp} spp, {variant}); cached in {path} ...", flush=True)
    img, dt = mitsuba_render(variant, res, ref_spp, max_depth, REF_SEED, pass_spp=min(256, ref_spp))
    print(f"  reference took {dt:.1f} s", flush=True)
    np.save(path, img)
    return img


def turbida_cli_render(res: int, spp: int, max_depth: int, seed: int):
    """Render with the CLI binary; returns (image, the render time the CLI reports)."""
    import turbida  # only to read the EXR

    out = RESULTS / "cornell_cli_render.exr"
    cmd = [turbida_bin(), "render", str(SCENE), "-o", str(out), "--spp", str(spp), "--seed", str(seed),
           "-D", f"res={res}", "-D", f"spp={spp}", "-D", f"max_depth={max_depth}"]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"{cmd} failed: {r.stderr[-2000:]}")
    m = re.search(r"rendered .* in ([0-9.]+) s", r.stdout + r.stderr)
    return np.asarray(turbida.read_image(out), dtype=np.float64)[..., :3], float(m.group(1))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--spp", type=int, default=64)
    ap.add_argument("--res", type=int, default=256)
    ap.add_argument("--max-depth", type=int, default=8)
    ap.add_argument("--ref-spp", type=int, default=2048)
    ap.add_argument("--repeats", type=int, default=3, help="timed renders per renderer (the fastest counts)")
    ap.add_argument("--no-turbida", action="store_true", help="time Mitsuba only")
    ap.add_argument("--turbida-cli", action="store_true",
                    help="time the turbida CLI binary ($TURBIDA_BIN or target/release/turbida) instead of the module")
    args = ap.parse_args()

    variants = mitsuba_variants(["llvm_ad_spectral", "scalar_spectral"])
    if not variants:
        raise SystemExit("no Mitsuba spectral variant works")
    ref = reference(args.res, args.ref_spp, args.max_depth, variants[0])
    samples = args.res * args.res * args.spp
    rows = {}
    for v in variants:
        img, dt = mitsuba_render(v, args.res, args.spp, args.max_depth, BENCH_SEED, repeats=args.repeats)
        rows[f"mitsuba {v}"] = (dt, rmse(img, ref))
    if not args.no_turbida and args.turbida_cli:
        RESULTS.mkdir(parents=True, exist_ok=True)
        turbida_cli_render(args.res, args.spp, args.max_depth, BENCH_SEED + 1000)  # warm-up (page cache)
        dt = math.inf
        for _ in range(args.repeats):
            img, t = turbida_cli_render(args.res, args.spp, args.max_depth, BENCH_SEED)
            dt = min(dt, t)
        rows["turbida"] = (dt, rmse(img, ref))
    elif not args.no_turbida:
        import turbida

        scene = turbida.load_file(SCENE, res=args.res, spp=args.spp, max_depth=args.max_depth)
        turbida.render(scene, spp=args.spp, seed=BENCH_SEED + 1000)  # warm-up, same as Mitsuba
        dt = math.inf
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            img = turbida.render(scene, spp=args.spp, seed=BENCH_SEED)
            dt = min(dt, time.perf_counter() - t0)
        rows["turbida"] = (dt, rmse(img, ref))

    if "turbida" in rows:
        print(f"turbida: {'CLI ' + turbida_bin() if args.turbida_cli else 'Python module'}")
    print(f"\ncornell_box.xml {args.res}x{args.res}, {args.spp} spp, max_depth {args.max_depth}, "
          f"{os.cpu_count()} cores; reference: Mitsuba {variants[0]} {args.ref_spp} spp "
          f"(adds ~{args.spp / args.ref_spp:.1%} to RMSE^2)")
    print(f"{'renderer':28s} {'time s':>9s} {'Msamples/s':>11s} {'RMSE':>9s}")
    for k, (dt, e) in rows.items():
        print(f"{k:28s} {dt:9.3f} {samples / dt / 1e6:11.3f} {e:9.5f}")
    best_m = min((k for k in rows if k.startswith("mitsuba")), key=lambda k: rows[k][0] * rows[k][1] ** 2)
    out = {"args": vars(args), "rows": {k: {"seconds": a, "rmse": b} for k, (a, b) in rows.items()}}
    if "turbida" in rows:
        (tm, em), (tt, et) = rows[best_m], rows["turbida"]
        eff = (em * em * tm) / (et * et * tt)
        out["efficiency_vs_" + best_m] = eff
        print(f"efficiency (RMSE_m^2 t_m)/(RMSE_t^2 t_t) against {best_m}: {eff:.3f}"
              f"  ({'turbida' if eff > 1 else 'Mitsuba'} is more efficient)")
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / f"bench_cornell_{time.strftime('%Y%m%d-%H%M%S')}.json").write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
