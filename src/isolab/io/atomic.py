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
from contextlib import contextmanager
from pathlib import Path

from ..core.errors import IsolabError

__all__ = ["OutputPathError", "check_output_path", "write_files_atomically", "write_text_atomically",
           "require_folder", "remove_stale_temps", "STALE_TEMP_AGE_S", "AtomicFiles", "open_atomically"]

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


class AtomicFiles:
    """Several output files written as one transaction, each streamed to its own temporary file.

    ``open(path)`` returns a binary file to write; ``commit()`` fsyncs and closes every
    temporary file, renames each over its target and fsyncs the folders; ``abort()``
    (or an exception inside ``with``) removes the temporary files and leaves every
    target as it was. A special file (device, FIFO) is written directly as it is
    opened. Errors name the user's path.
    """

    def __init__(self, what: str = "output"):
        self.what = what
        self.given: list[Path] = []
        self._temps: list = []  # (file, temporary path, target, given)
        self._direct: list = []  # (file, given)
        self._current = None

    def __enter__(self) -> "AtomicFiles":
        return self

    def __exit__(self, kind, exc, tb):
        if kind is None:
            self.commit()
        else:
            self.abort()
        return False

    def open(self, path):
        given = check_output_path(path, self.what)
        target = _resolve(given)
        self.given.append(given)
        with self._naming(given):
            if _is_special(target):
                fh = open(target, "wb")  # a device or FIFO: no temporary, no rename
                self._direct.append((fh, given))
                return fh
            folder = target.parent if str(target.parent) else Path(".")
            _make_folder(folder, self.what, given)
            remove_stale_temps(target)
            fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=_TEMP_SUFFIX, dir=folder)
            fh = os.fdopen(fd, "wb")
            self._temps.append((fh, tmp, target, given))
            return fh

    def write(self, path, data: bytes) -> None:
        fh = self.open(path)
        with self._naming(self.given[-1]):
            fh.write(data)

    def commit(self) -> list[Path]:
        try:
            for fh, tmp, target, given in self._temps:
                with self._naming(given):
                    fh.flush()
                    os.fsync(fh.fileno())
                    fh.close()
                    if target.exists():
                        os.chmod(tmp, target.stat().st_mode & 0o777)
                    else:
                        os.chmod(tmp, 0o644)  # mkstemp makes 0600; a report is for sharing
            folders = set()
            for fh, tmp, target, given in self._temps:
                with self._naming(given):
                    os.replace(tmp, target)
                folders.add(target.parent if str(target.parent) else Path("."))
            for folder in folders:
                _fsync_folder(folder)
            for fh, given in self._direct:
                with self._naming(given):
                    fh.close()
        except BaseException:
            self.abort()
            raise
        self._temps, self._direct = [], []
        return list(self.given)

    def abort(self) -> None:
        for fh, tmp, _, _ in self._temps:
            for step in (fh.close, lambda: os.unlink(tmp)):
                try:
                    step()
                except OSError:
                    pass
        for fh, _ in self._direct:
            try:
                fh.close()
            except OSError:
                pass
        self._temps, self._direct = [], []

    @contextmanager
    def _naming(self, given):
        """Re-raise an OSError with the user's path (never the temporary file's)."""
        try:
            yield
        except OutputPathError:
            raise
        except OSError as exc:
            shown = str(given)
            if exc.errno == errno.EISDIR:
                raise OutputPathError(f"{self.what}: {shown!r} is a folder, expected a file name") from None
            raise OSError(exc.errno, f"{self.what}: cannot write {shown!r}: {exc.strerror or exc}") from None


def write_files_atomically(contents: dict, what: str = "output") -> list[Path]:
    """Write ``{path: bytes}`` under the rule of this module: all temporary files first, then the renames.

    Returns the paths as given. Raises :class:`OutputPathError` for a path that
    cannot be written as asked, OSError (naming the user's path) when writing fails.
    """
    for path in contents:  # every path is checked before anything is written
        check_output_path(path, what)
    with AtomicFiles(what) as files:
        for path, data in contents.items():
            files.write(path, data)
    return files.given


@contextmanager
def open_atomically(path, what: str = "output"):
    """A binary file to stream one output into; it replaces ``path`` only when the block ends without error."""
    with AtomicFiles(what) as files:
        yield files.open(path)


def write_text_atomically(path, text: str, what: str = "output") -> Path:
    """Write one text file (UTF-8, line endings as in ``text``) under the rule of this module."""
    return write_files_atomically({path: text.encode("utf-8")}, what)[0]
