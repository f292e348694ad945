"""Isolator types: catalogue parts whose stiffness and damping depend on frequency and
temperature, and their ratings (SPEC §8).

The thesis' isolator (constant stiffness, constant loss factor) is the special case of
a type without a dynamic table. With a table, each own-axis spring of an isolator of
this type has the complex stiffness

.. math::

    k^*(f, T) = k_s(T)\\,\\rho(f\\,a_T)\\,\\bigl(1 + i\\,\\eta(f\\,a_T)\\bigr), \\qquad
    \\log_{10} a_T = -\\frac{C_1\\,(T - T_{ref})}{C_2 + T - T_{ref}} \\ \\text{(WLF)}

with ``k_s(T)`` the static stiffness at the reference temperature times the optional
static-factor table, ``ρ`` (storage stiffness / static stiffness) and ``η`` the dynamic
table at the reference temperature, interpolated linearly in ``log f`` and held
constant beyond its ends, and ``a_T`` the time–temperature shift (WLF, or a table of
``log10 a_T`` interpolated linearly in T and held at its ends). A colder part has
``a_T > 1``: it behaves as the reference part at a higher frequency.

Every value is SI (N/m, N, m, Hz) except temperatures, which are in °C as the files
have them. Messages name the field by its key path in the project file, e.g.
``isolator_types[1].dynamic.table[2].frequency_hz``; pass the type's own path as
``where``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from .errors import ModelError

__all__ = ["Rating", "IsolatorType", "AXIS_NAMES", "ABSOLUTE_ZERO_C", "MAX_STORAGE_SLOPE"]

#: the isolator's own axes, in the order of its springs [kp, kq, kr]
AXIS_NAMES = ("p", "q", "r")

#: 0 K in °C; no temperature may be at or below it
ABSOLUTE_ZERO_C = -273.15

#: largest admitted d ln(stiffness ratio) / d ln f between two table rows. The storage
#: stiffness of every elastomer rises far slower than f² (log-log slopes of a few
#: tenths even through the glass transition); below 2 each mode has exactly one
#: self-consistent natural frequency (see :mod:`isolab.core.dynamic_modal`)
MAX_STORAGE_SLOPE = 2.0

#: largest loss factor accepted (as for an inline isolator)
_MAX_LOSS_FACTOR = 2.0


# --------------------------------------------------------------------------- validation helpers


def _number(value, where, *, positive=False, nonnegative=False, what="a number"):
    if isinstance(value, bool):
        raise ModelError(f"{where}: expected {what}, got {value!r}")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ModelError(f"{where}: expected {what}, got {value!r}") from None
    if not math.isfinite(x):
        raise ModelError(f"{where}: expected a finite number, got {value!r}")
    if positive and x <= 0:
        raise ModelError(f"{where}: expected a positive number, got {x:g}")
    if nonnegative and x < 0:
        raise ModelError(f"{where}: expected a non-negative number, got {x:g}")
    return x


def _temperature(value, where):
    t = _number(value, where, what="a temperature [°C]")
    if t <= ABSOLUTE_ZERO_C:
        raise ModelError(f"{where}: expected a temperature above absolute zero ({ABSOLUTE_ZERO_C:g} °C), got {t:g} °C")
    return t


def _rows(value, where, columns, names):
    """A table as a tuple of float tuples, each of ``columns`` numbers, at least 2 rows."""
    if value is None:
        return None
    if isinstance(value, np.ndarray):
        value = value.tolist()
    try:
        rows = list(value)
    except TypeError:
        raise ModelError(f"{where}: expected a table of rows ({', '.join(names)}), got {value!r}") from None
    if len(rows) < 2:
        raise ModelError(f"{where}: expected at least 2 rows, got {len(rows)}")
    out = []
    for j, row in enumerate(rows):
        if isinstance(row, dict):
            missing = [n for n in names if n not in row]
            extra = [k for k in row if k not in names]
            if missing or extra:
                raise ModelError(f"{where}[{j}]: expected the keys {', '.join(names)}, got {', '.join(map(str, row))}")
            row = [row[n] for n in names]
        try:
            cells = list(row)
        except TypeError:
            raise ModelError(f"{where}[{j}]: expected {columns} numbers ({', '.join(names)}), got {row!r}") from None
        if len(cells) != columns:
            raise ModelError(f"{where}[{j}]: expected {columns} numbers ({', '.join(names)}), got {len(cells)}")
        out.append(tuple(_number(c, f"{where}[{j}].{n}") for c, n in zip(cells, names)))
    return tuple(out)


def _increasing(values, where, column, plural, unit):
    for j in range(1, len(values)):
        if not values[j] > values[j - 1]:
            raise ModelError(
                f"{where}[{j}].{column}: {plural} must increase, got {values[j]:g} {unit} after {values[j - 1]:g} {unit}"
            )


def _pair(value, where, what):
    try:
        items = [float(v) for v in value]
    except (TypeError, ValueError):
        raise ModelError(f"{where}: expected {what}, got {value!r}") from None
    if len(items) != 2 or not all(math.isfinite(v) for v in items):
        raise ModelError(f"{where}: expected {what}, got {value!r}")
    return tuple(items)


def _axis(value, where):
    key = str(value).strip().lower() if value is not None else None
    if key not in AXIS_NAMES:
        raise ModelError(f"{where}: expected one of p, q, r, got {value!r}")
    return key


# --------------------------------------------------------------------------- rating


@dataclass(frozen=True)
class Rating:
    """What the part is rated for (every entry optional).

    Parameters
    ----------
    axial_axis : "p", "q" or "r" — the isolator's own axis that carries the load
    axial_load_n : (min, max) — static load range along the axial axis [N]
    radial_load_n : float — largest static load across the axial axis [N]
    max_deflection_m : (axial, radial) — largest static + dynamic deflection along the
        axial axis and along each radial axis [m]
    temperature_c : (min, max) — operating temperature range [°C]
    where : key path of the rating in messages
    """

    axial_axis: str | None = None
    axial_load_n: tuple | None = None
    radial_load_n: float | None = None
    max_deflection_m: tuple | None = None
    temperature_c: tuple | None = None
    where: str = field(default="rating", compare=False, repr=False)

    def __post_init__(self):
        w = self.where
        if self.axial_axis is not None:
            object.__setattr__(self, "axial_axis", _axis(self.axial_axis, f"{w}.axial_axis"))
        if self.axial_load_n is not None:
            lo, hi = _pair(self.axial_load_n, f"{w}.axial_load_n", "[min, max] loads [N]")
            if not 0 <= lo <= hi:
                raise ModelError(f"{w}.axial_load_n: expected [min, max] with 0 <= min <= max, got [{lo:g}, {hi:g}] N")
            object.__setattr__(self, "axial_load_n", (lo, hi))
        if self.radial_load_n is not None:
            object.__setattr__(self, "radial_load_n", _number(self.radial_load_n, f"{w}.radial_load_n", positive=True))
        if self.max_deflection_m is not None:
            ax, rad = _pair(self.max_deflection_m, f"{w}.max_deflection", "[axial, radial] deflections [m]")
            if not (ax > 0 and rad > 0):
                raise ModelError(f"{w}.max_deflection: expected two positive deflections, got [{ax:g}, {rad:g}] m")
            object.__setattr__(self, "max_deflection_m", (ax, rad))
        if self.temperature_c is not None:
            lo, hi = _pair(self.temperature_c, f"{w}.temperature_c", "[min, max] temperatures [°C]")
            _temperature(lo, f"{w}.temperature_c[0]")
            if not lo <= hi:
                raise ModelError(f"{w}.temperature_c: expected [min, max] with min <= max, got [{lo:g}, {hi:g}] °C")
            object.__setattr__(self, "temperature_c", (lo, hi))

    @property
    def needs_axial_axis(self) -> bool:
        """True when a load or deflection rating is given (they are per axial / radial axis)."""
        return self.axial_load_n is not None or self.radial_load_n is not None or self.max_deflection_m is not None

    @property
    def axial_index(self) -> int | None:
        """Index (0, 1, 2) of the axial axis among p, q, r, or None."""
        return None if self.axial_axis is None else AXIS_NAMES.index(self.axial_axis)

    @property
    def radial_indices(self) -> tuple | None:
        """The two other own axes."""
        a = self.axial_index
        return None if a is None else tuple(i for i in range(3) if i != a)


# --------------------------------------------------------------------------- isolator type


@dataclass(frozen=True)
class IsolatorType:
    """A catalogue isolator: static stiffness, frequency and temperature dependence, rating.

    Parameters
    ----------
    name : str
    stiffness_n_per_m : (3,) — static kp, kq, kr at the reference temperature [N/m]
        (file key ``static_stiffness_n_per_m``); or give instead
    axial_n_per_m : float — axial static stiffness [N/m], with
    axial_to_radial : float — axial / radial stiffness ratio [-], and
    axial_axis : "p", "q" or "r" — the own axis along which ``axial_n_per_m`` acts
    loss_factor : float — constant loss factor [-] of a type without a dynamic table
        (default 0); with a table the loss factor is its third column
    reference_temperature_c : float — where the static stiffness and the dynamic table
        hold [°C]
    dynamic_table : rows (frequency_hz, stiffness_ratio, loss_factor), at least 2,
        frequencies increasing [Hz, -, -]; stiffness_ratio = storage / static stiffness
    wlf : (c1, c2_k) — WLF constants [-, K] of the time–temperature shift, or
    shift_table : rows (temperature_c, log10_shift), temperatures increasing, 0 at the
        reference temperature [°C, -]
    static_factor : rows (temperature_c, factor), temperatures increasing, 1 at the
        reference temperature [°C, -]: static stiffness at T / at the reference
    rating : Rating, optional
    where : key path of the type in messages, e.g. ``isolator_types[1]``
    """

    name: str
    stiffness_n_per_m: tuple | None = None
    axial_n_per_m: float | None = None
    axial_to_radial: float | None = None
    axial_axis: str | None = None
    loss_factor: float | None = None
    reference_temperature_c: float = 23.0
    dynamic_table: tuple | None = None
    wlf: tuple | None = None
    shift_table: tuple | None = None
    static_factor: tuple | None = None
    rating: Rating | None = None
    where: str = field(default="isolator_type", compare=False, repr=False)
    # the tables as arrays, for the vectorised methods (derived: not compared, not shown)
    _table: np.ndarray | None = field(default=None, init=False, compare=False, repr=False)
    _shift_table: np.ndarray | None = field(default=None, init=False, compare=False, repr=False)
    _static_factor: np.ndarray | None = field(default=None, init=False, compare=False, repr=False)

    def __post_init__(self):
        w = self.where
        if not isinstance(self.name, str) or not self.name.strip():
            raise ModelError(f"{w}.name: expected a non-empty name, got {self.name!r}")
        self._validate_stiffness()
        d = f"{w}.dynamic"
        ref = _temperature(self.reference_temperature_c, f"{d}.reference_temperature_c")
        object.__setattr__(self, "reference_temperature_c", ref)
        self._validate_dynamic_table(d)
        if self.loss_factor is not None:
            if self.dynamic_table is not None:
                raise ModelError(
                    f"{w}.loss_factor: a type with a dynamic table takes its loss factor from the table's "
                    "loss_factor column; remove loss_factor"
                )
            eta = _number(self.loss_factor, f"{w}.loss_factor", nonnegative=True)
            if eta > _MAX_LOSS_FACTOR:
                raise ModelError(f"{w}.loss_factor: expected a value between 0 and 2, got {eta:g}")
            object.__setattr__(self, "loss_factor", eta)
        self._validate_shift(w)
        self._validate_static_factor(w)
        self._validate_rating()
        tab = None if self.dynamic_table is None else np.array(self.dynamic_table)
        object.__setattr__(self, "_table", tab)
        for key in ("shift_table", "static_factor"):
            value = getattr(self, key)
            object.__setattr__(self, f"_{key}", None if value is None else np.array(value))

    # ------------------------------------------------------------------ validation

    def _validate_stiffness(self):
        w = self.where
        axial_given = [v is not None for v in (self.axial_n_per_m, self.axial_to_radial, self.axial_axis)]
        if self.stiffness_n_per_m is not None:
            if any(axial_given[:2]):
                raise ModelError(
                    f"{w}: give static_stiffness_n_per_m or axial_n_per_m with axial_to_radial, not both"
                )
            try:
                k = [float(v) for v in self.stiffness_n_per_m]
            except (TypeError, ValueError):
                raise ModelError(f"{w}.static_stiffness_n_per_m: expected 3 numbers, got {self.stiffness_n_per_m!r}") from None
            if len(k) != 3:
                raise ModelError(f"{w}.static_stiffness_n_per_m: expected 3 numbers, got {len(k)}")
            if not all(math.isfinite(v) and v > 0 for v in k):
                raise ModelError(f"{w}.static_stiffness_n_per_m: expected 3 positive numbers, got {k}")
            if self.axial_axis is not None:
                object.__setattr__(self, "axial_axis", _axis(self.axial_axis, f"{w}.axial_axis"))
            object.__setattr__(self, "stiffness_n_per_m", tuple(k))
            return
        if not all(axial_given):
            raise ModelError(
                f"{w}.static_stiffness_n_per_m: expected [kp, kq, kr], or axial_n_per_m with axial_to_radial "
                "and axial_axis"
            )
        ka = _number(self.axial_n_per_m, f"{w}.axial_n_per_m", positive=True)
        ratio = _number(self.axial_to_radial, f"{w}.axial_to_radial", positive=True)
        axis = _axis(self.axial_axis, f"{w}.axial_axis")
        k = [ka / ratio] * 3
        k[AXIS_NAMES.index(axis)] = ka
        object.__setattr__(self, "axial_n_per_m", ka)
        object.__setattr__(self, "axial_to_radial", ratio)
        object.__setattr__(self, "axial_axis", axis)
        object.__setattr__(self, "stiffness_n_per_m", tuple(k))

    def _validate_dynamic_table(self, d):
        names = ("frequency_hz", "stiffness_ratio", "loss_factor")
        rows = _rows(self.dynamic_table, f"{d}.table", 3, names)
        if rows is None:
            return
        t = f"{d}.table"
        for j, (f, ratio, eta) in enumerate(rows):
            if f <= 0:
                raise ModelError(f"{t}[{j}].frequency_hz: expected a positive frequency, got {f:g} Hz")
            if ratio <= 0:
                raise ModelError(f"{t}[{j}].stiffness_ratio: expected a positive number, got {ratio:g}")
            if not 0 <= eta <= _MAX_LOSS_FACTOR:
                raise ModelError(f"{t}[{j}].loss_factor: expected a value between 0 and 2, got {eta:g}")
        _increasing([r[0] for r in rows], t, "frequency_hz", "frequencies", "Hz")
        for j in range(1, len(rows)):
            (f0, r0, _), (f1, r1, _) = rows[j - 1], rows[j]
            slope = math.log(r1 / r0) / math.log(f1 / f0)
            if slope >= MAX_STORAGE_SLOPE:
                raise ModelError(
                    f"{t}[{j}].stiffness_ratio: the stiffness ratio rises from {r0:g} to {r1:g} between "
                    f"{f0:g} and {f1:g} Hz, as f^{slope:.3g}; expected less steep than f^{MAX_STORAGE_SLOPE:g} "
                    "(no elastomer stiffens that fast, and the natural frequencies would not be unique)"
                )
        object.__setattr__(self, "dynamic_table", rows)

    def _validate_shift(self, d):
        s = f"{d}.temperature_shift"
        if self.wlf is not None and self.shift_table is not None:
            raise ModelError(f"{s}: give wlf or table, not both")
        if self.wlf is not None:
            try:
                c1, c2 = self.wlf
            except (TypeError, ValueError):
                raise ModelError(f"{s}.wlf: expected the two constants c1 and c2_k, got {self.wlf!r}") from None
            c1 = _number(c1, f"{s}.wlf.c1", positive=True)
            c2 = _number(c2, f"{s}.wlf.c2_k", positive=True)
            object.__setattr__(self, "wlf", (c1, c2))
        if self.shift_table is not None:
            rows = _rows(self.shift_table, f"{s}.table", 2, ("temperature_c", "log10_shift"))
            _increasing([r[0] for r in rows], f"{s}.table", "temperature_c", "temperatures", "°C")
            for j, (temp, _) in enumerate(rows):
                _temperature(temp, f"{s}.table[{j}].temperature_c")
            at_ref = float(np.interp(self.reference_temperature_c, [r[0] for r in rows], [r[1] for r in rows]))
            if abs(at_ref) > 1e-9:
                raise ModelError(
                    f"{s}.table: expected log10_shift 0 at the reference temperature "
                    f"{self.reference_temperature_c:g} °C (the dynamic table holds there), got {at_ref:g}"
                )
            object.__setattr__(self, "shift_table", rows)

    def _validate_static_factor(self, d):
        if self.static_factor is None:
            return
        t = f"{d}.static_factor"
        rows = _rows(self.static_factor, t, 2, ("temperature_c", "factor"))
        _increasing([r[0] for r in rows], t, "temperature_c", "temperatures", "°C")
        for j, (temp, factor) in enumerate(rows):
            _temperature(temp, f"{t}[{j}].temperature_c")
            if factor <= 0:
                raise ModelError(f"{t}[{j}].factor: expected a positive number, got {factor:g}")
        at_ref = float(np.interp(self.reference_temperature_c, [r[0] for r in rows], [r[1] for r in rows]))
        if abs(at_ref - 1.0) > 1e-9:
            raise ModelError(
                f"{t}: expected factor 1 at the reference temperature {self.reference_temperature_c:g} °C "
                f"(the static stiffness holds there), got {at_ref:g}"
            )
        object.__setattr__(self, "static_factor", rows)

    def _validate_rating(self):
        r = self.rating
        if r is None:
            return
        if not isinstance(r, Rating):
            raise ModelError(f"{self.where}.rating: expected a Rating")
        if r.axial_axis is None and self.axial_axis is not None:
            r = replace(r, axial_axis=self.axial_axis)
            object.__setattr__(self, "rating", r)
        if r.needs_axial_axis and r.axial_axis is None:
            raise ModelError(
                f"{r.where}.axial_axis: expected one of p, q, r (the load and deflection ratings are along "
                "and across it)"
            )
        if r.temperature_c is not None and self.wlf is not None:
            pole = self.wlf_pole_c
            if r.temperature_c[0] <= pole:
                raise ModelError(
                    f"{self.where}.temperature_shift.wlf: the WLF denominator C2 + T - T_ref crosses zero "
                    f"at T = {pole:g} °C, inside the operating range {self.where}.rating.temperature_c "
                    f"[{r.temperature_c[0]:g}, {r.temperature_c[1]:g}] °C; expected c2_k > "
                    f"{self.reference_temperature_c - r.temperature_c[0]:g} K"
                )

    # ------------------------------------------------------------------ properties

    @property
    def frequency_dependent(self) -> bool:
        """True when the type has a dynamic table (its stiffness depends on frequency)."""
        return self.dynamic_table is not None

    @property
    def wlf_pole_c(self) -> float | None:
        """Temperature where the WLF denominator vanishes, ``T_ref − C2`` [°C]; WLF holds above it."""
        return None if self.wlf is None else self.reference_temperature_c - self.wlf[1]

    @property
    def nominal_loss_factor(self) -> float:
        """The loss-factor scale of an isolator of this type [-]: the table's largest loss
        factor (its constant loss factor without a table). ``η(f) = scale · shape(f)``,
        so that Monte Carlo scales a whole curve by deviating one number."""
        if self._table is not None:
            return float(self._table[:, 2].max())
        return 0.0 if self.loss_factor is None else float(self.loss_factor)

    # ------------------------------------------------------------------ temperature

    def check_temperature(self, temperature_c, where="temperature_c"):
        """Raise :class:`ModelError` unless every temperature [°C] can be evaluated.

        Temperatures must lie above absolute zero and, with WLF, above its pole.
        """
        t = np.asarray(temperature_c, dtype=float)
        if not np.all(np.isfinite(t)):
            raise ModelError(f"{where}: expected finite temperatures [°C], got {t.tolist()}")
        if np.any(t <= ABSOLUTE_ZERO_C):
            raise ModelError(f"{where}: expected temperatures above absolute zero, got {t.min():g} °C")
        pole = self.wlf_pole_c
        if pole is not None and np.any(t <= pole):
            raise ModelError(
                f"{where}: {t.min():g} °C is at or below the pole of the WLF shift of isolator type "
                f"{self.name!r} ({self.where}.temperature_shift.wlf: T_ref - C2 = {pole:g} °C); "
                "the WLF equation holds only above it"
            )
        return t

    def _temperature_or_reference(self, temperature_c):
        if temperature_c is None:
            return np.asarray(self.reference_temperature_c)
        return self.check_temperature(temperature_c)

    def log10_shift(self, temperature_c=None) -> np.ndarray:
        """log10 a_T at temperature(s) [°C] (default: the reference temperature) [-].

        .. math::  \\log_{10} a_T = -C_1 (T - T_{ref}) / (C_2 + T - T_{ref})

        or the shift table, linear in T and held at its ends; 0 without a temperature model.
        """
        t = self._temperature_or_reference(temperature_c)
        if self.wlf is not None:
            c1, c2 = self.wlf
            dt = t - self.reference_temperature_c
            return -c1 * dt / (c2 + dt)
        if self._shift_table is not None:
            return np.asarray(np.interp(t, self._shift_table[:, 0], self._shift_table[:, 1]))
        return np.zeros(np.shape(t))

    def static_stiffness_factor(self, temperature_c=None) -> np.ndarray:
        """Static stiffness at T over that at the reference temperature [-] (1 without a table)."""
        t = self._temperature_or_reference(temperature_c)
        if self._static_factor is None:
            return np.ones(np.shape(t))
        return np.asarray(np.interp(t, self._static_factor[:, 0], self._static_factor[:, 1]))

    def static_stiffness_n_per_m(self, temperature_c=None) -> np.ndarray:
        """Static [kp, kq, kr] at temperature(s) [°C]; shape ``T.shape + (3,)`` [N/m]."""
        return self.static_stiffness_factor(temperature_c)[..., None] * np.array(self.stiffness_n_per_m)

    # ------------------------------------------------------------------ frequency

    def stiffness_ratio_and_loss(self, frequencies_hz, temperature_c=None):
        """Stiffness ratio and loss factor at frequencies [Hz] and temperature(s) [°C].

        Returns two arrays of the broadcast shape of the two arguments: the ratio of the
        storage stiffness to the static stiffness at T, and the loss factor, both taken
        from the dynamic table at the reduced frequency ``f · a_T`` (linear in log f,
        held constant beyond the ends); 1 and the constant loss factor without a table.
        """
        f = np.asarray(frequencies_hz, dtype=float)
        if np.any(~np.isfinite(f) | (f <= 0)):
            raise ModelError(f"frequencies_hz: expected positive frequencies, got {f.min():g} Hz")
        shift = self.log10_shift(temperature_c)
        x = np.log10(f) + shift
        if self._table is None:
            return np.ones(x.shape), np.full(x.shape, self.nominal_loss_factor)
        nodes = np.log10(self._table[:, 0])
        return np.interp(x, nodes, self._table[:, 1]), np.interp(x, nodes, self._table[:, 2])

    def complex_factor(self, frequencies_hz, temperature_c=None) -> np.ndarray:
        """``ρ (1 + iη)`` at frequencies [Hz] and temperature(s) [°C]: k*(f, T) / k_s(T) [-]."""
        ratio, eta = self.stiffness_ratio_and_loss(frequencies_hz, temperature_c)
        return ratio * (1.0 + 1j * eta)

    def complex_stiffness_n_per_m(self, frequencies_hz, temperature_c=None) -> np.ndarray:
        """k*(f, T) of the three own-axis springs, shape ``broadcast(f, T).shape + (3,)`` [N/m]."""
        c = self.complex_factor(frequencies_hz, temperature_c)
        k = self.static_stiffness_n_per_m(temperature_c)
        return c[..., None] * k

    def table_at(self, temperature_c=None):
        """The dynamic table at a temperature: (log10 node frequencies [log10 Hz], stiffness
        ratio, loss factor), each (N,).

        The nodes are the table's frequencies divided by a_T (the physical frequency where
        row j applies at T); a type without a table gives one node with ratio 1 and its
        constant loss factor. This is the row of an isolator in
        :class:`~isolab.core.frequency_dependence.FrequencyDependence`.
        """
        t = self._temperature_or_reference(temperature_c)
        if t.ndim:
            raise ModelError(f"temperature_c: expected one temperature, got {t.tolist()}")
        if self._table is None:
            return np.zeros(1), np.ones(1), np.full(1, self.nominal_loss_factor)
        nodes = np.log10(self._table[:, 0]) - float(self.log10_shift(t))
        return nodes, self._table[:, 1].copy(), self._table[:, 2].copy()
