# The README's commands. Nothing beyond a Rust toolchain and Python 3 is assumed: the Python side
# (pytest, mcap, numpy) is installed into a fresh venv under .venv.
VENV ?= .venv
PY := $(VENV)/bin/python

.PHONY: test test-rust test-python run peers

test: test-rust test-python

test-rust:
	cargo test --locked

$(VENV)/.ready: Makefile
	python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet pytest mcap numpy
	touch $@

test-python: $(VENV)/.ready
	$(PY) -m pytest -q crates/sim/tests/python tests/python

# The README's first command: the default scene into out/.
run:
	cargo run --release --bin plan -- --out out

# twolink against OMPL on scenes/peers (docs/benchmarks.md, "Against OMPL"): its own venv with
# OMPL's wheel and the twolink wheel, about 5 minutes; not part of `make test`.
peers:
	benches/peers/run.sh
