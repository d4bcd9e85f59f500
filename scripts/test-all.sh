#!/usr/bin/env bash
# The whole test suite: Rust unit/integration tests, then the Python package and its pytest
# suite (API, CLI, and image comparisons against Mitsuba 3 and Mitsuba's media test data).
# Installs everything it needs from the project's own files (Cargo.lock, pyproject.toml).
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== rustfmt"
cargo fmt --all --check

echo "== cargo test"
cargo test --workspace --locked

echo "== rustdoc (broken intra-doc links are errors)"
RUSTDOCFLAGS="-D warnings" cargo doc --locked --no-deps -p turbida

echo "== build the CLI (release)"
cargo build --release --locked -p turbida-cli

echo "== Python package + test dependencies"
VENV=${TURBIDA_VENV:-.venv}
if [ ! -x "$VENV/bin/python" ]; then
  python3 -m venv "$VENV"
fi
"$VENV/bin/python" -m pip install -q --upgrade pip
"$VENV/bin/python" -m pip install -q -e ".[test]"

echo "== pytest"
set +e
# Cargo's own output folder, which CARGO_TARGET_DIR moves (relative to here, as cargo reads it).
TARGET_DIR=${CARGO_TARGET_DIR:-target}
case "$TARGET_DIR" in /*) ;; *) TARGET_DIR="$PWD/$TARGET_DIR" ;; esac
TURBIDA_BIN="$TARGET_DIR/release/turbida" "$VENV/bin/python" -m pytest -q -ra --runslow tests/python "$@"
rc=$?
set -e
if [ "$rc" -eq 5 ]; then
  echo "pytest collected no tests: that is a failure of the suite, not a pass" >&2
  exit 1
fi
exit "$rc"
