# One-command set-up and run: `make quickstart` and `make test` on a fresh machine.
# Both create the virtual environment and install the project the first time; later calls reuse it,
# and reinstall only when pyproject.toml changed (the stamp file below is older than it).
#
#   make quickstart                          # every stage, offline, small (python -m pipeline)
#   make test                                # ruff check and ruff format --check, then the fast test suite
#   make test PYTEST_ARGS="-m slow"          # pytest arguments: the slow tests, one file, -k ...
#   make test WORKERS=1                      # the suite in one process (default: one pytest-xdist worker a core)
#   make test VENV=/tmp/venv                 # another environment folder
#
# TORCH pins the CPU build of torch in the same pip command, so pip does not pull the multi-GB CUDA
# build; on a GPU machine install the CUDA torch you want into the venv first and pass TORCH=torch.

VENV ?= .venv
PYTHON ?= python3
TORCH ?= torch==2.13.0
PYTEST_ARGS ?=
# pytest-xdist workers: `auto` is one a core. Files go to workers whole (--dist loadfile), so a module's fixture
# (a stage run several tests read) is built once, not once a worker.
WORKERS ?= auto

PY := $(VENV)/bin/python
STAMP := $(VENV)/.plan2evolve-installed

.PHONY: quickstart test setup
.DELETE_ON_ERROR:

quickstart: $(STAMP)
	$(PY) -m pipeline

test: $(STAMP)
	$(PY) -m ruff check .
	$(PY) -m ruff format --check .
	$(PY) -m pytest -n $(WORKERS) --dist loadfile $(PYTEST_ARGS)

# The environment alone (what quickstart and test do first).
setup: $(STAMP)

$(PY):
	$(PYTHON) -m venv $(VENV)

# Order-only on the interpreter: a venv that exists is not a reason to reinstall.
$(STAMP): pyproject.toml | $(PY)
	$(PY) -m pip install $(TORCH) -e ".[train,dev,grid]"
	touch $@
