"""GUI responsiveness: event-loop stalls and edit-to-redraw latency through the real window.

A ``QTimer`` heartbeat ticks every 5 ms on the GUI thread; a gap between two ticks
longer than that is time the event loop could not run (a click would wait that long).
The script drives the real :class:`~isolab.gui.main_window.MainWindow`:

1. **Edits**, on every bundled example: ``--edits`` stiffness edits through the
   Isolators table (the model's ``setData``, as the cell editor commits), half of
   them with the Isolators page in front, half with a result page in front (cycling
   Summary, Modal, Static, Harmonic, Random, Transmissibility, Shock, Monte Carlo). The
   latency of one edit runs from the commit to the moment the window has repainted
   with the new results (results_ready handled and the paint events flushed); an
   analysis that is not reliably fast (shock, several temperatures) runs on a worker
   thread, so its latency is the analysis time while the window keeps running.
2. **Monte Carlo**: a ``--samples`` run (100 000 by default) started with the Run
   button on two examples, the longest stall while it runs and while its results are
   drawn, then a visit of every result tab.

Run it offscreen (``QT_QPA_PLATFORM=offscreen``) or on a display:

    QT_QPA_PLATFORM=offscreen .venv/bin/python bench/bench_gui.py [--edits 200] [--samples 100000]
        [--examples oh6a,c130b] [--size 1500x940]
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

from PySide6.QtCore import QElapsedTimer, QSettings, QTimer  # noqa: E402
from PySide6.QtWidgets import QApplication, QMessageBox  # noqa: E402

from isolab.gui.app import application  # noqa: E402
from isolab.gui.main_window import MainWindow  # noqa: E402
from isolab.io.project import example_paths  # noqa: E402

RESULT_PAGES = ("summary", "modal", "static", "harmonic", "random", "transmissibility", "shock", "montecarlo")


class Heartbeat:
    """Records the longest gap between ticks of a 5 ms timer (the event loop's stalls)."""

    def __init__(self, interval_ms=5):
        self.interval_ms = interval_ms
        self.timer = QTimer()
        self.timer.setInterval(interval_ms)
        self.timer.timeout.connect(self._tick)
        self.clock = QElapsedTimer()
        self.reset()

    def reset(self, label=""):
        self.label = label
        self.last = None
        self.worst_ms = 0.0
        self.worst_at = ""

    def start(self):
        self.clock.start()
        self.timer.start()

    def _tick(self):
        now = self.clock.nsecsElapsed() / 1e6
        if self.last is not None:
            gap = now - self.last - self.interval_ms
            if gap > self.worst_ms:
                self.worst_ms, self.worst_at = gap, self.label
        self.last = now

    def mark(self, label):
        self.label = label


def pump(seconds):
    end = time.perf_counter() + seconds
    while time.perf_counter() < end:
        QApplication.processEvents()
        time.sleep(0.001)


def wait_for(cond, timeout_s=120.0):
    end = time.perf_counter() + timeout_s
    while not cond():
        if time.perf_counter() > end:
            raise TimeoutError("condition not met")
        QApplication.processEvents()
        time.sleep(0.0005)


def edit_latencies(window, heart, n_edits):
    """Latency [ms] of ``n_edits`` stiffness edits (half with a result page in front)."""
    doc = window.document
    table = window.panels["isolators"].table.model
    col = [c.header for c in table.columns].index("kp [N/m]")  # after the Type column of typed projects
    done = {"n": 0}
    doc.results_ready.connect(lambda: done.__setitem__("n", done["n"] + 1))
    out = []
    for i in range(n_edits):
        if i % 2:
            window.show_panel(RESULT_PAGES[(i // 2) % len(RESULT_PAGES)])
        else:
            window.show_panel("isolators")
        pump(0.01)
        k = float(table.data(table.index(0, col)))  # the isolator's own kp, or its type's
        target = done["n"] + 1
        heart.mark(f"edit {i}")
        t0 = time.perf_counter()
        table.setData(table.index(0, col), f"{k * (1.01 if i % 4 < 2 else 1 / 1.01):.10g}")
        wait_for(lambda: done["n"] >= target)
        QApplication.processEvents()  # the repaint of what the results changed
        out.append((time.perf_counter() - t0) * 1e3)
    return out


def timed(action, repeat):
    """Latencies [ms] of ``action(i)`` followed by the repaint it causes."""
    out = []
    for i in range(repeat):
        QApplication.processEvents()
        t0 = time.perf_counter()
        action(i)
        QApplication.processEvents()
        out.append((time.perf_counter() - t0) * 1e3)
    return out


def page_redraws(window, heart, repeat=20):
    """Redraw latencies [ms] of the shock, isolator-type and temperature views (where the project has them)."""
    doc = window.document
    res = doc.results
    rows = []
    if res is not None and res.ok and res.analysis.shock is not None:
        panel = window.show_panel("shock")
        pump(0.2)
        n = panel.case.count()
        heart.mark("shock: another load case")
        rows.append(("Shock page: another load case", timed(lambda i: panel.case.setCurrentIndex(i % n), repeat)))
        heart.mark("shock: the page after an analysis")
        rows.append(("Shock page: show new results (tables + plots)",
                     timed(lambda i: panel.show_results(doc.shown_results), repeat)))
    if res is not None and res.ok and len(res.temperatures_c) > 1:
        for key in ("modal", "summary", "random"):
            window.show_panel(key)
            pump(0.2)
            heart.mark(f"{key}: another temperature")
            rows.append((f"{key.capitalize()} page: another operating temperature",
                         timed(lambda i: doc.set_display_temperature((i + 1) % len(res.temperatures_c)), repeat)))
        doc.set_display_temperature(0)
    if doc.model.isolator_types:
        panel = window.show_panel("types")
        pump(0.2)
        heart.mark("types: a dynamic-table edit")
        table = panel.dynamic.model

        def edit(i):
            value = float(table.data(table.index(0, 2)))
            table.setData(table.index(0, 2), f"{value * (1.01 if i % 2 == 0 else 1 / 1.01):.10g}")
        if doc.model.isolator_types[0].dynamic is not None:
            rows.append(("Isolator types: a dynamic-table edit (curves redrawn)", timed(edit, repeat)))
        window.show_panel("isolators")
    return rows


def p95(values):
    v = sorted(values)
    return v[min(len(v) - 1, int(round(0.95 * (len(v) - 1))))]


def run_montecarlo(window, heart, stem, samples):
    window.open_path(next(p for p in example_paths() if stem in p.stem), confirm=False)
    pump(0.2)
    mc = window.show_panel("montecarlo")
    mc.samples.line.setText(str(samples))
    mc.samples.commit()
    pump(0.2)
    state = {"done": False}
    mc.runner.finished.connect(lambda *_: state.__setitem__("done", True))
    heart.reset(f"{stem}: running")
    t0 = time.perf_counter()
    mc.run_button.click()
    wait_for(lambda: state["done"], 600)
    run_s = time.perf_counter() - t0
    heart.mark(f"{stem}: drawing the result")
    pump(0.5)
    running = (heart.worst_ms, heart.worst_at)
    heart.reset(f"{stem}: result tabs")
    t1 = time.perf_counter()
    for i in range(mc.tabs.count()):
        heart.mark(f"{stem}: tab {mc.tabs.tabText(i)}")
        mc.tabs.setCurrentIndex(i)
        pump(0.15)
    heart.mark(f"{stem}: other pages")
    for key in ("summary", "montecarlo", "isolators", "montecarlo"):
        window.show_panel(key)
        pump(0.1)
    tabs_s = time.perf_counter() - t1
    return run_s, running, (heart.worst_ms, heart.worst_at), tabs_s, mc.result.samples


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--edits", type=int, default=200, help="edits per example")
    ap.add_argument("--samples", type=int, default=100_000, help="Monte Carlo samples")
    ap.add_argument("--examples", default="", help="comma-separated parts of example names (default: all)")
    ap.add_argument("--mc-examples", default="c130b,oh6a_helicopter", help="examples of the Monte Carlo runs")
    ap.add_argument("--size", default="1500x940", help="window size WxH")
    args = ap.parse_args(argv)
    app = application()
    tmp = tempfile.mkdtemp(prefix="isolab-bench-")
    window = MainWindow(settings=QSettings(str(Path(tmp) / "s.ini"), QSettings.Format.IniFormat))
    window.ask_save_changes = lambda: QMessageBox.StandardButton.Discard
    w, h = (int(v) for v in args.size.split("x"))
    window.resize(w, h)
    window.show()
    heart = Heartbeat()
    heart.start()
    pump(0.3)
    wanted = [s for s in args.examples.split(",") if s]
    paths = [p for p in example_paths() if not wanted or any(s in p.stem for s in wanted)]
    print(f"platform {QApplication.platformName()}, window {w}x{h}, {args.edits} edits per example")
    print(f"{'example':38s} {'p50':>6s} {'p95':>6s} {'max':>6s}  stall  [ms]")
    worst_p95 = 0.0
    worst_stall = (0.0, "")
    for path in paths:
        window.open_path(path, confirm=False)
        wait_for(lambda: window.document.results_current and not window.document.analysis_pending)
        pump(0.2)
        heart.reset(path.stem)
        lat = edit_latencies(window, heart, args.edits)
        worst_p95 = max(worst_p95, p95(lat))
        if heart.worst_ms > worst_stall[0]:
            worst_stall = (heart.worst_ms, heart.worst_at + f" ({path.stem})")
        print(f"{path.stem:38s} {statistics.median(lat):6.1f} {p95(lat):6.1f} {max(lat):6.1f} {heart.worst_ms:6.1f}")
        wait_for(lambda: window.document.results_current and not window.document.analysis_pending)
        heart.reset(path.stem + " pages")
        for label, values in page_redraws(window, heart):
            print(f"    {label:58s} p50 {statistics.median(values):6.1f}  max {max(values):6.1f} ms")
        if heart.worst_ms > worst_stall[0]:
            worst_stall = (heart.worst_ms, heart.worst_at + f" ({path.stem})")
        sys.stdout.flush()
    print(f"edits: worst p95 {worst_p95:.1f} ms; longest stall {worst_stall[0]:.1f} ms at {worst_stall[1]}")
    for stem in [s for s in args.mc_examples.split(",") if s]:
        run_s, running, tabs, tabs_s, n = run_montecarlo(window, heart, stem, args.samples)
        print(f"Monte Carlo {stem}, {n} samples: run {run_s:.2f} s; longest stall while running and drawing "
              f"{running[0]:.1f} ms ({running[1]}); visiting the result tabs and pages {tabs[0]:.1f} ms "
              f"({tabs[1]}), {tabs_s:.2f} s")
        sys.stdout.flush()
    window.shutdown()
    window.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
