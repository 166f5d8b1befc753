# Two commands: `make reproduce` (the paper's DAG) and `make test` (the test suite); `make beyond` runs
# the beyond-the-paper workbench (workflow/beyond.smk, config/beyond.yaml), which is not part of the paper's DAG.
# Each bootstraps .venv from environment.lock when it is missing or older than the lock.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
STAMP := $(VENV)/.installed
PY := $(VENV)/bin/python
CORES ?= 2

.PHONY: test reproduce beyond venv bench clean-venv

$(STAMP): environment.lock pyproject.toml
	rm -rf $(VENV)
	$(PYTHON) -m venv $(VENV)
	$(VENV)/bin/pip install --no-cache-dir --no-deps -r environment.lock
	$(VENV)/bin/pip install --no-deps --no-build-isolation -e .
	touch $(STAMP)

venv: $(STAMP)

test: $(STAMP)
	$(PY) -m pytest -q -p no:cacheprovider tests

reproduce: $(STAMP)
	$(VENV)/bin/snakemake --cores $(CORES) --scheduler greedy

beyond: $(STAMP)
	$(VENV)/bin/snakemake -s workflow/beyond.smk --configfile config/beyond.yaml --cores $(CORES) --scheduler greedy

bench: $(STAMP)
	for b in benchmarks/bench_*.py; do $(PY) $$b || exit 1; done

clean-venv:
	rm -rf $(VENV)
