# The README's two commands: `make demo` (the main job) and `make test` (the suite).
# Each creates .venv if needed and installs what it needs into it, with the versions of
# constraints.txt (tools/lock.py wrote it; `make CONSTRAINTS= demo` installs without it).
# PYTHON: the interpreter that makes .venv, 3.11 to 3.13 as pyproject.toml allows
# (`make PYTHON=python3.13 demo`; an existing .venv keeps its Python: `make clean` first).
PYTHON ?= python3.11
CONSTRAINTS ?= constraints.txt
PIP_C := $(if $(CONSTRAINTS),-c $(CONSTRAINTS))
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-$(shell cat pyproject.toml | sha1sum | cut -c1-12)
TEST_STAMP := $(VENV)/.installed-test-$(shell cat pyproject.toml | sha1sum | cut -c1-12)
# rSim (rc-robosim), the second physics engine: built from its sdist by tools/build_rsim.sh
RSIM_STAMP := $(VENV)/.installed-rsim-$(shell cat tools/build_rsim.sh | sha1sum | cut -c1-12)

.PHONY: demo test bench rsim clean lock

$(BIN)/python:
	@command -v $(PYTHON) >/dev/null || { echo "make: PYTHON=$(PYTHON) is not installed (Debian/Ubuntu: apt-get install python3 python3-venv; or make PYTHON=python3.12)"; exit 1; }
	@$(PYTHON) -c 'import sys; v = sys.version_info[:2]; ok = (3, 11) <= v <= (3, 13); print(f"make: using $(PYTHON) (Python {v[0]}.{v[1]}) for $(VENV)" if ok else f"make: PYTHON=$(PYTHON) is Python {v[0]}.{v[1]}; sslcombo needs 3.11 to 3.13"); sys.exit(0 if ok else 1)'
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip

$(STAMP): $(BIN)/python pyproject.toml $(CONSTRAINTS)
	@echo "make: installing sslcombo into $(VENV) ($$($(BIN)/python --version))$(if $(CONSTRAINTS), with the versions of $(CONSTRAINTS))"
	$(BIN)/pip install --quiet $(PIP_C) -e .
	$(BIN)/python -m sslcombo.kernels  # compile the numba kernels into the user's cache now, not at the first run
	touch $@

$(TEST_STAMP): $(BIN)/python pyproject.toml $(CONSTRAINTS)
	@echo "make: installing sslcombo[test] into $(VENV) ($$($(BIN)/python --version))$(if $(CONSTRAINTS), with the versions of $(CONSTRAINTS))"
	$(BIN)/pip install --quiet $(PIP_C) -e '.[test]'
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

lock: $(TEST_STAMP)
	$(BIN)/python tools/lock.py

clean:
	rm -rf $(VENV) build src/*.egg-info
