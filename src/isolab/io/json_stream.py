"""Strict JSON written piece by piece: large numpy arrays never become one big Python list or string.

:func:`iter_json` yields the text of a document made of dicts, lists, numbers, text,
booleans, None and numpy arrays; a non-finite number raises
:class:`~isolab.io.results_json.NonFiniteJsonError` naming its key path (as
:func:`isolab.io.results_json.to_json_text` does), or with ``non_finite="null"`` becomes
``null`` (a document where NaN means "no value", e.g. statistics of no valid sample). Objects and lists are indented;
an array's innermost rows are written on one line each. Numbers are written as
``json.dumps`` writes them (``repr`` of the float), so the values read back exactly.
"""

from __future__ import annotations

import json
import math
import sys

import numpy as np

from .atomic import open_atomically

__all__ = ["iter_json", "write_json"]

#: numbers formatted per piece of text (bounds the memory of one piece)
_PIECE_NUMBERS = 2**16


def _number(x, non_finite: str, path: str) -> str:
    if isinstance(x, (bool, np.bool_)):
        return "true" if x else "false"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    x = float(x)
    if math.isfinite(x):
        return repr(x)
    return _non_finite(x, non_finite, path)


def _non_finite(x: float, non_finite: str, path: str) -> str:
    if non_finite == "null":
        return "null"
    from .results_json import NonFiniteJsonError

    raise NonFiniteJsonError(f"{path or '(top level)'}: {x} is not a finite number; JSON refuses it")


def _row(values: np.ndarray, non_finite: str, path: str, start: int = 0) -> str:
    """A 1-D array as a JSON list on one line."""
    if values.dtype == bool:
        return "[" + ", ".join("true" if v else "false" for v in values.tolist()) + "]"
    if np.issubdtype(values.dtype, np.integer):
        return "[" + ", ".join(str(v) for v in values.tolist()) + "]"
    values = values.astype(float)
    bad = ~np.isfinite(values)
    if non_finite != "null" and bad.any():
        i = int(np.argmax(bad))
        _non_finite(float(values[i]), non_finite, f"{path}[{start + i}]")
    return "[" + ", ".join(repr(v) if math.isfinite(v) else "null" for v in values.tolist()) + "]"


def _array(a: np.ndarray, level: int, indent: int, non_finite: str, path: str):
    if a.ndim == 0:
        yield _number(a.item(), non_finite, path)
        return
    if a.ndim == 1:
        if a.size <= _PIECE_NUMBERS:
            yield _row(a, non_finite, path)
            return
        yield "["
        for i in range(0, a.size, _PIECE_NUMBERS):
            yield ("" if i == 0 else ", ") + _row(a[i: i + _PIECE_NUMBERS], non_finite, path, i)[1:-1]
        yield "]"
        return
    if a.shape[0] == 0:
        yield "[]"
        return
    pad = "\n" + " " * (indent * (level + 1))
    yield "["
    for i in range(a.shape[0]):
        yield ("," if i else "") + pad
        yield from _array(a[i], level + 1, indent, non_finite, f"{path}[{i}]")
    yield "\n" + " " * (indent * level) + "]"


def iter_json(obj, indent: int = 2, level: int = 0, non_finite: str = "error", path: str = ""):
    """Pieces of the JSON text of ``obj`` (see the module docstring)."""
    if isinstance(obj, np.ndarray):
        yield from _array(obj, level, indent, non_finite, path)
    elif isinstance(obj, dict):
        if not obj:
            yield "{}"
            return
        pad = "\n" + " " * (indent * (level + 1))
        yield "{"
        for i, (key, value) in enumerate(obj.items()):
            yield ("," if i else "") + pad + json.dumps(str(key)) + ": "
            yield from iter_json(value, indent, level + 1, non_finite, f"{path}.{key}" if path else str(key))
        yield "\n" + " " * (indent * level) + "}"
    elif isinstance(obj, (list, tuple)):
        if not obj:
            yield "[]"
            return
        pad = "\n" + " " * (indent * (level + 1))
        yield "["
        for i, value in enumerate(obj):
            yield ("," if i else "") + pad
            yield from iter_json(value, indent, level + 1, non_finite, f"{path}[{i}]")
        yield "\n" + " " * (indent * level) + "]"
    elif obj is None:
        yield "null"
    elif isinstance(obj, str):
        yield json.dumps(obj)
    elif isinstance(obj, (bool, int, float, np.generic)):
        yield _number(obj, non_finite, path)
    else:
        raise TypeError(f"JSON: cannot write a {type(obj).__name__}")


def write_json(target, doc, what: str = "--json", non_finite: str = "error") -> None:
    """Write ``doc`` as JSON to ``target`` ('-' = standard output), streamed; files atomically.

    ``non_finite``: see :func:`iter_json`. A refused number stops the writing before the file
    is replaced (the old file stays); on standard output the text stops there."""
    if target == "-":
        for piece in iter_json(doc, non_finite=non_finite):
            sys.stdout.write(piece)
        sys.stdout.write("\n")
        sys.stdout.flush()
        return
    with open_atomically(target, what) as fh:
        buffer, size = [], 0
        for piece in iter_json(doc, non_finite=non_finite):
            buffer.append(piece)
            size += len(piece)
            if size > 2**20:
                fh.write("".join(buffer).encode("utf-8"))
                buffer, size = [], 0
        buffer.append("\n")
        fh.write("".join(buffer).encode("utf-8"))
