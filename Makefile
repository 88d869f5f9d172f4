# robograde: set-up and everyday commands. Every target builds .venv from setup.cfg first.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: demo test test-slow test-all bench clean

$(STAMP): setup.cfg pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

## demo: install, then solve every bundled problem and check the bundled solutions
demo: $(STAMP)
	$(BIN)/python -m robograde demo problems solutions

## test: the default test suite (slow tests excluded)
test: $(STAMP)
	$(BIN)/python -m pytest -q

## test-slow: only the tests marked slow
test-slow: $(STAMP)
	$(BIN)/python -m pytest -q -m slow

## test-all: every test
test-all: $(STAMP)
	$(BIN)/python -m pytest -q -m "slow or not slow"

## bench: the benchmarks in bench/, printing figures and ratios
bench: $(STAMP)
	$(BIN)/python bench/run.py

clean:
	rm -rf $(VENV) build dist cli/*.egg-info .pytest_cache
