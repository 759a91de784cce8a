#!/usr/bin/env bash
# Builds the Python package `sinew` from this checkout and runs its pytest suite:
#   1. a venv in target/py-venv with maturin, pytest, numpy and scipy (pip, from PyPI);
#   2. the `sinew` CLI the tests compare with: $SINEW_BIN, else `cargo build --release -p sinew-cli`
#      (from .ci/run, after `cargo test --release --workspace`, pass SINEW_BIN=target/release/sinew);
#   3. `maturin build --release` of crates/sinew-py into target/wheels (SINEW_OFFLINE=1 adds
#      --offline once the crates are fetched), then `pip install` of that wheel;
#   4. pytest on crates/sinew-py/tests.
# Usage: bash crates/sinew-py/run_tests.sh [pytest arguments]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$ROOT"
VENV="$ROOT/target/py-venv"
PYTHON="${PYTHON:-python3}"

if [ ! -x "$VENV/bin/python" ]; then
    echo "== creating $VENV"
    "$PYTHON" -m venv "$VENV"
fi
echo "== pip install maturin pytest numpy scipy"
"$VENV/bin/python" -m pip install -q --disable-pip-version-check "maturin>=1.9.4,<2" pytest numpy scipy

offline=()
if [ -n "${SINEW_OFFLINE:-}" ]; then offline=(--offline); fi
# The CLI the tests compare with: $SINEW_BIN if given (CI passes the binary `cargo test` built),
# else this checkout's, built here.
if [ -z "${SINEW_BIN:-}" ]; then
    echo "== sinew CLI (reference for the tests)"
    cargo build --release -p sinew-cli ${offline[@]+"${offline[@]}"}
    SINEW_BIN="$ROOT/target/release/sinew"
fi
[ -x "$SINEW_BIN" ] || { echo "SINEW_BIN=$SINEW_BIN is not an executable" >&2; exit 1; }
export SINEW_BIN

echo "== maturin build --release"
rm -f "$ROOT"/target/wheels/sinew-*.whl
start=$(date +%s)
"$VENV/bin/maturin" build --release --strip -m crates/sinew-py/Cargo.toml --out "$ROOT/target/wheels" ${offline[@]+"${offline[@]}"}
echo "wheel built in $(( $(date +%s) - start )) s"
"$VENV/bin/python" -m pip install -q --disable-pip-version-check --force-reinstall --no-deps "$ROOT"/target/wheels/sinew-*.whl

echo "== pytest crates/sinew-py/tests"
cd "$ROOT/crates/sinew-py"
"$VENV/bin/python" -m pytest -q -rA tests "$@"
