# Two commands for a new user: `make demo` and `make test`.
# Each creates .venv when it is missing and installs what pyproject.toml declares.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: demo test lint bench docs clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev,distributed,docs,app]'
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/magclamp demo --out magclamp-demo

test: $(STAMP)
	@# the report and app tests render in Debian's chromium (the app's through its
	@# chromedriver); install them when missing (root, apt)
	@{ command -v chromium && command -v chromedriver; } >/dev/null 2>&1 || \
	  { command -v apt-get >/dev/null 2>&1 && (apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium chromium-driver) \
	  >/dev/null 2>&1; } || echo "chromium not installable here: its tests will be skipped"
	$(BIN)/ruff check src tests benchmarks examples docs
	$(BIN)/ruff format --check src tests benchmarks examples docs
	$(BIN)/mypy
	@# both cores for the suite; the tests that start worker processes or Dask clusters
	@# run after it in the main process (a worker of pytest-xdist is multi-threaded)
	@# worksteal: an idle worker takes tests queued on the other (the compile-heavy
	@# first planar runs made one worker finish long after the other: 4:32 against 5:04)
	$(BIN)/python -m pytest -n 2 --dist worksteal --durations=15 -m "not serial" src tests
	$(BIN)/python -m pytest --durations=10 -m serial tests

docs: $(STAMP)
	$(BIN)/sphinx-build -W --keep-going -q -b html docs docs/_build/html

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks examples docs
	$(BIN)/ruff format --check src tests benchmarks examples docs

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_linear.py
	$(BIN)/python benchmarks/bench_coulomb.py
	$(BIN)/python benchmarks/bench_magnets.py
	$(BIN)/python benchmarks/bench_identify.py
	$(BIN)/python benchmarks/bench_validate.py
	$(BIN)/python benchmarks/bench_planar.py
	$(BIN)/python benchmarks/bench_planar_mujoco.py
	$(BIN)/python benchmarks/bench_follow.py
	$(BIN)/python benchmarks/bench_optimize.py
	$(BIN)/python benchmarks/bench_sweep.py
	$(BIN)/python benchmarks/bench_startup.py
	$(BIN)/python benchmarks/bench_calibration.py

clean:
	rm -rf $(VENV) magclamp-demo .pytest_cache .mypy_cache docs/_build docs/tutorials_gallery
