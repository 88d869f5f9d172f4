# robograde: set-up and everyday commands. Every target builds .venv from setup.cfg first.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
# the dependency versions the tests verify and the course recipes install (docs/ci.md)
PINS   := docs/ci/robograde-constraints.txt

.PHONY: demo test test-slow test-all bench gallery clean

$(STAMP): setup.cfg pyproject.toml $(PINS)
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet --constraint $(PINS) -e '.[test]' || { \
	  echo "note: the pinned versions of $(PINS) do not install on this Python; installing the newest instead"; \
	  $(BIN)/python -m pip install --quiet -e '.[test]'; }
	touch $(STAMP)

SEED := seed-q1-one-link seed-q2-pr seed-q3-pr-cartesian
PUMA_POSE := --at theta1=0 --at theta2=-90deg --at theta3=90deg --at theta4=0 --at theta5=0 --at theta6=0

## demo: install, then solve the bundled problems, check the seed's solutions, grade the corpus
demo: $(STAMP)
	@for p in $(SEED) craig-6.7-planar-rr; do \
	  echo "=== robograde solve problems/$$p.yaml"; $(BIN)/robograde solve problems/$$p.yaml || exit $$?; echo; done
	@echo "=== robograde solve problems/puma560.yaml -q M -q G (numeric path, ready pose)"
	@$(BIN)/robograde solve problems/puma560.yaml -q M -q G $(PUMA_POSE) || exit $$?
	@for p in $(SEED); do \
	  echo; echo "=== robograde check problems/$$p.yaml solutions/$$p.yaml"; \
	  $(BIN)/robograde check problems/$$p.yaml solutions/$$p.yaml; s=$$?; [ $$s -le 1 ] || exit $$s; done
	@for d in solutions/*/; do p=$$(basename $$d); \
	  echo; echo "=== robograde grade problems/$$p.yaml --submissions $$d --out out/demo/$$p"; \
	  $(BIN)/robograde grade problems/$$p.yaml --submissions $$d --out out/demo/$$p --cache out/demo/cache || exit $$?; done
	@echo; cat out/demo/craig-6.7-planar-rr/summary.md

# Test worker processes (pytest-xdist): one per core by default; TEST_JOBS=0 runs in this process.
TEST_JOBS ?= auto

## test: the default test suite (slow tests excluded), one worker per core
test: $(STAMP)
	$(BIN)/python -m pytest -q -n $(TEST_JOBS)

## test-slow: only the tests marked slow
test-slow: $(STAMP)
	$(BIN)/python -m pytest -q -n $(TEST_JOBS) -m slow

## test-all: every test
test-all: $(STAMP)
	$(BIN)/python -m pytest -q -n $(TEST_JOBS) -m "slow or not slow"

## bench: the benchmarks in bench/, printing figures and ratios
bench: $(STAMP)
	$(BIN)/python bench/run.py

## gallery: the answer-key pictures of docs/keys.md (needs pdflatex, pdftoppm, chromium)
gallery: $(STAMP)
	$(BIN)/python docs/gallery.py

clean:
	rm -rf $(VENV) build dist cli/*.egg-info .pytest_cache
