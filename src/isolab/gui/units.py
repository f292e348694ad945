"""Display units in the window: the file keeps mm, N/m, N, kg, kg·m²; fields, tables and
plots show the chosen :data:`isolab.core.units.UNIT_SYSTEMS` entry.

A displayed value is the file value times :meth:`DisplayUnits.factor`; a typed value
is divided by it before it is stored. Results in report tables are relabelled by
their unit text (``mm``, ``mm-rms``, ``N``, ``mm^2/Hz``...) with :meth:`DisplayUnits.for_unit`.
"""

from __future__ import annotations

from ..core.units import DEFAULT_UNIT_SYSTEM, UNIT_SYSTEMS, DisplayUnit

__all__ = ["DisplayUnits", "CONVERTED_KINDS", "FILE_SYSTEM"]

#: the kinds of quantity the window converts (angles, frequencies and accelerations keep
#: the file's deg, Hz and g in every system)
CONVERTED_KINDS = ("length", "stiffness", "force", "mass", "inertia")
#: the system whose units are those of the project file keys
FILE_SYSTEM = DEFAULT_UNIT_SYSTEM

#: result unit text -> (kind of quantity, power, suffix)
_RESULT_UNITS = {
    "mm": ("length", 1, ""), "mm-rms": ("length", 1, "-rms"), "mm^2/Hz": ("length", 2, "/Hz"),
    "mm²/Hz": ("length", 2, "/Hz"), "N": ("force", 1, ""), "N-rms": ("force", 1, "-rms"),
    "N/m": ("stiffness", 1, ""), "kg": ("mass", 1, ""), "kg m^2": ("inertia", 1, ""), "kg·m²": ("inertia", 1, ""),
}


class DisplayUnits:
    """One display-unit system, with the conversions from and to the file's units."""

    def __init__(self, key: str = DEFAULT_UNIT_SYSTEM):
        if key not in UNIT_SYSTEMS:
            key = DEFAULT_UNIT_SYSTEM
        self.key = key
        self.system: dict[str, DisplayUnit] = UNIT_SYSTEMS[key]

    @staticmethod
    def label_of(key: str) -> str:
        """``"US: in, lbf/in, lb"``: the menu text of a system."""
        s = UNIT_SYSTEMS[key]
        return f"{key}: {s['length'].symbol}, {s['stiffness'].symbol}, {s['mass'].symbol}"

    @property
    def label(self) -> str:
        return self.label_of(self.key)

    @property
    def is_file_units(self) -> bool:
        return all(self.factor(kind) == 1.0 for kind in CONVERTED_KINDS)

    def symbol(self, kind: str) -> str:
        return self.system[kind].symbol

    def factor(self, kind: str) -> float:
        """Display value per file value of this kind (1 for the file's own units)."""
        return self.system[kind].per_si / UNIT_SYSTEMS[FILE_SYSTEM][kind].per_si

    def show(self, kind: str | None, value: float) -> float:
        return value if kind is None else value * self.factor(kind)

    def store(self, kind: str | None, value: float) -> float:
        return value if kind is None else value / self.factor(kind)

    def for_unit(self, unit: str) -> tuple[str, float]:
        """(display unit text, factor) for a result given in ``unit`` (file units)."""
        spec = _RESULT_UNITS.get(unit)
        if spec is None:
            return unit, 1.0
        kind, power, suffix = spec
        sym = self.symbol(kind)
        if power == 2:
            return f"{sym}²{suffix}", self.factor(kind) ** 2
        return f"{sym}{suffix}", self.factor(kind)
