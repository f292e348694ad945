"""Writing output files so that they never harm what they replace.

One rule for every output (``--json``, ``--csv``, ``--save``, ``--report``, the GUI's
saves and exports):

- the path must be usable text: not empty, no NUL character, encodable for the
  file system (:class:`OutputPathError` otherwise, exit status 2 at the command line);
- missing parent folders are created (like ``mkdir -p``); a parent that is a file,
  or a target that is a folder, is an :class:`OutputPathError`;
- a symbolic link is followed: its target file is written, the link stays;
- a special file (a device such as ``/dev/null``, a FIFO) is written directly, never
  replaced; a socket is refused;
- a regular file (or a new one) is written to a temporary file in the same folder
  (``.NAME.XXXXXXXX.tmp``), flushed and fsynced, renamed over the target, and the
  folder is fsynced so the rename survives a crash. Several files are all written
  before any is renamed, so a failure leaves every previous file as it was;
- temporary files of this pattern for the same target older than
  :data:`STALE_TEMP_AGE_S` (left by a killed save) are removed;
- error messages name the user's path, never the temporary file.
"""

from __future__ import annotations

import errno
import os
import re
import stat
import tempfile
import time
from pathlib import Path

from ..core.errors import IsolabError

__all__ = ["OutputPathError", "check_output_path", "write_files_atomically", "write_text_atomically",
           "require_folder", "STALE_TEMP_AGE_S"]

#: a temporary file of ours older than this is a leftover of a killed save [s]
STALE_TEMP_AGE_S = 15 * 60

_TEMP_SUFFIX = ".tmp"
_RANDOM = re.compile(r"[a-z0-9_]{8}")  # tempfile.mkstemp's random part


class OutputPathError(IsolabError, ValueError):
    """An output path that cannot be written as asked (bad argument: exit status 2)."""


def _text(path, what: str) -> str:
    text = os.fspath(path) if not isinstance(path, str) else path
    if isinstance(text, bytes):
        text = os.fsdecode(text)
    if text == "":
        raise OutputPathError(f"{what}: expected a file name, got an empty text")
    if "\x00" in text:
        raise OutputPathError(f"{what}: the path {text!r} contains a NUL character")
    try:
        os.fsencode(text)
    except UnicodeError:
        raise OutputPathError(f"{what}: the path {text!r} has characters the file system cannot store") from None
    return text


def check_output_path(path, what: str = "output", *, folder: bool = False) -> Path:
    """Check that ``path`` can be written under the rule of this module; returns it as a Path.

    Nothing is created. With ``folder=True`` the path is an output folder (``--csv DIR``):
    it may exist as a folder or be created. Raises :class:`OutputPathError`.
    """
    text = _text(path, what)
    p = Path(text)
    if not folder and (text.endswith(("/", os.sep)) or p.is_dir()):
        raise OutputPathError(f"{what}: {text!r} is a folder, expected a file name")
    if folder and p.exists() and not p.is_dir():
        raise OutputPathError(f"{what}: {text!r} is a file, expected a folder")
    if not folder and os.path.lexists(p):
        mode = os.stat(p).st_mode if p.exists() else 0
        if stat.S_ISSOCK(mode):
            raise OutputPathError(f"{what}: {text!r} is a socket, expected a file")
        if mode and not stat.S_ISREG(mode):  # a device or FIFO: written in place
            if not os.access(p, os.W_OK):
                raise OutputPathError(f"{what}: {text!r} is not writable")
            return p
    real = p.resolve() if os.path.islink(p) else p
    start = real if folder else real.parent
    ancestor = start if str(start) else Path(".")
    while not ancestor.exists():
        if os.path.lexists(ancestor):  # a dangling link in the way
            raise OutputPathError(f"{what}: the folder {str(ancestor)!r} (for {text!r}) is a broken link")
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise OutputPathError(f"{what}: {str(ancestor)!r} is a file, so the folder for {text!r} cannot be made")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise OutputPathError(f"{what}: the folder {str(ancestor)!r} is not writable (for {text!r})")
    return p


def require_folder(path: Path, what: str) -> Path:
    """The folder that will hold ``path``, created when missing (see the module rule)."""
    check_output_path(path, what)
    folder = Path(path).parent if str(Path(path).parent) else Path(".")
    _make_folder(folder, what, path)
    return folder


def _make_folder(folder: Path, what: str, shown) -> None:
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OSError(exc.errno, f"{what}: cannot create the folder {str(folder)!r} for {str(shown)!r}: "
                                 f"{exc.strerror}") from None


def _fsync_folder(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    except OSError:
        return  # e.g. Windows: folders cannot be opened; the rename is as durable as it gets
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def remove_stale_temps(target: Path, age_s: float = STALE_TEMP_AGE_S) -> list[Path]:
    """Remove our own temporary files for ``target`` (``.NAME.XXXXXXXX.tmp``, regular, ours, older than ``age_s``)."""
    folder = target.parent if str(target.parent) else Path(".")
    prefix = f".{target.name}."
    removed: list[Path] = []
    now = time.time()
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    for entry in entries:
        name = entry.name
        if not (name.startswith(prefix) and name.endswith(_TEMP_SUFFIX)):
            continue
        if not _RANDOM.fullmatch(name[len(prefix): -len(_TEMP_SUFFIX)]):
            continue
        try:
            st = entry.stat(follow_symlinks=False)
            if (stat.S_ISREG(st.st_mode) and now - st.st_mtime > age_s
                    and (not hasattr(os, "geteuid") or st.st_uid == os.geteuid())):
                os.unlink(entry.path)
                removed.append(Path(entry.path))
        except OSError:
            continue  # another process cleaned it, or it is not ours to remove
    return removed


def _resolve(path: Path) -> Path:
    """The file to write for ``path``: a symbolic link's final target, else ``path``."""
    return Path(os.path.realpath(path)) if os.path.islink(path) else path


def _is_special(path: Path) -> bool:
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        return False
    return not stat.S_ISREG(mode) and not stat.S_ISDIR(mode)


def _write_direct(path: Path, data: bytes) -> None:
    with open(path, "wb") as fh:  # a device or FIFO: no temporary, no rename, no truncation games
        fh.write(data)
        fh.flush()


def write_files_atomically(contents: dict, what: str = "output") -> list[Path]:
    """Write ``{path: bytes}`` under the rule of this module: all temporary files first, then the renames.

    Returns the paths as given. Raises :class:`OutputPathError` for a path that
    cannot be written as asked, OSError (naming the user's path) when writing fails.
    """
    plan = []  # (given path, file to write, special?)
    for path, data in contents.items():
        given = check_output_path(path, what)
        target = _resolve(given)
        plan.append((given, target, _is_special(target), data))
    temps = []  # (temporary file, target, given)
    current = None
    try:
        for given, target, special, data in plan:
            if special:
                continue
            current = given
            folder = target.parent if str(target.parent) else Path(".")
            _make_folder(folder, what, given)
            remove_stale_temps(target)
            fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=_TEMP_SUFFIX, dir=folder)
            temps.append((tmp, target, given))
            with os.fdopen(fd, "wb") as fh:
                fh.write(data)
                fh.flush()
                os.fsync(fh.fileno())
            if target.exists():
                os.chmod(tmp, target.stat().st_mode & 0o777)
            else:
                os.chmod(tmp, 0o644)  # mkstemp makes 0600; a report is for sharing
        folders = set()
        for tmp, target, given in temps:
            current = given
            os.replace(tmp, target)
            folders.add(target.parent if str(target.parent) else Path("."))
        for folder in folders:
            _fsync_folder(folder)
        for given, target, special, data in plan:
            if special:
                current = given
                _write_direct(target, data)
    except OSError as exc:
        _discard(temps)
        shown = str(current) if current is not None else "the output"
        reason = exc.strerror or str(exc)
        if exc.errno == errno.EISDIR:
            raise OutputPathError(f"{what}: {shown!r} is a folder, expected a file name") from None
        raise OSError(exc.errno, f"{what}: cannot write {shown!r}: {reason}") from None
    except BaseException:
        _discard(temps)
        raise
    return [given for given, *_ in plan]


def _discard(temps) -> None:
    for tmp, _, _ in temps:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        except OSError:
            pass


def write_text_atomically(path, text: str, what: str = "output") -> Path:
    """Write one text file (UTF-8, line endings as in ``text``) under the rule of this module."""
    return write_files_atomically({path: text.encode("utf-8")}, what)[0]
