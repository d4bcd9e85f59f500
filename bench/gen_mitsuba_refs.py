"""Render the Mitsuba 3 reference images for the canonical surface and media scenes.

    .venv/bin/python bench/gen_mitsuba_refs.py [--spp 16384] [--scenes cornell_box ...] [--preview]
    .venv/bin/python bench/gen_mitsuba_refs.py --set media [--spp 16384] [--preview] [--preview-hires 256]

For each ``scenes/<name>.xml`` it loads the scene unchanged (``res=64``), wraps the scene's own
``path`` integrator in Mitsuba's ``moment`` integrator and renders in passes of
``--pass-spp`` samples (pass k uses seed ``--seed + k``), accumulating the first and second
moments in float64. It writes, as float32 3-channel EXRs:

* ``tests/refs/<name>_mean.exr``: the mean, linear Rec.709 RGB (XYZ mean put through the
  XYZ->RGB matrix below; ``conftest.RGB_TO_XYZ`` is its exact inverse);
* ``tests/refs/<name>_var.exr``: the **per-sample variance in XYZ** (E[x^2] - E[x]^2 of the
  XYZ sample values), channels stored in the R, G, B slots = X, Y, Z. (Unlike Mitsuba's own
  ``_var`` files, which put the XYZ variance through XYZ->RGB.)

and ``tests/refs/refs.json`` with the metadata (Mitsuba version, variant, spp, seed, time,
mean RGB). ``--preview`` also writes sRGB PNGs of the 64x64 means to ``bench/results/previews``.
Uses ``llvm_ad_spectral`` when libLLVM 19 is available (set DRJIT_LIBLLVM_PATH or install
Debian's libllvm19), else ``scalar_spectral``; ``--variant`` forces one.

``--set media`` does the same for the participating-media scenes ``scenes/media/<name>.xml``
(their own ``volpath`` integrator, wrapped in ``moment``) and writes to ``tests/refs/media/``,
for ``tests/python/test_mitsuba_media_compare.py``; its self-check uses that test's spp
(MEDIA_TEST_SPP). ``--preview-hires SPP`` also renders each scene at 256x256 with SPP samples
(sRGB PNG ``bench/results/previews/<name>_mitsuba_256.png``), to look at the scenes.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "tests" / "python"))
import _refcheck as rc  # noqa: E402  (the test suite's checks and settings)

SCENES = ["cornell_box", "glass_sphere", "envmap", "mesh"]
# Participating-media scenes (scenes/media/, refs in tests/refs/media/). Keep MEDIA_SCENES and
# MEDIA_TEST_SPP equal to SCENES and SPP in tests/python/test_mitsuba_media_compare.py (the
# test checks the spp recorded in refs.json's "selfcheck").
MEDIA_SCENES = ["homogeneous_box", "hg_sphere_sun", "hetero_cloud", "chromatic_medium"]
MEDIA_TEST_SPP = 1024
SETS = {
    # name: (scene directory, default output directory, scene list, the test's spp)
    "surface": (REPO / "scenes", REPO / "tests" / "refs", SCENES, rc.COMPARE_SPP),
    "media": (REPO / "scenes" / "media", REPO / "tests" / "refs" / "media", MEDIA_SCENES, MEDIA_TEST_SPP),
}
RES = rc.COMPARE_RES
SELFCHECK_SEED = 1_000_003  # far from the reference passes' seeds
DEFAULT_SPP = 16384
DEFAULT_PASS_SPP = 1024
DEFAULT_SEED = 0
LLVM19 = "/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1"

XYZ_TO_RGB = rc.XYZ_TO_RGB


def pick_variant(requested: str | None) -> str:
    import mitsuba as mi

    if requested:
        mi.set_variant(requested)
        return requested
    if "DRJIT_LIBLLVM_PATH" not in os.environ and os.path.exists(LLVM19):
        os.environ["DRJIT_LIBLLVM_PATH"] = LLVM19
    for v in ("llvm_ad_spectral", "scalar_spectral"):
        try:
            mi.set_variant(v)
            # Force the JIT backend to initialise now, so a missing libLLVM fails here.
            mi.load_dict({"type": "sphere"})
            return v
        except Exception as e:  # noqa: BLE001
            print(f"variant {v} unavailable: {e}", file=sys.stderr)
    raise SystemExit("no spectral Mitsuba variant works")


def render_moments(path: Path, spp: int, pass_spp: int, seed: int):
    """Returns (mean_xyz, per-sample var_xyz) as float64 (H, W, 3)."""
    import mitsuba as mi

    scene = mi.load_file(str(path), res=RES, spp=pass_spp)
    moment = mi.load_dict({"type": "moment", "integrator": scene.integrator()})
    names = moment.aov_names()
    assert names[:3] == ["integrator.X", "integrator.Y", "integrator.Z"], names
    assert names[3:6] == ["m2_integrator.X", "m2_integrator.Y", "m2_integrator.Z"], names
    npass = max(1, spp // pass_spp)
    m1 = np.zeros((RES, RES, 3))
    m2 = np.zeros((RES, RES, 3))
    for k in range(npass):
        img = np.array(mi.render(scene, integrator=moment, spp=pass_spp, seed=seed + k), dtype=np.float64)
        # Channels: film R, G, B, then the moment AOVs X, Y, Z, X^2, Y^2, Z^2 (XYZ, per pixel
        # averages over this pass's samples).
        assert img.shape == (RES, RES, 9), img.shape
        m1 += img[..., 3:6]
        m2 += img[..., 6:9]
    m1 /= npass
    m2 /= npass
    return m1, m2 - m1 * m1, npass * pass_spp


def selfcheck(
    name: str,
    ref_xyz: np.ndarray,
    var_xyz: np.ndarray,
    ref_spp: int,
    scene_dir: Path = REPO / "scenes",
    test_spp: int = rc.COMPARE_SPP,
) -> dict:
    """Render with Mitsuba at the test's spp and an unrelated seed; apply the test's checks."""
    import mitsuba as mi

    scene = mi.load_file(str(scene_dir / f"{name}.xml"), res=RES, spp=test_spp)
    img = np.array(mi.render(scene, spp=test_spp, seed=SELFCHECK_SEED), dtype=np.float64)
    ours_xyz = rc.rgb_to_xyz(img[..., :3])
    # Round-trip the reference through float32 RGB exactly as the test reads it.
    ref_rgb = (ref_xyz @ XYZ_TO_RGB.T).astype(np.float32)
    ref_xyz32 = rc.rgb_to_xyz(ref_rgb)
    zt = rc.z_test(ours_xyz, ref_xyz32, var_xyz.astype(np.float32), test_spp)
    ratio = rc.mean_ratio(img[..., :3], ref_rgb)
    rmse = rc.rmse_xyz(ours_xyz, ref_xyz32)
    exp_rmse = rc.expected_rmse_xyz(var_xyz, test_spp, ref_spp)
    return {
        "spp": test_spp,
        "seed": SELFCHECK_SEED,
        "z_fail": zt.n_fail,
        "z_allowed": zt.n_allowed,
        "z_passed": zt.passed,
        "mean_ratio_rgb": [round(float(x), 5) for x in ratio],
        "rmse_xyz": round(rmse, 5),
        "expected_rmse_xyz": round(exp_rmse, 5),
        "rmse_over_expected": round(rmse / exp_rmse, 3),
        "mean_stderr_rel_xyz": [round(float(x), 5) for x in rc.mean_stderr_rel(var_xyz, ref_xyz, test_spp)],
    }


def inputs_sha1(xml: Path) -> str:
    """SHA-1 over the scene XML and the files it names (``name="filename"``) that exist relative
    to it, so a test can tell when a reference is older than its scene."""
    import hashlib
    import re

    h = hashlib.sha1(xml.read_bytes())
    for fn in re.findall(r'name="filename"\s+value="([^"$]+)"', xml.read_text()):
        f = xml.parent / fn
        if f.is_file():
            h.update(f.read_bytes())
    return h.hexdigest()


def write_exr(path: Path, arr: np.ndarray) -> None:
    import mitsuba as mi

    mi.Bitmap(np.ascontiguousarray(arr, dtype=np.float32), mi.Bitmap.PixelFormat.RGB).write(str(path))


def write_png(path: Path, rgb: np.ndarray, scale: int = 4) -> None:
    from PIL import Image

    a = np.clip(rgb, 0, None)
    srgb = np.where(a <= 0.0031308, 12.92 * a, 1.055 * np.power(a, 1 / 2.4) - 0.055)
    img = Image.fromarray((np.clip(srgb, 0, 1) * 255 + 0.5).astype(np.uint8))
    img.resize((img.width * scale, img.height * scale), Image.NEAREST).save(path)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--spp", type=int, default=DEFAULT_SPP)
    ap.add_argument("--pass-spp", type=int, default=DEFAULT_PASS_SPP)
    ap.add_argument("--seed", type=int, default=DEFAULT_SEED)
    ap.add_argument("--set", choices=sorted(SETS), default="surface", help="scene set (default: surface)")
    ap.add_argument("--scenes", nargs="*", default=None, help="default: every scene of the set")
    ap.add_argument("--variant", default=None)
    ap.add_argument("--out", type=Path, default=None, help="default: tests/refs (surface) or tests/refs/media")
    ap.add_argument("--preview", action="store_true")
    ap.add_argument(
        "--preview-hires",
        type=int,
        default=0,
        metavar="SPP",
        help="also render each scene at 256x256 with SPP samples to bench/results/previews/<name>_mitsuba_256.png",
    )
    ap.add_argument(
        "--no-selfcheck",
        action="store_true",
        help="skip rendering an independent Mitsuba image at the test's spp and applying the test's checks to it",
    )
    ap.add_argument("--selfcheck-only", action="store_true", help="only re-run the self-check on the stored refs")
    args = ap.parse_args()
    scene_dir, default_out, default_scenes, test_spp = SETS[args.set]
    args.out = args.out or default_out
    args.scenes = args.scenes or default_scenes

    variant = pick_variant(args.variant)
    import mitsuba as mi

    args.out.mkdir(parents=True, exist_ok=True)
    meta_path = args.out / "refs.json"
    meta = json.loads(meta_path.read_text()) if meta_path.exists() else {}
    meta["_convention"] = (
        "<scene>_mean.exr: linear Rec.709 RGB mean; <scene>_var.exr: per-sample variance in CIE XYZ "
        "(X, Y, Z stored in the R, G, B channels); 64x64 float32"
    )
    pass_spp = min(args.pass_spp, args.spp)
    for name in args.scenes:
        if args.selfcheck_only:
            ref_rgb = np.array(mi.Bitmap(str(args.out / f"{name}_mean.exr")), dtype=np.float64)
            var_xyz = np.array(mi.Bitmap(str(args.out / f"{name}_var.exr")), dtype=np.float64)
            meta[name]["selfcheck"] = selfcheck(
                name, rc.rgb_to_xyz(ref_rgb), var_xyz, meta[name]["spp"], scene_dir, test_spp
            )
            print(name, json.dumps(meta[name]["selfcheck"]), flush=True)
            continue
        if args.preview_hires:
            prev = REPO / "bench" / "results" / "previews"
            prev.mkdir(parents=True, exist_ok=True)
            hi = mi.load_file(str(scene_dir / f"{name}.xml"), res=256, spp=args.preview_hires)
            img = np.array(mi.render(hi, spp=args.preview_hires, seed=args.seed), dtype=np.float64)[..., :3]
            write_png(prev / f"{name}_mitsuba_256.png", img, scale=1)
        t0 = time.time()
        mean_xyz, var_xyz, spp = render_moments(scene_dir / f"{name}.xml", args.spp, pass_spp, args.seed)
        dt = time.time() - t0
        mean_rgb = mean_xyz @ XYZ_TO_RGB.T
        write_exr(args.out / f"{name}_mean.exr", mean_rgb)
        write_exr(args.out / f"{name}_var.exr", var_xyz)
        if args.preview:
            prev = REPO / "bench" / "results" / "previews"
            prev.mkdir(parents=True, exist_ok=True)
            write_png(prev / f"{name}_mitsuba_64.png", mean_rgb)
        # Relative standard error of the reference's mean (per entry), for the README.
        rel_se = np.sqrt(np.maximum(var_xyz, 0) / spp) / np.maximum(mean_xyz, 1e-3)
        entry = {
            "mitsuba": mi.__version__,
            "variant": variant,
            "res": RES,
            "spp": spp,
            "pass_spp": pass_spp,
            "seeds": f"{args.seed}..{args.seed + spp // pass_spp - 1}",
            "seconds": round(dt, 1),
            "mean_rgb": [round(float(x), 5) for x in mean_rgb.reshape(-1, 3).mean(0)],
            "mean_xyz": [round(float(x), 5) for x in mean_xyz.reshape(-1, 3).mean(0)],
            "max_var_xyz": round(float(var_xyz.max()), 4),
            "median_rel_stderr_Y": round(float(np.median(rel_se[..., 1])), 5),
        }
        if args.set != "surface":
            entry["inputs_sha1"] = inputs_sha1(scene_dir / f"{name}.xml")
        if not args.no_selfcheck:
            entry["selfcheck"] = selfcheck(name, mean_xyz, var_xyz, spp, scene_dir, test_spp)
        meta[name] = entry
        print(name, json.dumps(entry), flush=True)
    meta_path.write_text(json.dumps(meta, indent=1, sort_keys=True) + "\n")


if __name__ == "__main__":
    main()
