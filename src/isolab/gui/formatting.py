"""Numbers as an engineer reads them: input values as typed, results to 5 significant
digits without needless exponents, numerical noise as 0, margins that stay readable.

- :func:`fmt` — an input value (up to 10 significant digits, as the user typed it);
- :func:`fmt_num` — a result (``10342.018`` -> ``10342``, ``123456.7`` -> ``123457``,
  ``3.16e-13`` deg with ``zero=1e-9`` -> ``0``);
- :func:`fmt_margin` — a limit margin: ``+12.3 %``, or the ratio to the limit when it is
  far beyond (``109× limit`` instead of ``+10866 %``);
- :func:`noise_floor` — the |value| below which a result in a unit is noise.
"""

from __future__ import annotations

import math

from ..core.units import M_PER_INCH, M_PER_MM, N_PER_LBF
from ..report._text import ZERO_BELOW as _REPORT_ZERO

__all__ = ["fmt", "fmt_num", "fmt_margin", "noise_floor", "ZERO_BELOW"]

#: |x| below this (in the display unit) is numerical noise and shows as 0: the report's
#: thresholds, and the same ones for the US display units
ZERO_BELOW = {
    **{k.replace("^2", "²"): v for k, v in _REPORT_ZERO.items()},
    "in": _REPORT_ZERO["mm"] * M_PER_MM / M_PER_INCH, "in-rms": _REPORT_ZERO["mm"] * M_PER_MM / M_PER_INCH,
    "lbf": _REPORT_ZERO["N"] / N_PER_LBF, "lbf-rms": _REPORT_ZERO["N"] / N_PER_LBF,
}


def noise_floor(unit: str) -> float:
    """The |value| in ``unit`` below which a result is rounding noise (0 when unknown)."""
    return ZERO_BELOW.get(unit.replace("^2", "²"), 0.0)


def fmt(value) -> str:
    """A number as the user typed it: up to 10 significant digits, no trailing zeros."""
    if value is None:
        return ""
    v = float(value)
    if v == 0:
        return "0"
    return f"{v:.10g}"


def fmt_num(value, spec=".5g", zero: float = 0.0) -> str:
    """A result for a table or label.

    ``spec`` ``".Ng"`` gives N significant digits, written without an exponent from
    0.001 up to 10⁷ (an integer part never loses digits: 123456.7 -> 123457);
    any other spec is used as is. Values with |value| < ``zero`` print as 0; no
    ``-0``; ``—`` for not-a-number.
    """
    v = float(value)
    if not math.isfinite(v):
        return "—"
    if abs(v) < zero:
        v = 0.0
    if spec.endswith("g") and spec[1:-1].isdigit() and spec.startswith("."):
        digits = int(spec[1:-1])
        a = abs(v)
        if a == 0:
            text = "0"
        elif 1e-3 <= a < 1e7:
            exp = math.floor(math.log10(a))
            decimals = max(digits - 1 - exp, 0)
            text = f"{v:.{decimals}f}"
            if "." in text:
                text = text.rstrip("0").rstrip(".")
        else:
            text = format(v, spec)
    else:
        text = format(v, spec)
    try:
        if text.startswith("-") and float(text) == 0:
            text = text[1:]
    except ValueError:
        pass
    return text


def fmt_margin(margin: float) -> str:
    """A limit margin (fraction of the limit still free; negative = violated).

    Up to ±1000 % it reads as a signed percentage; beyond, as the ratio of the value
    to the limit (a first natural frequency 110 times its 0.1 Hz limit is ``110× limit``,
    not ``+10866 %``).
    """
    m = float(margin)
    if not math.isfinite(m):
        return "—"
    if abs(m) < 10:
        text = f"{100 * m:+.1f} %"
        return "0.0 %" if text in ("+0.0 %", "-0.0 %") else text
    # only a lower limit has margins above +1 (value/limit = 1 + m), only an upper
    # limit margins below -1 (value/limit = 1 - m)
    return f"{fmt_num(1 + m if m > 0 else 1 - m, '.3g')}× limit"
