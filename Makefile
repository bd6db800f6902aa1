# Two commands on a fresh machine with Python 3 and make:
#   make demo   creates .venv, installs the package and reproduces the paper's Section IV
#   make test   creates .venv, installs .[test] and runs every test, notebooks included
# and, for the documentation:
#   make docs   creates .venv, installs .[docs] and builds docs/_build/html (warnings are errors)
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
OUT    ?= hinf_tracking_out

.PHONY: demo test test-slow bench docs clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

$(VENV)/.installed: setup.cfg pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e '.[all]'
	touch $@

$(VENV)/.installed-test: setup.cfg pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(VENV)/.installed $@

$(VENV)/.installed-docs: setup.cfg pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e '.[docs]'
	touch $(VENV)/.installed $@

demo: $(VENV)/.installed
	$(BIN)/hinf-tracking example --out $(OUT)

# pytest-xdist: one worker per core (at most 4), one BLAS thread per worker
# (two workers with two OpenBLAS threads each on two cores were 10% slower)
JOBS ?= $(shell $(PYTHON) -c "import os; print(min(4, os.cpu_count() or 1))")

test: $(VENV)/.installed-test
	MPLBACKEND=Agg OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 \
	  $(BIN)/python -m pytest -n $(JOBS) --dist worksteal

# the slow-marked tests (each has a faster test of the same behaviour in make test)
test-slow: $(VENV)/.installed-test
	MPLBACKEND=Agg $(BIN)/python -m pytest -m slow tests

bench: $(VENV)/.installed
	$(BIN)/python benchmarks/run.py

docs: $(VENV)/.installed-docs
	$(BIN)/sphinx-build -W --keep-going -b html docs docs/_build/html

clean:
	rm -rf $(VENV) $(OUT) .pytest_cache .hypothesis
