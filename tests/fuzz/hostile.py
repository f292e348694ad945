"""Hypothesis strategies for hostile project files, and the property every run must have.

A mutant is an example project with one to three of: a key deleted, a value replaced by a
value of another type, a number replaced by None / bool / list / mapping / NaN / inf / an
extreme float / a huge integer, a value replaced by raw YAML (deep nesting, an alias bomb,
a mapping of many keys, a long list), a list reshaped; or the text itself damaged (garbage
bytes, truncation). The property (:func:`check_run`): exit 0 with finite JSON, or exit 2
with a message naming a key path (or the YAML position / the file), never anything else.
"""

from __future__ import annotations

import copy
import io
import json
import math
import re
from contextlib import redirect_stderr, redirect_stdout

import yaml
from hypothesis import strategies as st

from isolab.cli import main
from isolab.io.project import example_paths

#: the examples, decoded once (the shock example is slow to analyse: two of its pulses are kept)
EXAMPLES = {p.name: yaml.safe_load(p.read_text(encoding="utf-8")) for p in example_paths()}
EXAMPLE_TEXTS = {p.name: p.read_text(encoding="utf-8") for p in example_paths()}
_RAW = "@@RAW{}@@"

#: a key path: one that starts with a key of the project file, or any key path followed by ":" (an unknown
#: key, a YAML limit passed inside it), or a YAML / file position
KEY_PATH = re.compile(
    r"^((format|name|description|body|gravity_ms2|isolator_types|isolators|points|excitation|analysis|montecarlo"
    r"|optimization|report|types)\b|([\w\-]+|\x22[^\x22\n]*\x22)((\.([\w\-]+|\x22[^\x22\n]*\x22))|(\[\d+\]))*(\.\.\.)?:|\[\d+\]|\(YAML( syntax)?\)|\(file\)"
    r"|\(top level\)|SRS frequencies)")


def first_problem(err: str) -> str:
    """The first problem of an ``isolab: error:`` message (after the file name of a project error)."""
    text = err.removeprefix("isolab: error: ")
    lines = text.splitlines()
    if lines and "problem" in lines[0] and len(lines) > 1 and lines[1].startswith("  - "):
        return lines[1][4:]
    return text


def _paths(node, path=()):
    yield path, node
    if isinstance(node, dict):
        for key, value in node.items():
            yield from _paths(value, path + (key,))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from _paths(value, path + (i,))


def _is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def alias_bomb(levels: int = 9, width: int = 9) -> str:
    parts = ["&a0 [" + ", ".join(["lol"] * width) + "]"]
    parts += [f"&a{k} [" + ", ".join([f"*a{k - 1}"] * width) + "]" for k in range(1, levels)]
    return "[" + ", ".join(parts) + "]"


extreme_floats = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([1e308, -1e308, 1e300, 1e-300, -1e-300, 1e15, 1.0000001e15, 1e-15, 0.0, -0.0, 5e-324]),
)
huge_ints = st.one_of(st.integers(min_value=2**53, max_value=2**70), st.sampled_from([10**400, -(10**309), 2**1024]))
wrong_values = st.one_of(
    st.none(), st.booleans(), st.text(max_size=12), st.integers(min_value=-5, max_value=5), extreme_floats,
    huge_ints, st.lists(st.one_of(st.floats(allow_nan=False), st.none(), st.text(max_size=3)), max_size=4),
    st.dictionaries(st.text(max_size=4), st.one_of(st.integers(), st.none()), max_size=3),
)
raw_yaml = st.one_of(
    st.builds(lambda d: "[" * d + "1" + "]" * d, st.sampled_from([40, 1000, 20000])),
    st.builds(lambda d: "{a: " * d + "1" + "}" * d, st.sampled_from([40, 1000])),
    st.builds(alias_bomb, st.integers(4, 10), st.integers(5, 10)),
    st.builds(lambda n: "{" + ", ".join(f"k{i}: {i}" for i in range(n)) + "}", st.sampled_from([100, 12000])),
    st.builds(lambda n: "[" + ", ".join(["1.5"] * n) + "]", st.sampled_from([7, 1000, 30000])),
    st.builds(lambda d: "9" * d, st.sampled_from([20, 309, 400, 5000])),
    st.sampled_from(["2024-13-45", "!!binary AAAA", "!!python/object:os.system x", "*undefined", ".nan", "-.inf",
                     "0x1F", "1_000", "0o17", "~", "[]", "{}", "''", "1e400"]),
)


@st.composite
def mutated_projects(draw, names=None) -> bytes:
    """The bytes of a hostile mutant of one of the examples."""
    name = draw(st.sampled_from(sorted(names or EXAMPLES)))
    if draw(st.integers(0, 9)) == 0:  # damage the text itself
        data = bytearray(EXAMPLE_TEXTS[name].encode("utf-8"))
        if draw(st.booleans()):
            return bytes(data[: draw(st.integers(0, len(data)))])
        at = draw(st.integers(0, len(data)))
        data[at:at] = draw(st.binary(min_size=1, max_size=30))
        return bytes(data)
    doc = copy.deepcopy(EXAMPLES[name])
    raws: list[str] = []
    for _ in range(draw(st.integers(1, 3))):
        items = [(p, v) for p, v in _paths(doc) if p]
        if not items:
            break
        kind = draw(st.sampled_from(["delete", "wrong", "number", "number", "raw", "reshape"]))
        if kind == "number":
            numbers = [(p, v) for p, v in items if _is_number(v)]
            items = numbers or items
        if kind == "reshape":
            items = [(p, v) for p, v in items if isinstance(v, list)] or items
        path, value = draw(st.sampled_from(items))
        parent = doc
        for part in path[:-1]:
            parent = parent[part]
        if kind == "delete":
            del parent[path[-1]]
        elif kind == "wrong":
            parent[path[-1]] = draw(wrong_values)
        elif kind == "number":
            parent[path[-1]] = draw(st.one_of(extreme_floats, huge_ints, st.none(), st.booleans(),
                                              st.just([1.0]), st.just({"v": 1.0})))
        elif kind == "raw":
            raws.append(draw(raw_yaml))
            parent[path[-1]] = _RAW.format(len(raws) - 1)
        elif isinstance(value, list):
            parent[path[-1]] = draw(st.sampled_from([[], value + value[:1], value[:-1], [[v] for v in value]]))
    text = yaml.safe_dump(doc, sort_keys=False, allow_unicode=True, width=10**9)
    for i, raw in enumerate(raws):
        text = text.replace(f"'{_RAW.format(i)}'", raw, 1)
    return text.encode("utf-8", "surrogatepass")


def run_cli(argv) -> tuple[int, str, str]:
    """``isolab argv`` in this process: (exit status, stdout, stderr); an exception escaping is a failure."""
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        try:
            status = main(argv)
        except SystemExit as exc:  # argparse
            status = exc.code if isinstance(exc.code, int) else 1
    return status, out.getvalue(), err.getvalue()


def non_finite_in_json(text: str) -> str:
    """"" when ``text`` is JSON without NaN, Infinity or null numbers, else what was found."""
    found = []
    doc = json.loads(text, parse_constant=lambda c: found.append(c))
    if found:
        return f"{found[0]} in the JSON"
    nulls = [p for p, v in _paths(doc) if v is None or (isinstance(v, float) and not math.isfinite(v))]
    return f"null at {nulls[0]}" if nulls else ""


def check_run(status: int, out: str, err: str, json_expected: bool = True) -> None:
    """The property: exit 0 with finite JSON, or exit 2 with a message naming a key path; nothing else."""
    assert "Traceback" not in err, err[-2000:]
    assert status in (0, 2), f"exit {status}: {err[-1000:]}"
    if status == 0:
        if json_expected:
            bad = non_finite_in_json(out)
            assert not bad, bad
    else:
        assert err.startswith("isolab: error: "), err[:500]
        assert KEY_PATH.match(first_problem(err)), f"no key path in: {err[:800]}"
        assert len(err) < 40_000, f"a message of {len(err)} characters"
