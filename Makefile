# Two entry points for a fresh machine with only python3, pip and make:
#   make demo   set everything up, then run the main job (margins, figures,
#               inter-foot report, exo-drake reproduce into out/reproduce and
#               the second machine's runs into out/machine)
#   make test   set everything up, then lint and run the tests
#   make check  the quick subset for the edit loop (lint, tests not marked slow)
#   make mutation  the mutation score of the core math (not in CI; ~30 min)
# The interpreter: drake 1.58 needs Python >= 3.12. python3 when it is new
# enough, else python3.13 or python3.12 on PATH, else one that pyenv has
# installed (its shims answer only for the version it has selected); a
# candidate counts only if it runs and is >= 3.12.
PYTHON_CANDIDATES := python3 python3.13 python3.12 \
  $(wildcard $(shell pyenv root 2>/dev/null)/versions/3.13*/bin/python3) \
  $(wildcard $(shell pyenv root 2>/dev/null)/versions/3.12*/bin/python3)
PYTHON ?= $(firstword $(foreach p,$(PYTHON_CANDIDATES),$(shell $(p) -c \
  'import sys; print(sys.executable if sys.version_info >= (3, 12) else "")' \
  2>/dev/null)))
VENV ?= .venv
BIN := $(VENV)/bin
OUT ?= out
# pytest-xdist workers: CI has two cores.
WORKERS ?= 2
export MPLBACKEND := Agg

.PHONY: setup demo test check lint bench mutation clean

$(BIN)/.installed: pyproject.toml
	@test -n "$(PYTHON)" || { echo "make: no Python >= 3.12 found (tried \
	python3, python3.13, python3.12 and pyenv's versions): install one or run \
	make PYTHON=/path/to/python3.12"; exit 1; }
	$(PYTHON) -m venv --clear $(VENV)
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
	$(BIN)/python -m pytest -q -n $(WORKERS) --dist worksteal

check: lint
	$(BIN)/python -m pytest -q -m "not slow"

bench: setup
	$(BIN)/exo-drake bench

mutation: setup
	$(BIN)/python -m pip install --quiet -e '.[test,mutation]'
	$(BIN)/exo-drake mutation --out $(OUT)/mutation

clean:
	rm -rf $(VENV) $(OUT) build *.egg-info mutants
