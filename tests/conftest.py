import os
from pathlib import Path

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

#: the test files that take longest (about 170 to 15 s each in a two-process run on a loaded 2-core machine), run
#: first: `make test` runs the files on two worker processes (pytest-xdist, ``--dist loadfile
#: --no-loadscope-reorder``), each taking the next file in this order when it is free, so the two end at about the
#: same time (a long file last would run alone)
SLOW_FIRST = (
    "gui/test_trust.py", "optim/test_solver.py", "report/test_pdf_report.py", "gui/test_app.py", "gui/test_studies.py",
    "report/test_montecarlo_optimization_reports.py", "gui/test_editing.py", "cluster/test_dask.py",
    "core/test_shock.py", "optim/test_best_so_far.py", "fuzz/test_corpus.py", "gui/test_results.py",
    "gui/test_edit_storm.py", "report/test_large_reports.py", "core/test_montecarlo_memory.py",
    "optim/test_shock_optimization.py", "gui/test_shock_gui.py", "gui/test_optimization_live.py",
    "optim/test_relaxation.py",
)


def pytest_collection_modifyitems(config, items):
    """The files of SLOW_FIRST first (a stable sort: every other order is kept)."""
    here = Path(__file__).parent
    rank = {name: i for i, name in enumerate(SLOW_FIRST)}

    def key(item):
        try:
            return rank.get(item.path.relative_to(here).as_posix(), len(rank))
        except ValueError:  # not under tests/
            return len(rank)

    items.sort(key=key)
