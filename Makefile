# All set-up on a fresh Debian machine lives here. Targets are idempotent and fast once done.
#   make demo   set up, then run the main job
#   make test   set up, then run every test
#   make up     set up, then start the whole stack (Ctrl-C stops it)

PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.mira-installed
TORCH  := torch==2.13.0

.PHONY: setup debian venv test demo up lint format clean

setup: debian venv

debian:
	@scripts/install_debian_packages.sh

venv: $(STAMP)

# torch first and pinned: 2.13.0 is the CPU wheel on local disk; any other spec pulls a CUDA build.
$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet $(TORCH)
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $@

# pytest's exit code 5 ("no tests collected") is a failure too.
test: setup lint
	@$(BIN)/python -m pytest -q; rc=$$?; \
	if [ $$rc -eq 5 ]; then echo "make test: no tests were collected" >&2; exit 1; fi; exit $$rc

demo: setup
	$(BIN)/mira demo

up: setup
	$(BIN)/mira up

lint: venv
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

format: venv
	$(BIN)/ruff check --fix .
	$(BIN)/ruff format .

clean:
	rm -rf $(VENV) runs .pytest_cache .ruff_cache .hypothesis
