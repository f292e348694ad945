"""`isolab optimize`: JSON of SPEC §6.3, --save, exit status 2 for bad settings."""

import json

import pytest

from isolab.cli import main
from isolab.core import analyze
from isolab.io import EXAMPLES_DIR, load_project, save_project
from isolab.optim import OptimizationProblem, objective_of

from .conftest import CASE1, SCENARIOS, variant


def test_optimize_writes_json_saves_the_design_and_prints_a_summary(tmp_path, capsys):
    out, saved = tmp_path / "opt.json", tmp_path / "best.isoproj"
    rc = main(["optimize", str(CASE1), "--seed", "2", "--time-limit", "20", "--json", str(out), "--save", str(saved)])
    assert rc == 0
    captured = capsys.readouterr()
    assert "feasible design" in captured.out and "static isolator deflection" in captured.out
    assert "active" in captured.out and "I4" in captured.out
    assert captured.err == ""  # no progress line when stderr is not a terminal
    doc = json.loads(out.read_text())
    assert {"objective", "feasible", "violations", "design", "evaluations", "elapsed_s"} <= set(doc)
    assert doc["feasible"] is True and doc["violations"] == [] and doc["seed"] == 2
    assert doc["active"] == ["static_deflection_mm"]
    assert [d["name"] for d in doc["design"]] == ["I1", "I2", "I3", "I4"]
    assert set(doc["design"][0]) == {"name", "position_mm", "stiffness_n_per_m", "loss_factor", "orientation_deg"}
    assert doc["design"][0]["stiffness_n_per_m"][1] == pytest.approx(12976.6, rel=1e-3)
    assert doc["evaluations"] > 0 and 0 < doc["elapsed_s"] < 20 + 5
    # `isolab analyze` of the saved project gives the objective reported
    project = load_project(saved)
    result = analyze(project.system(), project.harmonic(), project.random())
    problem = OptimizationProblem.from_project(project)
    assert objective_of(problem, result) == pytest.approx(doc["objective"], rel=1e-12)
    assert project.model.optimization == load_project(CASE1).model.optimization


def test_json_to_stdout_moves_the_summary_to_stderr(capsys):
    assert main(["optimize", str(CASE1), "--json", "-"]) == 0
    captured = capsys.readouterr()
    doc = json.loads(captured.out)
    assert doc["feasible"] and "feasible design" in captured.err


def test_an_infeasible_result_is_reported_not_an_error(tmp_path, capsys):
    path = tmp_path / "tight.isoproj"
    save_project(variant(variables=SCENARIOS["single-fixed"][0], limits={"static_deflection_mm": 0.5},
                         settings={"generations": 10, "population": 8}), path)
    out = tmp_path / "r.json"
    assert main(["optimize", str(path), "--json", str(out)]) == 0
    doc = json.loads(out.read_text())
    assert doc["feasible"] is False and [v["name"] for v in doc["violations"]] == ["static_deflection_mm"]
    assert "no feasible design found" in capsys.readouterr().out


@pytest.mark.parametrize("args, message", [
    (["optimize", str(EXAMPLES_DIR / "oh6a_instrument_panel.isoproj")], "nothing to optimise"),
    (["optimize", str(CASE1), "--time-limit", "0"], "--time-limit: expected a positive number"),
    (["optimize", str(CASE1), "--seed", "-1"], "--seed: expected a non-negative integer"),
    (["optimize", str(CASE1), "--seed", "x"], "invalid int value"),
    (["optimize", "missing.isoproj"], "no such file"),
])
def test_bad_settings_exit_2_with_a_message(args, message, capsys):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_a_project_without_optimization_section_exits_2(tmp_path, capsys):
    path = tmp_path / "plain.isoproj"
    save_project(variant(drop=["optimization"]), path)
    assert main(["optimize", str(path)]) == 2
    assert "optimization: the project has no optimization section" in capsys.readouterr().err


def test_report_option_writes_the_optimization_section(tmp_path, capsys):
    from pypdf import PdfReader

    out = tmp_path / "opt.pdf"
    assert main(["optimize", str(CASE1), "--seed", "1", "--quiet", "--report", str(out)]) == 0
    text = " ".join(page.extract_text() or "" for page in PdfReader(str(out)).pages)
    assert load_project(CASE1).name.split()[0] in text
    assert "Optimization: optimized isolators" in text and "k_axial 10000 20000 12976.6 N/m" in text


def test_optimize_runs_the_robust_and_pareto_sections(tmp_path, capsys):
    data = load_project(CASE1).model.model_dump(mode="python", exclude_none=True)
    data["optimization"]["robust"] = {"samples": 16, "check_samples": 64}
    data["optimization"]["pareto"] = {"second": "static_deflection_mm", "points": 3}
    data["optimization"]["settings"].update(population=8, generations=20, stall_generations=6, polish_starts=1)
    path = tmp_path / "robust_pareto.isoproj"
    save_project(type(load_project(CASE1).model).model_validate(data), path)
    out = tmp_path / "opt.json"
    assert main(["optimize", str(path), "--time-limit", "12", "--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert "Optimization: nominal and robust values" in text and "Optimization: trade-off front" in text
    doc = json.loads(out.read_text())
    rb = doc["robust"]
    assert rb["samples"] == 16 and rb["check_samples"] == 64 and rb["statistic"] == "mean_plus_3sigma"
    assert {lim["name"] for lim in rb["limits"]} == {s["name"] for s in doc["limits"]}
    assert doc["pareto"]["second"] == "static_deflection_mm" and 1 <= len(doc["pareto"]["points"]) <= 3
