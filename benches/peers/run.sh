#!/usr/bin/env bash
# `make peers`: twolink against OMPL on scenes/peers/ (docs/benchmarks.md, "Against OMPL").
# Makes its own venv (benches/peers/.venv) with OMPL's PyPI wheel and numpy, builds and installs
# the twolink wheel from this checkout (crates/py, maturin through pip; the Rust build is cached
# in target/), then runs compare.py, which writes benches/peers/out/{results.json,results.csv,
# summary.md}. Arguments are passed on to compare.py (--time-limit, --seed, scene files, ...).
set -euo pipefail
cd "$(dirname "$0")/../.."
VENV=benches/peers/.venv
PY="$VENV/bin/python"
if [ ! -x "$PY" ]; then
    python3 -m venv "$VENV"
    "$PY" -m pip install --quiet --upgrade pip
fi
"$PY" -m pip install --quiet -r benches/peers/requirements.txt
"$PY" -m pip install --quiet ./crates/py
exec "$PY" benches/peers/compare.py "$@"
