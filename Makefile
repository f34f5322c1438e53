# The two set-up commands of the README:
#   make demo   - install into .venv (first time) and run Finder's main job on the shipped demo scene
#   make test   - install into .venv (first time) and run the test suite
PY ?= python3
VENV ?= .venv
EXTRAS ?= dev,world
BIN := $(VENV)/bin

.PHONY: demo test install bench clean

$(BIN)/finder: pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e ".[$(EXTRAS)]"
	@touch $(BIN)/finder

install: $(BIN)/finder

demo: install
	$(BIN)/finder demo

test: install
	$(BIN)/python -m pytest

bench: install
	$(BIN)/python benchmarks/run_all.py
