# The two commands of the README: `make demo` and `make test`. Both create .venv and install
# sapomdp with everything it needs; `make test` also installs the Debian packages the tests use
# (when run as root) and runs ruff, mypy and pytest (which builds the documentation site strict:
# tests/docs/test_site.py).
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
EXTRAS ?= sim,bench,ray,ros,learn,devices,view,docs,dev
# pytest-xdist: the suite on 2 worker processes (its subprocesses, ports, X displays and temp
# directories are per test; see docs/testing.md). PYTEST_WORKERS=0 runs it in one process.
PYTEST_WORKERS ?= 2
PYTEST_ARGS ?=
LINT_PATHS := src tests $(wildcard benchmarks) scripts/docs_site.py scripts/docs_roles.py

.PHONY: demo test test-loaded install system-deps lint typecheck bench docs clean clean-numba

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e ".[$(EXTRAS)]"
	touch $(STAMP)

install: $(STAMP)

system-deps:
	bash scripts/install-system-deps.sh

demo: install system-deps
	$(BIN)/sapomdp demo

lint: install
	$(BIN)/ruff check $(LINT_PATHS)
	$(BIN)/ruff format --check $(LINT_PATHS)

typecheck: install
	$(BIN)/mypy

test: install system-deps lint typecheck
	$(BIN)/python -m pytest -n $(PYTEST_WORKERS) $(PYTEST_ARGS)

# The suite beside two CPU-bound processes (a loaded 2-core machine): it must pass the same.
test-loaded: install system-deps lint typecheck
	$(BIN)/python scripts/test_under_load.py --hogs 2 -- -n $(PYTEST_WORKERS) $(PYTEST_ARGS)

bench: install system-deps
	$(BIN)/sapomdp bench

# The documentation site into site/ (strict: a broken link or reference fails the build).
docs: install
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict

# numba checks only a cached function's own file for changes (the POMCP entry points also
# follow their model's dynamics files): after editing a helper another file's step calls, drop
# the cached code.
clean-numba:
	find src -name '*.nbi' -delete -o -name '*.nbc' -delete

clean: clean-numba
	rm -rf $(VENV) .pytest_cache .mypy_cache .ruff_cache site
