# The project's commands. `make test` is the one test command (README, CI): it creates the
# Python virtual environment if needed, installs the Python module `sph` into it, then runs every
# Rust test and every Python test.

VENV := .venv
PYTHON := $(VENV)/bin/python
CARGO ?= cargo

.PHONY: test rust-test python-test python-module venv sod stability convergence-docs scaling-docs clean

test: rust-test python-test

# The benches are compiled too (not run: benchmarks measure, tests assert), so that an API
# change cannot leave them broken.
rust-test:
	$(CARGO) test --release --workspace
	$(CARGO) bench --workspace --no-run

python-test: python-module
	$(CARGO) build --release --bin sph
	$(PYTHON) -m pytest -q tests/python

# The README's install line, into .venv. The build shares the workspace's target/ (and so the
# HDF5 built from source for the CLI) instead of one of its own; after the first build it takes
# seconds.
python-module: venv
	CARGO_TARGET_DIR=$(CURDIR)/target $(PYTHON) -m pip install --disable-pip-version-check ./crates/sph-py

venv: $(VENV)/.installed

$(VENV)/.installed: requirements-test.txt
	python3 -m venv $(VENV)
	$(PYTHON) -m pip install --quiet --upgrade pip
	$(PYTHON) -m pip install --quiet -r requirements-test.txt
	touch $@

sod:
	$(CARGO) run --release -- cases/sod.toml

# The numerical stability study (issue 7): runs it and writes docs/stability.md with its data in
# docs/stability/*.csv, then draws the plots (about ten minutes on two cores).
stability: venv
	$(CARGO) run --release -p sph-studies --bin sph-stability
	$(PYTHON) scripts/plot_stability.py

# The generated sections of docs/performance.md and their data in docs/performance/ (run time
# against error on Sod: a few minutes; scaling of the block impact up to 10^6 particles: longer).
# `sph convergence` and `sph scaling` without --docs write into out/ instead.
convergence-docs:
	$(CARGO) run --release -- convergence cases/sod.toml --docs

scaling-docs:
	$(CARGO) run --release -- scaling --docs

clean:
	rm -rf out $(VENV)
