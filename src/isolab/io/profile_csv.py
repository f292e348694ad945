"""CSV import and export of PSD tables and sine-tone lists.

Files carry a header row with units; these are written and read:

.. code-block:: text

    frequency [Hz],psd [g^2/Hz]          frequency [Hz],acceleration [g],label
    15,0.003                             8.1,0.27,main rotor 1P
    64.6,0.003                           32.4,1.75,main rotor 4P

A tone list has an ``acceleration [g]`` or a ``displacement [mm]`` column, or both
(each row then fills exactly one), and an optional ``label`` column. Reading also
accepts ``g²/Hz`` for ``g^2/Hz``, units in ``( )``, the project-file key names
(``frequency_hz``, ``psd_g2_per_hz``, ``acceleration_g``, ``displacement_mm``),
``;`` or tab as separator (then ``0,05`` is read as 0.05), ``#`` comment lines and a
UTF-8 byte-order mark. Every problem is reported with its row (the line number in
the file) and column: a non-numeric cell, a frequency that does not increase, a
negative level.
"""

from __future__ import annotations

import csv
import io
import math
import re
from pathlib import Path

import numpy as np
from pydantic import ValidationError

from ..core.errors import IsolabError
from ..core.excitation import Tone
from ..core.psd import AccelerationPsd
from ..core.units import MM_PER_M
from .atomic import write_text_atomically
from .schema import ToneModel, shown

__all__ = [
    "CsvError",
    "PSD_HEADER",
    "psd_to_csv",
    "psd_from_csv",
    "read_psd_csv",
    "write_psd_csv",
    "tones_to_csv",
    "tones_from_csv",
    "read_tones_csv",
    "write_tones_csv",
]

FREQUENCY = "frequency [Hz]"
PSD = "psd [g^2/Hz]"
ACCELERATION = "acceleration [g]"
DISPLACEMENT = "displacement [mm]"
LABEL = "label"
PSD_HEADER = (FREQUENCY, PSD)

#: accepted column names (lower case, no spaces) -> canonical column
_NAMES = {
    "frequency": FREQUENCY, "freq": FREQUENCY, "f": FREQUENCY, "frequency_hz": FREQUENCY,
    "psd": PSD, "level": PSD, "psd_g2_per_hz": PSD,
    "acceleration": ACCELERATION, "amplitude": ACCELERATION, "acceleration_g": ACCELERATION,
    "displacement": DISPLACEMENT, "displacement_mm": DISPLACEMENT,
    "label": LABEL, "name": LABEL, "source": LABEL,
}
#: canonical column -> accepted units (normalised)
_UNITS = {
    FREQUENCY: {"hz"},
    PSD: {"g^2/hz", "g2/hz", "g**2/hz"},
    ACCELERATION: {"g"},
    DISPLACEMENT: {"mm"},
    LABEL: {""},
}
_KEY_UNITS = {"frequency_hz": "hz", "psd_g2_per_hz": "g^2/hz", "acceleration_g": "g", "displacement_mm": "mm"}


class CsvError(IsolabError, ValueError):
    """A CSV file cannot be read; the message names the file, row and column."""


# --------------------------------------------------------------------------- reading


#: the longest cell of a CSV file (Python's csv module refuses longer ones)
MAX_CELL_CHARS = 131072


def _rows(text: str, source: str = "CSV file"):
    """(line number, cells) of the non-empty, non-comment lines, and the delimiter (CsvError naming the
    row for a line the csv module cannot split: a NUL character, an over-long cell)."""
    lines = [(i + 1, line) for i, line in enumerate(text.removeprefix("\ufeff").splitlines())]
    content = [(n, line) for n, line in lines if line.strip() and not line.lstrip().startswith("#")]
    if not content:
        return [], ","
    head = content[0][1]
    delimiter = "\t" if "\t" in head else ";" if head.count(";") > head.count(",") else ","
    out = []
    for n, line in content:
        if "\x00" in line:
            raise CsvError(f"{source}: row {n}: a NUL character (the file is not a text CSV file)")
        if len(line) > MAX_CELL_CHARS:
            raise CsvError(f"{source}: row {n}: a line of {len(line)} characters, more than {MAX_CELL_CHARS}")
        try:
            cells = next(csv.reader([line], delimiter=delimiter), [])
        except csv.Error as exc:
            raise CsvError(f"{source}: row {n}: cannot be split into cells ({exc})") from None
        out.append((n, [c.strip() for c in cells]))
    return out, delimiter


def _column(cell: str, source: str, row: int, index: int, expected: str) -> str:
    raw = cell.strip()
    norm = raw.lower().replace("²", "^2").replace(" ", "")
    m = re.fullmatch(r"([a-z_0-9]+)(?:[\[(](.*)[\])])?", norm)
    if not m or m.group(1) not in _NAMES:
        raise CsvError(f"{source}: row {row}, column {index + 1}: header {shown(raw)} not understood; "
                       f"expected a header row like {expected}")
    name, unit = m.group(1), m.group(2)
    canonical = _NAMES[name]
    if unit is None:
        unit = _KEY_UNITS.get(name, "" if canonical == LABEL else None)
    if unit is None:
        raise CsvError(f"{source}: row {row}, column {index + 1}: header {shown(raw)} needs its unit; "
                       f"expected {canonical!r}")
    if unit not in _UNITS[canonical]:
        raise CsvError(f"{source}: row {row}, column {index + 1}: header {shown(raw)} has the wrong unit; "
                       f"expected {canonical!r}")
    return canonical


def _header(rows, source, allowed, expected):
    if not rows:
        raise CsvError(f"{source}: the file is empty; expected a header row like {expected}")
    n, cells = rows[0]
    while cells and cells[-1] == "":  # a trailing separator
        cells = cells[:-1]
    if cells and _looks_numeric(cells[0]):
        raise CsvError(f"{source}: row {n}: expected a header row like {expected} (with units), "
                       f"got numbers {shown(','.join(cells))}")
    columns = [_column(c, source, n, i, expected) for i, c in enumerate(cells)]
    for i, c in enumerate(columns):
        if c not in allowed:
            raise CsvError(f"{source}: row {n}, column {i + 1}: column {c!r} does not belong here; "
                           f"expected a header row like {expected}")
        if columns.index(c) != i:
            raise CsvError(f"{source}: row {n}, column {i + 1}: column {c!r} appears twice")
    return columns


def _looks_numeric(cell: str) -> bool:
    try:
        float(cell.replace(",", "."))
        return True
    except ValueError:
        return False


def _number(cell, source, row, column, decimal_comma):
    text = cell.strip()
    if decimal_comma:
        text = text.replace(",", ".")
    try:
        x = float(text)
    except ValueError:
        what = "an empty cell" if not text else shown(cell)
        raise CsvError(f"{source}: row {row}, column {column!r}: expected a number, got {what}") from None
    if not math.isfinite(x):
        raise CsvError(f"{source}: row {row}, column {column!r}: expected a finite number, got {shown(cell)}")
    return x


def _cells(cells, columns, source, row):
    if len(cells) != len(columns):
        # a trailing empty cell from a trailing separator is harmless
        while len(cells) > len(columns) and cells[-1] == "":
            cells = cells[:-1]
        if len(cells) != len(columns):
            raise CsvError(f"{source}: row {row}: expected {len(columns)} values ({', '.join(columns)}), "
                           f"got {len(cells)}")
    return dict(zip(columns, cells))


def psd_from_csv(text: str, source: str = "PSD table") -> AccelerationPsd:
    """Parse a PSD table (``frequency [Hz]``, ``psd [g^2/Hz]``) into an :class:`AccelerationPsd`."""
    rows, delimiter = _rows(text, source)
    expected = f"'{FREQUENCY},{PSD}'"
    columns = _header(rows, source, {FREQUENCY, PSD}, expected)
    if set(columns) != {FREQUENCY, PSD}:
        raise CsvError(f"{source}: row {rows[0][0]}: expected the columns {expected}, got {shown(','.join(columns))}")
    decimal_comma = delimiter != ","
    f: list[float] = []
    s: list[float] = []
    for n, cells in rows[1:]:
        values = _cells(cells, columns, source, n)
        fi = _number(values[FREQUENCY], source, n, FREQUENCY, decimal_comma)
        si = _number(values[PSD], source, n, PSD, decimal_comma)
        if fi <= 0:
            raise CsvError(f"{source}: row {n}, column {FREQUENCY!r}: frequency must be positive, got {fi:g}")
        if f and fi <= f[-1]:
            raise CsvError(f"{source}: row {n}, column {FREQUENCY!r}: frequencies must increase, "
                           f"got {fi:g} Hz after {f[-1]:g} Hz")
        if si < 0:
            raise CsvError(f"{source}: row {n}, column {PSD!r}: level must be non-negative, got {si:g}")
        f.append(fi)
        s.append(si)
    if len(f) < 2:
        raise CsvError(f"{source}: expected at least 2 rows of breakpoints, got {len(f)}")
    return AccelerationPsd(np.asarray(f), np.asarray(s), source)


def tones_from_csv(text: str, source: str = "tone list") -> list[ToneModel]:
    """Parse a tone list into project-file tones (:class:`~isolab.io.schema.ToneModel`).

    Frequencies must be positive and distinct (any order); amplitudes non-negative.
    """
    rows, delimiter = _rows(text, source)
    expected = f"'{FREQUENCY},{ACCELERATION},{LABEL}' or '{FREQUENCY},{DISPLACEMENT}'"
    columns = _header(rows, source, {FREQUENCY, ACCELERATION, DISPLACEMENT, LABEL}, expected)
    if FREQUENCY not in columns or not ({ACCELERATION, DISPLACEMENT} & set(columns)):
        raise CsvError(f"{source}: row {rows[0][0]}: expected the columns {expected}, got {shown(','.join(columns))}")
    decimal_comma = delimiter != ","
    tones: list[ToneModel] = []
    seen: dict[float, int] = {}
    for n, cells in rows[1:]:
        values = _cells(cells, columns, source, n)
        fi = _number(values[FREQUENCY], source, n, FREQUENCY, decimal_comma)
        if fi <= 0:
            raise CsvError(f"{source}: row {n}, column {FREQUENCY!r}: frequency must be positive, got {fi:g}")
        if fi in seen:
            raise CsvError(f"{source}: row {n}, column {FREQUENCY!r}: {fi:g} Hz is already listed in row {seen[fi]}")
        seen[fi] = n
        filled = [c for c in (ACCELERATION, DISPLACEMENT) if c in values and values[c] != ""]
        if len(filled) != 1:
            both = [c for c in (ACCELERATION, DISPLACEMENT) if c in values]
            raise CsvError(f"{source}: row {n}: give exactly one amplitude ({' or '.join(repr(c) for c in both)}), "
                           f"got {len(filled)}")
        col = filled[0]
        amp = _number(values[col], source, n, col, decimal_comma)
        if amp < 0:
            raise CsvError(f"{source}: row {n}, column {col!r}: amplitude must be non-negative, got {amp:g}")
        label = values.get(LABEL) or None
        amplitude = {"acceleration_g": amp} if col == ACCELERATION else {"displacement_mm": amp}
        try:
            tones.append(ToneModel(frequency_hz=fi, label=label, **amplitude))
        except ValidationError as exc:  # the project file's rules (e.g. the largest magnitude)
            err = exc.errors()[0]
            column = {"frequency_hz": FREQUENCY, "label": LABEL}.get(str(err["loc"][0]) if err["loc"] else "", col)
            message = str(err["msg"]).removeprefix("Value error, ")
            raise CsvError(f"{source}: row {n}, column {column!r}: {message}") from None
    if not tones:
        raise CsvError(f"{source}: expected at least one tone below the header")
    return tones


def read_psd_csv(path) -> AccelerationPsd:
    """Read a PSD table from a CSV file."""
    return psd_from_csv(_read(path), str(path))


def read_tones_csv(path) -> list[ToneModel]:
    """Read a tone list from a CSV file."""
    return tones_from_csv(_read(path), str(path))


def _read(path) -> str:
    try:
        return Path(path).read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise CsvError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise CsvError(f"{path}: cannot be read ({exc})") from None


# --------------------------------------------------------------------------- writing


def _fmt(x) -> str:
    return repr(float(x))  # shortest text that reads back to the same float


def _write_rows(header, rows) -> str:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(header)
    writer.writerows(rows)
    return buf.getvalue()


def psd_to_csv(psd) -> str:
    """CSV text of a PSD table (an AccelerationPsd or ``[[f, S], ...]``)."""
    if not isinstance(psd, AccelerationPsd):
        psd = AccelerationPsd.from_pairs(psd)
    return _write_rows(PSD_HEADER, [(_fmt(f), _fmt(s)) for f, s in zip(psd.frequencies_hz, psd.levels_g2_per_hz)])


def _tone_row(t):
    """(frequency_hz, acceleration_g or None, displacement_mm or None, label)."""
    if isinstance(t, ToneModel):
        return t.frequency_hz, t.acceleration_g, t.displacement_mm, t.label or ""
    if isinstance(t, Tone):
        if t.given_as == "displacement":
            return t.frequency_hz, None, t.displacement_m * MM_PER_M, ""
        return t.frequency_hz, t.acceleration_g, None, ""
    raise TypeError(f"expected ToneModel or Tone, got {type(t).__name__}")


def tones_to_csv(tones, labels=None) -> str:
    """CSV text of a tone list (ToneModel or core Tone items).

    Each tone is written the way it was given (acceleration or displacement); the
    ``displacement [mm]`` column appears only when a tone was given that way, the
    ``label`` column only when a tone has a label.
    """
    rows = [_tone_row(t) for t in tones]
    if labels is not None:
        labels = list(labels)
        if len(labels) != len(rows):
            raise ValueError(f"labels: expected {len(rows)} labels, got {len(labels)}")
        rows = [(f, a, d, lab or "") for (f, a, d, _), lab in zip(rows, labels)]
    has_acc = any(a is not None for _, a, _, _ in rows) or not rows
    has_disp = any(d is not None for _, _, d, _ in rows)
    has_label = any(lab for *_, lab in rows)
    header = [FREQUENCY] + ([ACCELERATION] if has_acc else []) + ([DISPLACEMENT] if has_disp else [])
    header += [LABEL] if has_label else []
    out = []
    for f, a, d, lab in rows:
        row = [_fmt(f)]
        if has_acc:
            row.append("" if a is None else _fmt(a))
        if has_disp:
            row.append("" if d is None else _fmt(d))
        if has_label:
            row.append(lab)
        out.append(row)
    return _write_rows(header, out)


def _write(path, text) -> Path:
    return write_text_atomically(path, text)


def write_psd_csv(psd, path) -> Path:
    """Write a PSD table as CSV (atomically)."""
    return _write(path, psd_to_csv(psd))


def write_tones_csv(tones, path, labels=None) -> Path:
    """Write a tone list as CSV (atomically)."""
    return _write(path, tones_to_csv(tones, labels))
