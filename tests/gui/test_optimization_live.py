"""The optimization panel's Best design tab follows the running optimizer's best design
(``on_best`` snapshots through the worker's task-id-checked ``partial`` signal)."""

from PySide6.QtWidgets import QApplication

from isolab.gui.widgets import fmt_num
from isolab.optim import BestSoFar

from .test_editing import type_into


def table_rows(table):
    return [[table.cell_text(r, c) for c in range(table.columnCount())] for r in range(table.rowCount())]


def expected_rows(design):
    """The table rows of a design: name, x y z [mm], kp kq kr [N/m], loss, rx ry rz [deg] (5 digits)."""
    rows = []
    for d in design:
        vals = list(d["position_mm"]) + list(d["stiffness_n_per_m"]) + [d["loss_factor"]] + list(d["orientation_deg"])
        rows.append([d["name"]] + [fmt_num(v, ".5g", zero=1e-9) for v in vals])
    return rows


def long_optimization(window, qtbot, opt):
    """Settings that keep the global search going until Stop (or 60 s)."""
    type_into(qtbot, opt.population.line, "6")
    type_into(qtbot, opt.generations.line, "2000")
    type_into(qtbot, opt.stall.line, "2000")
    type_into(qtbot, opt.time_limit.line, "60")
    s = window.document.model.optimization.settings
    assert (s.population, s.generations, s.stall_generations) == (6, 2000, 2000)


def test_best_design_tab_is_filled_while_running(window, qtbot, opened, screenshots):
    opened("thesis_case6_discrete_free")  # locations on a grid + individual stiffness
    window.resize(1500, 940)
    opt = window.show_panel("optimization")
    long_optimization(window, qtbot, opt)
    opt.tabs.setCurrentIndex(opt.tabs.indexOf(opt.design_table.parentWidget()))
    assert opt.tabs.tabText(opt.tabs.currentIndex()) == "Best design"
    seen = []  # what the tab showed as each snapshot arrived (the panel's slot runs first)
    opt.runner.partial.connect(lambda s: seen.append((s, table_rows(opt.design_table), opt.design_summary.text(),
                                                      opt.result)))
    opt.run()
    assert opt.design_table.rowCount() == 0 and "Running" in opt.design_summary.text()
    qtbot.waitUntil(lambda: len(seen) >= 2, timeout=30000)
    assert opt.runner.running and opt.result is None  # still running, no final result yet
    snap = opt.best
    assert isinstance(snap, BestSoFar) and snap is seen[-1][0]
    assert table_rows(opt.design_table) == expected_rows(snap.design)
    assert len(snap.design) == len(window.document.model.isolators) == opt.design_table.rowCount()
    assert opt.design_table.headers()[:4] == ["Isolator", "x [mm]", "y [mm]", "z [mm]"]
    text = opt.design_summary.text()
    assert "Best so far" in text and f"objective {fmt_num(snap.objective)} g-rms" in text
    assert ("every limit met" in text) == snap.feasible
    if not snap.feasible:
        assert f"{snap.n_violated} limit(s) violated" in text
    for s, rows, summary, result in seen:
        assert result is None and rows == expected_rows(s.design) and fmt_num(s.objective) in summary
    scores = [s.score for s, *_ in seen]
    assert all(b < a for a, b in zip(scores, scores[1:]))  # the global search only improves
    assert window.grab().save(str(screenshots / "extra_optimization_best_live.png"))
    # Stop: the final (stopped) result replaces the snapshot, and it is the last one shown
    with qtbot.waitSignal(opt.runner.cancelled, timeout=30000):
        opt.stop()
    r = opt.result
    assert r.cancelled and r.design == seen[-1][0].design
    assert table_rows(opt.design_table) == expected_rows(r.design)
    assert "Stopped design" in opt.design_summary.text()
    assert f"objective {fmt_num(r.objective)} g-rms" in opt.design_summary.text()


def test_a_superseded_run_never_shows_its_best_design(window, qtbot, opened):
    opened("thesis_case6_discrete_free")
    opt = window.show_panel("optimization")
    long_optimization(window, qtbot, opt)
    units = []
    opt.runner.partial.connect(lambda s: units.append(s.objective_unit))
    first = opt.run()
    qtbot.waitUntil(lambda: opt.best is not None, timeout=30000)
    assert opt.best.objective_unit == "g-rms"
    # a second run, with another objective (so its snapshots tell themselves apart)
    assert not window.document.edit(("optimization", "objective", "quantity"), "displacement", "Edit objective")
    type_into(qtbot, opt.generations.line, "3")
    type_into(qtbot, opt.time_limit.line, "10")  # its local phase and further rounds end within 10 s
    units.clear()
    with qtbot.waitSignal(opt.runner.finished, timeout=30000):
        second = opt.run()
    assert second == first + 1
    opt.runner.pool.waitForDone(30000)  # the first run has ended (cancelled) by now
    qtbot.waitUntil(lambda: all(w.done for w in opt.runner._workers), timeout=30000)
    QApplication.processEvents()  # deliver anything the first run might still have queued
    r = opt.result
    assert units and set(units) == {"mm-rms"} and r.objective_unit == "mm-rms"
    assert table_rows(opt.design_table) == expected_rows(r.design)
    assert "Final design" in opt.design_summary.text() and "mm-rms" in opt.design_summary.text()
