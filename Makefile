# Set-up and the two jobs of the README. Everything is installed from this project's files.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
EXAMPLE ?= examples/oh6a_instrument_panel.isoproj

.PHONY: run test venv bench screenshots clean

$(VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[gui,test,cluster]"
	touch $@

venv: $(VENV)/.installed

# the main job: the GUI on a bundled example project
run: venv
	$(VENV)/bin/isolab gui $(EXAMPLE)

# the whole test suite (the README's test command; .ci/run calls it): two worker processes (pytest-xdist),
# each test file on one of them (its module fixtures are built once), the longest files first (tests/conftest.py);
# one BLAS thread per process (two processes on two cores)
test: venv
	$(VENV)/bin/lint-imports
	$(VENV)/bin/mypy src/isolab/core src/isolab/optim src/isolab/io
	QT_QPA_PLATFORM=offscreen OPENBLAS_NUM_THREADS=1 $(PY) -m pytest -n 2 --dist loadfile --no-loadscope-reorder

bench: venv
	$(PY) bench/bench_analysis.py

# refresh the README's screenshots (docs/screenshots/): the GUI tests that take them write
# there instead of a temporary folder
screenshots: venv
	ISOLAB_SCREENSHOTS=docs/screenshots QT_QPA_PLATFORM=offscreen $(PY) -m pytest -q -p no:cacheprovider \
		tests/gui/test_app.py::test_screenshots_of_every_panel \
		tests/gui/test_optimization_live.py::test_best_design_tab_is_filled_while_running

clean:
	rm -rf $(VENV) build src/*.egg-info .pytest_cache
