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
	$(BIN)/python -m pip install -q "$(TORCH_SPEC)" || $(BIN)/python -m pip install -q torch
	$(BIN)/python -m pip install -q -e ".[dev,rl]"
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
