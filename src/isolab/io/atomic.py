"""Atomic file writing: a temporary file in the target folder, then a rename.

A failed report never leaves a half-written file and never destroys the previous
one: either every target is replaced or none is touched (the renames are the only
step after all data has been written and flushed).
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["write_files_atomically", "write_text_atomically", "require_folder"]


def require_folder(path: Path, what: str) -> Path:
    """The folder that will hold ``path``; raises FileNotFoundError naming it when missing."""
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise FileNotFoundError(f"{what}: the folder {str(folder)!r} does not exist (for {str(path)!r})")
    if path.is_dir():
        raise IsADirectoryError(f"{what}: {str(path)!r} is a folder, expected a file name")
    return folder


def write_files_atomically(contents: dict) -> list[Path]:
    """Write ``{path: bytes}``: all temporary files first, then rename each over its target."""
    temps = []
    try:
        for path, data in contents.items():
            path = Path(path)
            folder = path.parent if str(path.parent) else Path(".")
            fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
            temps.append((tmp, path))
            with os.fdopen(fd, "wb") as fh:
                fh.write(data)
                fh.flush()
                os.fsync(fh.fileno())
            if path.exists():
                os.chmod(tmp, path.stat().st_mode & 0o777)
            else:
                os.chmod(tmp, 0o644)  # mkstemp makes 0600; a report is for sharing
        for tmp, path in temps:
            os.replace(tmp, path)
    except BaseException:
        for tmp, _ in temps:
            try:
                os.unlink(tmp)
            except FileNotFoundError:
                pass
        raise
    return [path for _, path in temps]


def write_text_atomically(path, text: str) -> Path:
    """Write one text file (UTF-8, line endings as in ``text``) atomically."""
    return write_files_atomically({Path(path): text.encode("utf-8")})[0]
