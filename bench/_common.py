"""Helpers shared by the benchmark scripts (not a test)."""

from __future__ import annotations

import os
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
