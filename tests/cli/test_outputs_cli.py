"""One rule for every output argument (--json, --csv, --report, --save) and bad arguments exit 2."""

import json

import pytest

from isolab.cli import main
from isolab.io import EXAMPLES_DIR, load_project

SMALL = EXAMPLES_DIR / "thesis_ch3_orthogonal.isoproj"
OH6A = EXAMPLES_DIR / "oh6a_instrument_panel.isoproj"
OPT = EXAMPLES_DIR / "thesis_case1_single_fixed.isoproj"

# (command line before the output argument, the output option, what it writes: file or folder)
OUTPUTS = [
    (["analyze", str(SMALL)], "--json", "file"),
    (["analyze", str(SMALL)], "--csv", "folder"),
    (["analyze", str(SMALL)], "--report", "file"),
    (["montecarlo", str(OH6A), "--samples", "8"], "--json", "file"),
    (["montecarlo", str(OH6A), "--samples", "8"], "--report", "file"),
    (["optimize", str(OPT), "--time-limit", "0.3"], "--json", "file"),
    (["optimize", str(OPT), "--time-limit", "0.3"], "--save", "file"),
    (["optimize", str(OPT), "--time-limit", "0.3"], "--report", "file"),
]
IDS = [f"{a[0]} {opt}" for a, opt, _ in OUTPUTS]


@pytest.fixture
def no_work(monkeypatch):
    """Fail loudly if a command starts its computation: bad outputs must be refused before it."""
    import isolab.cli.analyze as analyze_cli
    import isolab.cli.montecarlo as mc_cli
    import isolab.optim as optim

    def boom(*args, **kwargs):
        raise AssertionError("the work started before the output arguments were checked")

    monkeypatch.setattr(analyze_cli, "run_analysis", boom)
    monkeypatch.setattr(mc_cli, "run", boom)
    monkeypatch.setattr(optim, "optimize", boom)


@pytest.mark.parametrize("argv, option, kind", [OUTPUTS[i] for i in (0, 1, 2, 4, 6)], ids=[IDS[i] for i in (0, 1, 2, 4, 6)])
def test_missing_folders_are_created(tmp_path, argv, option, kind):
    target = tmp_path / "new" / "deeper" / ("out" if kind == "folder" else "out.file")
    assert main(argv + [option, str(target), "--quiet"]) == 0
    assert target.is_dir() if kind == "folder" else target.is_file()


@pytest.mark.parametrize("value, message", [
    ("", "expected a file name, got an empty text"),
    ("out\x00.json", "contains a NUL character"),
])
@pytest.mark.parametrize("argv, option, kind", OUTPUTS, ids=IDS)
def test_empty_or_nul_paths_exit_2_before_the_work(tmp_path, capsys, no_work, argv, option, kind, value, message):
    assert main(argv + [option, value, "--quiet"]) == 2
    err = capsys.readouterr().err
    assert f"{option}: " in err and message in err and "Traceback" not in err


@pytest.mark.parametrize("argv, option, kind", OUTPUTS, ids=IDS)
def test_a_file_in_the_way_exits_2_and_names_the_users_path(tmp_path, capsys, no_work, argv, option, kind):
    blocker = tmp_path / "blocker"
    blocker.write_text("keep")
    target = blocker / "out" if kind == "file" else blocker
    assert main(argv + [option, str(target), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert str(blocker) in err and "is a file" in err and ".tmp" not in err and "Traceback" not in err
    assert blocker.read_text() == "keep"


@pytest.mark.parametrize("argv, option, kind", [o for o in OUTPUTS if o[2] == "file"],
                         ids=[i for i, o in zip(IDS, OUTPUTS) if o[2] == "file"])
def test_a_folder_where_a_file_is_expected_exits_2(tmp_path, capsys, no_work, argv, option, kind):
    assert main(argv + [option, str(tmp_path), "--quiet"]) == 2
    assert "is a folder, expected a file name" in capsys.readouterr().err


@pytest.mark.parametrize("option", ["--csv", "--report"])
def test_dash_is_standard_output_for_json_only(capsys, no_work, option):
    assert main(["analyze", str(SMALL), option, "-", "--quiet"]) == 2
    assert "only for --json" in capsys.readouterr().err


def test_a_failed_write_names_the_users_path(tmp_path, capsys, monkeypatch):
    from isolab.io import atomic

    def no_space(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(atomic.os, "replace", no_space)
    target = tmp_path / "r.json"
    assert main(["analyze", str(SMALL), "--json", str(target), "--quiet"]) == 1
    err = capsys.readouterr().err
    assert f"--json: cannot write '{target}'" in err and ".tmp" not in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


def test_json_to_a_symlink_writes_its_target(tmp_path):
    real = tmp_path / "real.json"
    real.write_text("{}")
    link = tmp_path / "link.json"
    link.symlink_to(real)
    assert main(["analyze", str(SMALL), "--json", str(link), "--quiet"]) == 0
    assert link.is_symlink() and "modal" in json.loads(real.read_text())


def test_a_project_name_with_a_nul_does_not_load(tmp_path, capsys):
    bad = tmp_path / "nul.isoproj"
    bad.write_text(SMALL.read_text().replace(f"name: {load_project(SMALL).name}", 'name: "Bad\\0name"', 1))
    assert 'name: "Bad\\0name"' in bad.read_text()
    for argv in (["validate", str(bad)], ["analyze", str(bad), "--quiet"]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert "name: expected text without control characters" in err and "U+0000" in err
    # a description may have line breaks, not other control characters
    ok = tmp_path / "ok.isoproj"
    ok.write_text(SMALL.read_text().replace("\nbody:", '\ndescription: "two\\nlines\\ttab"\nbody:', 1))
    assert main(["validate", str(ok)]) == 0
    bell = tmp_path / "bell.isoproj"
    bell.write_text(SMALL.read_text().replace("\nbody:", '\ndescription: "ring\\a"\nbody:', 1))
    assert main(["validate", str(bell)]) == 2
    assert "description: expected text without control characters" in capsys.readouterr().err


def test_a_nul_in_the_project_path_exits_2(capsys):
    assert main(["analyze", "exam\x00ple.isoproj"]) == 2
    err = capsys.readouterr().err
    assert "NUL character" in err and "Traceback" not in err


@pytest.mark.parametrize("samples", ["10000001", "100000000"])
def test_samples_above_the_schema_cap_exit_2(capsys, samples):
    assert main(["montecarlo", str(OH6A), "--samples", samples, "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "montecarlo.samples" in err and "less than or equal to 10000000" in err


def test_samples_json_beyond_the_memory_budget_exits_2_at_once(capsys):
    assert main(["montecarlo", str(OH6A), "--samples", "10000000", "--samples-json", "--json", "-", "--quiet"]) == 2
    captured = capsys.readouterr()
    assert "keep_samples: 10000000 samples" in captured.err and "keep at most" in captured.err
    assert captured.out == ""


def test_help_states_the_output_rule(capsys):
    for command in ("analyze", "montecarlo", "optimize"):
        with pytest.raises(SystemExit):
            main([command, "--help"])
        assert "missing folders are created" in capsys.readouterr().out
