# Entry points on a fresh machine (Python 3.11+ and pip only; docs/results.md):
#   make figures     install, then redraw every figure and the comparison table from the
#                    published datasets in results/datasets (no simulation, no analysis)
#   make reproduce   install, rerun the study from scratch into reproduction/ (the published
#                    results/ untouched), then compare its headline numbers with the published
#   make study       install, then run (or resume) the study of config/config.yaml into
#                    results/: the published reference itself
#   make test        install, then lint, validate CITATION.cff and run the default test suite
#                    (two test files at a time)
# and `make plan`: what `make study` would run (Snakemake's job counts) and what the runs
# left to run cost.
# JOBS=N runs N simulations at a time (one core each); CONFIG=file picks the study.
PYTHON ?= python3
VENV ?= .venv
BIN = $(VENV)/bin
JOBS ?= 2
CONFIG ?= config/config.yaml
REPRODUCTION ?= reproduction
# (--configfile and --config take several values: a target goes before them)
SNAKEMAKE = PATH="$(abspath $(BIN)):$$PATH" $(BIN)/snakemake -j$(JOBS) --profile profiles/local
CONFIGFILE = --configfile $(CONFIG)
# The study's cost (it also reads the config first: a YAML error names its file and line)
ESTIMATE = $(BIN)/granwaves workflow-estimate --summary -j$(JOBS) $(CONFIG)

# cffconvert (the citation file's validator) has a venv of its own: it pins jsonschema < 4,
# which Snakemake cannot share.
CFFCONVERT = $(VENV)-cffconvert/bin/cffconvert

.PHONY: install plan figures reproduce study test test-slow lint cite-check bench clean

$(BIN)/granwaves: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test,workflow]'
	touch $@

install: $(BIN)/granwaves

# The dry run's jobs, and the cost of the runs it schedules (what is left; a dry run that
# fails is shown by workflow-estimate, which then fails too)
plan: install
	$(SNAKEMAKE) $(CONFIGFILE) --dry-run --printshellcmds 2>&1 \
	  | $(BIN)/granwaves workflow-estimate --summary -j$(JOBS) --dry-run-log - $(CONFIG)

figures: install
	$(SNAKEMAKE) figures $(CONFIGFILE) --config from_datasets=True --forcerun figure compare

reproduce: install
	$(ESTIMATE)
	$(SNAKEMAKE) $(CONFIGFILE) --config results_root=$(REPRODUCTION)
	$(BIN)/granwaves reproduction-check results $(REPRODUCTION) \
	  -o $(REPRODUCTION)/tables/reproduction-check.md

study: install
	$(ESTIMATE)
	$(SNAKEMAKE) $(CONFIGFILE)

lint: install
	$(BIN)/ruff check .

$(CFFCONVERT):
	$(PYTHON) -m venv $(VENV)-cffconvert
	$(VENV)-cffconvert/bin/pip install --quiet 'cffconvert==2.0.0'

cite-check: $(CFFCONVERT)
	$(CFFCONVERT) --validate -i CITATION.cff

test: install lint cite-check
	$(BIN)/pytest -q -n 2 --dist loadfile

test-slow: install
	$(BIN)/pytest -q -m slow -n 2

bench: install
	$(BIN)/python benchmarks/engine.py

# Never the published results/: what runs make and git does not hold.
clean:
	rm -rf $(REPRODUCTION) results-tiny .snakemake
