"""Shared helpers of the subcommands: writing to a file or '-', progress on a terminal."""

from __future__ import annotations

import sys
from pathlib import Path

from ..io.atomic import write_text_atomically

__all__ = ["write_text", "Progress"]


def write_text(target: str, text: str) -> None:
    """Write ``text`` to ``target`` ('-' is standard output); files are written atomically."""
    if target == "-":
        sys.stdout.write(text)
        sys.stdout.flush()
        return
    path = Path(target)
    (path.parent if str(path.parent) else Path(".")).mkdir(parents=True, exist_ok=True)
    write_text_atomically(path, text)


class Progress:
    """A one-line progress display on stderr, shown only when stderr is a terminal."""

    def __init__(self, label: str, stream=None):
        self.label = label
        self.stream = stream or sys.stderr
        self.enabled = hasattr(self.stream, "isatty") and self.stream.isatty()

    def __call__(self, fraction: float, message: str = "") -> None:
        if not self.enabled:
            return
        pct = max(0.0, min(1.0, float(fraction))) * 100
        self.stream.write(f"\r{self.label}: {pct:5.1f}% {message}".ljust(79)[:79])
        self.stream.flush()

    def done(self) -> None:
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()
