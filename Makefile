# handlegrasp: `make setup`, `make test`, `make bench`. Everything installs into .venv from nothing.
SHELL := bash
.SHELLFLAGS := -euo pipefail -c
.DEFAULT_GOAL := help
MAKEFLAGS += --warn-undefined-variables --no-builtin-rules

PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
PIP := $(PY) -m pip
STAMP := $(VENV)/.installed
LOCK := requirements.lock
TORCH := 2.13.0
BENCH_OUT ?= results/bench
export MUJOCO_GL ?= osmesa
export PYOPENGL_PLATFORM ?= osmesa
export RAY_USAGE_STATS_ENABLED := 0

.PHONY: help setup system-deps lock test bench bench-quick bench-components lint clean

help: ## list the targets
	@grep -E '^[a-zA-Z_-]+:.*## ' $(MAKEFILE_LIST) | awk -F':.*## ' '{printf "  make %-18s %s\n", $$1, $$2}'

$(STAMP): pyproject.toml $(LOCK)
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PIP) install --quiet --upgrade pip
	# the CPU build of torch lies on this disk; a bare `torch` requirement would pull CUDA
	$(PIP) install --quiet torch==$(TORCH)
	# exactly the locked versions, then the project itself without resolving anything more
	$(PIP) install --quiet -r $(LOCK)
	$(PIP) install --quiet --no-deps -e .
	$(PIP) check
	@touch $(STAMP)

setup: system-deps $(STAMP) ## create .venv and install the project and the locked versions (idempotent)

lock: ## re-resolve pyproject.toml's ranges into requirements.lock (then run make test)
	PYTHON=$(PYTHON) tools/lock.sh

system-deps: ## off-screen GL for MuJoCo snapshots (Debian's libosmesa6), when root and missing
	@if ! ldconfig -p 2>/dev/null | grep -q libOSMesa; then \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libosmesa6 >/dev/null) \
	      || echo "note: could not install libosmesa6; PNG snapshots will be skipped"; \
	  else echo "note: libosmesa6 missing; PNG snapshots will be skipped"; fi; \
	fi

test: setup ## run the whole test suite
	$(PY) -m pytest -q

BENCH_ARGS ?=
# the Princeton Segmentation Benchmark subset (../shared/data/psb-seg or $HANDLEGRASP_PSB_SEG)
# runs where present, its labelled cups first, at most PSB_SEG_LIMIT objects; PSB=DIR and NTU=DIR
# add a full Princeton Shape Benchmark (db/*/m*/m*.off with .cla) or NTU (.obj) folder; UP=y
# turns those folders' +y axis to the table's normal (as stored when empty)
PSB ?=
NTU ?=
UP ?=
PSB_SEG_LIMIT ?= 6
bench: setup ## the main job: every planner over synthetic, YCB and (where present) Princeton objects
	$(VENV)/bin/handlegrasp bench --corpus synthetic --corpus ycb --trials 3 --limit 12 \
	  --corpus-if-present psb-seg --corpus-limit psb-seg=$(PSB_SEG_LIMIT) \
	  $(if $(PSB),--corpus $(PSB)) $(if $(NTU),--corpus $(NTU)) $(if $(UP),--up $(UP)) \
	  --out $(BENCH_OUT) $(BENCH_ARGS)

bench-quick: setup ## a one-minute smoke run of the benchmark (results/bench-quick)
	$(VENV)/bin/handlegrasp bench --corpus synthetic --limit 2 --planner handle \
	  --planner hull-random --planner random --trials 1 --gallery 2 --out results/bench-quick

lint: setup ## ruff
	$(VENV)/bin/ruff check handlegrasp envs benchmarks tests

clean: ## remove the venv, caches and results
	rm -rf $(VENV) results .pytest_cache .ruff_cache build *.egg-info
	find . -name __pycache__ -type d -prune -exec rm -rf {} +
