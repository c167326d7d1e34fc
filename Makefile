# The README's commands. Nothing beyond a Rust toolchain and Python 3 is assumed: the Python side
# (pytest, mcap, numpy, hypothesis, mypy) is installed into a fresh venv under .venv, and the
# binding (crates/py) is built into it by pip, which fetches maturin as the build backend.
VENV ?= .venv
PY := $(VENV)/bin/python

.PHONY: test test-rust test-python test-js test-browser python-binding bench-python bench-serve run peers

test: test-rust test-python test-js test-browser

test-rust:
	cargo test --locked

$(VENV)/.ready: Makefile crates/py/requirements-test.txt
	python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r crates/py/requirements-test.txt
	touch $@

# The wheel of crates/py in the dev profile, built into the workspace's target/ so that it reuses
# what `cargo test` compiled (the two builds resolve the same dependency features: see the
# comments in crates/py/Cargo.toml); reinstalled on every run, so the tests see the current source.
python-binding: $(VENV)/.ready
	MATURIN_PEP517_ARGS="--profile dev" $(PY) -m pip install --quiet --force-reinstall --no-deps ./crates/py

test-python: python-binding
	$(PY) -m mypy.stubtest twolink._twolink
	$(PY) -m mypy --strict examples/quickstart.py crates/py/bench/query_overhead.py
	$(PY) -m pytest -q crates/py/tests crates/sim/tests/python tests/python

# The page of `plan serve`: its pure ES modules under node's own test runner (no npm packages).
test-js:
	node --test tests/js/

# `plan serve` in a real browser: Debian's Chromium (installed when missing; never
# `playwright install`) driven by Playwright's Python client from .venv, against the debug `plan`
# binary that `cargo test` built; paths are re-checked with the binding. The binary comes from
# `cargo test --no-run`, a no-op after `cargo test`: `cargo build --bin plan` resolves the
# dependencies' features for the root package alone and compiled the whole tree again.
$(VENV)/.browser-ready: $(VENV)/.ready tests/browser/requirements.txt
	tests/browser/ensure-chromium.sh
	$(PY) -m pip install --quiet -r tests/browser/requirements.txt
	touch $@

test-browser: python-binding $(VENV)/.browser-ready
	cargo test --locked --no-run
	$(PY) -m pytest -q tests/browser/test_serve.py

# The page's speed on the release binary (docs/benchmarks.md, "plan serve"): drag end to path
# drawn, and the WebSocket round trip while dragging. Numbers, not a pass/fail test.
bench-serve: $(VENV)/.browser-ready
	cargo build --release --locked --bin plan
	TWOLINK_PLAN_BIN=target/release/plan $(PY) tests/browser/bench_serve.py

# The Python overhead of a roadmap query against criterion's prm/query_astar_shortcut: a release
# wheel in its own venv (.venv-bench), then the timeit script.
bench-python:
	python3 -m venv .venv-bench
	.venv-bench/bin/python -m pip install --quiet --upgrade pip
	.venv-bench/bin/python -m pip install --quiet --force-reinstall ./crates/py
	.venv-bench/bin/python crates/py/bench/query_overhead.py

# The README's first command: the default scene into out/.
run:
	cargo run --release --bin plan -- --out out

# twolink against OMPL on scenes/peers (docs/benchmarks.md, "Against OMPL"): its own venv with
# OMPL's wheel and the twolink wheel, about 5 minutes; not part of `make test`.
peers:
	benches/peers/run.sh
