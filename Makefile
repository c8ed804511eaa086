# getup: two commands do all the set-up on a fresh machine (see README).
PY      ?= python3
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed
TSTAMP  := $(VENV)/.installed-test
OUT     ?= runs

export OMP_NUM_THREADS := 1
export MPLBACKEND := Agg

.PHONY: run test bench lint clean

$(BIN)/python:
	$(PY) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e .
	touch $@

$(TSTAMP): pyproject.toml $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $@

## run: install, solve T1 with the default strategy, and write its figures, animation and report
run: $(STAMP)
	$(BIN)/getup run-main --out $(OUT)

## test: install the test extras and run the fast suite, then ruff
test: $(TSTAMP)
	$(BIN)/python -m pytest -q
	$(BIN)/ruff check src tests

## bench: reproduce Table II (all 16 cells) and write bench/table.md
bench: $(STAMP)
	$(BIN)/getup bench --out bench

lint: $(TSTAMP)
	$(BIN)/ruff check src tests

clean:
	rm -rf $(VENV) runs bench .pytest_cache
