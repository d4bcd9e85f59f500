"""Helpers shared by the benchmark scripts (not a test)."""

from __future__ import annotations

import os
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def turbida_bin() -> str:
    """The CLI binary to time: ``$TURBIDA_BIN``, else this repository's release (or debug) build."""
    env = os.environ.get("TURBIDA_BIN")
    if env:
        return env
    for sub in ("release", "debug"):
        p = REPO / "target" / sub / "turbida"
        if p.is_file():
            return str(p)
    raise SystemExit("no turbida binary (set TURBIDA_BIN)")


# Debian's libllvm19: Mitsuba's LLVM variants refuse LLVM 14 and abort with 15/16.
LLVM19 = "/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1"


def mitsuba_variants(requested: list[str]) -> list[str]:
    """The Mitsuba variants of ``requested`` that load here (pointing Dr.Jit at LLVM 19)."""
    import mitsuba as mi

    if "DRJIT_LIBLLVM_PATH" not in os.environ and os.path.exists(LLVM19):
        os.environ["DRJIT_LIBLLVM_PATH"] = LLVM19
    out = []
    for v in requested:
        try:
            mi.set_variant(v)
            mi.load_dict({"type": "sphere"})
            out.append(v)
        except Exception as e:  # noqa: BLE001
            print(f"(Mitsuba variant {v} unavailable: {e})", file=sys.stderr)
    return out
