"""Units: the conversion constants and the display-unit systems, written once.

The core computes in SI (m, kg, N, rad, s); files and people use mm, degrees and g
(SPEC §1), and US vendors publish in, lbf/in and lb. Every conversion in isolab reads
its factor from here, so ``value_mm = value_m * MM_PER_M`` and never ``* 1e3``.

A :class:`DisplayUnit` converts one kind of quantity between SI and what a person
reads; :data:`UNIT_SYSTEMS` groups them (the GUI's unit choice). Project files always
keep their unit-suffixed SI/mm keys whatever the display system.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = [
    "M_PER_MM", "MM_PER_M", "RAD_PER_DEG", "DEG_PER_RAD", "S_PER_MS", "MS_PER_S", "STANDARD_GRAVITY",
    "M_PER_INCH", "N_PER_LBF", "KG_PER_LB", "DisplayUnit", "QUANTITY_KINDS", "UNIT_SYSTEMS",
    "DEFAULT_UNIT_SYSTEM", "display_unit", "UNIT_FACTORS", "si_per_unit", "unit_per_si",
]

#: metres per millimetre and millimetres per metre
M_PER_MM = 1e-3
MM_PER_M = 1e3
#: radians per degree and degrees per radian
RAD_PER_DEG = math.pi / 180.0
DEG_PER_RAD = 180.0 / math.pi
#: seconds per millisecond and milliseconds per second
S_PER_MS = 1e-3
MS_PER_S = 1e3
#: standard gravity [m/s²]: 1 g in every acceleration conversion (SPEC §1)
STANDARD_GRAVITY = 9.80665
#: exact definitions of the US customary units (NIST SP 811)
M_PER_INCH = 0.0254
N_PER_LBF = 4.4482216152605
KG_PER_LB = 0.45359237


#: the units of project files and reports (ASCII symbols) -> (SI per unit, units per SI);
#: a value in the file is ``si * units_per_si``; both factors are written out so that
#: conversions in either direction are the exact products the file keys imply
UNIT_FACTORS = {
    "mm": (M_PER_MM, MM_PER_M),
    "mm-rms": (M_PER_MM, MM_PER_M),
    "deg": (RAD_PER_DEG, DEG_PER_RAD),
    "m": (1.0, 1.0),
    "rad": (1.0, 1.0),
    "Hz": (1.0, 1.0),
    "g": (1.0, 1.0),
    "g-rms": (1.0, 1.0),
    "g^2/Hz": (1.0, 1.0),
    "N": (1.0, 1.0),
    "N/m": (1.0, 1.0),
    "kg": (1.0, 1.0),
    "s": (1.0, 1.0),
    "ms": (S_PER_MS, MS_PER_S),
    "%": (1.0, 1.0),
    "degC": (1.0, 1.0),
    "-": (1.0, 1.0),
}


def si_per_unit(symbol: str) -> float:
    """SI units per one ``symbol`` (a key of :data:`UNIT_FACTORS`): ``si = value * si_per_unit``."""
    return _factors(symbol)[0]


def unit_per_si(symbol: str) -> float:
    """``symbol`` units per SI unit: ``value = si * unit_per_si``."""
    return _factors(symbol)[1]


def _factors(symbol):
    try:
        return UNIT_FACTORS[symbol]
    except KeyError:
        raise KeyError(f"unknown unit {symbol!r}; expected one of {', '.join(UNIT_FACTORS)}") from None


@dataclass(frozen=True)
class DisplayUnit:
    """How one kind of quantity is shown: ``display = si * per_si``.

    Attributes
    ----------
    symbol : str — as printed, e.g. ``"mm"``, ``"lbf/in"``
    per_si : float — display units per SI unit
    """

    symbol: str
    per_si: float

    def from_si(self, value):
        """SI value(s) in this unit."""
        return value * self.per_si

    def to_si(self, value):
        """Value(s) in this unit back to SI."""
        return value / self.per_si


#: quantity kind -> its SI unit (what the core computes in)
QUANTITY_KINDS = {
    "length": "m",
    "stiffness": "N/m",
    "force": "N",
    "mass": "kg",
    "inertia": "kg·m²",
    "angle": "rad",
    "frequency": "Hz",
    "acceleration": "m/s²",
}

_SI = {
    "length": DisplayUnit("mm", MM_PER_M),
    "stiffness": DisplayUnit("N/m", 1.0),
    "force": DisplayUnit("N", 1.0),
    "mass": DisplayUnit("kg", 1.0),
    "inertia": DisplayUnit("kg·m²", 1.0),
    "angle": DisplayUnit("deg", DEG_PER_RAD),
    "frequency": DisplayUnit("Hz", 1.0),
    "acceleration": DisplayUnit("g", 1.0 / STANDARD_GRAVITY),
}

#: display-unit systems: name -> {quantity kind: DisplayUnit}
UNIT_SYSTEMS = {
    "SI": dict(_SI),
    "SI (N/mm)": {**_SI, "stiffness": DisplayUnit("N/mm", M_PER_MM)},
    "US": {
        **_SI,
        "length": DisplayUnit("in", 1.0 / M_PER_INCH),
        "stiffness": DisplayUnit("lbf/in", M_PER_INCH / N_PER_LBF),
        "force": DisplayUnit("lbf", 1.0 / N_PER_LBF),
        "mass": DisplayUnit("lb", 1.0 / KG_PER_LB),
        "inertia": DisplayUnit("lb·in²", 1.0 / (KG_PER_LB * M_PER_INCH**2)),
    },
}
DEFAULT_UNIT_SYSTEM = "SI"


def display_unit(kind: str, system: str = DEFAULT_UNIT_SYSTEM) -> DisplayUnit:
    """The :class:`DisplayUnit` of a quantity kind (:data:`QUANTITY_KINDS`) in a unit system."""
    try:
        units = UNIT_SYSTEMS[system]
    except KeyError:
        raise KeyError(f"unknown unit system {system!r}; expected one of {', '.join(UNIT_SYSTEMS)}") from None
    try:
        return units[kind]
    except KeyError:
        raise KeyError(f"unknown quantity kind {kind!r}; expected one of {', '.join(QUANTITY_KINDS)}") from None
