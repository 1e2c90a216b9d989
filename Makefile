# Two commands do everything on a fresh machine: `make reproduce` and `make test`.
# Each first builds .venv from environment.lock (hash-checked) when it is missing or older
# than the lock, then installs the repro package itself without dependencies.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-from-lock
NOTEBOOKS := $(sort $(wildcard notebooks/[0-9][0-9]_*.py))

export MPLBACKEND := Agg
export PYTHONHASHSEED := 0
export PYDEVD_DISABLE_FILE_VALIDATION := 1

.PHONY: reproduce test unit nbtest notebooks lint lab lock bench book clean

$(STAMP): environment.lock pyproject.toml
	rm -rf $(VENV)
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --require-hashes --no-deps -r environment.lock
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
	$(BIN)/python -m ipykernel install --sys-prefix --name python3 >/dev/null
	touch $(STAMP)

venv: $(STAMP)

## reproduce: execute every notebook in place, refresh figures/ and the README's table
reproduce: $(STAMP)
	@for nb in $(NOTEBOOKS); do \
	  echo "== $$nb"; \
	  $(BIN)/jupytext --quiet --to ipynb --update "$$nb" || exit 1; \
	  $(BIN)/jupyter nbconvert --log-level=WARN --to notebook --execute --inplace \
	    --ExecutePreprocessor.timeout=1200 --ExecutePreprocessor.record_timing=False "$${nb%.py}.ipynb" || exit 1; \
	done
	$(BIN)/python -m repro claims --readme
	@echo "figures: $$(ls figures/*.png | wc -l) files in figures/"

## test: lint, unit and property tests, then every notebook under nbval
test: $(STAMP) lint unit nbtest

lint: $(STAMP)
	$(BIN)/ruff check repro tests notebooks

unit: $(STAMP)
	$(BIN)/pytest -q -p no:cacheprovider tests

nbtest: $(STAMP)
	$(BIN)/pytest -q -p no:cacheprovider -n 2 --dist loadfile --nbval-lax --nbval-current-env notebooks

bench: $(STAMP)
	$(BIN)/python -m repro bench

## lab: JupyterLab on notebooks/
lab: $(STAMP)
	$(BIN)/jupyter lab notebooks/

## lock: rewrite environment.lock from pyproject.toml (every package pinned with hashes)
lock:
	@test -x $(BIN)/uv || { $(PYTHON) -m venv $(VENV) && $(BIN)/pip install --quiet uv; }
	$(BIN)/uv pip compile pyproject.toml --all-extras --generate-hashes --python-version 3.11 \
	  --no-header --quiet -o environment.lock

clean:
	rm -rf $(VENV) .pytest_cache .hypothesis
