"""The output writer (io.atomic): never harms what it replaces; one rule for every output path."""

import os
import socket
import stat
import threading
import time

import pytest

from isolab.io import atomic
from isolab.io.atomic import (STALE_TEMP_AGE_S, OutputPathError, check_output_path, write_files_atomically,
                              write_text_atomically)


def _names(folder):
    return sorted(p.name for p in folder.iterdir())


def test_a_new_file_and_a_replaced_one(tmp_path):
    target = tmp_path / "a" / "b" / "out.json"  # missing folders are made
    write_text_atomically(target, "one")
    assert target.read_text() == "one" and stat.S_IMODE(target.stat().st_mode) == 0o644
    os.chmod(target, 0o600)
    write_text_atomically(target, "two")
    assert target.read_text() == "two" and stat.S_IMODE(target.stat().st_mode) == 0o600
    assert _names(target.parent) == ["out.json"]  # no temporary left


def test_a_symlink_is_followed_and_stays_a_link(tmp_path):
    real = tmp_path / "real.json"
    real.write_text("old")
    link = tmp_path / "link.json"
    link.symlink_to(real)
    write_text_atomically(link, "new")
    assert link.is_symlink() and os.readlink(link) == str(real)
    assert real.read_text() == "new"
    # a chain of links, and a dangling one: its target is created
    chain = tmp_path / "chain.json"
    chain.symlink_to(link)
    write_text_atomically(chain, "newer")
    assert chain.is_symlink() and real.read_text() == "newer"
    dangling = tmp_path / "dangling.json"
    dangling.symlink_to(tmp_path / "made.json")
    write_text_atomically(dangling, "made")
    assert dangling.is_symlink() and (tmp_path / "made.json").read_text() == "made"
    assert _names(tmp_path) == ["chain.json", "dangling.json", "link.json", "made.json", "real.json"]


def test_a_fifo_is_written_directly(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    got = []
    reader = threading.Thread(target=lambda: got.append(open(fifo, "rb").read()))
    reader.start()
    write_text_atomically(fifo, "through the pipe")
    reader.join(5)
    assert got == [b"through the pipe"]
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)  # still the FIFO
    assert _names(tmp_path) == ["pipe"]


def test_a_device_is_never_replaced(tmp_path):
    dev = tmp_path / "null"
    try:
        os.mknod(dev, stat.S_IFCHR | 0o666, os.makedev(1, 3))  # a /dev/null of our own
    except (PermissionError, OSError) as exc:
        pytest.skip(f"cannot make a device here: {exc}")
    write_files_atomically({dev: b"x" * 1000})
    mode = os.lstat(dev).st_mode
    assert stat.S_ISCHR(mode) and os.major(os.lstat(dev).st_rdev) == 1
    assert _names(tmp_path) == ["null"]
    link = tmp_path / "to-null"
    link.symlink_to(dev)
    write_text_atomically(link, "y")
    assert link.is_symlink() and stat.S_ISCHR(os.lstat(dev).st_mode)


def test_a_socket_is_refused(tmp_path):
    path = tmp_path / "sock"
    s = socket.socket(socket.AF_UNIX)
    try:
        s.bind(str(path))
        with pytest.raises(OutputPathError, match="is a socket"):
            write_text_atomically(path, "x")
    finally:
        s.close()


@pytest.mark.parametrize("path, message", [
    ("", "expected a file name, got an empty text"),
    ("a\x00b.json", "contains a NUL character"),
    ("bad\udcff\ud800.json", "cannot store"),
])
def test_bad_paths(tmp_path, path, message):
    with pytest.raises(OutputPathError, match=message):
        check_output_path(path, "--json")
    with pytest.raises(OutputPathError, match=message):
        write_text_atomically(path, "x", "--json")


def test_a_folder_target_and_a_file_in_the_way(tmp_path):
    with pytest.raises(OutputPathError, match="is a folder, expected a file name"):
        write_text_atomically(tmp_path, "x")
    with pytest.raises(OutputPathError, match="is a folder"):
        check_output_path(str(tmp_path / "new") + "/", "--report")
    (tmp_path / "f").write_text("keep")
    with pytest.raises(OutputPathError, match=r"is a file, so the folder for .* cannot be made"):
        write_text_atomically(tmp_path / "f" / "deeper" / "x.json", "x")
    with pytest.raises(OutputPathError, match="is a file, expected a folder"):
        check_output_path(tmp_path / "f", "--csv", folder=True)
    assert (tmp_path / "f").read_text() == "keep" and _names(tmp_path) == ["f"]


def test_an_unwritable_folder_is_refused(tmp_path, monkeypatch):
    real_access = os.access
    monkeypatch.setattr(atomic.os, "access", lambda p, mode: False if str(p) == str(tmp_path) else real_access(p, mode))
    with pytest.raises(OutputPathError, match="is not writable"):
        check_output_path(tmp_path / "x.json", "--json")


def test_stale_temporaries_of_our_own_pattern_are_removed(tmp_path):
    target = tmp_path / "big.pdf"
    old = time.time() - STALE_TEMP_AGE_S - 60
    stale = tmp_path / ".big.pdf.k3j_9xq2.tmp"  # a killed save's leftover
    fresh = tmp_path / ".big.pdf.a1b2c3d4.tmp"  # maybe a save in progress
    other = tmp_path / ".other.pdf.k3j_9xq2.tmp"  # another target's
    mine_not = tmp_path / ".big.pdf.backup.tmp"  # not our random part
    for p in (stale, fresh, other, mine_not):
        p.write_bytes(b"x" * 100)
    for p in (stale, other, mine_not):
        os.utime(p, (old, old))
    write_files_atomically({target: b"%PDF"})
    assert _names(tmp_path) == sorted([".big.pdf.a1b2c3d4.tmp", ".big.pdf.backup.tmp", ".other.pdf.k3j_9xq2.tmp",
                                       "big.pdf"])


def test_file_and_folder_are_fsynced_after_the_rename(tmp_path, monkeypatch):
    synced = []
    real_fsync = os.fsync

    def fsync(fd):
        synced.append(stat.S_ISDIR(os.fstat(fd).st_mode))
        real_fsync(fd)

    events = []
    real_replace = os.replace
    monkeypatch.setattr(atomic.os, "fsync", fsync)
    monkeypatch.setattr(atomic.os, "replace", lambda a, b: (events.append(list(synced)), real_replace(a, b)))
    write_text_atomically(tmp_path / "x.json", "{}")
    assert events == [[False]]  # the file before the rename
    assert synced == [False, True]  # the folder after it


def test_a_failed_write_names_the_users_path_and_keeps_the_old_file(tmp_path, monkeypatch):
    target = tmp_path / "keep.json"
    target.write_text("old")

    def no_space(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(atomic.os, "replace", no_space)
    with pytest.raises(OSError) as info:
        write_text_atomically(target, "new", "--json")
    message = str(info.value)
    assert "--json: cannot write" in message and str(target) in message and "No space" in message
    assert ".tmp" not in message
    assert target.read_text() == "old" and _names(tmp_path) == ["keep.json"]


def test_several_files_are_all_or_nothing(tmp_path, monkeypatch):
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    a.write_text("old a")
    b.write_text("old b")
    real_mkstemp = atomic.tempfile.mkstemp
    calls = []

    def second_fails(*args, **kwargs):
        calls.append(1)
        if len(calls) == 2:
            raise OSError(13, "Permission denied")
        return real_mkstemp(*args, **kwargs)

    monkeypatch.setattr(atomic.tempfile, "mkstemp", second_fails)
    with pytest.raises(OSError, match=r"cannot write '.*b\.csv': Permission denied"):
        write_files_atomically({a: b"new a", b: b"new b"}, "CSV report")
    assert a.read_text() == "old a" and b.read_text() == "old b" and _names(tmp_path) == ["a.csv", "b.csv"]


def test_streamed_json_reads_back_as_the_plain_writer_writes(tmp_path):
    import json

    import numpy as np

    from isolab.io.json_stream import iter_json, write_json
    from isolab.io.results_json import to_json_text

    rng = np.random.default_rng(1)
    doc = {"a": rng.normal(size=(4, 3, 2)), "b": [1, 2.5, float("nan"), None, True, "x\u00e9\"q"],
           "c": {"d": np.array([np.inf, -0.0, 1e-300]), "e": np.array([True, False]), "f": np.arange(3)},
           "g": np.zeros((0, 3)), "h": np.float64(2.0), "i": {}, "j": [], "long": rng.normal(size=70000)}
    plain = {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in doc.items()}
    plain["c"] = {k: v.tolist() for k, v in doc["c"].items()}
    plain["h"] = 2.0
    expected = json.loads(to_json_text(plain, non_finite="null"))
    assert json.loads("".join(iter_json(doc, non_finite="null"))) == expected
    write_json(tmp_path / "x.json", doc, non_finite="null")
    assert json.loads((tmp_path / "x.json").read_text()) == expected
    assert json.loads("".join(iter_json(doc, non_finite="null")))["long"] == doc["long"].tolist()  # exact round trip


def test_json_writers_refuse_non_finite_numbers_by_key_path(tmp_path):
    import numpy as np
    import pytest

    from isolab.io.json_stream import iter_json, write_json
    from isolab.io.results_json import NonFiniteJsonError, to_json_text

    with pytest.raises(NonFiniteJsonError, match=r"^b\[2\]: nan is not a finite number"):
        to_json_text({"a": 1.0, "b": [1, 2.5, float("nan")]})
    with pytest.raises(NonFiniteJsonError, match=r"^c\.d: inf is not a finite number"):
        to_json_text({"c": {"d": np.float64(np.inf)}})
    long = np.zeros(70000)
    long[69999] = -np.inf
    with pytest.raises(NonFiniteJsonError, match=r"^x\.y\[1\]\[69999\]: -inf is not a finite number"):
        "".join(iter_json({"x": {"y": np.stack([np.zeros(70000), long])}}))
    target = tmp_path / "old.json"
    target.write_text("{}")
    with pytest.raises(NonFiniteJsonError, match=r"^v: nan"):
        write_json(target, {"v": float("nan")})
    assert target.read_text() == "{}"  # the refused document never replaced the old file
