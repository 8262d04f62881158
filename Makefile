# The README's two commands: `make demo` (the main job) and `make test` (the suite).
# Each creates .venv if needed and installs what it needs into it.
PYTHON ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-$(shell cat pyproject.toml | sha1sum | cut -c1-12)
TEST_STAMP := $(VENV)/.installed-test-$(shell cat pyproject.toml | sha1sum | cut -c1-12)
# rSim (rc-robosim), the second physics engine: built from its sdist by tools/build_rsim.sh
RSIM_STAMP := $(VENV)/.installed-rsim-$(shell cat tools/build_rsim.sh | sha1sum | cut -c1-12)

.PHONY: demo test bench rsim clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip

$(STAMP): $(BIN)/python pyproject.toml
	$(BIN)/pip install --quiet -e .
	$(BIN)/python -m sslcombo.kernels  # compile the numba kernels into the user's cache now, not at the first run
	touch $@

$(TEST_STAMP): $(BIN)/python pyproject.toml
	$(BIN)/pip install --quiet -e '.[test]'
	touch $@

$(RSIM_STAMP): $(BIN)/python tools/build_rsim.sh
	bash tools/build_rsim.sh $(BIN)/python
	touch $@

rsim: $(STAMP) $(RSIM_STAMP)

demo: $(STAMP)
	$(BIN)/sslcombo reproduce

test: $(TEST_STAMP) $(RSIM_STAMP)
	$(BIN)/python -m pytest -q

bench: $(STAMP)
	$(BIN)/python benchmarks/run_all.py

clean:
	rm -rf $(VENV) build src/*.egg-info
