# The project's commands. `make test` is the one test command (README, CI): it creates the
# Python virtual environment if needed, then runs every Rust test and every Python test.

VENV := .venv
PYTHON := $(VENV)/bin/python
CARGO ?= cargo

.PHONY: test rust-test python-test venv sod clean

test: rust-test python-test

rust-test:
	$(CARGO) test --release --workspace

python-test: venv
	$(CARGO) build --release --bin sph
	$(PYTHON) -m pytest -q tests/python

venv: $(VENV)/.installed

$(VENV)/.installed: requirements-test.txt
	python3 -m venv $(VENV)
	$(PYTHON) -m pip install --quiet --upgrade pip
	$(PYTHON) -m pip install --quiet -r requirements-test.txt
	touch $@

sod:
	$(CARGO) run --release -- cases/sod.toml

clean:
	rm -rf out $(VENV)
