# Two entry points for a fresh machine with only python3, pip and make:
#   make demo   set everything up, then run the main job (margins, figures,
#               inter-foot report, exo-drake reproduce into out/reproduce and
#               the second machine's runs into out/machine)
#   make test   set everything up, then lint and run the tests
#   make check  the quick subset for the edit loop (lint, tests not marked slow)
#   make mutation  the mutation score of the core math (not in CI; ~30 min)
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
OUT ?= out
# pytest-xdist workers: CI has two cores.
WORKERS ?= 2
export MPLBACKEND := Agg

.PHONY: setup demo test check lint bench mutation clean

$(BIN)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	$(BIN)/python -m exo_drake.analysis.warmup
	touch $@

setup: $(BIN)/.installed

demo: setup
	$(BIN)/exo-drake demo --out $(OUT)

lint: setup
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

test: lint
	$(BIN)/python -m pytest -q -n $(WORKERS)

check: lint
	$(BIN)/python -m pytest -q -m "not slow"

bench: setup
	$(BIN)/exo-drake bench

mutation: setup
	$(BIN)/python -m pip install --quiet -e '.[test,mutation]'
	$(BIN)/exo-drake mutation --out $(OUT)/mutation

clean:
	rm -rf $(VENV) $(OUT) build *.egg-info mutants
