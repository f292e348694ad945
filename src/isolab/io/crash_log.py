"""Crash logs: the details of an unexpected exception, written where the user can find them.

The command line and the GUI never show a traceback to the user (the command line does
under ``--debug``): they write one of these files and say where it is. The folder is
``$ISOLAB_CRASH_DIR``, else ``$XDG_CACHE_HOME/isolab/crash`` (``~/.cache/isolab/crash``),
else the system's temporary folder; a file is never overwritten (the name holds the time
and the process id).
"""

from __future__ import annotations

import datetime
import os
import platform
import sys
import tempfile
import traceback
from pathlib import Path

from .. import __version__

__all__ = ["crash_folder", "write_crash_log", "crash_summary"]


def crash_folder() -> Path:
    """Where crash logs go (see the module docstring)."""
    explicit = os.environ.get("ISOLAB_CRASH_DIR")
    if explicit:
        return Path(explicit)
    cache = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(cache) / "isolab" / "crash"


def crash_summary(exc: BaseException, limit: int = 160) -> str:
    """``"TypeError: what it says"`` on one line, at most ``limit`` characters."""
    text = " ".join(str(exc).split()) if str(exc) else ""
    line = f"{type(exc).__name__}: {text}" if text else type(exc).__name__
    return line if len(line) <= limit else line[: limit - 3] + "..."


def write_crash_log(exc: BaseException, context: str = "") -> Path | None:
    """Write the traceback of ``exc`` with ``context`` (what was being done) and the versions;
    the path, or None when no folder can be written (never raises)."""
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S-%f")
    text = "".join([
        f"isolab {__version__} crash log, {datetime.datetime.now().isoformat(timespec='seconds')}\n",
        f"context: {context}\n" if context else "",
        f"python {sys.version.split()[0]} on {platform.platform()}\n\n",
        *traceback.format_exception(type(exc), exc, exc.__traceback__),
    ])
    for folder in (crash_folder(), Path(tempfile.gettempdir())):
        try:
            folder.mkdir(parents=True, exist_ok=True)
            path = folder / f"isolab-crash-{stamp}-{os.getpid()}.log"
            with open(path, "x", encoding="utf-8", errors="replace") as fh:
                fh.write(text)
            return path
        except OSError:  # MemoryError too would end here: nothing left to do
            continue
    return None
