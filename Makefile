# Every target bootstraps .venv itself, so a fresh clone needs only `make repro` or `make test`.
PYTHON ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: setup repro test lab bench lock

setup: $(STAMP)

$(STAMP): environment.lock pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --no-deps --require-hashes -r environment.lock
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
	@sh scripts/system-deps.sh
	@touch $(STAMP)

repro: setup
	PATH="$(CURDIR)/$(BIN):$$PATH" PTOOL_STAGE_TIMES=$(CURDIR)/reports/bench/stages/paper $(BIN)/dvc repro

test: setup
	PATH="$(CURDIR)/$(BIN):$$PATH" $(BIN)/python -m pytest

lab: setup
	$(BIN)/jupyter lab

bench: setup
	$(BIN)/python -m bench

# Regenerate environment.lock from pyproject.toml (needs network access to PyPI).
lock:
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet uv
	$(BIN)/uv pip compile pyproject.toml --generate-hashes --python-version 3.11 \
		--python-platform x86_64-manylinux_2_35 -o environment.lock
