"""A mutation fuzzer of the ``isolab`` command: hostile and broken project files.

Mutants of the bundled examples (``examples/*.isoproj``): deleted keys, wrong types,
None / bool / list / mapping in number fields, NaN / inf / huge floats and huge ints,
deep nesting, YAML alias bombs placed in list fields, mappings with 200 000 keys,
long lists and texts, garbage bytes, truncation and invalid UTF-8. Each mutant goes
through ``isolab validate FILE`` and ``isolab analyze --quiet --json - FILE`` in a child
process with a time limit (10 s) and a memory cap (RLIMIT_AS, 2 GB), and each run is
classified:

- ``exit 2``: a clean message (no traceback);
- ``exit 0``: for analyze the JSON on stdout is parsed; ``NaN``, ``Infinity`` or ``null``
  numbers count as non-finite output;
- ``traceback``: a Python traceback reached the user (any exit status);
- ``exit 1``: no traceback, exit status 1 (the last line of defence: an internal error);
- ``killed``: over the time limit (a hang) or over the memory cap.

The children are forked from this process after isolab is imported (fast: about 10 ms
per run instead of a 1 s interpreter start); ``--spawn`` runs ``python -m isolab`` instead.

    OPENBLAS_NUM_THREADS=1 PYTHONPATH=src .venv/bin/python bench/fuzz_cli.py --mutants 2000 --seed 7 \
        [--jobs 2] [--timeout 10] [--memory-gb 2] [--worst DIR] [--spawn] [--kinds alias_bomb,deep_nesting]

It prints the outcome table per command, the outcome per mutation kind, the slowest
rejection and the worst cases; every mutant that gave a traceback, exit 1, a hang, a
memory kill or non-finite JSON (and the slowest rejections) is written into ``--worst``
(default: a new temporary folder) with a ``summary.json``.
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import os
import random
import resource
import signal
import subprocess
import sys
import tempfile
import time
from collections import Counter, defaultdict
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import yaml  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "examples").glob("*.isoproj"))
COMMANDS = {
    "validate": ["validate"],
    "analyze": ["analyze", "--quiet", "--json", "-"],
}
OUTCOMES = ("exit 2", "exit 0", "exit 0 non-finite JSON", "traceback", "exit 1", "killed (time)",
            "killed (memory)", "other")
_RAW = "@@RAW{}@@"


# ---------------------------------------------------------------- mutations of the decoded document


def _paths(node, path=()):
    """Every (path, value) in the document, depth first."""
    yield path, node
    if isinstance(node, dict):
        for key, value in node.items():
            yield from _paths(value, path + (key,))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from _paths(value, path + (i,))


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _set(doc, path, value):
    node = doc
    for part in path[:-1]:
        node = node[part]
    node[path[-1]] = value


def _delete(doc, path):
    node = doc
    for part in path[:-1]:
        node = node[part]
    del node[path[-1]]


_WRONG = [None, True, False, "text", "", [], {}, [1, 2], {"a": 1}, 0, -1, 1.5, [[1]], "1e5", "nan", ".inf", [None],
          {"x": None}, "x" * 300]
_NONFINITE = [math.nan, math.inf, -math.inf, 1e308, -1e308, 1e300, 1e-300, -1e-300, 10**400, -(10**400), 2**64,
              2**1023 * 2, 0, -0.0, 1e20, 1e-20, 1e15, -1.0, 123456789012345678901234567890]


class Mutator:
    """Mutants of one example: ``(kind, description, text_or_bytes)``."""

    def __init__(self, rng: random.Random):
        self.rng = rng
        self.docs = [(p.name, yaml.safe_load(p.read_text(encoding="utf-8")), p.read_text(encoding="utf-8"))
                     for p in EXAMPLES]

    KINDS = ("delete_key", "wrong_type", "number_field_type", "nonfinite_number", "huge_int", "deep_nesting",
             "alias_bomb", "big_mapping", "long_list", "long_text", "list_shape", "garbage_bytes", "truncate",
             "multi")

    def mutant(self, kind=None):
        name, doc, text = self.rng.choice(self.docs)
        kind = kind or self.rng.choice(self.KINDS)
        doc = copy.deepcopy(doc)
        raws: list[str] = []
        if kind == "multi":
            what = []
            for _ in range(self.rng.randint(2, 5)):
                what.append(self._mutate_doc(doc, self.rng.choice(("delete_key", "wrong_type", "number_field_type",
                                                                   "nonfinite_number", "huge_int", "list_shape")),
                                             raws))
            return kind, f"{name}: " + "; ".join(what), self._render(doc, raws)
        if kind == "garbage_bytes":
            return kind, f"{name}: " + "garbage", self._garbage(text.encode("utf-8"))
        if kind == "truncate":
            data = text.encode("utf-8")
            cut = self.rng.randrange(len(data))
            return kind, f"{name}: truncated at byte {cut}", data[:cut]
        what = self._mutate_doc(doc, kind, raws)
        return kind, f"{name}: {what}", self._render(doc, raws)

    def _render(self, doc, raws) -> bytes:
        text = yaml.safe_dump(doc, sort_keys=False, allow_unicode=True, width=10**9)
        for i, raw in enumerate(raws):
            for quoted in (f"'{_RAW.format(i)}'", f'"{_RAW.format(i)}"', _RAW.format(i)):
                if quoted in text:
                    text = text.replace(quoted, raw, 1)
                    break
        return text.encode("utf-8", "surrogatepass")

    def _pick(self, doc, want=None):
        items = [(p, v) for p, v in _paths(doc) if p and (want is None or want(v))]
        return self.rng.choice(items) if items else (None, None)

    def _raw(self, raws, text) -> str:
        raws.append(text)
        return _RAW.format(len(raws) - 1)

    def _mutate_doc(self, doc, kind, raws) -> str:
        rng = self.rng
        if kind == "delete_key":
            path, _ = self._pick(doc)
            if path is None:
                return "nothing"
            _delete(doc, path)
            return f"deleted {_show(path)}"
        if kind == "wrong_type":
            path, _ = self._pick(doc)
            value = copy.deepcopy(rng.choice(_WRONG))
            _set(doc, path, value)
            return f"{_show(path)} = {value!r:.40}"
        if kind == "number_field_type":
            path, _ = self._pick(doc, _is_number)
            if path is None:
                return "no number"
            value = copy.deepcopy(rng.choice([None, True, False, [], {}, [1.0], {"v": 1.0}, "abc", [[1.0, 2.0]]]))
            _set(doc, path, value)
            return f"{_show(path)} = {value!r}"
        if kind == "nonfinite_number":
            path, _ = self._pick(doc, _is_number)
            if path is None:
                return "no number"
            value = rng.choice(_NONFINITE)
            _set(doc, path, value)
            return f"{_show(path)} = {value!r:.40}"
        if kind == "huge_int":
            path, _ = self._pick(doc, _is_number)
            if path is None:
                return "no number"
            digits = rng.choice([19, 20, 64, 309, 400, 4300, 5000, 100000])
            raw = rng.choice(["", "-"]) + "9" * digits  # an int with more digits than str() may convert
            _set(doc, path, self._raw(raws, raw))
            return f"{_show(path)} = int with {digits} digits"
        if kind == "deep_nesting":
            path, _ = self._pick(doc)
            depth = rng.choice([50, 200, 1000, 5000, 20000, 100000])
            if rng.random() < 0.5:
                raw = "[" * depth + "1" + "]" * depth
            else:
                raw = "{a: " * depth + "1" + "}" * depth
            _set(doc, path, self._raw(raws, raw))
            return f"{_show(path)} nested {depth} levels"
        if kind == "alias_bomb":
            path, _ = self._pick(doc, lambda v: isinstance(v, list)) if rng.random() < 0.8 else self._pick(doc)
            levels, width = rng.choice([(6, 10), (8, 9), (9, 9), (10, 10)])
            parts = ["&a0 [" + ", ".join(["lol"] * width) + "]"]
            for k in range(1, levels):
                parts.append(f"&a{k} [" + ", ".join([f"*a{k - 1}"] * width) + "]")
            if rng.random() < 0.5:
                raw = "[" + ", ".join(parts) + "]"
            else:  # the anchors in an extra top-level key, the field holds the last alias
                doc["x-anchors"] = self._raw(raws, "[" + ", ".join(parts) + "]")
                raw = f"*a{levels - 1}"
            _set(doc, path, self._raw(raws, raw))
            return f"{_show(path)} = alias bomb {width}^{levels}"
        if kind == "big_mapping":
            path, _ = self._pick(doc, lambda v: isinstance(v, dict)) if rng.random() < 0.7 else self._pick(doc)
            n = rng.choice([20000, 200000])
            raw = "{" + ", ".join(f"k{i}: {i}" for i in range(n)) + "}"
            if path is None:
                return "no mapping"
            _set(doc, path, self._raw(raws, raw))
            return f"{_show(path)} = mapping of {n} keys"
        if kind == "long_list":
            path, value = self._pick(doc, lambda v: isinstance(v, list))
            if path is None:
                return "no list"
            n = rng.choice([1000, 100000, 1000000])
            item = value[0] if value else 1.0
            raw = "[" + ", ".join([json.dumps(item)] * n) + "]"
            _set(doc, path, self._raw(raws, raw))
            return f"{_show(path)} = list of {n} items"
        if kind == "long_text":
            path, _ = self._pick(doc, lambda v: isinstance(v, str))
            if path is None:
                return "no text"
            n = rng.choice([10**4, 10**6, 3 * 10**7])
            escape = rng.choice(["x", "\\0", "é", "\\u202e", "\\t"])  # YAML double-quoted escapes
            _set(doc, path, self._raw(raws, '"' + escape * n + '"'))
            return f"{_show(path)} = text of {n} characters"
        if kind == "list_shape":
            path, value = self._pick(doc, lambda v: isinstance(v, list))
            if path is None:
                return "no list"
            choice = rng.randrange(4)
            if choice == 0:
                new = []
            elif choice == 1:
                new = value + copy.deepcopy(value[:1])
            elif choice == 2:
                new = value[:-1]
            else:
                new = [[v] for v in value]
            _set(doc, path, new)
            return f"{_show(path)} reshaped ({['emptied', 'one more', 'one less', 'wrapped'][choice]})"
        raise ValueError(kind)

    def _garbage(self, data: bytes) -> bytes:
        rng = self.rng
        data = bytearray(data)
        choice = rng.randrange(6)
        if choice == 0:  # overwrite a few bytes
            for _ in range(rng.randint(1, 20)):
                data[rng.randrange(len(data))] = rng.randrange(256)
        elif choice == 1:  # insert random bytes
            at = rng.randrange(len(data))
            data[at:at] = bytes(rng.randrange(256) for _ in range(rng.randint(1, 200)))
        elif choice == 2:  # all random
            data = bytearray(rng.randbytes(rng.choice([10, 1000, 100000])))
        elif choice == 3:  # invalid UTF-8 / BOM / NUL
            data[rng.randrange(len(data)):0] = rng.choice([b"\xff\xfe", b"\xef\xbb\xbf", b"\x00", b"\xc3", b"\xed\xa0\x80"])
        elif choice == 4:  # YAML tags and directives
            data = bytearray(rng.choice([b"%YAML 1.1\n---\n", b"!!python/object:os.system\n", b"--- !!set\n",
                                         b"!!binary |\n  AAAA\n"])) + data
        else:  # swap two lines
            lines = bytes(data).split(b"\n")
            i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
            lines[i], lines[j] = lines[j], lines[i]
            data = bytearray(b"\n".join(lines))
        return bytes(data)


def _show(path) -> str:
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else ("." if out else "") + str(part)
    return out


# ---------------------------------------------------------------- running one command


def _limit_memory(cap_bytes: int) -> None:
    resource.setrlimit(resource.RLIMIT_AS, (cap_bytes, cap_bytes))


def _child(argv, out_path, err_path, cap_bytes):  # runs in the forked child; never returns
    try:
        _limit_memory(cap_bytes)
        out = os.open(out_path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
        err = os.open(err_path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
        os.dup2(out, 1)
        os.dup2(err, 2)
        signal.signal(signal.SIGINT, signal.SIG_DFL)
        from isolab.cli import main

        try:
            rc = main(argv)
        except SystemExit as exc:
            rc = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
        except BaseException:  # noqa: BLE001 - what `python -m isolab` would print
            import traceback

            traceback.print_exc()
            rc = 1
        sys.stdout.flush()
        sys.stderr.flush()
    except BaseException:  # noqa: BLE001
        rc = 120
    os._exit(int(rc) if isinstance(rc, int) else 1)


class Runner:
    """Runs commands in forked (or spawned) children, ``jobs`` at a time."""

    def __init__(self, folder: Path, timeout: float, cap_bytes: int, spawn: bool):
        self.folder, self.timeout, self.cap, self.spawn = folder, timeout, cap_bytes, spawn
        if not spawn:
            import isolab.cli  # noqa: F401 - import once, before forking
            import isolab.cli.analyze  # noqa: F401
            import isolab.io.project  # noqa: F401
            import isolab.io.results_json  # noqa: F401
            import isolab.core.analysis  # noqa: F401

    def start(self, key, argv):
        out_path = self.folder / f"{key}.out"
        err_path = self.folder / f"{key}.err"
        t0 = time.perf_counter()
        if self.spawn:
            env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
            with open(out_path, "wb") as out, open(err_path, "wb") as err:
                proc = subprocess.Popen([sys.executable, "-m", "isolab", *argv], stdout=out, stderr=err, env=env,
                                        preexec_fn=lambda: _limit_memory(self.cap))
            return {"pid": proc.pid, "proc": proc, "t0": t0, "out": out_path, "err": err_path}
        sys.stdout.flush()
        sys.stderr.flush()
        pid = os.fork()
        if pid == 0:
            _child(argv, str(out_path), str(err_path), self.cap)
        return {"pid": pid, "proc": None, "t0": t0, "out": out_path, "err": err_path}

    def poll(self, job):
        """None while running, else (status, seconds, timed_out)."""
        elapsed = time.perf_counter() - job["t0"]
        pid, status = os.waitpid(job["pid"], os.WNOHANG)
        if pid != 0:
            if job["proc"] is not None:
                job["proc"].returncode = os.waitstatus_to_exitcode(status)
            return status, elapsed, False
        if elapsed > self.timeout:
            os.kill(job["pid"], signal.SIGKILL)
            _, status = os.waitpid(job["pid"], 0)
            if job["proc"] is not None:
                job["proc"].returncode = -9
            return status, elapsed, True
        return None


def classify(command, status, timed_out, out_path: Path, err_path: Path):
    """(outcome, detail) of one run."""
    err = err_path.read_bytes()[-20000:].decode("utf-8", "replace")
    if timed_out:
        return "killed (time)", ""
    if os.WIFSIGNALED(status):
        return "killed (memory)", f"signal {os.WTERMSIG(status)}"
    rc = os.WEXITSTATUS(status)
    if "Traceback (most recent call last)" in err:
        last = [line for line in err.strip().splitlines() if line.strip()][-1:]
        kind = last[0] if last else "?"
        if "MemoryError" in kind:
            return "killed (memory)", kind
        return "traceback", kind[:160]
    if "MemoryError" in err:
        return "killed (memory)", err.strip()[-160:]
    if rc == 2:
        return "exit 2", err.strip().splitlines()[0][:200] if err.strip() else "(no message)"
    if rc == 0:
        if command == "analyze":
            bad = _nonfinite_json(out_path)
            if bad:
                return "exit 0 non-finite JSON", bad
        return "exit 0", ""
    if rc == 1:
        return "exit 1", err.strip()[-200:]
    return "other", f"exit {rc}: {err.strip()[-160:]}"


def _nonfinite_json(path: Path) -> str:
    text = path.read_text(encoding="utf-8", errors="replace")
    found = []

    def constant(name):
        found.append(name)
        return None

    try:
        doc = json.loads(text, parse_constant=constant)
    except ValueError as exc:
        return f"not JSON ({exc})"
    if found:
        return f"{found[0]} in the JSON"
    nulls = [p for p, v in _paths(doc) if v is None]
    if nulls:
        return f"null at {_show(nulls[0])} ({len(nulls)} nulls)"
    return ""


# ---------------------------------------------------------------- the campaign


def run(args) -> dict:
    rng = random.Random(args.seed)
    mutator = Mutator(rng)
    kinds = args.kinds.split(",") if args.kinds else None
    folder = Path(tempfile.mkdtemp(prefix="isolab_fuzz_"))
    worst = Path(args.worst) if args.worst else Path(tempfile.mkdtemp(prefix="isolab_fuzz_worst_"))
    worst.mkdir(parents=True, exist_ok=True)
    os.environ.setdefault("ISOLAB_CRASH_DIR", str(worst / "crash"))  # the children's crash logs, if any
    runner = Runner(folder, args.timeout, int(args.memory_gb * 2**30), args.spawn)
    queue = []
    for i in range(args.mutants):
        kind, what, data = mutator.mutant(rng.choice(kinds) if kinds else None)
        path = folder / f"m{i:05d}.isoproj"
        path.write_bytes(data)
        for command, argv in COMMANDS.items():
            queue.append((i, kind, what, command, [*argv, str(path)]))
    records = []
    running = []
    t_start = time.perf_counter()
    done = 0
    while queue or running:
        while queue and len(running) < args.jobs:
            i, kind, what, command, argv = queue.pop(0)
            running.append((runner.start(f"m{i:05d}.{command}", argv), i, kind, what, command))
        still = []
        for job, i, kind, what, command in running:
            res = runner.poll(job)
            if res is None:
                still.append((job, i, kind, what, command))
                continue
            status, seconds, timed_out = res
            outcome, detail = classify(command, status, timed_out, job["out"], job["err"])
            records.append({"mutant": i, "kind": kind, "what": what, "command": command, "outcome": outcome,
                            "detail": detail, "seconds": round(seconds, 3)})
            job["out"].unlink(missing_ok=True)
            job["err"].unlink(missing_ok=True)
            done += 1
            if args.progress and done % 100 == 0:
                print(f"  {done} runs, {time.perf_counter() - t_start:.0f} s", file=sys.stderr, flush=True)
        running = still
        if running:
            time.sleep(0.005)
    wall = time.perf_counter() - t_start
    summary = _report(records, args, wall)
    _keep_worst(records, folder, worst, summary)
    for p in folder.glob("m*.isoproj"):
        p.unlink()
    folder.rmdir()
    return summary


def _report(records, args, wall) -> dict:
    table = {c: Counter(r["outcome"] for r in records if r["command"] == c) for c in COMMANDS}
    print(f"\nisolab fuzz: {args.mutants} mutants (seed {args.seed}), {len(records)} runs in {wall:.0f} s, "
          f"time limit {args.timeout:g} s, memory cap {args.memory_gb:g} GB, {'spawned' if args.spawn else 'forked'}"
          " children\n")
    print(f"| outcome | {' | '.join(COMMANDS)} |")
    print("|---|" + "---|" * len(COMMANDS))
    for outcome in OUTCOMES:
        if any(table[c][outcome] for c in COMMANDS):
            print(f"| {outcome} | " + " | ".join(str(table[c][outcome]) for c in COMMANDS) + " |")
    bad = ("exit 0 non-finite JSON", "traceback", "exit 1", "killed (time)", "killed (memory)", "other")
    by_kind = defaultdict(Counter)
    for r in records:
        by_kind[r["kind"]][r["outcome"]] += 1
    print("\nper mutation kind (both commands):")
    for kind in sorted(by_kind):
        c = by_kind[kind]
        print(f"  {kind:18s} " + ", ".join(f"{o}: {n}" for o, n in c.most_common()))
    details = Counter((r["outcome"], r["detail"].split(":")[0][:80]) for r in records if r["outcome"] in bad)
    if details:
        print("\nfailures by detail:")
        for (outcome, detail), n in details.most_common(25):
            print(f"  {n:5d}  {outcome}: {detail}")
    rejections = sorted((r for r in records if r["outcome"] == "exit 2"), key=lambda r: -r["seconds"])
    slowest = rejections[0] if rejections else None
    if slowest:
        print(f"\nslowest rejection: {slowest['seconds']:.2f} s ({slowest['command']}, {slowest['what']}): "
              f"{slowest['detail'][:150]}")
    slowest_ok = max((r["seconds"] for r in records if r["outcome"] == "exit 0"), default=0.0)
    print(f"slowest exit 0: {slowest_ok:.2f} s")
    return {"mutants": args.mutants, "seed": args.seed, "runs": len(records), "wall_s": round(wall, 1),
            "table": {c: dict(table[c]) for c in COMMANDS}, "slowest_rejection": slowest,
            "failures": [r for r in records if r["outcome"] in bad], "slowest_rejections": rejections[:5]}


def _keep_worst(records, folder: Path, worst: Path, summary: dict) -> None:
    keep = {r["mutant"] for r in summary["failures"]} | {r["mutant"] for r in summary["slowest_rejections"]}
    for i in sorted(keep):
        src = folder / f"m{i:05d}.isoproj"
        if src.exists():
            (worst / src.name).write_bytes(src.read_bytes())
    (worst / "summary.json").write_text(json.dumps(summary, indent=1, default=str))
    print(f"\n{len(keep)} worst mutants and summary.json written to {worst}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--mutants", type=int, default=300)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--timeout", type=float, default=10.0)
    parser.add_argument("--memory-gb", type=float, default=2.0)
    parser.add_argument("--worst", help="folder for the worst mutants (default: a new temporary folder)")
    parser.add_argument("--kinds", help=f"comma-separated subset of {','.join(Mutator.KINDS)}")
    parser.add_argument("--spawn", action="store_true", help="run `python -m isolab` instead of forked children")
    parser.add_argument("--progress", action="store_true")
    args = parser.parse_args(argv)
    summary = run(args)
    fails = len(summary["failures"])
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
