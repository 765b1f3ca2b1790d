# Two commands on a fresh machine with Python 3.11+: `make demo` and `make test`.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test lint install clean

$(STAMP): pyproject.toml
	$(PYTHON) -c 'import sys; assert sys.version_info >= (3, 11), "vaco needs Python 3.11+"'
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[dev]"
	touch $(STAMP)

install: $(STAMP)

# Trains BC, IQL and VACO on the built-in projectile toy (3 seeds) and prints their scores.
demo: $(STAMP)
	$(BIN)/vaco compare --algos bc,iql,vaco --dataset projectile --out runs/demo

lint: $(STAMP)
	$(BIN)/ruff check vaco tests benchmarks
	$(BIN)/ruff format --check vaco tests benchmarks
	$(BIN)/mypy

# Two test processes (pytest-xdist): most tests wait on XLA compiling, one core each.
test: lint
	$(BIN)/python -m pytest -q -n 2 --dist loadgroup --durations=15

clean:
	rm -rf $(VENV) runs
