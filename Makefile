# Two commands do all the set-up: `make paper` (the paper's experiments) and `make test`.
# Each creates the virtual environment on first use.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
BENCH_STAMP := $(VENV)/.bench-installed

.PHONY: paper test bench clean

$(STAMP): pyproject.toml
	@echo "Setting up $(VENV): windpath and its dependencies (numpy, scipy, numba, xarray, netCDF4, dask,"
	@echo "matplotlib, folium, shapely, pyproj) and the test tools (pytest, JAX, pymavlink, eccodes):"
	@echo "a few hundred MB to download, about 2 minutes on a fast connection, the first time only."
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --progress-bar on --upgrade pip
	$(BIN)/python -m pip install --progress-bar on -e ".[test]"
	touch $(STAMP)

paper: $(STAMP)
	$(BIN)/windpath paper --out results

test: $(STAMP)
	$(BIN)/python -m pytest -q

# the benchmarks' peers (hj-reachability) on top of the test set-up
$(BENCH_STAMP): $(STAMP)
	@echo "Installing the benchmarks peer hj-reachability into $(VENV); under a minute."
	$(BIN)/python -m pip install --progress-bar on -e ".[test,bench]"
	touch $(BENCH_STAMP)

bench: $(BENCH_STAMP)
	$(BIN)/python benchmarks/run_all.py

clean:
	rm -rf $(VENV) results
