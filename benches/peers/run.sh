#!/usr/bin/env bash
# `make peers`: twolink against OMPL on scenes/peers/ (docs/benchmarks.md, "Against OMPL").
# Makes its own venv (benches/peers/.venv) with OMPL's PyPI wheel and numpy, builds and installs
# the twolink wheel from this checkout (crates/py, maturin through pip; the Rust build is cached
# in target/), then:
# 1. native OMPL: builds benches/peers/ompl_native.cpp with g++ against Debian's libompl-dev
#    (`apt-get install libompl-dev g++`; the binary goes to benches/peers/out/, not committed) and
#    runs native.py, which writes benches/peers/out/{native.json,native.md};
# 2. OMPL's PyPI wheel (Python validity callbacks): compare.py, which writes
#    benches/peers/out/{results.json,results.csv,summary.md}.
# Arguments are passed on to both (--time-limit, --seed, scene files, ...); PEERS_SKIP_PIP=1 runs
# the native comparison only.
set -euo pipefail
cd "$(dirname "$0")/../.."
VENV=benches/peers/.venv
PY="$VENV/bin/python"
OUT=benches/peers/out
if [ ! -x "$PY" ]; then
    python3 -m venv "$VENV"
    "$PY" -m pip install --quiet --upgrade pip
fi
"$PY" -m pip install --quiet -r benches/peers/requirements.txt
"$PY" -m pip install --quiet --force-reinstall --no-deps ./crates/py
OMPL_INC=$(ls -d /usr/include/ompl-1.* 2>/dev/null | sort -V | tail -1 || true)
if [ -z "$OMPL_INC" ]; then
    echo "run.sh: native OMPL is missing: apt-get install libompl-dev g++" >&2
    exit 1
fi
mkdir -p "$OUT"
g++ -O2 -std=c++17 -I"$OMPL_INC" -I/usr/include/eigen3 benches/peers/ompl_native.cpp -o "$OUT/ompl_native" -lompl
"$PY" benches/peers/native.py --binary "$OUT/ompl_native" "$@"
if [ "${PEERS_SKIP_PIP:-0}" != 1 ]; then
    "$PY" benches/peers/compare.py "$@"
fi
