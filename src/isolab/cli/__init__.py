"""The ``isolab`` command: GUI by default, headless analyze / montecarlo / optimize / validate.

Exit status: 0 success, 2 invalid project or arguments (message on stderr, no
traceback), 1 anything else. An unexpected exception (a bug) prints one line saying what
failed and where its crash log is (:mod:`isolab.io.crash_log`); the traceback is printed
only with ``--debug`` (anywhere on the command line) or ``ISOLAB_DEBUG=1``.
"""

from __future__ import annotations

import argparse
import os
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
    parser.add_argument("--debug", action="store_true",
                        help="print the traceback of an internal error (anywhere on the command line)")
    sub = parser.add_subparsers(dest="command", parser_class=_Parser)
    for module in (gui, analyze, montecarlo, optimize, catalog):
        module.register(sub)
    return parser


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    debug = "--debug" in argv or os.environ.get("ISOLAB_DEBUG", "") not in ("", "0")
    argv = [a for a in argv if a != "--debug"]
    try:
        return _run(argv)
    except MemoryError:
        print("isolab: error: out of memory (the project needs more memory than this computer gives)",
              file=sys.stderr)
        return 1
    except Exception as exc:  # the last line of defence: one line and a crash log, never a traceback
        return _internal_error(exc, argv, debug)


def _internal_error(exc: BaseException, argv, debug: bool) -> int:
    from ..io.crash_log import crash_summary, write_crash_log

    if debug:
        import traceback

        traceback.print_exception(type(exc), exc, exc.__traceback__, file=sys.stderr)
    command = "isolab " + " ".join(argv)
    log = write_crash_log(exc, context=command)
    where = f"details in {log}" if log is not None else "no crash log could be written"
    print(f"isolab: internal error in `{command[:120]}`: {crash_summary(exc)} ({where}; this is a bug in isolab, "
          "please report it with that file)", file=sys.stderr)
    return 1


def _run(argv) -> int:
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
