"""The optimization page's Robust and Trade-off front tabs (issue 14): a front point applied as the design."""

from .test_editing import type_into


def test_a_front_point_is_selectable_and_applicable(window, qtbot, opened, screenshots):
    opened("thesis_case1_single_fixed")
    doc = window.document
    opt = window.show_panel("optimization")
    assert not opt.robust_on.isChecked() and not opt.robust_samples.isEnabled()
    opt.robust_on.setChecked(True)  # the page's switches add the sections
    opt.pareto_on.setChecked(True)
    assert doc.model.optimization.robust is not None and opt.robust_samples.isEnabled()
    assert doc.model.optimization.pareto.second == "static_deflection_mm"
    type_into(qtbot, opt.robust_samples.line, "8")
    type_into(qtbot, opt.robust_check.line, "32")
    type_into(qtbot, opt.pareto_points.line, "3")
    assert (doc.model.optimization.robust.samples, doc.model.optimization.pareto.points) == (8, 3)
    type_into(qtbot, opt.population.line, "6")
    type_into(qtbot, opt.generations.line, "15")
    type_into(qtbot, opt.time_limit.line, "9")
    with qtbot.waitSignal(opt.runner.finished, timeout=120000):
        opt.run()
    front = opt.result.pareto
    assert front is not None and front.points
    assert opt.pareto_table.rowCount() == len(front.points) + len(front.dropped)
    assert opt.robust_table.rowCount() == 2 + len(opt.result.robust["limits"])
    assert not opt.pareto_apply.isEnabled()
    opt.tabs.setCurrentIndex(opt.tabs.indexOf(opt.pareto_table.parentWidget()))
    opt.pareto_table.selectRow(0)
    assert opt.pareto_index() == 0 and opt.pareto_apply.isEnabled()
    assert "selected" in opt.pareto_plot.curves
    for size in ((1280, 720), (1920, 1080)):
        window.resize(*size)
        qtbot.wait(50)
        assert window.grab().save(str(screenshots / f"optimization_front_{size[0]}.png"))
    opt.setup_tabs.setCurrentIndex(3)
    qtbot.wait(50)
    assert window.grab().save(str(screenshots / "optimization_robust_settings.png"))
    assert opt.apply_pareto_point() == []
    stiff = doc.model.isolators[0].stiffness_n_per_m[1]
    assert stiff == front.points[0].design[0]["stiffness_n_per_m"][1]
    opt.robust_on.setChecked(False)
    assert doc.model.optimization.robust is None and not opt.robust_samples.isEnabled()
