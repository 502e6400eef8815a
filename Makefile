# resetlab: `make all` rebuilds every result, `make test` runs the tests, `make design` reruns
# the automatic design (its files are committed in designs/, which make all reads).
# All create .venv/ (the project installed editable with its dev extras) when it is missing.
SHELL := bash
.SHELLFLAGS := -euo pipefail -c
.DELETE_ON_ERROR:
# Two notebooks at a time on the project's 2-core machines (the only order between them is
# sensitivity after open_loop); each notebook's output is printed whole when it ends.
MAKEFLAGS += --jobs=2 --output-sync=target
.DEFAULT_GOAL := all

ROOT := $(patsubst %/,%,$(dir $(abspath $(lastword $(MAKEFILE_LIST)))))
PYTHON ?= python3
VENV := $(ROOT)/.venv
PY := $(VENV)/bin/python
BUILD := $(ROOT)/build
STAMP := $(VENV)/.installed
export JUPYTER_PLATFORM_DIRS := 1
# Bytecode caching on (__pycache__/ is git-ignored): where the machine turns it off, every
# process (each test worker, each notebook's kernel) compiles the library again and pytest
# rewrites the assertions of every test module again, about a third of make test-fast.
unexport PYTHONDONTWRITEBYTECODE
export PYDEVD_DISABLE_FILE_VALIDATION := 1
# One BLAS thread per process: the suite's parallelism is processes (two notebooks, the test
# workers, the design's workers), and a thread pool of OpenBLAS per process spins on the core
# the other process needs (docs/suite/commands.md, "Speed"). Dask's workers set the same.
export OPENBLAS_NUM_THREADS := 1
export OMP_NUM_THREADS := 1
export MKL_NUM_THREADS := 1
# One floating-point path on every x86-64 machine: numpy's AVX-512 loops (exp, sin, log, ...)
# round some results differently in the last bit from its AVX2 loops, and the committed designs
# (designs/) are the AVX2 loops' numbers; with these off, make design rebuilds them byte for byte
# on an AVX-512 machine too (docs/suite/commands.md). numpy ignores a name it does not have.
export NPY_DISABLE_CPU_FEATURES := X86_V4 AVX512_ICL AVX512_SPR

STEMS := $(basename $(notdir $(wildcard $(ROOT)/notebooks/*.ipynb)))
# Beyond the paper (the worked example, the automatic design, the controller benchmark): compared
# apart and not counted in the report's summary (the report shows the scorecard on its own).
EXAMPLE_STEMS := toolbox_example design scorecard
PAPER_STEMS := $(filter-out $(EXAMPLE_STEMS),$(STEMS))
# make starts them in this order, as its two slots free. A target whose prerequisites are still
# running when make reaches it waits until make has gone through the whole list once, so
# scorecard (the longest, after design) comes after a notebook that outlasts design, and
# sensitivity after open_loop; a notebook not named here follows in name order.
FIRST := design plant toolbox_example scorecard open_loop tracking virtual_experiment \
  multiple_reset sensitivity shaping_filter closed_loop
EXECUTED := $(foreach s,$(filter $(STEMS),$(FIRST)) $(filter-out $(FIRST),$(STEMS)),\
  $(BUILD)/notebooks/$(s).ipynb)
# What a notebook reads of the library: every module but the report's (report*.py) and the
# comparison CLI, which run after the notebooks and read their outputs.
LIB := $(filter-out $(wildcard $(ROOT)/lib/resetlab/paper/report*.py) %/paper/compare.py,\
  $(wildcard $(ROOT)/lib/resetlab/*.py $(ROOT)/lib/resetlab/*/*.py $(ROOT)/lib/resetlab/*/data/*))

# The committed designs (make design writes them; the design notebook reads them).
DESIGNS := $(ROOT)/designs
DESIGN_FILES := $(foreach f,case8.json case7_constrained.json search.json front.json case9.json,\
  $(DESIGNS)/$(f))
# The tests on every core (pytest-xdist), a test file to a worker (--dist loadfile): a module's
# fixtures (the documentation site's build, the quick design search, the Dask cluster) are made
# once, not once on each worker its tests would be spread over. The fast inner loop leaves out what
# runs notebooks, a browser or a cluster, and every test of a tenth of a second or more; it runs in
# one process (two workers would each pay the imports and first calls it is made of), without
# pytest's log capture (no test reads a captured log, and its handler wraps every phase of every
# test).
TEST_WORKERS ?= auto
FAST := not notebook and not browser and not cluster and not slow

.PHONY: all test test-fast bench clean venv compare lint report lab design docs

all: $(EXECUTED) compare report

venv: $(STAMP)

$(STAMP): $(ROOT)/pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip 'setuptools>=77'
	$(PY) -m pip install --quiet -e '$(ROOT)[dev]'
	touch $@

# The executed notebook is the stamp for its results and figures: the runner writes it (by a
# rename) only when every cell ran, so an interrupted or failed run leaves no stamp. A notebook
# reads its own expected/<stem>.csv and the library (whose package data holds the calibrated
# stage and whose resetlab.paper.cases holds the transcribed tables); nothing else of expected/.
$(BUILD)/notebooks/%.ipynb: $(ROOT)/notebooks/%.ipynb $(ROOT)/expected/%.csv $(LIB) | $(STAMP)
	$(PY) -m resetlab.paper.runner $* --out-dir $(BUILD) -p quick False

# sensitivity reads the tuned controllers open_loop writes (results/open_loop_tuned.json, part of
# open_loop's stamp); run alone (e.g. by the tests) it tunes them itself.
$(BUILD)/notebooks/sensitivity.ipynb: $(BUILD)/notebooks/open_loop.ipynb

# design checks and scores the committed Case 8 (designs/) with the tracking notebook's
# calibration, which reads expected/tracking.csv.
$(BUILD)/notebooks/design.ipynb: $(ROOT)/expected/tracking.csv $(DESIGN_FILES)

# scorecard scores Cases 8 and 9 (design's results/design_case8.json, design_case9.json) beside
# Cases 1-7 and checks Case 8's card against design's results/design.csv.
$(BUILD)/notebooks/scorecard.ipynb: $(BUILD)/notebooks/design.ipynb

# `make nb-<stem>` rebuilds one notebook (and what it makes) if it is out of date.
nb-%: $(BUILD)/notebooks/%.ipynb ;

compare: $(EXECUTED) | $(STAMP)
	$(PY) -m resetlab.paper.compare --build $(BUILD) $(EXAMPLE_STEMS)
	$(PY) -m resetlab.paper.compare --build $(BUILD) $(PAPER_STEMS)

# The reproduction report, build/report/index.html (open it from the file system): every table
# and figure of the paper beside ours, then the scorecard beyond the paper (not counted in its
# summary), the executed notebooks rendered to HTML beside it.
# Rebuilt every time (its header gives the commit and the date); it fails, naming what is
# missing, when a notebook's results, executed copy or figure is not there.
report: $(EXECUTED) | $(STAMP)
	$(PY) -m resetlab.paper.report --build $(BUILD)

# The documentation site, build/docs/index.html (docs/conf.py): strict (-W: every warning an
# error; -n: every unresolved reference one), offline. Its gallery is the executed notebooks of
# the last make all and its report (build/notebooks/, build/report/; it says "run make all
# first" when they are missing), shown as they ran.
docs: $(STAMP)
	$(PY) -m sphinx -W --keep-going -n -j auto -b html $(ROOT)/docs $(BUILD)/docs

# The notebooks in JupyterLab (the lab extra), on the kernel make all uses: python3 of .venv/
# (its kernelspec is the venv's own, which JupyterLab run from the venv prefers). As root (a
# container, CI's machine) JupyterLab needs --allow-root.
lab: $(STAMP)
	$(PY) -m pip install --quiet -e '$(ROOT)[dev,lab]'
	$(PY) -m jupyter lab $(if $(filter 0,$(shell id -u)),--allow-root) $(ROOT)/notebooks

test: $(STAMP)
	cd $(ROOT) && $(PY) -m pytest -n $(TEST_WORKERS) --dist loadfile

test-fast: $(STAMP)
	cd $(ROOT) && $(PY) -m pytest -m '$(FAST)' -q -p no:logging

# The automatic design, seeded (the same files byte for byte on every run, whatever the
# workers): the full search into designs/, then the quick one into designs/quick/ (the
# files the tests rebuild and compare). Its evaluations spread over DESIGN_WORKERS local
# processes (resetlab.sweep).
DESIGN_WORKERS ?= 2
design: $(STAMP)
	$(PY) -m resetlab.paper.designs --budget full --seed 0 --workers $(DESIGN_WORKERS)
	$(PY) -m resetlab.paper.designs --budget quick --seed 0 --workers 1

bench: $(STAMP)
	cd $(ROOT) && $(PY) -m pytest benchmarks -p no:randomly --benchmark-only \
	  --benchmark-columns=min,mean,rounds -o testpaths=benchmarks -s

lint: $(STAMP)
	$(PY) -m ruff check $(ROOT)/lib $(ROOT)/tests $(ROOT)/benchmarks

clean:
	rm -rf $(BUILD)
