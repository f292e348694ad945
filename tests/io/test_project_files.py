"""Project files: round trip, every problem by key path, nothing half-loaded, atomic save."""

import os
import textwrap

import numpy as np
import pytest

from isolab.io import FORMAT, ProjectError, dumps_project, example_paths, load_project, loads_project, save_project

MINIMAL = textwrap.dedent("""\
    format: isolab-project/1
    name: Minimal
    body:
      mass_kg: 2.0
      inertia_kgm2: {xx: 0.01, yy: 0.02, zz: 0.015}
    isolators:
      - {name: A, position_mm: [50, -20, 40], stiffness_n_per_m: [5000, 5000, 5000], loss_factor: 0.1}
      - {name: B, position_mm: [-50, -20, 40], stiffness_n_per_m: [5000, 5000, 5000], loss_factor: 0.1}
      - {name: C, position_mm: [-50, -20, -40], stiffness_n_per_m: [5000, 5000, 5000], loss_factor: 0.1}
      - {name: D, position_mm: [50, -20, -40], stiffness_n_per_m: [5000, 5000, 5000], loss_factor: 0.1}
    """)


def test_examples_exist_and_load():
    names = {p.name for p in example_paths()}
    assert {"thesis_ch3_orthogonal.isoproj", "thesis_ch3_inclined.isoproj", "oh6a_instrument_panel.isoproj",
            "c130b_propeller.isoproj"} <= names
    for path in example_paths():
        project = load_project(path)
        assert project.model.format == FORMAT
        project.system()


@pytest.mark.parametrize("path", example_paths(), ids=lambda p: p.name)
def test_round_trip_is_identical(tmp_path, path):
    project = load_project(path)
    out = tmp_path / "copy.isoproj"
    save_project(project, out)
    again = load_project(out)
    assert again.model == project.model
    # and saving again gives byte-identical text
    assert dumps_project(again.model) == out.read_text(encoding="utf-8")


def test_defaults_and_units_conversion():
    project = loads_project(MINIMAL)
    system = project.system()
    assert system.gravity_ms2 == pytest.approx([0, -9.80665, 0])
    assert system.isolators[0].position_m == pytest.approx([0.05, -0.02, 0.04])
    assert project.harmonic() is None and project.random() is None
    assert project.limits().is_empty()


def test_yaml_exponent_without_dot_is_a_number():
    text = MINIMAL.replace("stiffness_n_per_m: [5000, 5000, 5000], loss_factor: 0.1}\n", "stiffness_n_per_m: [5e3, 2.5e3, 1e4], loss_factor: 0.1}\n", 1)
    project = loads_project(text)
    assert project.system().isolators[0].stiffness_n_per_m == pytest.approx([5000, 2500, 10000])


def test_tone_given_as_displacement():
    text = MINIMAL + "excitation:\n  harmonic:\n    tones:\n      - {frequency_hz: 10, displacement_mm: 1.0}\n"
    tone = loads_project(text).harmonic().tones[0]
    assert tone.displacement_m == pytest.approx(1e-3)
    assert tone.acceleration_g == pytest.approx(1e-3 * (2 * np.pi * 10) ** 2 / 9.80665)


@pytest.mark.parametrize(
    "edit, expected",
    [
        (("stiffness_n_per_m: [5000, 5000, 5000], loss_factor: 0.1}\n  - {name: C",
          "stiffness_n_per_m: [5000, 5000], loss_factor: 0.1}\n  - {name: C"),
         "isolators[1].stiffness_n_per_m: expected 3 positive numbers, got 2"),
        (("mass_kg: 2.0", "mass_kg: -2.0"), "body.mass_kg: Input should be greater than 0"),
        (("mass_kg: 2.0", "mass_kg: heavy"), "body.mass_kg: expected a number, got 'heavy'"),
        (("mass_kg: 2.0", "mass_kg: .nan"), "body.mass_kg: expected a finite number"),
        (("mass_kg: 2.0", "mass_kg: 2.0\n  colour: red"), "body.colour: unknown key"),
        (("mass_kg: 2.0", "mass_kg: 2.0\n  (# my note: red"), "body.\"(# my note\": unknown key"),
        (("format: isolab-project/1", "format: isolab-project/9"), "format: unknown format 'isolab-project/9'"),
        (("name: Minimal\n", ""), "name: required key is missing"),
        (("name: Minimal", 'name: ""'), "name: expected a non-empty text"),
        (("isolators:\n", "isolators: []\nunused:\n"), "isolators: expected at least 1 item, got 0"),
        (("{name: B,", "{name: A,"), "isolators[1].name: the name 'A' is used twice"),
        (("loss_factor: 0.1}\n  - {name: B", "loss_factor: 5}\n  - {name: B"),
         "isolators[0].loss_factor: Input should be less than or equal to 2"),
    ],
)
def test_bad_file_reports_key_path(edit, expected):
    text = MINIMAL.replace(*edit, 1)
    assert text != MINIMAL
    with pytest.raises(ProjectError) as info:
        loads_project(text)
    assert any(expected in p for p in info.value.problems), info.value.problems


def test_every_problem_is_reported_at_once():
    text = MINIMAL.replace("mass_kg: 2.0", "mass_kg: 0").replace("xx: 0.01", "xx: -1").replace(
        "name: D", "nom: D")
    with pytest.raises(ProjectError) as info:
        loads_project(text)
    joined = "\n".join(info.value.problems)
    assert "body.mass_kg" in joined and "body.inertia_kgm2.xx" in joined and "isolators[3].nom: unknown key" in joined
    assert "4 problems" in str(info.value)  # isolators[3].name is missing too


def test_physics_problems_are_reported_too():
    text = MINIMAL + "excitation:\n  random:\n    psd_g2_per_hz: [[10, 0.1], [5, 0.1]]\n"
    with pytest.raises(ProjectError, match=r"excitation.random.psd_g2_per_hz.*frequencies must increase"):
        loads_project(text)


def test_yaml_syntax_error_names_the_line():
    with pytest.raises(ProjectError, match=r"\(YAML syntax\) line \d+"):
        loads_project(MINIMAL + "points: [unclosed\n")


def test_unsafe_yaml_is_refused():
    with pytest.raises(ProjectError):
        loads_project("!!python/object/apply:os.system ['echo hacked']\n")


def test_missing_file():
    with pytest.raises(ProjectError, match="no such file"):
        load_project("/nonexistent/dir/x.isoproj")


def test_migration_from_format_0():
    text = MINIMAL.replace("isolab-project/1", "isolab-project/0").replace("stiffness_n_per_m", "stiffness")
    project = loads_project(text)
    assert project.model.format == FORMAT
    assert project.system().isolators[0].stiffness_n_per_m == pytest.approx([5000] * 3)


def test_failed_save_keeps_the_old_file(tmp_path, monkeypatch):
    target = tmp_path / "design.isoproj"
    target.write_text("old content", encoding="utf-8")
    project = loads_project(MINIMAL)

    def broken_replace(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(OSError, match="disk full"):
        save_project(project, target)
    assert target.read_text(encoding="utf-8") == "old content"
    assert [p.name for p in tmp_path.iterdir()] == ["design.isoproj"]  # no temporary file left


def test_save_into_missing_directory_creates_it_and_under_a_file_fails_cleanly(tmp_path):
    from isolab.io.atomic import OutputPathError

    project = loads_project(MINIMAL)
    save_project(project, tmp_path / "nope" / "x.isoproj")  # the one output rule: folders are made
    assert load_project(tmp_path / "nope" / "x.isoproj").name == project.name
    (tmp_path / "file").write_text("keep")
    with pytest.raises(OutputPathError, match="is a file"):
        save_project(project, tmp_path / "file" / "x.isoproj")
    assert (tmp_path / "file").read_text() == "keep"
