# Two entry points on a fresh machine (Python 3.11+ and pip only):
#   make reproduce   install, then run the paper's study (snakemake -j2) -> results/figures/
#   make test        install, then lint and run the default test suite
PYTHON ?= python3
VENV ?= .venv
BIN = $(VENV)/bin
JOBS ?= 2

.PHONY: install reproduce test test-slow lint bench clean

$(BIN)/granwaves: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test,workflow]'
	touch $@

install: $(BIN)/granwaves

reproduce: install
	PATH="$(abspath $(BIN)):$$PATH" $(BIN)/snakemake -j$(JOBS) --profile profiles/local

lint: install
	$(BIN)/ruff check .

test: install lint
	$(BIN)/pytest -q

test-slow: install
	$(BIN)/pytest -q -m slow -n 2

bench: install
	$(BIN)/python benchmarks/engine.py

clean:
	rm -rf results logs .snakemake
