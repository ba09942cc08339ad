# The project's commands. `make test` is the one test command (README, CI): it runs every Rust
# test, builds the Python wheel, installs it into the virtual environment .venv (with no Rust
# toolchain on the PATH, as a user's machine has none) and runs every Python test against it.

VENV := .venv
PYTHON := $(VENV)/bin/python
CARGO ?= cargo
# maturin builds the wheel from a venv of its own, so that .venv holds what a user installs.
BUILD_VENV := target/build-venv
WHEELS := target/wheels
# The PATH without the directories that hold cargo or rustc: installing the wheel must not need them.
NO_RUST_PATH := $(shell echo "$$PATH" | tr ':' '\n' | while read -r d; do [ -x "$$d/cargo" ] || [ -x "$$d/rustc" ] || printf '%s:' "$$d"; done | sed 's/:$$//')

.PHONY: test rust-test python-test python-module wheel venv sod stability convergence-docs solid-convergence-docs scaling-docs clean

test: rust-test python-test

# The benches are compiled too (not run: benchmarks measure, tests assert), so that an API
# change cannot leave them broken.
rust-test:
	$(CARGO) test --release --workspace
	$(CARGO) bench --workspace --no-run

python-test: python-module
	$(CARGO) build --release --bin sph
	$(PYTHON) -m pytest -q tests/python

# The wheel users install (`pip install target/wheels/sph_solver-*.whl`): the solver with HDF5
# linked in statically, tagged manylinux by maturin's compliance check. It shares the workspace's
# target/ (and so the HDF5 built for the CLI).
wheel: $(BUILD_VENV)/.installed
	rm -rf $(WHEELS)
	CARGO_TARGET_DIR=$(CURDIR)/target $(BUILD_VENV)/bin/maturin build --release \
		--manifest-path crates/sph-py/Cargo.toml --out $(WHEELS)

$(BUILD_VENV)/.installed: requirements-build.txt
	python3 -m venv $(BUILD_VENV)
	$(BUILD_VENV)/bin/python -m pip install --quiet --disable-pip-version-check -r requirements-build.txt
	touch $@

# The module in .venv, from the wheel alone: no Rust on the PATH, no source build allowed.
python-module: wheel venv
	env PATH="$(NO_RUST_PATH)" $(PYTHON) -m pip install --quiet --disable-pip-version-check \
		--force-reinstall --no-deps --only-binary :all: $(WHEELS)/sph_solver-*.whl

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

# Run time against error for solids (the free plate, the Taylor bar): about 35 minutes on 2 cores.
solid-convergence-docs:
	$(CARGO) run --release -- solid-convergence --docs

scaling-docs:
	$(CARGO) run --release -- scaling --docs

clean:
	rm -rf out $(VENV) $(BUILD_VENV) $(WHEELS)
