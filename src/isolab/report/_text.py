"""Number and unit text shared by the PDF and CSV reports.

Units are written in ASCII in the tables (``g^2/Hz``, ``kg m^2``) so that CSV headers
survive any spreadsheet; :func:`pretty` turns them into typographic text for the PDF.
"""

from __future__ import annotations

import math
import re

__all__ = ["format_number", "csv_number", "pretty", "ZERO_BELOW"]

#: |x| below this (in the display unit) prints as 0 in the PDF: numerical noise
ZERO_BELOW = {
    "mm": 1e-9, "mm-rms": 1e-9, "deg": 1e-9, "N": 1e-9, "N-rms": 1e-9,
    "g": 1e-12, "g-rms": 1e-12, "mm^2/Hz": 1e-18, "g^2/Hz": 1e-18, "%": 1e-9, "-": 1e-12,
}

_PRETTY = (
    (re.compile(r"\^2\b"), "²"),
    (re.compile(r"\^3\b"), "³"),
    (re.compile(r"\bkg m²"), "kg·m²"),
    (re.compile(r"\b3-sigma\b"), "3σ"),
    (re.compile(r"\bsigma\b"), "σ"),
    (re.compile(r"\beta\b"), "η"),
    (re.compile(r"\bdegC\b"), "°C"),
)


def pretty(text: str) -> str:
    """Typographic form of an ASCII unit or header (``g^2/Hz`` -> ``g²/Hz``, ``eta`` -> ``η``).

    Only for text isolab writes (units, headers, notes): whole words are replaced, but
    user text (names, descriptions) is never passed through it.
    """
    for pattern, replacement in _PRETTY:
        text = pattern.sub(replacement, text)
    return text


def format_number(value, fmt: str = ".5g", zero: float = 0.0) -> str:
    """A number for a printed table: ``fmt`` spec, no ``-0``, noise below ``zero`` as 0.

    Non-numbers are returned as text; NaN prints as ``n/a``, infinities as ``inf``.
    """
    if value is None:
        return ""
    if isinstance(value, str):
        return value
    if isinstance(value, bool):
        return "yes" if value else "no"
    try:
        x = float(value)
    except (TypeError, ValueError):
        return str(value)
    if math.isnan(x):
        return "n/a"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    if abs(x) < zero:
        x = 0.0
    text = format(x, fmt)
    if text.startswith("-") and float(text) == 0:
        text = text[1:]
    return text


def csv_number(value) -> str:
    """Full precision (round-trips exactly); text stays text; None is empty."""
    if value is None:
        return ""
    if isinstance(value, str):
        return value
    if isinstance(value, bool):
        return "1" if value else "0"
    if isinstance(value, int):
        return str(value)
    try:
        x = float(value)
    except (TypeError, ValueError):
        return str(value)
    if math.isnan(x):
        return "nan"
    return repr(x)
