"""Shared helpers of the subcommands: output arguments, writing to a file or '-', progress on a terminal.

Every output argument follows one rule (:mod:`isolab.io.atomic`): missing parent
folders are created; an empty path, a NUL character, a folder where a file is
expected (or a file where a folder is expected), an unwritable folder are bad
arguments (exit status 2, checked before any computation); ``-`` means standard
output for ``--json`` only.
"""

from __future__ import annotations

import sys
from contextlib import contextmanager
from pathlib import Path

from ..io.atomic import OutputPathError, check_output_path, write_text_atomically

__all__ = ["write_text", "Progress", "check_outputs", "output_errors", "OUTPUT_RULE"]

#: the rule, as the --help texts state it
OUTPUT_RULE = "missing folders are created; an existing file is replaced only once the new one is complete"


def _usage(exc: Exception):
    from . import UsageError

    return UsageError(str(exc))


def check_outputs(*items) -> None:
    """Check output arguments before the work starts: ``(value, what, kind)`` with kind
    ``"file"``, ``"stdout"`` (a file or ``-``) or ``"folder"``; None values are skipped.

    Raises UsageError (exit status 2) naming the argument.
    """
    for value, what, kind in items:
        if value is None:
            continue
        if value == "-":
            if kind == "stdout":
                continue
            raise _usage(OutputPathError(f"{what}: '-' (standard output) is only for --json; give a file name"))
        try:
            check_output_path(value, what, folder=kind == "folder")
        except OutputPathError as exc:
            raise _usage(exc) from None


@contextmanager
def output_errors():
    """Turn an :class:`~isolab.io.atomic.OutputPathError` met while writing into a UsageError (exit 2)."""
    try:
        yield
    except OutputPathError as exc:
        raise _usage(exc) from None


def write_text(target: str, text: str, what: str = "output") -> None:
    """Write ``text`` to ``target`` ('-' is standard output); files are written atomically."""
    if target == "-":
        sys.stdout.write(text)
        sys.stdout.flush()
        return
    with output_errors():
        write_text_atomically(Path(target), text, what)


class Progress:
    """A one-line progress display on stderr, shown only when stderr is a terminal."""

    def __init__(self, label: str, stream=None):
        self.label = label
        self.stream = stream or sys.stderr
        self.enabled = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.shown = False

    def __call__(self, fraction: float, message: str = "") -> None:
        if not self.enabled:
            return
        self.shown = True
        pct = max(0.0, min(1.0, float(fraction))) * 100
        self.stream.write(f"\r{self.label}: {pct:5.1f}% {message}".ljust(79)[:79])
        self.stream.flush()

    def done(self) -> None:
        if self.enabled and self.shown:
            self.stream.write("\n")
            self.stream.flush()
