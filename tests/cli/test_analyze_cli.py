"""`isolab analyze` / `isolab validate`: JSON layout of SPEC §6.3, exit codes, messages."""

import json
import subprocess
import sys

import numpy as np
import pytest

from isolab.cli import main
from isolab.core import analyze
from isolab.io import example_paths, load_project


@pytest.mark.parametrize("path", example_paths(), ids=lambda p: p.name)
def test_analyze_writes_spec_json_and_a_summary(tmp_path, capsys, path):
    out = tmp_path / "r.json"
    assert main(["analyze", str(path), "--json", str(out)]) == 0
    summary = capsys.readouterr().out
    project = load_project(path)
    assert project.name in summary and "Natural frequencies" in summary
    doc = json.loads(out.read_text())
    assert set(doc) >= {"isolab_version", "modal", "static"}
    result = project.analyze()  # at the first operating temperature when the project lists several (SPEC §8)
    assert doc["modal"]["frequencies_hz"] == pytest.approx(result.modal.frequencies_hz.tolist())
    assert np.array(doc["modal"]["kinetic_energy_fraction"]).shape == (6, 6)
    assert len(doc["static"]["cg_translation_mm"]) == 3 and len(doc["static"]["rotation_deg"]) == 3
    isolators = doc["static"]["isolators"]
    assert [i["name"] for i in isolators] == [i.name for i in project.system().isolators]
    assert isolators[0]["deflection_mm"] == pytest.approx((result.static.isolator_deflection_m[0] * 1e3).tolist())
    names = ["CG"] + [p.name for p in project.system().points]
    assert ("harmonic" in doc) == (project.harmonic() is not None)
    assert ("random" in doc) == (project.random() is not None)
    if "harmonic" in doc:
        h = doc["harmonic"]
        assert [p["name"] for p in h["points"]] == names
        assert np.array(h["points"][0]["acceleration_g"]).shape == (len(h["tones_hz"]), 3)
        assert np.array(h["points"][1]["displacement_mm"]) == pytest.approx(result.harmonic.displacement_m[:, 1] * 1e3)
    if "random" in doc:
        r = doc["random"]
        assert r["input_grms"] == pytest.approx(project.random().psd.grms())
        assert [p["name"] for p in r["points"]] == names
        assert r["points"][1]["acceleration_grms"] == pytest.approx(result.random.acceleration_grms[1].tolist())
        assert r["points"][0]["displacement_mm_rms"] == pytest.approx((result.random.displacement_rms_m[0] * 1e3).tolist())


def test_json_to_stdout_keeps_stdout_clean(capsys):
    path = example_paths()[0]
    assert main(["analyze", str(path), "--json", "-"]) == 0
    captured = capsys.readouterr()
    json.loads(captured.out)
    assert "Natural frequencies" in captured.err


def test_validate_good_and_bad(tmp_path, capsys):
    assert main(["validate", str(example_paths()[0])]) == 0
    assert "valid isolab project" in capsys.readouterr().out
    bad = tmp_path / "bad.isoproj"
    bad.write_text(example_paths()[0].read_text().replace("mass_kg: 6.4", "mass_kg: -6.4").replace(
        "mass_kg: 2.2271", "mass_kg: -2.2271"))
    assert main(["validate", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "body.mass_kg" in err and "Traceback" not in err


def test_unstable_layout_is_exit_2(tmp_path, capsys):
    text = """format: isolab-project/1
name: one isolator
body: {mass_kg: 1.0, inertia_kgm2: {xx: 0.01, yy: 0.01, zz: 0.01}}
isolators:
  - {name: A, position_mm: [0, -10, 0], stiffness_n_per_m: [1000, 1000, 1000], loss_factor: 0.1}
"""
    p = tmp_path / "one.isoproj"
    p.write_text(text)
    assert main(["analyze", str(p)]) == 2
    assert "rigid-body mode / unstable mount layout" in capsys.readouterr().err


@pytest.mark.parametrize("argv", [["analyze"], ["analyze", "x.isoproj", "--bogus"], ["frobnicate"]])
def test_bad_arguments_exit_2_without_traceback(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("isolab: error:") and "Traceback" not in err


def test_console_script_runs(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "isolab", "analyze", str(example_paths()[0]), "--quiet",
                           "--json", str(tmp_path / "o.json")], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert json.loads((tmp_path / "o.json").read_text())["isolab_version"]
