"""Strict JSON written piece by piece: large numpy arrays never become one big Python list or string.

:func:`iter_json` yields the text of a document made of dicts, lists, numbers, text,
booleans, None and numpy arrays; non-finite numbers become ``null`` (as
:func:`isolab.io.results_json.to_json_text` does). Objects and lists are indented;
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


def _number(x) -> str:
    if isinstance(x, (bool, np.bool_)):
        return "true" if x else "false"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    x = float(x)
    return repr(x) if math.isfinite(x) else "null"


def _row(values: np.ndarray) -> str:
    """A 1-D array as a JSON list on one line."""
    if values.dtype == bool:
        return "[" + ", ".join("true" if v else "false" for v in values.tolist()) + "]"
    if np.issubdtype(values.dtype, np.integer):
        return "[" + ", ".join(str(v) for v in values.tolist()) + "]"
    return "[" + ", ".join(repr(v) if math.isfinite(v) else "null" for v in values.astype(float).tolist()) + "]"


def _array(a: np.ndarray, level: int, indent: int):
    if a.ndim == 0:
        yield _number(a.item())
        return
    if a.ndim == 1:
        if a.size <= _PIECE_NUMBERS:
            yield _row(a)
            return
        yield "["
        for i in range(0, a.size, _PIECE_NUMBERS):
            yield ("" if i == 0 else ", ") + _row(a[i: i + _PIECE_NUMBERS])[1:-1]
        yield "]"
        return
    if a.shape[0] == 0:
        yield "[]"
        return
    pad = "\n" + " " * (indent * (level + 1))
    yield "["
    for i in range(a.shape[0]):
        yield ("," if i else "") + pad
        yield from _array(a[i], level + 1, indent)
    yield "\n" + " " * (indent * level) + "]"


def iter_json(obj, indent: int = 2, level: int = 0):
    """Pieces of the JSON text of ``obj`` (see the module docstring)."""
    if isinstance(obj, np.ndarray):
        yield from _array(obj, level, indent)
    elif isinstance(obj, dict):
        if not obj:
            yield "{}"
            return
        pad = "\n" + " " * (indent * (level + 1))
        yield "{"
        for i, (key, value) in enumerate(obj.items()):
            yield ("," if i else "") + pad + json.dumps(str(key)) + ": "
            yield from iter_json(value, indent, level + 1)
        yield "\n" + " " * (indent * level) + "}"
    elif isinstance(obj, (list, tuple)):
        if not obj:
            yield "[]"
            return
        pad = "\n" + " " * (indent * (level + 1))
        yield "["
        for i, value in enumerate(obj):
            yield ("," if i else "") + pad
            yield from iter_json(value, indent, level + 1)
        yield "\n" + " " * (indent * level) + "]"
    elif obj is None:
        yield "null"
    elif isinstance(obj, str):
        yield json.dumps(obj)
    elif isinstance(obj, (bool, int, float, np.generic)):
        yield _number(obj)
    else:
        raise TypeError(f"JSON: cannot write a {type(obj).__name__}")


def write_json(target, doc, what: str = "--json") -> None:
    """Write ``doc`` as JSON to ``target`` ('-' = standard output), streamed; files atomically."""
    if target == "-":
        for piece in iter_json(doc):
            sys.stdout.write(piece)
        sys.stdout.write("\n")
        sys.stdout.flush()
        return
    with open_atomically(target, what) as fh:
        buffer, size = [], 0
        for piece in iter_json(doc):
            buffer.append(piece)
            size += len(piece)
            if size > 2**20:
                fh.write("".join(buffer).encode("utf-8"))
                buffer, size = [], 0
        buffer.append("\n")
        fh.write("".join(buffer).encode("utf-8"))
