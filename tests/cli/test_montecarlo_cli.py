"""`isolab montecarlo`: JSON statistics, per-sample arrays, summary, exit codes."""

import importlib.util
import json

import numpy as np
import pytest

from isolab.cli import main
from isolab.core.montecarlo import run_montecarlo
from isolab.io import EXAMPLES_DIR, load_project

OH6A = EXAMPLES_DIR / "oh6a_instrument_panel.isoproj"
HELI = EXAMPLES_DIR / "oh6a_helicopter_sine_on_random.isoproj"


def test_json_holds_samples_statistics_and_limits(tmp_path, capsys):
    out = tmp_path / "mc.json"
    assert main(["montecarlo", str(HELI), "--samples", "40", "--seed", "3", "--json", str(out)]) == 0
    captured = capsys.readouterr()
    assert "Natural frequencies" in captured.out and "Random RMS acceleration" in captured.out
    assert captured.err == ""  # no progress line when stderr is not a terminal
    doc = json.loads(out.read_text())
    assert doc["samples"] == 40 and doc["settings"]["seed"] == 3 and doc["complete"] is True
    assert doc["settings"]["point_mm"] == 1.0 and doc["settings"]["orientation_deg"] == pytest.approx(2.0)
    assert doc["points"] == ["CG", "Lens"] and len(doc["tones_hz"]) == 8
    assert "per_sample" not in doc
    project = load_project(HELI)
    ref = run_montecarlo(project.system(), project.montecarlo_settings(samples=40, seed=3), project.harmonic(),
                         project.random(), project.limits())
    f = doc["statistics"]["frequencies_hz"]
    assert f["p95"] == pytest.approx(ref.stats["frequencies_hz"].p95.tolist(), rel=1e-12)
    assert f["nominal"] == pytest.approx(ref.nominal.modal.frequencies_hz.tolist(), rel=1e-12)
    sd = doc["statistics"]["static_deflection_mm"]
    assert sd["shape"] == [4, 3] and sd["unit"] == "mm"
    assert np.array(sd["max"]) == pytest.approx(ref.stats["static_deflection_m"].maximum * 1e3, rel=1e-12)
    assert np.array(doc["statistics"]["harmonic_acceleration_g"]["min"]).shape == (8, 2, 3)
    assert np.array(doc["statistics"]["random_displacement_mm_rms"]["p50"]).shape == (2, 3)
    # dynamic isolator deflections (the CLI computes them), mm
    iso = run_montecarlo(project.system(), project.montecarlo_settings(samples=40, seed=3), project.harmonic(),
                         project.random(), project.limits(), isolators=True)
    for name, key, shape in (("random_isolator_deflection_mm_rms", "random_isolator_deflection_rms_m", (4, 3)),
                             ("random_isolator_deflection_mm_3sigma", "random_isolator_deflection_3sigma_m", (4, 3)),
                             ("harmonic_isolator_deflection_mm", "harmonic_isolator_deflection_m", (8, 4, 3)),
                             ("harmonic_isolator_deflection_sum_mm", "harmonic_isolator_deflection_sum_m", (4, 3))):
        got = doc["statistics"][name]
        assert got["shape"] == list(shape) and got["unit"].startswith("mm")
        assert np.array(got["p95"]) == pytest.approx(iso.stats[key].p95 * 1e3, rel=1e-12)
        assert np.array(got["nominal"]) == pytest.approx(iso.stats[key].nominal * 1e3, rel=1e-12)
    env = doc["psd_envelope"]
    assert np.array(env["acceleration_g2_per_hz"]["max"]).shape == (len(env["frequencies_hz"]), 2, 3)
    limits = {x["name"]: x for x in doc["limits"]}
    assert set(limits) == set(ref.exceed_probability)
    assert limits["static_deflection_mm"]["probability_exceeded"] == ref.exceed_probability["static_deflection_mm"]
    assert limits["static_deflection_mm"]["limit"] == 1.5 and limits["static_deflection_mm"]["unit"] == "mm"


def test_samples_json_and_stdout(capsys):
    assert main(["montecarlo", str(OH6A), "--samples", "12", "--json", "-", "--samples-json"]) == 0
    captured = capsys.readouterr()
    doc = json.loads(captured.out)
    assert "Natural frequencies" in captured.err  # the summary moves to stderr
    ps = doc["per_sample"]
    assert len(ps["valid"]) == 12 and all(ps["valid"])
    assert np.array(ps["frequencies_hz"]).shape == (12, 6)
    assert np.array(ps["harmonic_displacement_mm"]).shape == (12, 8, 2, 3)
    assert np.array(ps["harmonic_isolator_deflection_mm"]).shape == (12, 8, 4, 3)
    assert np.array(ps["designs"]["stiffness_n_per_m"]).shape == (12, 4, 3)
    assert np.array(ps["limits"]["stability_min_hz"]) == pytest.approx(np.array(ps["frequencies_hz"])[:, 0])


def test_defaults_come_from_the_project(tmp_path):
    out = tmp_path / "mc.json"
    assert main(["montecarlo", str(OH6A), "--quiet", "--json", str(out)]) == 0
    doc = json.loads(out.read_text())
    assert doc["samples"] == 100 and doc["settings"]["stiffness_pct"] == 10.0


def test_report_option(tmp_path, capsys):
    pdf = tmp_path / "mc.pdf"
    code = main(["montecarlo", str(OH6A), "--samples", "10", "--quiet", "--report", str(pdf)])
    if importlib.util.find_spec("isolab.report.pdf_report") is None:
        assert code == 1 and "PDF reports are not available" in capsys.readouterr().err
    else:
        assert code == 0 and pdf.read_bytes().startswith(b"%PDF")


@pytest.mark.parametrize(
    "args, message",
    [(["montecarlo", "missing.isoproj"], "no such file"),
     (["montecarlo", str(OH6A), "--samples", "0"], "montecarlo.samples: expected at least 1"),
     (["montecarlo", str(OH6A), "--samples", "many"], "invalid int value"),
     (["montecarlo", str(OH6A), "--seed", "-4"], "montecarlo.seed"),
     (["montecarlo", str(OH6A), "--frobnicate"], "unrecognized arguments"),
     (["montecarlo"], "the following arguments are required: project")],
)
def test_bad_arguments_exit_2(args, message, capsys):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_invalid_project_exits_2(tmp_path, capsys):
    bad = tmp_path / "bad.isoproj"
    bad.write_text(OH6A.read_text().replace("samples: 100", "samples: -3"))
    assert main(["montecarlo", str(bad)]) == 2
    assert "montecarlo.samples" in capsys.readouterr().err


@pytest.mark.parametrize("path", [p for p in sorted(EXAMPLES_DIR.glob("*.isoproj"))], ids=lambda p: p.name)
def test_every_example_runs(path, tmp_path):
    out = tmp_path / "mc.json"
    assert main(["montecarlo", str(path), "--samples", "16", "--quiet", "--json", str(out)]) == 0
    doc = json.loads(out.read_text())
    assert doc["samples"] == 16 and doc["valid_samples"] == 16
    project = load_project(path)
    assert ("psd_envelope" in doc) == (project.random() is not None)
    assert (doc["tones_hz"] is not None) == (project.harmonic() is not None)
