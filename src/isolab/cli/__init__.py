"""The ``isolab`` command: GUI by default, headless analyze / montecarlo / optimize / validate.

Exit status: 0 success, 2 invalid project or arguments (message on stderr, no
traceback), 1 anything else.
"""

from __future__ import annotations

import argparse
import sys

from .. import __version__
from ..core.errors import IsolabError, ModelError
from ..io.catalog import CatalogError
from ..io.profile_csv import CsvError
from ..io.project import ProjectError

__all__ = ["main", "UsageError"]


class UsageError(IsolabError):
    """Bad command-line arguments (exit status 2)."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise UsageError(f"{self.prog}: {message}")


def _build_parser() -> argparse.ArgumentParser:
    from . import analyze, catalog, gui, montecarlo, optimize

    parser = _Parser(prog="isolab", description="Vibration isolation analysis and optimization.")
    parser.add_argument("--version", action="version", version=f"isolab {__version__}")
    sub = parser.add_subparsers(dest="command", parser_class=_Parser)
    for module in (gui, analyze, montecarlo, optimize, catalog):
        module.register(sub)
    return parser


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        parser = _build_parser()
        args = parser.parse_args(argv)
        if args.command is None:
            from .gui import run_gui

            return run_gui(None)
        return int(args.func(args) or 0)
    except (ProjectError, CatalogError, CsvError, ModelError, UsageError) as exc:
        print(f"isolab: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("isolab: interrupted", file=sys.stderr)
        return 1
    except IsolabError as exc:
        print(f"isolab: error: {exc}", file=sys.stderr)
        return 1
    except OSError as exc:
        print(f"isolab: error: {exc}", file=sys.stderr)
        return 1
