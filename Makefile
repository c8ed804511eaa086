# getup: two commands do all the set-up on a fresh machine (see README).
PY      ?= python3
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed
TSTAMP  := $(VENV)/.installed-test
OUT     ?= runs

export OMP_NUM_THREADS := 1
export MPLBACKEND := Agg

.PHONY: run test bench grid robustness lint mutate clean

$(BIN)/python:
	$(PY) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e .
	touch $@

$(TSTAMP): pyproject.toml $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $@

## run: install, solve T1 with the default strategy (A, F+C, 4S-FM), then write its figures,
## animation (GIF and MP4) and HTML report, and say where they are
run: $(STAMP)
	$(BIN)/getup solve T1 --out $(OUT)/T1 --force
	$(BIN)/getup check $(OUT)/T1
	$(BIN)/getup plot $(OUT)/T1
	$(BIN)/getup animate $(OUT)/T1 --format gif
	$(BIN)/getup animate $(OUT)/T1 --format mp4
	$(BIN)/getup report $(OUT)/T1
	@echo "T1 run folder:   $(OUT)/T1 (trajectory.npz, summary.json, warmstart.npz)"
	@echo "figures:         $(OUT)/T1/figures/"
	@echo "animations:      $(OUT)/T1/animation.gif, $(OUT)/T1/animation.mp4"
	@echo "report:          file://$(CURDIR)/$(OUT)/T1/report.html (open in any browser)"
	@echo "commands:        $(BIN)/getup --help (or . $(BIN)/activate, then getup --help)"

## test: install the test extras and run the fast suite (under getup's pinned numerics, as
## the command line runs), then ruff
test: $(TSTAMP)
	$(BIN)/python -m getup.numerics $(BIN)/python -m pytest -q
	$(BIN)/ruff check src tests examples tools

## bench: reproduce Table II (its 16 cells and our two columns, 24 cells) and write bench/table.md
bench: $(STAMP)
	$(BIN)/getup bench --out bench --repeat 3 --force

## grid: robustness over the grid, A,F+C with 1S, 2S, 3S-E and 4S-FM on T1-T4 at N = 20 ... 200
## (the shipped sweep spec `grid`, 144 items) into bench-grid/; run again, it resumes
grid: $(STAMP)
	$(BIN)/getup sweep grid --out bench-grid

## robustness: the paper's robustness claim, the shipped sweep spec `robustness` (T1-T4 x 25
## samples of contact law, weight scalings and grid; 100 items) into sweeps/robustness/
robustness: $(STAMP)
	$(BIN)/getup sweep robustness --out sweeps/robustness

## mutate: apply each one-line physics mutation of tools/mutations.toml to a copy of the
## tree; say whether the fast suite and `getup check` (of this tree) catch it (about 30 min)
mutate: $(TSTAMP)
	$(BIN)/python tools/mutate.py $(MUTATE_ARGS)

lint: $(TSTAMP)
	$(BIN)/ruff check src tests examples tools

clean:
	rm -rf $(VENV) runs bench bench-grid sweeps .pytest_cache
