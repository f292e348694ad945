"""The optimization page's Parts tab: how long one part-choice edit holds the event loop.

A ``QTimer`` heartbeat ticks every 5 ms on the GUI thread; the longest gap between two
ticks is the longest time a click would have waited. The script opens the jet example in
the real window, shows the optimization page's Parts tab and repeats ``--rounds`` times:
switch the part choice on (the bundled catalog, 9 parts), one part per isolator, back to
one part, untick the bundled catalog after adding a second catalog file, tick it again,
switch off. An edit's latency runs from the call to the moment the window has handled the
edit's results and repainted.

    OPENBLAS_NUM_THREADS=1 QT_QPA_PLATFORM=offscreen .venv/bin/python bench/bench_part_editor.py [--rounds 10]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--rounds", type=int, default=10)
    args = parser.parse_args()

    from PySide6.QtCore import QSettings, QTimer
    from PySide6.QtWidgets import QApplication

    from isolab.gui.main_window import MainWindow
    from isolab.io.catalog import BUNDLED_CATALOG, Catalog, dumps_catalog, load_catalog
    from isolab.io.project import example_paths

    app = QApplication.instance() or QApplication([])
    folder = Path(tempfile.mkdtemp(prefix="isolab-bench-parts-"))
    window = MainWindow(settings=QSettings(str(folder / "settings.ini"), QSettings.Format.IniFormat))
    window.resize(1280, 720)
    window.show()
    window.open_path(next(p for p in example_paths() if "jet_equipment" in p.stem))
    opt = window.show_panel("optimization")
    opt.setup_tabs.setCurrentWidget(opt.parts)
    bundled = load_catalog(BUNDLED_CATALOG)
    other = folder / "two parts.yaml"
    other.write_text(dumps_catalog(Catalog("two", bundled.types[:2])), encoding="utf-8")

    beats = []
    heart = QTimer()
    heart.setInterval(5)
    heart.timeout.connect(lambda: beats.append(time.perf_counter()))
    heart.start()

    def settle():
        doc = window.document
        end = time.perf_counter() + 5.0
        while (doc.analysis_pending or not doc.results_current) and time.perf_counter() < end:
            app.processEvents()
        app.processEvents()

    parts = opt.parts
    steps = [("on", lambda: parts.set_enabled(True)), ("individual", lambda: parts.set_choose("individual")),
             ("single", lambda: parts.set_choose("single")), ("add file", lambda: parts.add_catalog_file(other)),
             ("untick bundled", lambda: parts.set_candidate("bundled", False)),
             ("tick bundled", lambda: parts.set_candidate("bundled", True)), ("off", lambda: parts.set_enabled(False))]
    latency: dict = {name: [] for name, _ in steps}
    settle()
    beats.clear()
    for _ in range(args.rounds):
        for name, step in steps:
            t0 = time.perf_counter()
            problems = step()
            settle()
            latency[name].append(time.perf_counter() - t0)
            assert not problems, problems
    heart.stop()
    gaps = [b - a for a, b in zip(beats, beats[1:])]
    print(f"{args.rounds} rounds of {len(steps)} part-choice edits (jet example, bundled catalog, 1280x720)")
    for name, values in latency.items():
        print(f"  {name:15s} median {statistics.median(values) * 1e3:6.1f} ms   max {max(values) * 1e3:6.1f} ms")
    print(f"longest event-loop stall: {max(gaps) * 1e3:.1f} ms (heartbeat 5 ms)")
    window.shutdown()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
