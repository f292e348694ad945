"""An unexpected exception in a command: one line, a crash log, exit 1; the traceback only with --debug."""

from __future__ import annotations

import pytest

import isolab.cli.analyze as analyze_cli
from isolab.cli import main
from isolab.io import EXAMPLES_DIR
from isolab.io.crash_log import crash_folder, write_crash_log

EXAMPLE = str(EXAMPLES_DIR / "thesis_ch3_orthogonal.isoproj")


@pytest.fixture
def crash_dir(tmp_path, monkeypatch):
    folder = tmp_path / "crash"
    monkeypatch.setenv("ISOLAB_CRASH_DIR", str(folder))
    monkeypatch.delenv("ISOLAB_DEBUG", raising=False)
    return folder


def _broken(*_args, **_kwargs):
    raise TypeError("unsupported operand type(s) for +: 'int' and 'NoneType'")


def test_an_internal_error_is_one_line_and_a_log(crash_dir, monkeypatch, capsys):
    monkeypatch.setattr(analyze_cli, "run_analysis", _broken)
    assert main(["validate", EXAMPLE]) == 1
    err = capsys.readouterr().err
    assert "Traceback" not in err and err.count("\n") == 1
    assert err.startswith(f"isolab: internal error in `isolab validate {EXAMPLE}`: TypeError: unsupported operand")
    logs = list(crash_dir.glob("isolab-crash-*.log"))
    assert len(logs) == 1 and str(logs[0]) in err
    text = logs[0].read_text()
    assert f"context: isolab validate {EXAMPLE}" in text and "Traceback (most recent call last)" in text
    assert "in _broken" in text


def test_debug_prints_the_traceback(crash_dir, monkeypatch, capsys):
    monkeypatch.setattr(analyze_cli, "run_analysis", _broken)
    assert main(["validate", "--debug", EXAMPLE]) == 1
    err = capsys.readouterr().err
    assert "Traceback (most recent call last)" in err and "in _broken" in err
    assert "isolab: internal error in" in err.splitlines()[-1]
    monkeypatch.setenv("ISOLAB_DEBUG", "1")
    assert main(["validate", EXAMPLE]) == 1
    assert "Traceback (most recent call last)" in capsys.readouterr().err


def test_memory_error_is_one_line(crash_dir, monkeypatch, capsys):
    def out_of_memory(*_args, **_kwargs):
        raise MemoryError()

    monkeypatch.setattr(analyze_cli, "run_analysis", out_of_memory)
    assert main(["validate", EXAMPLE]) == 1
    assert capsys.readouterr().err == ("isolab: error: out of memory (the project needs more memory than this "
                                       "computer gives)\n")


def test_no_writable_folder_still_one_line(tmp_path, monkeypatch, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("")
    monkeypatch.setenv("ISOLAB_CRASH_DIR", str(blocker / "sub"))  # below a file: cannot be created
    monkeypatch.setattr("tempfile.gettempdir", lambda: str(blocker / "tmp"))
    monkeypatch.setattr(analyze_cli, "run_analysis", _broken)
    assert main(["validate", EXAMPLE]) == 1
    err = capsys.readouterr().err
    assert "no crash log could be written" in err and err.count("\n") == 1


def test_crash_folder_default(monkeypatch, tmp_path):
    monkeypatch.delenv("ISOLAB_CRASH_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert crash_folder() == tmp_path / "isolab" / "crash"
    try:
        raise ValueError("x")
    except ValueError as exc:
        a, b = write_crash_log(exc), write_crash_log(exc)
    assert a != b and a.parent == b.parent == tmp_path / "isolab" / "crash"  # never overwritten
