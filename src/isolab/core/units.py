"""Unit constants and the display-unit systems (the one place that defines them).

The core computes in SI; files and reports use mm, deg, N/m, kg (the keys carry their
unit); the GUI can show lengths, stiffness, forces and masses in another system. A
value in SI times :attr:`DisplayUnit.per_si` is the value in that unit:

.. math::

    v_\\text{shown} = v_\\text{SI} \\cdot \\text{per\\_si}

US customary units are exact by definition: 1 in = 0.0254 m, 1 lb = 0.45359237 kg,
1 lbf = 1 lb · 9.80665 m/s².
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = [
    "M_PER_MM", "MM_PER_M", "RAD_PER_DEG", "DEG_PER_RAD", "STANDARD_GRAVITY",
    "M_PER_IN", "KG_PER_LB", "N_PER_LBF",
    "DisplayUnit", "UnitSystem", "UNIT_SYSTEMS", "DEFAULT_UNIT_SYSTEM", "FILE_UNITS", "QUANTITY_KINDS",
]

M_PER_MM = 1e-3
MM_PER_M = 1e3
RAD_PER_DEG = math.pi / 180.0
DEG_PER_RAD = 180.0 / math.pi
#: standard gravity [m/s²] (1 g)
STANDARD_GRAVITY = 9.80665
M_PER_IN = 0.0254
KG_PER_LB = 0.45359237
N_PER_LBF = KG_PER_LB * STANDARD_GRAVITY

#: the kinds of quantity a display-unit system converts
QUANTITY_KINDS = ("length", "stiffness", "force", "mass", "inertia")


@dataclass(frozen=True)
class DisplayUnit:
    """A unit to show a quantity in: its symbol and how many of it make one SI unit."""

    symbol: str
    per_si: float

    def from_si(self, value):
        return value * self.per_si

    def to_si(self, value):
        return value / self.per_si


@dataclass(frozen=True)
class UnitSystem:
    """One choice of display units: a :class:`DisplayUnit` per kind of quantity."""

    key: str
    label: str
    length: DisplayUnit
    stiffness: DisplayUnit
    force: DisplayUnit
    mass: DisplayUnit
    inertia: DisplayUnit

    def unit(self, kind: str) -> DisplayUnit:
        if kind not in QUANTITY_KINDS:
            raise KeyError(f"unknown kind of quantity {kind!r}; expected one of {', '.join(QUANTITY_KINDS)}")
        return getattr(self, kind)


_MM = DisplayUnit("mm", MM_PER_M)
_N_PER_M = DisplayUnit("N/m", 1.0)
_N = DisplayUnit("N", 1.0)
_KG = DisplayUnit("kg", 1.0)
_KGM2 = DisplayUnit("kg·m²", 1.0)

#: the units of the project file keys (``_mm``, ``_n_per_m``, ``_kg``, ``_kgm2``)
FILE_UNITS = UnitSystem("si", "SI: mm, N/m, kg", _MM, _N_PER_M, _N, _KG, _KGM2)

#: key -> UnitSystem, in menu order
UNIT_SYSTEMS = {
    "si": FILE_UNITS,
    "si_n_per_mm": UnitSystem("si_n_per_mm", "SI: mm, N/mm, kg", _MM, DisplayUnit("N/mm", M_PER_MM), _N, _KG, _KGM2),
    "us": UnitSystem("us", "US: in, lbf/in, lb", DisplayUnit("in", 1.0 / M_PER_IN),
                     DisplayUnit("lbf/in", M_PER_IN / N_PER_LBF), DisplayUnit("lbf", 1.0 / N_PER_LBF),
                     DisplayUnit("lb", 1.0 / KG_PER_LB), DisplayUnit("lb·in²", 1.0 / (KG_PER_LB * M_PER_IN ** 2))),
}
DEFAULT_UNIT_SYSTEM = "si"
