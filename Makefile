# ship-env: install, test, demo. Works on a fresh machine with Python 3.11.
PYTHON ?= python3.11
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: install test test-fast demo bench clean

install: $(STAMP)

# torch: the CPU build (about 190 MB) is all we need. On these machines pip finds
# torch 2.13.0+cpu in its find-links; elsewhere, set TORCH_SPEC or install a CPU
# wheel yourself before `make install`.
TORCH_SPEC ?= torch==2.13.0

$(STAMP): pyproject.toml
	@command -v $(PYTHON) >/dev/null 2>&1 || { echo "need $(PYTHON) (set PYTHON=...)" >&2; exit 2; }
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q "$(TORCH_SPEC)" || { echo "could not install $(TORCH_SPEC): set TORCH_SPEC to a CPU torch wheel (a plain 'pip install torch' pulls a CUDA build of several GB)" >&2; exit 2; }
	# rl: stable-baselines3 (torch above); bem: Capytaine, so the suite's BEM tests run too.
	$(BIN)/python -m pip install -q -e ".[dev,rl,bem]"
	touch $(STAMP)

# One BLAS thread per worker: two pytest workers on two cores must not oversubscribe them.
test: install
	MPLBACKEND=Agg OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 $(BIN)/python -m pytest -n 2 -q

test-fast: install
	MPLBACKEND=Agg OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 $(BIN)/python -m pytest -n 2 -q -m "not slow"

# The main job: do deck-motion forecasts buy safer landings? The quick benchmark on
# ShipLanding-v0 (rule agents, sea states 4-7, 100 episodes each; about a minute),
# printing the summary table; files in results/benchmark-ShipLanding-v0/.
demo: install
	MPLBACKEND=Agg OPENBLAS_NUM_THREADS=1 $(BIN)/ship-env benchmark --quick --env ShipLanding-v0 \
		--out results/benchmark-ShipLanding-v0

bench: install
	$(BIN)/python benchmarks/throughput.py

clean:
	rm -rf $(VENV) results .pytest_cache

# The docs site (docs/, Sphinx; the docs extra): make docs builds docs/_build/html with
# warnings as errors, make doctest runs the examples of the pages and the docstrings,
# make docs-figures regenerates the figures and tables the pages show (scripts/docs_figures.py,
# about ten minutes; scripts/model_tables.py, the numbers of docs/model.md, 15 s; the
# vessel checks; scripts/world_tables.py and world_ablation.py, the worlds' coverage and
# what each part of the realistic world costs, about 20 minutes; scripts/forecast_tables.py,
# docs/forecasting.md's tables, about 20 minutes). make test
# builds the site too (tests/test_docs.py), so it needs the extra.
DOCS_STAMP   := $(VENV)/.docs-installed
SPHINX_BUILD := MPLBACKEND=Agg OPENBLAS_NUM_THREADS=1 $(BIN)/python -m sphinx -W --keep-going -q -d docs/_build/doctrees

.PHONY: docs doctest docs-figures docs-install

docs-install: $(DOCS_STAMP)

$(DOCS_STAMP): $(STAMP) pyproject.toml
	$(BIN)/python -m pip install -q -e ".[docs]"
	touch $(DOCS_STAMP)

test test-fast: $(DOCS_STAMP)

docs: $(DOCS_STAMP)
	$(SPHINX_BUILD) -b html docs docs/_build/html
	@echo "docs: open docs/_build/html/index.html"

doctest: $(DOCS_STAMP)
	$(SPHINX_BUILD) -b doctest docs docs/_build/doctest

docs-figures: install
	MPLBACKEND=Agg OPENBLAS_NUM_THREADS=1 $(BIN)/python scripts/docs_figures.py
	OPENBLAS_NUM_THREADS=1 $(BIN)/python scripts/model_tables.py
	OPENBLAS_NUM_THREADS=1 $(BIN)/python scripts/vessel_checks.py
	OPENBLAS_NUM_THREADS=1 $(BIN)/python scripts/world_tables.py
	OPENBLAS_NUM_THREADS=1 $(BIN)/python scripts/world_ablation.py
	MPLBACKEND=Agg OPENBLAS_NUM_THREADS=1 $(BIN)/python scripts/forecast_tables.py
