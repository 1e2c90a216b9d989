# Two commands do everything on a fresh machine: `make reproduce` and `make test`.
# Each first builds .venv from environment.lock (hash-checked) when it is missing or older than
# the lock, then installs the repro package itself without dependencies (again whenever
# pyproject.toml changes, without rebuilding the environment). `make help` lists every target.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-from-lock
PKG := $(VENV)/.installed-package
NOTEBOOKS := $(sort $(wildcard notebooks/[0-9][0-9]_*.py))

export MPLBACKEND := Agg
export PYTHONHASHSEED := 0
# One BLAS kernel on every x86-64 machine: OpenBLAS picks its kernels by CPU (SkylakeX on one
# EPYC, Haswell on the next), and the rounding of each kernel moves seeded optimisations and
# simulations (repro/__init__.py sets the same default for commands run outside make).
export OPENBLAS_CORETYPE ?= $(if $(filter x86_64,$(shell uname -m)),Haswell,)
export PYDEVD_DISABLE_FILE_VALIDATION := 1
# Bytecode caches (__pycache__, ignored by git) are written even where the environment sets
# PYTHONDONTWRITEBYTECODE: otherwise every process of a run (pytest's workers, each notebook's
# kernel, each command a test starts) compiles the package's modules again, about 0.5 s for
# the experiments, and pytest rewrites the test modules' assertions again in every worker.
unexport PYTHONDONTWRITEBYTECODE

.PHONY: help venv reproduce notebooks claims test checks unit nbtest book lint lab lock bench mutation clean robustness

## help: list the targets with their whole descriptions
help:
	@awk '/^## [a-z-]+:/ { sub(/^## /, ""); n = index($$0, ":"); more = 1; \
	        printf "  make %-11s %s\n", substr($$0, 1, n - 1), substr($$0, n + 2); next } \
	      /^## / && more { sub(/^## /, ""); printf "  %-16s %s\n", "", $$0; next } \
	      { more = 0 }' $(MAKEFILE_LIST)

$(STAMP): environment.lock
	rm -rf $(VENV)
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --require-hashes --no-deps -r environment.lock
	$(BIN)/python -m ipykernel install --sys-prefix --name python3 >/dev/null
	touch $(STAMP)

$(PKG): $(STAMP) pyproject.toml
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
	touch $(PKG)

## venv: build .venv from environment.lock (only when the lock changed) and install repro
venv: $(PKG)

## reproduce: execute every notebook in place, refresh figures/, results/ and the README's table
## (prints the time of each notebook and the total)
reproduce: $(PKG)
	@start=$$(date +%s); $(MAKE) --no-print-directory notebooks claims || exit 1; \
	echo "figures: $$(ls figures/*.png | wc -l) files in figures/"; \
	echo "make reproduce: $$(( $$(date +%s) - start )) s wall"

## notebooks: pair (jupytext) and execute every notebook in place, writing figures/ and results/
## (one line per notebook with its time)
notebooks: $(PKG)
	@for nb in $(NOTEBOOKS); do \
	  echo "== $$nb"; t0=$$(date +%s); \
	  $(BIN)/jupytext --quiet --to ipynb --update "$$nb" || exit 1; \
	  REPRO_PROGRESS=plain $(BIN)/jupyter nbconvert --log-level=WARN --to notebook --execute --inplace \
	    --ExecutePreprocessor.timeout=1200 --ExecutePreprocessor.record_timing=False "$${nb%.py}.ipynb" || exit 1; \
	  echo "   $$nb: $$(( $$(date +%s) - t0 )) s"; \
	done

## claims: check the reproduction table against its rules and write it into README.md
claims: $(PKG)
	$(BIN)/python -m repro claims --check
	$(BIN)/python -m repro claims --readme

## robustness: vary each paper's open choices, recompute its verdicts (results/robustness/)
robustness: $(PKG)
	REPRO_PROGRESS=plain $(BIN)/python -m repro.robustness

## test: lint, then unit and property tests and every notebook under nbval (one pytest session
## over both cores) beside the book, which reads the stored outputs (leaves the tree clean)
test: $(PKG)
	@start=$$(date +%s); $(MAKE) --no-print-directory lint || exit 1; \
	$(MAKE) --no-print-directory -j2 --output-sync=target checks book || exit 1; \
	echo "make test: $$(( $$(date +%s) - start )) s wall"

## checks: `unit` and `nbtest` in one pytest session on two workers; a test file or a notebook
## is one unit of work, handed out in the order given: the longest notebooks first
## (CHECKS_FIRST), the other notebooks, then the unit tests, which fill the gaps; outputs as
## in nbtest
CHECKS_FIRST := $(addprefix notebooks/,04_tracking_moving_objects.ipynb 01_markov_legged.ipynb \
  03_entropy_action_selection.ipynb 02_omnidirectional_appearance.ipynb)
CHECKS_NOTEBOOKS := $(CHECKS_FIRST) $(filter-out $(CHECKS_FIRST),$(sort $(wildcard notebooks/*.ipynb)))
checks: $(PKG)
	@out=$$(mktemp -d); \
	REPRO_OUTPUT_DIR=$$out REPRO_PROGRESS=plain REPRO_ANIMATION_FRAMES=first-last REPRO_FIGURE_FILES=off \
	  $(BIN)/pytest -q -p no:cacheprovider -n 2 --dist loadfile \
	  --no-loadscope-reorder --nbval-lax --nbval-current-env $(CHECKS_NOTEBOOKS) tests; \
	rc=$$?; rm -rf $$out; exit $$rc

## lint: ruff over the package, the tests and the notebooks' py twins
lint: $(PKG)
	$(BIN)/ruff check repro tests notebooks

## unit: unit and property tests
unit: $(PKG)
	$(BIN)/pytest -q -p no:cacheprovider -n 2 tests

## nbtest: notebooks under nbval; their figures, results and table rows go to a temporary
## directory (REPRO_OUTPUT_DIR), so testing leaves the work tree as it was
nbtest: $(PKG)
	@out=$$(mktemp -d); \
	REPRO_OUTPUT_DIR=$$out REPRO_PROGRESS=plain REPRO_ANIMATION_FRAMES=first-last REPRO_FIGURE_FILES=off \
	  $(BIN)/pytest -q -p no:cacheprovider -n 2 --dist loadfile \
	  --nbval-lax --nbval-current-env notebooks; rc=$$?; rm -rf $$out; exit $$rc

## book: the HTML book in build/book/ from the notebooks' stored outputs (warnings are errors);
## then fails on raw TeX, a list item that split an equation, or a broken link (repro.bookcheck)
book: $(PKG)
	$(BIN)/python -m repro.book build/book-src
	$(BIN)/sphinx-build -q -W --keep-going -b html -d build/book-doctrees build/book-src build/book
	$(BIN)/python -m repro.bookcheck build/book build/book-src
	@echo "book: build/book/index.html"

## bench: benchmarks as ratios against a baseline in the same run; keeps the latest run in
## results/bench.json and prints each ratio's change against the stored one
bench: $(PKG)
	@out=$${REPRO_OUTPUT_DIR:-.}/results/bench.json; \
	$(BIN)/python -m repro bench --compare $$out --json $$out

## mutation: mutmut over the algorithm modules against their unit tests (slow, not in CI);
## writes results/mutation.json (one module: make mutation MODULES=tracking)
mutation: $(PKG)
	$(BIN)/python tools/mutation.py $(MODULES)

## lab: JupyterLab on notebooks/; figures, results and table rows of the notebooks you run go
## to build/lab/ (REPRO_OUTPUT_DIR), not into the repository's tracked files; set
## REPRO_OUTPUT_DIR= (empty) to write into the repository, as make reproduce does
LAB_OUTPUT := build/lab
lab: $(PKG)
	@out="$${REPRO_OUTPUT_DIR-$(LAB_OUTPUT)}"; \
	if [ -n "$$out" ]; then mkdir -p "$$out"; \
	  echo "make lab: figures, results and table rows go to $$out/ (REPRO_OUTPUT_DIR); saving a notebook still writes it"; \
	else echo "make lab: REPRO_OUTPUT_DIR is empty: notebooks you run rewrite figures/, results/ and data/reference/claims.csv"; fi; \
	REPRO_OUTPUT_DIR="$$out" $(BIN)/jupyter lab $(if $(filter 0,$(shell id -u)),--allow-root) notebooks/

## lock: rewrite environment.lock from pyproject.toml (every package pinned with hashes)
lock:
	@test -x $(BIN)/uv || { $(PYTHON) -m venv $(VENV) && $(BIN)/pip install --quiet uv; }
	$(BIN)/uv pip compile pyproject.toml --all-extras --generate-hashes --python-version 3.11 \
	  --no-header --quiet -o environment.lock

## clean: remove .venv, build/ and caches
clean:
	rm -rf $(VENV) build .pytest_cache .hypothesis
