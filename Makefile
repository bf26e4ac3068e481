# Two entry points on a fresh machine (Python 3.11+ and pip only):
#   make reproduce   install, then run the paper's study (snakemake -j2) -> results/figures/
#   make test        install, then lint and run the default test suite
# and `make plan`: what `make reproduce` would run (job counts) and what it costs.
# JOBS=N runs N simulations at a time (one core each); CONFIG=file picks the study.
PYTHON ?= python3
VENV ?= .venv
BIN = $(VENV)/bin
JOBS ?= 2
CONFIG ?= config/config.yaml
SNAKEMAKE = PATH="$(abspath $(BIN)):$$PATH" $(BIN)/snakemake -j$(JOBS) --profile profiles/local \
	--configfile $(CONFIG)
# The study's cost (it also reads the config first: a YAML error names its file and line)
ESTIMATE = $(BIN)/granwaves workflow-estimate --summary -j$(JOBS) $(CONFIG)

.PHONY: install plan reproduce test test-slow lint bench clean

$(BIN)/granwaves: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test,workflow]'
	touch $@

install: $(BIN)/granwaves

plan: install
	$(ESTIMATE)
	$(SNAKEMAKE) --dry-run --quiet rules

reproduce: install
	$(ESTIMATE)
	$(SNAKEMAKE)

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
