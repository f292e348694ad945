"""Monte Carlo and optimization panels: runs on worker threads, live progress, cancel,
superseded runs, apply design (undoable), and the worker machinery itself."""

import os
import threading

import numpy as np
import pytest
from PySide6.QtCore import Qt
from PySide6.QtWidgets import QApplication

from isolab.core.montecarlo import run_montecarlo
from isolab.gui import panel_montecarlo
from isolab.gui.panel_montecarlo import DOTS_PER_MODE
from isolab.gui.workers import TaskRunner
from isolab.io import load_project

from .test_editing import type_into


def test_montecarlo_runs_to_completion(window, qtbot, opened):
    path = opened("thesis_ch3_inclined")
    mc = window.show_panel("montecarlo")
    type_into(qtbot, mc.samples.line, "60")
    type_into(qtbot, mc.seed.line, "7")
    assert window.document.model.montecarlo.samples == 60
    with qtbot.waitSignal(mc.runner.finished, timeout=30000):
        qtbot.mouseClick(mc.run_button, Qt.MouseButton.LeftButton)
        assert not mc.run_button.isEnabled() and mc.stop_button.isEnabled()
    assert mc.run_button.isEnabled() and mc.progress.value() == 1000
    r = mc.result
    assert r.complete and r.samples == 60 and "Complete: 60 of 60" in mc.message.text()
    # the data behind the scatter is the engine's, for the same seeded settings
    p = load_project(path)
    settings = p.montecarlo_settings(samples=60, seed=7)
    ref = run_montecarlo(p.system(), settings, p.harmonic(), p.random(), p.limits(), keep_samples=True)
    x, y = mc.dots_xy
    np.testing.assert_allclose(np.sort(y), np.sort(ref.per_sample["frequencies_hz"][ref.valid].ravel()))
    assert np.all(np.abs(x - np.round(x)) <= 0.4)  # jittered inside the density outline
    _, nominal = mc.scatter.curves["nominal"].getData()
    np.testing.assert_allclose(nominal, [15.1251, 16.4021, 16.4659, 20.5758, 22.8393, 29.9562], atol=6e-5)
    # histogram of f1: every valid sample counted once
    mc.tabs.setCurrentIndex(1)
    assert mc.hist_quantity.currentText() == "natural frequency, mode 1 [Hz]"
    edges, counts = mc.histogram.curves["samples"].getData()
    assert counts.sum() == int(ref.valid.sum())
    # PSD envelopes bracket the nominal PSD (drawn when their tab is shown)
    assert "envelope" in mc._stale_plots and not mc.envelope.curves
    mc.tabs.setCurrentIndex(2)
    assert "envelope" not in mc._stale_plots
    mc.env_point.setCurrentText("Corner")
    env = {k: mc.envelope.curves[k].getOriginalDataset()[1] for k in ("min", "median", "max", "nominal")}
    assert np.all(env["min"] <= env["max"]) and np.all(env["min"] <= env["median"] + 1e-30)
    np.testing.assert_allclose(env["max"], ref.psd_envelope.acceleration_max_g2_per_hz[:, 1, 1])
    # statistics: the report's tables, one quantity at a time
    stats = [mc.stats_quantity.itemText(i) for i in range(mc.stats_quantity.count())]
    assert stats[0] == "natural frequency"
    mc.stats_quantity.setCurrentIndex(0)
    assert mc.stats_table.headers()[:3] == ["item", "nominal [Hz]", "min [Hz]"]
    assert mc.stats_table.cell_text(0, 0) == "mode 1"
    assert float(mc.stats_table.cell_text(0, 2)) == round(float(ref.stats["frequencies_hz"].minimum[0]), 4)
    # the dynamic isolator deflections: statistics rows and histogram choices per isolator and axis
    iso = run_montecarlo(p.system(), settings, p.harmonic(), p.random(), p.limits(), isolators=True)
    name = r.isolator_names[0]
    mc.stats_quantity.setCurrentIndex(stats.index("random isolator deflection, 3-sigma"))
    labels = [mc.stats_table.cell_text(i, 0) for i in range(mc.stats_table.rowCount())]
    row = labels.index(f"{name} y")
    headers = mc.stats_table.headers()
    assert headers[6] == "max [mm]"
    assert float(mc.stats_table.cell_text(row, 6)) == float(
        f"{iso.stats['random_isolator_deflection_3sigma_m'].maximum[0, 1] * 1e3:.4g}")
    assert "random RMS isolator deflection" in stats and "harmonic isolator deflection, sum over tones" in stats
    assert not any(lab.startswith("harmonic isolator deflection amplitude per tone") for lab in stats)
    choices = [mc.hist_quantity.itemText(i) for i in range(mc.hist_quantity.count())]
    assert f"random isolator deflection, 3-sigma, {name} y [mm]" in choices
    assert window.document.study("montecarlo", current_only=True) is r


def test_montecarlo_stop_midway_keeps_partial_result(window, qtbot, opened):
    opened("c130b")
    mc = window.show_panel("montecarlo")
    type_into(qtbot, mc.samples.line, "200000")
    stopped = []

    def stop_once(fraction, message):
        if fraction > 0.2 and not stopped:  # past the first pass (the frequencies of every sample)
            stopped.append(fraction)
            mc.stop_button.click()

    mc.runner.progress.connect(stop_once)
    with qtbot.waitSignal(mc.runner.cancelled, timeout=60000):
        mc.run_button.click()
    r = mc.result
    assert stopped and r is not None and not r.complete and 0 < r.samples < r.requested == 200000
    assert mc.message.text().startswith(f"Stopped: {r.samples} of 200000 samples")
    assert mc.run_button.isEnabled() and not mc.stop_button.isEnabled()
    valid = int(r.valid[: r.samples].sum())
    assert len(mc.dots_xy[1]) == 6 * min(valid, DOTS_PER_MODE)


def test_montecarlo_computes_every_sample_once(window, qtbot, opened, monkeypatch):
    """No preview run whose samples the full run would compute again."""
    opened("oh6a_instrument_panel")
    mc = window.show_panel("montecarlo")
    type_into(qtbot, mc.samples.line, "400")
    calls = []
    real = panel_montecarlo.run_montecarlo

    def counting(system, settings, *args, **kw):
        calls.append(settings.samples)
        return real(system, settings, *args, **kw)

    monkeypatch.setattr(panel_montecarlo, "run_montecarlo", counting)
    with qtbot.waitSignal(mc.runner.finished, timeout=30000):
        mc.run()
    assert calls == [400]
    assert mc.result.samples == 400 and mc.result.complete
    x, y = mc.dots_xy
    assert len(y) == 6 * 400


def test_closing_the_window_stops_a_running_study(window, qtbot, opened):
    opened("c130b")
    mc = window.show_panel("montecarlo")
    type_into(qtbot, mc.samples.line, "200000")
    with qtbot.waitSignal(mc.runner.progress, timeout=30000):
        mc.run()
    assert mc.runner.running
    window.close()  # clean document: no prompt; the task is cancelled and joined
    assert not window.isVisible() and not mc.runner.running
    assert all(w.done for w in mc.runner._workers)


def test_superseded_montecarlo_never_overwrites_newer(window, qtbot, opened):
    opened("c130b")
    mc = window.show_panel("montecarlo")
    type_into(qtbot, mc.samples.line, "200000")
    finished = []
    mc.runner.finished.connect(lambda v: finished.append(v.result.requested))
    mc.runner.cancelled.connect(lambda r: finished.append(("cancelled", r)))
    first = mc.run()
    type_into(qtbot, mc.samples.line, "40")
    with qtbot.waitSignal(mc.runner.finished, timeout=30000):
        second = mc.run()
    assert second == first + 1
    mc.runner.pool.waitForDone(60000)  # the first run has ended (cancelled) by now
    qtbot.waitUntil(lambda: all(w.done for w in mc.runner._workers), timeout=60000)
    QApplication.processEvents()  # deliver anything the first run might still have queued
    assert finished == [40] and mc.result.requested == 40


def test_task_runner_ignores_superseded_results(qtbot):
    runner = TaskRunner()
    release = threading.Event()
    results, partials = [], []
    runner.finished.connect(results.append)
    runner.partial.connect(partials.append)

    def slow(progress, cancel):
        progress.partial("slow-preview")
        release.wait(10)
        return "slow"

    def fast(progress, cancel):
        progress(0.5, "half")
        return "fast"

    runner.start(slow)
    with qtbot.waitSignal(runner.finished, timeout=10000):
        runner.start(fast)
    release.set()
    runner.pool.waitForDone(10000)
    qtbot.waitUntil(lambda: all(w.done for w in runner._workers), timeout=5000)
    QApplication.processEvents()
    assert results == ["fast"] and "slow-preview" not in partials[1:]
    assert not runner.running


@pytest.mark.skipif(not hasattr(os, "SCHED_BATCH"), reason="Linux scheduling classes")
def test_workers_are_batch_work_with_the_processs_own_niceness(qtbot):
    """A worker yields to the window's thread on wake-up but keeps its fair share against other
    programs (a positive niceness made a Monte Carlo beside two busy cores 9x slower)."""
    runner = TaskRunner()

    def scheduling(progress, cancel):
        tid = threading.get_native_id()
        return os.sched_getscheduler(tid), os.getpriority(os.PRIO_PROCESS, tid)

    with qtbot.waitSignal(runner.finished, timeout=10000) as blocker:
        runner.start(scheduling)
    assert blocker.args == [(os.SCHED_BATCH, os.getpriority(os.PRIO_PROCESS, 0))]


def test_task_runner_reports_failures(qtbot):
    runner = TaskRunner()

    def broken(progress, cancel):
        raise RuntimeError("boom")

    with qtbot.waitSignal(runner.failed, timeout=10000) as blocker:
        runner.start(broken)
    assert blocker.args == ["RuntimeError: boom"]


def _small_optimization(window, qtbot, opt, generations="4", time_limit="20"):
    type_into(qtbot, opt.population.line, "6")
    type_into(qtbot, opt.generations.line, generations)
    type_into(qtbot, opt.time_limit.line, time_limit)
    s = window.document.model.optimization.settings
    assert (s.population, s.generations) == (6, int(generations))


def test_optimization_runs_applies_and_undoes(window, qtbot, opened):
    opened("thesis_case1_single_fixed")
    opt = window.show_panel("optimization")
    assert "parameters, single isolator type, fixed orientation" in opt.scenario.text()
    _small_optimization(window, qtbot, opt)
    before = window.document.model
    progress = []
    opt.runner.progress.connect(lambda f, m: progress.append(f))
    with qtbot.waitSignal(opt.runner.finished, timeout=60000):
        qtbot.mouseClick(opt.run_button, Qt.MouseButton.LeftButton)
    r = opt.result
    assert progress and r.feasible and "Feasible" in opt.message.text()
    # convergence plot: the optimizer's history
    t, best = opt.convergence.curves["best objective"].getData()
    np.testing.assert_allclose(best, [h["best_objective"] for h in r.history])
    assert np.all(np.diff(t) >= 0)
    # best design table and limits with margins
    k = r.design[0]["stiffness_n_per_m"][1]
    assert float(opt.design_table.cell_text(0, 5)) == round(k)  # 5 digits: 12977, not 12976.6018...
    names = [opt.limits_table.cell_text(i, 0) for i in range(opt.limits_table.rowCount())]
    assert names == [s["label"] for s in r.limits]
    assert opt.limits_table.headers()[-2:] == ["margin after", "state after"]
    assert all(opt.limits_table.cell_text(i, 7) in ("met", "active") for i in range(len(names)))
    # before / after comparison
    assert opt.compare_table.cell_text(0, 0) == "objective"
    assert float(opt.compare_table.cell_text(0, 3)) == float(f"{r.objective:.5g}")
    # apply the design, as one undoable edit
    with qtbot.waitSignal(window.document.results_ready, timeout=10000):
        qtbot.mouseClick(opt.apply_button, Qt.MouseButton.LeftButton)
    assert [i.stiffness_n_per_m for i in window.document.model.isolators] == [d["stiffness_n_per_m"]
                                                                              for d in r.design]
    assert window.document.undo_stack.undoText() == "Apply optimized design"
    window.undo_action.trigger()
    assert window.document.model == before
    window.redo_action.trigger()
    assert window.document.model.isolators[0].stiffness_n_per_m == r.design[0]["stiffness_n_per_m"]
    assert window.document.study("optimization") is r


def test_optimization_stop_keeps_best_so_far(window, qtbot, opened):
    opened("thesis_case6_discrete_free")
    opt = window.show_panel("optimization")
    _small_optimization(window, qtbot, opt, generations="500", time_limit="60")
    stopped = []

    def stop_once(fraction, message):
        # in the grid search's global phase (after the continuous relaxation, which reports as "relaxation, ...")
        if message.startswith("generation") and not stopped:
            stopped.append(message)
            opt.stop()

    opt.runner.progress.connect(stop_once)
    with qtbot.waitSignal(opt.runner.cancelled, timeout=60000):  # the best design so far comes with it
        opt.run()
    r = opt.result
    assert stopped and r.cancelled and "Stopped</b>: the best design so far" in opt.message.text()
    assert r.elapsed_s < 30 and len(r.design) == len(window.document.model.isolators)
    assert opt.apply_button.isEnabled()
    assert opt.live  # the live convergence plot got the progress messages


def test_optimization_problem_errors_are_shown(window, qtbot, opened):
    opened("oh6a_instrument_panel")  # limits but no design variables
    opt = window.show_panel("optimization")
    assert "nothing to optimise" in opt.problem_error.text()
    assert opt.run() == 0 and "nothing to optimise" in opt.error.text()
    opt.k_axial.mode.setCurrentIndex(opt.k_axial.mode.findData("range"))
    opt.k_axial._mode_picked()
    opt.k_axial.low.setText("5000")
    opt.k_axial.high.setText("20000")
    opt.k_axial.commit()
    assert window.document.model.optimization.variables.axial_stiffness_n_per_m == [5000.0, 20000.0]
    assert not opt.problem_error.isVisible() and "1 variable" in opt.scenario.text()
    # location: a discrete grid from the isolators' bounding box
    opt.location.kind.setCurrentIndex(opt.location.kind.findData("discrete"))
    opt.location._kind_picked()
    loc = window.document.model.optimization.variables.location
    assert loc.kind == "discrete" and loc.grid_mm == 10.0 and loc.regions[0].x_mm == [-78.0, 120.0]
    opt.setup_tabs.setCurrentWidget(opt.location)
    assert opt.location.regions.isVisibleTo(opt) and "discrete location" in opt.scenario.text()
