# nnfb: `make run` to simulate the default experiment, `make test` to check everything.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
ARGS ?=
TEST_WORKERS ?= 2
# a test file's tests on one worker (tests/conftest.py::worker_group): what they share
# (compositions, built components, executables, JAX's compiled operations) is made once, not
# once per worker (docs/design.md)
TEST_DIST ?= loadgroup
# pip --quiet still shows setuptools' boxed notice on every editable install: information only
PIP_INSTALL := PYTHONWARNINGS='ignore:Editable installation' $(BIN)/python -m pip install --quiet
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.DEFAULT_GOAL := help
.PHONY: help install install-ray install-slurm install-browser run test test-full bench lint view figures clean

help:  ## list the targets
	@grep -E '^[a-z-]+:.*## ' $(MAKEFILE_LIST) | awk 'BEGIN {FS = ":.*## "}; {printf "  make %-16s %s\n", $$1, $$2}'
	@echo "  (pass overrides with ARGS=, e.g. make run ARGS='controller=pd gains.Kv=30')"

$(STAMP): pyproject.toml
	@$(PYTHON) -c 'import sys; assert sys.version_info >= (3, 11)' 2>/dev/null || { echo "need Python 3.11 or newer (make PYTHON=/path/to/python3.11)"; exit 1; }
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(PIP_INSTALL) -e '.[dev]'
	@touch $(STAMP)

install: $(STAMP)  ## create .venv and install nnfb with its test tools

install-ray: $(STAMP)  ## add the Ray launcher extra (pins cloudpickle<3)
	$(PIP_INSTALL) -e '.[dev,ray]'

install-slurm: $(STAMP)  ## add the Slurm launcher extra (hydra-submitit-launcher)
	$(PIP_INSTALL) -e '.[dev,slurm]'

install-browser:  ## Debian's Chromium and its driver, for the web viewer's browser test
	@command -v chromium >/dev/null && command -v chromedriver >/dev/null || { \
	  $(SUDO) apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq chromium chromium-driver; }

run: $(STAMP)  ## run the default experiment (twolink arm, Lewis NN); ARGS= for overrides
	$(BIN)/nnfb run $(ARGS)

test: $(STAMP)  ## every component, claim and CLI behaviour once (about 5 minutes on 2 cores)
	$(BIN)/python -m pytest -q -n $(TEST_WORKERS) --dist $(TEST_DIST) -m "not full" $(ARGS)

test-full: $(STAMP)  ## everything: the whole pair matrix, long horizons, browser and Ray (CI)
	$(BIN)/python -m pytest -q -n $(TEST_WORKERS) --dist $(TEST_DIST) $(ARGS)

bench: $(STAMP)  ## benchmark report (speed ratios measured in one run)
	$(BIN)/python -m nnfbctl.evidence.bench $(ARGS)

lint: $(STAMP)  ## ruff
	$(BIN)/ruff check .

view: $(STAMP)  ## open the latest run in the Rerun viewer
	$(BIN)/nnfb view $(ARGS)

figures: $(STAMP)  ## run every experiment, write one figure per claim to docs/figures/
	$(BIN)/python -m nnfbctl.evidence.gallery docs/figures $(ARGS)

clean:  ## remove run outputs and caches (keeps .venv)
	rm -rf outputs/2* multirun/2* designs/2* designs/sweeps .pytest_cache .ruff_cache
	find . -name __pycache__ -type d -prune -not -path './.venv/*' -exec rm -rf {} +
