"""CSV import and export of tabulated shock time histories (``pulse: table``).

A file has a header row with units and one ``[t, a]`` row per sample:

.. code-block:: text

    time [s],acceleration [g]
    0,0
    0.002,8
    0.005,3

Reading also accepts ``time [ms]`` (converted to s), ``acceleration [m/s^2]``
(converted to g with 1 g = 9.80665 m/s²), the project-file names ``t_s`` / ``a_g``
and ``time_s`` / ``acceleration_g``, and — as the PSD and tone files of
:mod:`isolab.io.profile_csv` — ``;`` or tab separators (then ``0,05`` is 0.05),
``#`` comment lines and a UTF-8 byte-order mark. Every problem names its row (the
line number in the file) and column: a non-numeric cell, a time that does not
increase, a negative first time. The rows are the ``time_history`` of a table pulse:
zero before the first and after the last row (see :mod:`isolab.core.pulses`).
"""

from __future__ import annotations

import re

import numpy as np

from ..core.errors import ModelError
from ..core.pulses import ShockPulse
from ..core.units import S_PER_MS, STANDARD_GRAVITY
from .profile_csv import CsvError, _cells, _fmt, _looks_numeric, _number, _read, _rows, _write, _write_rows
from .schema import shown

__all__ = [
    "TIME_HISTORY_HEADER",
    "time_history_from_csv",
    "time_history_to_csv",
    "read_time_history_csv",
    "write_time_history_csv",
    "pulse_from_csv",
    "pulse_time_history",
]

TIME = "time [s]"
ACCELERATION = "acceleration [g]"
TIME_HISTORY_HEADER = (TIME, ACCELERATION)
_EXPECTED = f"'{TIME},{ACCELERATION}'"
#: accepted column names -> canonical column, and the unit a bare key name implies
_NAMES = {"time": TIME, "t": TIME, "time_s": TIME, "t_s": TIME, "time_ms": TIME,
          "acceleration": ACCELERATION, "accel": ACCELERATION, "a": ACCELERATION, "acceleration_g": ACCELERATION,
          "a_g": ACCELERATION}
_KEY_UNITS = {"time_s": "s", "t_s": "s", "time_ms": "ms", "acceleration_g": "g", "a_g": "g"}
#: unit -> factor to the core unit (s, g)
_FACTORS = {TIME: {"s": 1.0, "ms": S_PER_MS},
            ACCELERATION: {"g": 1.0, "m/s^2": 1 / STANDARD_GRAVITY, "m/s2": 1 / STANDARD_GRAVITY}}


def _column(cell, source, row, index):
    raw = cell.strip()
    norm = raw.lower().replace("²", "^2").replace(" ", "")
    m = re.fullmatch(r"([a-z_]+)(?:[\[(](.*)[\])])?", norm)
    if not m or m.group(1) not in _NAMES:
        raise CsvError(f"{source}: row {row}, column {index + 1}: header {shown(raw)} not understood; "
                       f"expected a header row like {_EXPECTED}")
    canonical = _NAMES[m.group(1)]
    unit = m.group(2) if m.group(2) is not None else _KEY_UNITS.get(m.group(1))
    if unit is None:
        raise CsvError(f"{source}: row {row}, column {index + 1}: header {shown(raw)} needs its unit; "
                       f"expected {canonical!r}")
    if unit not in _FACTORS[canonical]:
        raise CsvError(f"{source}: row {row}, column {index + 1}: header {shown(raw)} has an unknown unit; "
                       f"expected one of {', '.join(_FACTORS[canonical])}")
    return canonical, _FACTORS[canonical][unit]


def time_history_from_csv(text: str, source: str = "time history") -> list:
    """Parse a time history into rows ``[[t_s, a_g], ...]`` (times increasing from >= 0)."""
    rows, delimiter = _rows(text, source)
    if not rows:
        raise CsvError(f"{source}: the file is empty; expected a header row like {_EXPECTED}")
    n, cells = rows[0]
    while cells and cells[-1] == "":
        cells = cells[:-1]
    if cells and _looks_numeric(cells[0]):
        raise CsvError(f"{source}: row {n}: expected a header row like {_EXPECTED} (with units), "
                       f"got numbers {shown(','.join(cells))}")
    parsed = [_column(c, source, n, i) for i, c in enumerate(cells)]
    columns = [c for c, _ in parsed]
    for i, c in enumerate(columns):
        if columns.index(c) != i:
            raise CsvError(f"{source}: row {n}, column {i + 1}: column {c!r} appears twice")
    if set(columns) != {TIME, ACCELERATION}:
        raise CsvError(f"{source}: row {n}: expected the columns {_EXPECTED}, got {shown(','.join(cells))}")
    factor = dict(parsed)
    decimal_comma = delimiter != ","
    out: list = []
    for row, cells in rows[1:]:
        values = _cells(cells, columns, source, row)
        t = _number(values[TIME], source, row, TIME, decimal_comma) * factor[TIME]
        a = _number(values[ACCELERATION], source, row, ACCELERATION, decimal_comma) * factor[ACCELERATION]
        if not out and t < 0:
            raise CsvError(f"{source}: row {row}, column {TIME!r}: the first time must be >= 0 s, got {t:g} s")
        if out and t <= out[-1][0]:
            raise CsvError(f"{source}: row {row}, column {TIME!r}: times must increase, "
                           f"got {t:g} s after {out[-1][0]:g} s")
        out.append([t, a])
    if len(out) < 2:
        raise CsvError(f"{source}: expected at least 2 rows below the header, got {len(out)}")
    return out


def pulse_from_csv(text: str, name: str, source: str = "time history", peak_g=None,
                   where: str = "shock pulse") -> ShockPulse:
    """A table :class:`~isolab.core.pulses.ShockPulse` from CSV text (``peak_g`` scales it)."""
    rows = time_history_from_csv(text, source)
    try:
        return ShockPulse(name, "table", peak_g=peak_g, time_history=np.array(rows), where=where)
    except ModelError as exc:
        raise CsvError(f"{source}: {exc}") from None


def read_time_history_csv(path) -> list:
    """Read a time history ``[[t_s, a_g], ...]`` from a CSV file."""
    return time_history_from_csv(_read(path), str(path))


def pulse_time_history(pulse: ShockPulse, samples: int = 201) -> np.ndarray:
    """(M, 2) rows ``[t_s, a_g]`` of a pulse as a table: the breakpoints of a piecewise-linear
    shape (exact), a half-sine sampled at ``samples`` points."""
    if pulse.time_history is not None:
        return pulse.time_history
    if pulse.kind == "half_sine":  # not piecewise linear: sampled
        t = np.linspace(0.0, pulse.duration_s, samples)
        a = pulse.peak_g * np.sin(np.pi * t / pulse.duration_s)
        a[-1] = 0.0
        return np.column_stack([t, a])
    # piecewise linear: the breakpoints reproduce the shape exactly (a table is zero outside its rows)
    t = pulse.breakpoints_s()
    seg = pulse.segments(pulse.duration_s)
    a = np.append(seg.acceleration_g(t[:-1]), 0.0)
    left = seg.start_g[-1] + seg.slope_g_per_s[-1] * (t[-1] - seg.nodes_s[-2])  # value just before the end
    a[-1] = left
    return np.column_stack([t, a])


def time_history_to_csv(history, samples: int = 201) -> str:
    """CSV text of a time history (rows ``[[t_s, a_g], ...]`` or a ShockPulse).

    A piecewise-linear pulse is written as its breakpoints (exact as a table); a
    half-sine is sampled at ``samples`` points (a table cannot hold a sine exactly).
    """
    rows = pulse_time_history(history, samples) if isinstance(history, ShockPulse) else np.asarray(history, dtype=float)
    if rows.ndim != 2 or rows.shape[1] != 2:
        raise ValueError(f"history: expected rows [t_s, a_g], got an array of shape {rows.shape}")
    return _write_rows(TIME_HISTORY_HEADER, [(_fmt(t), _fmt(a)) for t, a in rows])


def write_time_history_csv(history, path, samples: int = 201):
    """Write a time history (rows or a ShockPulse) as CSV (atomically)."""
    return _write(path, time_history_to_csv(history, samples))
