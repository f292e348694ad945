"""Design limits (thesis §2.6.4, SPEC §5): the registry, the values and their evaluation.

:data:`LIMITS` is the one description of every limit isolab knows — its key in the
project file, its SI name, labels, unit, sense, the excitation it needs, what it
applies to and how it is measured on results. The project schema, ``Project.limits()``,
the GUI form, the reports, the command line and the optimizer all read it, so a new
limit is one :class:`LimitSpec` here, its measuring function, and its tests.

Each set limit becomes a :class:`LimitCheck`: the worst value over points, axes, tones
and isolators, the limit, and the margin. Analysis reports, Monte Carlo (probability
of exceeding) and the optimizer (penalties and SLSQP constraints) all use this one
evaluation.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from .errors import ModelError
from .harmonic import HarmonicResult
from .modal import ModalResult
from .psd import AccelerationPsd
from .random_response import RandomResult
from .ratings import RatingArrays, rating_quantities, shock_rating_deflection
from .shock import ShockResult
from .static import StaticResult
from .units import si_per_unit, unit_per_si

__all__ = [
    "LimitSpec", "LIMITS", "LIMIT_SPECS", "LIMIT_NAMES", "Limits", "LimitCheck", "LimitInputs", "Measured",
    "evaluate_limits", "psd_envelope_excess", "worst_over_temperatures", "RATED_UTILISATION_PCT",
]


@dataclass(frozen=True)
class LimitInputs:
    """What a limit can be measured on (leading batch axes allowed on the results).

    Attributes
    ----------
    modal : ModalResult
    static, harmonic, random, shock : the results that were computed, else None
    point_names, isolator_names : labels of the worst entry (unbatched results only)
    ratings : RatingArrays or None — the isolators' rated values (rating checks)
    temperature_c : float or None — the operating temperature of these results [°C]
    """

    modal: ModalResult
    static: StaticResult | None = None
    harmonic: HarmonicResult | None = None
    random: RandomResult | None = None
    point_names: list | None = None
    isolator_names: list | None = None
    shock: ShockResult | None = None
    ratings: RatingArrays | None = None
    temperature_c: float | None = None

    @property
    def batched(self) -> bool:
        return self.modal.frequencies_hz.ndim > 1


@dataclass(frozen=True)
class Measured:
    """A limited quantity measured on results: the worst value, where, every entry.

    ``value`` (...) is the worst entry (max for "max" limits, the value for one-entry
    limits); ``entries`` (..., E) every value the limit applies to, or None for a limit
    whose entries must not be constrained one by one (see :class:`LimitCheck`).
    """

    value: np.ndarray
    where: str = ""
    entries: np.ndarray | None = None


#: measure(inputs, limit_si) -> Measured, or None when the needed result was not computed
Measure = Callable[[LimitInputs, Any], "Measured | None"]


@dataclass(frozen=True)
class LimitSpec:
    """One kind of limit.

    Attributes
    ----------
    key : str — key in ``optimization.limits`` of a project file (carries the file unit)
    field : str — name of the SI value in :class:`Limits`
    label : str — what is limited, as a setting ("static isolator deflection")
    check_label : str — the row of a limit check ("harmonic acceleration (each tone)")
    form_label : str — the GUI form's label
    unit : str — unit of the file value (a key of :data:`isolab.core.units.UNIT_FACTORS`)
    sense : "max" (value <= limit) or "min" (value >= limit)
    needs : "random", "harmonic", "shock" or None — the excitation without which it cannot be checked
    applies_to : str — the entries it bounds ("each isolator and global axis, at most")
    measure : Measure — how the worst value is found on results
    value_kind : "number", "psd" (a breakpoint table [[Hz, g²/Hz], ...]) or "switch"
        (true/false: a check against the isolators' own ratings, at 100 % utilisation)
    default_on : bool — a switch that is on unless the file turns it off
    allow_zero : bool — the file value may be 0 (else it must be positive)
    check_unit : str — unit of the checked value when it differs from ``unit`` (the PSD
        envelope is checked as a ratio "-")
    gradual : callable ``(inputs, limit_si) -> (...)`` or None — a relative violation that
        grows smoothly with the excess, for the penalties of the optimizer's global search
        (thesis Eq. 73 for the PSD envelope); None: the relative violation ``-margin``
    """

    key: str
    field: str
    label: str
    check_label: str
    form_label: str
    unit: str
    sense: str
    needs: str | None
    applies_to: str
    measure: Measure = dataclasses.field(repr=False, compare=False)
    value_kind: str = "number"
    allow_zero: bool = False
    check_unit: str | None = None
    default_on: bool = False
    gradual: Callable[[LimitInputs, Any], np.ndarray] | None = dataclasses.field(default=None, repr=False, compare=False)

    @property
    def si_per_unit(self) -> float:
        return si_per_unit(self.unit)

    @property
    def scale(self) -> float:
        """SI -> display factor of the checked value."""
        return unit_per_si(self.check_unit or self.unit)

    def to_si(self, file_value, where: str = ""):
        """The file's value in SI (a number, or an AccelerationPsd for a PSD table); a switch: 100 %."""
        if self.value_kind == "switch":
            return RATED_UTILISATION_PCT
        if self.value_kind == "psd":
            return AccelerationPsd.from_pairs(file_value, where or f"optimization.limits.{self.key}")
        return float(file_value) * self.si_per_unit

    def to_file(self, si_value):
        """Inverse of :meth:`to_si`: the value as written in a project file."""
        if self.value_kind == "switch":
            return True
        if self.value_kind == "psd":
            return si_value.as_pairs()
        return float(si_value) * unit_per_si(self.unit)


#: a rating check holds while the isolator uses at most this share of its rating [%]
RATED_UTILISATION_PCT = 100.0

# --------------------------------------------------------------------------- measuring

_AXES = ("x", "y", "z")


def _argmax_where(values, labels):
    """Text naming the entry of the worst (unbatched) value."""
    if values.size == 0:
        return ""
    idx = np.unravel_index(int(np.nanargmax(values)), values.shape)
    return ", ".join(lab[i] for lab, i in zip(labels, idx) if lab is not None)


def _worst(inputs: LimitInputs, arr, n_axes, labels) -> Measured:
    """Largest |value| over the last ``n_axes`` axes, the entry's name, every entry."""
    arr = np.asarray(arr, dtype=float)
    flat = np.abs(arr).reshape(arr.shape[: arr.ndim - n_axes] + (-1,))
    where = "" if inputs.batched else _argmax_where(np.abs(arr), labels)
    return Measured(flat.max(axis=-1), where, flat)


def _points(inputs):
    return None if inputs.point_names is None else list(inputs.point_names)


def _isolators(inputs):
    return None if inputs.isolator_names is None else list(inputs.isolator_names)


def _tones(inputs):
    return [f"{f:g} Hz" for f in inputs.harmonic.frequencies_hz]


def _random_acceleration(inputs, _limit):
    if inputs.random is None:
        return None
    return _worst(inputs, inputs.random.acceleration_grms, 2, (_points(inputs), _AXES))


def _random_displacement(inputs, _limit):
    if inputs.random is None:
        return None
    return _worst(inputs, inputs.random.displacement_rms_m, 2, (_points(inputs), _AXES))


def _harmonic_acceleration(inputs, _limit):
    if inputs.harmonic is None:
        return None
    return _worst(inputs, inputs.harmonic.acceleration_g, 3, (_tones(inputs), _points(inputs), _AXES))


def _harmonic_displacement(inputs, _limit):
    if inputs.harmonic is None:
        return None
    return _worst(inputs, inputs.harmonic.displacement_m, 3, (_tones(inputs), _points(inputs), _AXES))


def _static_deflection(inputs, _limit):
    if inputs.static is None:
        return None
    return _worst(inputs, inputs.static.isolator_deflection_m, 2, (_isolators(inputs), _AXES))


def _static_rotation(inputs, _limit):
    if inputs.static is None:
        return None
    return _worst(inputs, inputs.static.rotation_rad, 1, (("about x", "about y", "about z"),))


def _psd_envelope(inputs, envelope: AccelerationPsd):
    """Ratio response PSD / envelope, worst over the grid inside the envelope's range.

    One ratio per grid frequency moves with the grid, so the entries are not
    constrained one by one (``entries`` = None).
    """
    random = inputs.random
    if random is None:
        return None
    f = random.frequencies_hz
    inside = (f >= envelope.f_min) & (f <= envelope.f_max)
    env = envelope(f[inside])
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = random.acceleration_psd_g2_per_hz[..., inside, :, :] / env[:, None, None]
    ratio = np.where(np.isfinite(ratio), ratio, np.where(env[:, None, None] > 0, 0.0, np.inf))
    freqs = [f"{x:.4g} Hz" for x in f[inside]]
    m = _worst(inputs, ratio, 3, (freqs, _points(inputs), _AXES))
    return Measured(m.value, m.where)


def _psd_envelope_gradual(inputs, envelope: AccelerationPsd):
    """Eq. 73 integrated over frequency, relative to the envelope's own mean square."""
    if inputs.random is None:
        return None
    return psd_envelope_excess(envelope, inputs.random, integrate=True) / envelope.mean_square_g2()


def _cases(inputs):
    return [c.name for c in inputs.shock.cases]


def _shock_acceleration(inputs, _limit):
    if inputs.shock is None:
        return None
    return _worst(inputs, inputs.shock.acceleration_g, 3, (_cases(inputs), _points(inputs), _AXES))


def _shock_isolator_deflection(inputs, _limit):
    if inputs.shock is None:
        return None
    return _worst(inputs, inputs.shock.isolator_deflection_m, 3, (_cases(inputs), _isolators(inputs), ("p", "q", "r")))


def _shock_clearance(inputs, _limit):
    shock = inputs.shock
    if shock is None:
        return None
    corners = [f"corner {k + 1}" for k in range(shock.corner_excursion_m.shape[-2])]
    return _worst(inputs, shock.corner_excursion_m, 3, (_cases(inputs), corners, _AXES))


def _rated_isolators(inputs):
    names = _isolators(inputs)
    types = inputs.ratings.type_names
    if names is None:
        return None
    return [f"{n} ({t})" if t else n for n, t in zip(names, types)]


def _utilisation(value, rated):
    """value / rated in %, 0 where there is no rating (NaN)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.asarray(value, dtype=float) / rated * 100.0
    return np.where(np.isnan(rated), 0.0, np.nan_to_num(u, nan=0.0, posinf=np.inf))


def _rating_axial_load(inputs, _limit):
    r = inputs.ratings
    if r is None or inputs.static is None or np.all(np.isnan(r.axial_load_max_n)):
        return None
    force = np.asarray(inputs.static.isolator_force_local_n)
    axial = np.abs(np.where(r.onehot(), force, 0.0).sum(axis=-1))  # (..., n)
    above = _utilisation(axial, r.axial_load_max_n)
    with np.errstate(divide="ignore"):
        below = _utilisation(r.axial_load_min_n, np.where(np.isnan(r.axial_load_min_n), np.nan, axial))
    below = np.where(np.isnan(r.axial_load_min_n) | (r.axial_load_min_n == 0), 0.0, below)
    return _worst(inputs, np.stack([above, below], axis=-1), 2,
                  (_rated_isolators(inputs), ("above the rated maximum", "below the rated minimum")))


def _rating_radial_load(inputs, _limit):
    r = inputs.ratings
    if r is None or inputs.static is None or np.all(np.isnan(r.radial_load_max_n)):
        return None
    force = np.asarray(inputs.static.isolator_force_local_n)
    radial = np.sqrt(np.where(r.onehot(), 0.0, force**2).sum(axis=-1))
    return _worst(inputs, _utilisation(radial, r.radial_load_max_n), 1, (_rated_isolators(inputs),))


def _rating_deflection(inputs, _limit):
    """Static + dynamic deflection along own axes (:func:`~isolab.core.ratings.rating_quantities`) and,
    separately, static + shock peak, against the rated deflection of each axis."""
    r = inputs.ratings
    if r is None or inputs.static is None or np.all(np.isnan(r.max_deflection_axial_m)):
        return None
    q = rating_quantities(inputs.static, r.axial_axes, inputs.harmonic, inputs.random)
    deflection = q.deflection_m
    if inputs.shock is not None:
        deflection = np.maximum(deflection, shock_rating_deflection(inputs.static, inputs.shock))
    allowed = np.where(r.onehot(), r.max_deflection_axial_m[..., None], r.max_deflection_radial_m[..., None])
    return _worst(inputs, _utilisation(deflection, allowed), 2, (_rated_isolators(inputs), ("p", "q", "r")))


def _rating_temperature(inputs, _limit):
    """Where the operating temperature sits in each rated range: 100 % at either end."""
    r = inputs.ratings
    if r is None or inputs.temperature_c is None or np.all(np.isnan(r.temperature_min_c)):
        return None
    mid = 0.5 * (r.temperature_min_c + r.temperature_max_c)
    half = 0.5 * (r.temperature_max_c - r.temperature_min_c)
    distance = np.abs(float(inputs.temperature_c) - mid)
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.where(half > 0, distance / np.where(half > 0, half, 1.0) * 100.0,
                     np.where(distance > 0, np.inf, RATED_UTILISATION_PCT))
    u = np.where(np.isnan(r.temperature_min_c), 0.0, u)
    u = np.broadcast_to(u, inputs.modal.frequencies_hz.shape[:-1] + u.shape[-1:])  # one value per design
    return _worst(inputs, u, 1, (_rated_isolators(inputs),))


def _first_frequency(inputs, _limit):
    return Measured(inputs.modal.frequencies_hz[..., 0], "mode 1")


#: every limit, in the order of reports and checks
LIMITS: tuple[LimitSpec, ...] = (
    LimitSpec("random_acceleration_grms", "random_acceleration_grms", "random acceleration", "random acceleration",
              "Random acceleration", "g-rms", "max", "random", "each point and axis, at most", _random_acceleration),
    LimitSpec("random_displacement_mm_rms", "random_displacement_m_rms", "random displacement", "random displacement",
              "Random displacement", "mm-rms", "max", "random", "each point and axis, at most", _random_displacement),
    LimitSpec("harmonic_acceleration_g", "harmonic_acceleration_g", "harmonic acceleration",
              "harmonic acceleration (each tone)", "Harmonic acceleration", "g", "max", "harmonic",
              "each point, axis and single tone, at most", _harmonic_acceleration),
    LimitSpec("harmonic_displacement_mm", "harmonic_displacement_m", "harmonic displacement",
              "harmonic displacement (each tone)", "Harmonic displacement", "mm", "max", "harmonic",
              "each point, axis and single tone, at most", _harmonic_displacement),
    LimitSpec("static_deflection_mm", "static_deflection_m", "static isolator deflection",
              "static isolator deflection", "Static deflection", "mm", "max", None,
              "each isolator and global axis, at most", _static_deflection),
    LimitSpec("static_rotation_deg", "static_rotation_rad", "static body rotation", "static body rotation",
              "Static rotation", "deg", "max", None, "each axis, at most", _static_rotation),
    LimitSpec("psd_envelope_g2_per_hz", "psd_envelope", "response PSD envelope", "response PSD / envelope",
              "Response PSD envelope", "g^2/Hz", "max", "random", "each point and axis over its range, at most",
              _psd_envelope, value_kind="psd", check_unit="-", gradual=_psd_envelope_gradual),
    LimitSpec("shock_acceleration_g", "shock_acceleration_g", "shock acceleration", "shock peak acceleration",
              "Shock acceleration", "g", "max", "shock", "each point, axis and shock case, at most",
              _shock_acceleration),
    LimitSpec("shock_isolator_deflection_mm", "shock_isolator_deflection_m", "shock isolator deflection",
              "shock peak isolator deflection", "Shock isolator deflection", "mm", "max", "shock",
              "each isolator, own axis (p, q, r) and shock case, at most", _shock_isolator_deflection),
    LimitSpec("shock_clearance_mm", "shock_clearance_m", "shock clearance (sway space)",
              "shock peak excursion of the body", "Shock clearance", "mm", "max", "shock",
              "each box corner (else isolator point), global axis and shock case, at most", _shock_clearance),
    LimitSpec("rating_axial_load", "rating_axial_load", "rated axial load", "static axial load / rated range",
              "Rated axial load", "%", "max", None, "each rated isolator: static load along its axial axis within "
              "the rated range (100 % = at an end)", _rating_axial_load, value_kind="switch", default_on=True),
    LimitSpec("rating_radial_load", "rating_radial_load", "rated radial load", "static radial load / rated maximum",
              "Rated radial load", "%", "max", None, "each rated isolator: static load across its axial axis",
              _rating_radial_load, value_kind="switch", default_on=True),
    LimitSpec("rating_deflection", "rating_deflection", "rated deflection",
              "static + dynamic deflection / rated maximum", "Rated deflection", "%", "max", None,
              "each rated isolator and own axis: static + 3 sigma random + sum of tones, and static + shock peak",
              _rating_deflection, value_kind="switch", default_on=True),
    LimitSpec("rating_temperature", "rating_temperature", "rated temperature", "operating temperature in rated range",
              "Rated temperature", "%", "max", None, "each rated isolator at each operating temperature "
              "(100 % = at an end of the range)", _rating_temperature, value_kind="switch", default_on=True),
    LimitSpec("alignment_min_hz", "alignment_min_hz", "alignment", "alignment: first natural frequency",
              "Alignment: f₁ at least", "Hz", "min", None, "first natural frequency, at least", _first_frequency,
              allow_zero=True),
    LimitSpec("stability_min_hz", "stability_min_hz", "stability", "stability: first natural frequency",
              "Stability: f₁ at least", "Hz", "min", None, "first natural frequency, at least", _first_frequency,
              allow_zero=True),
)

#: file key -> LimitSpec
LIMIT_SPECS = {spec.key: spec for spec in LIMITS}
#: the file keys, in registry order
LIMIT_NAMES = tuple(LIMIT_SPECS)
_BY_FIELD = {spec.field: spec for spec in LIMITS}


# --------------------------------------------------------------------------- values


class Limits:
    """The limits of a design in SI, by the registry's SI field names; unset = None.

    ``Limits(static_deflection_m=1.5e-3, stability_min_hz=10)``; read them as
    attributes (``limits.static_deflection_m``, None when not set) or as
    ``limits.items()`` (spec, SI value) of the set ones in registry order.
    """

    __slots__ = ("_values",)

    def __init__(self, **values):
        unknown = sorted(set(values) - set(_BY_FIELD))
        if unknown:
            raise TypeError(f"Limits: unknown limit {unknown[0]!r}; expected one of {', '.join(_BY_FIELD)}")
        object.__setattr__(self, "_values", {k: v for k, v in values.items() if v is not None})

    @classmethod
    def from_file(cls, file_values: dict, where: str = "optimization.limits", *, defaults: bool = True) -> "Limits":
        """From ``{file key: value in the file unit}`` (None = not set); raises ModelError.

        With ``defaults``, switches that are on by default (the rating checks) are set
        unless the file turns them off with ``false``.
        """
        for key in file_values:
            if key not in LIMIT_SPECS:
                raise ModelError(f"{where}.{key}: unknown limit; expected one of {', '.join(LIMIT_NAMES)}")
        values = {}
        for spec in LIMITS:
            value = file_values.get(spec.key)
            if spec.value_kind == "switch":
                if value is False or (value is None and not (defaults and spec.default_on)):
                    continue
            elif value is None:
                continue
            values[spec.field] = spec.to_si(value, f"{where}.{spec.key}")
        return cls(**values)

    def __getattr__(self, name):
        if name in _BY_FIELD:
            return self._values.get(name)
        raise AttributeError(name)

    def __setattr__(self, name, value):
        raise AttributeError("Limits are immutable")

    def __reduce__(self):  # pickled for a cluster's workers (isolab.core.executor)
        return (_limits_from_values, (dict(self._values),))

    def __eq__(self, other):
        return isinstance(other, Limits) and self._values == other._values

    __hash__ = None  # type: ignore[assignment]  # values may be PSD tables

    def __repr__(self):
        return "Limits(" + ", ".join(f"{k}={v!r}" for k, v in self._values.items()) + ")"

    def items(self) -> list[tuple[LimitSpec, Any]]:
        """(spec, SI value) of every set limit, in registry order."""
        return [(spec, self._values[spec.field]) for spec in LIMITS if spec.field in self._values]

    def specs(self) -> list[LimitSpec]:
        """The specs of the set limits, in registry order."""
        return [spec for spec, _ in self.items()]

    def needs(self, excitation: str) -> bool:
        """Is a limit set that needs this excitation ("random", "harmonic")?"""
        return any(spec.needs == excitation for spec in self.specs())

    def is_empty(self) -> bool:
        return not self._values


# --------------------------------------------------------------------------- checks


@dataclass(frozen=True)
class LimitCheck:
    """One limit against the worst value (leading batch axes on ``value``).

    ``value`` and ``limit`` are in SI (``scale`` converts them to ``unit``);
    ``margin`` is the fraction of the limit still free (negative = violated).
    ``entries`` (..., E) holds every individual value the limit applies to (each
    point, axis, tone, isolator; ``value`` is their maximum) so that a gradient
    optimizer can constrain each one smoothly. Limits on a single value (the first
    natural frequency) and the PSD envelope (one ratio per grid frequency, which
    moves with the grid) keep just ``value[..., None]``.
    """

    name: str
    label: str
    unit: str
    scale: float
    sense: str
    limit: float
    value: np.ndarray
    where: str = ""
    entries: np.ndarray | None = dataclasses.field(default=None, compare=False, repr=False)
    gradual: np.ndarray | None = dataclasses.field(default=None, compare=False, repr=False)

    @property
    def spec(self) -> LimitSpec:
        return LIMIT_SPECS[self.name]

    def with_values(self, value, entries=None, where: str = "", gradual=None) -> "LimitCheck":
        """The same limit with other values (e.g. a slice or a concatenation of a batch)."""
        return LimitCheck(self.name, self.label, self.unit, self.scale, self.sense, self.limit,
                          np.asarray(value, dtype=float), where, entries, gradual)

    @property
    def margin(self) -> np.ndarray:
        lim = self.limit if self.limit != 0 else 1.0
        if self.sense == "max":
            return (self.limit - self.value) / abs(lim)
        return (self.value - self.limit) / abs(lim)

    @property
    def ok(self) -> np.ndarray:
        return self.margin >= -1e-9

    @property
    def entry_margins(self) -> np.ndarray:
        """(..., E) margin of every entry (negative = that entry violates the limit)."""
        entries = self.value[..., None] if self.entries is None else self.entries
        lim = self.limit if self.limit != 0 else 1.0
        if self.sense == "max":
            return (self.limit - entries) / abs(lim)
        return (entries - self.limit) / abs(lim)

    @property
    def display_value(self):
        return self.value * self.scale

    @property
    def display_limit(self) -> float:
        return self.limit * self.scale


def _check(spec: LimitSpec, limit_si, measured: Measured, inputs: LimitInputs, gradual: bool) -> LimitCheck:
    value = np.asarray(measured.value, dtype=float)
    entries = value[..., None] if measured.entries is None else measured.entries
    # a PSD envelope is checked as the ratio response / envelope against 1
    limit = 1.0 if spec.value_kind == "psd" else float(limit_si)
    smooth = spec.gradual(inputs, limit_si) if gradual and spec.gradual is not None else None
    return LimitCheck(spec.key, spec.check_label, spec.check_unit or spec.unit, spec.scale, spec.sense, limit, value,
                      "" if inputs.batched else measured.where, entries, smooth)


def worst_over_temperatures(checks_by_temperature, temperatures_c) -> list[LimitCheck]:
    """One check per limit: the worst over the operating temperatures, ``where`` naming it.

    Parameters
    ----------
    checks_by_temperature : sequence (one per temperature) of lists of unbatched LimitCheck
    temperatures_c : the temperatures [°C], in the same order
    """
    names = []
    for checks in checks_by_temperature:
        names += [c.name for c in checks if c.name not in names]
    out = []
    for name in [s.key for s in LIMITS if s.key in names]:
        found = [(c, t) for checks, t in zip(checks_by_temperature, temperatures_c) for c in checks if c.name == name]
        pick = max if found[0][0].sense == "max" else min
        worst, t_worst = pick(found, key=lambda ct: float(ct[0].value))
        where = f"{worst.where}, at {float(t_worst):g} °C" if worst.where else f"at {float(t_worst):g} °C"
        entries = np.concatenate([np.atleast_1d(c.entries if c.entries is not None else c.value) for c, _ in found],
                                 axis=-1)
        out.append(worst.with_values(worst.value, entries, where))
    return out


def psd_envelope_excess(envelope: AccelerationPsd, random: RandomResult, integrate: bool = False) -> np.ndarray:
    """Thesis Eq. 73: sum over the grid of the response PSD above the envelope [g²/Hz], (...).

    With ``integrate=True`` the excess is integrated over frequency instead
    (trapezoid rule on the grid, [g²]), which does not depend on the grid density.
    """
    f = random.frequencies_hz
    inside = (f >= envelope.f_min) & (f <= envelope.f_max)
    env = envelope(f[inside])
    resp = random.acceleration_psd_g2_per_hz[..., inside, :, :]
    excess = np.maximum(resp - env[:, None, None], 0.0).sum(axis=(-2, -1))
    if not integrate:
        return excess.sum(axis=-1)
    fi = f[inside]
    if fi.size < 2:
        return np.zeros(excess.shape[:-1])
    return (0.5 * (excess[..., 1:] + excess[..., :-1]) * np.diff(fi)).sum(axis=-1)


def evaluate_limits(
    limits: Limits,
    modal: ModalResult,
    static: StaticResult | None = None,
    harmonic: HarmonicResult | None = None,
    random: RandomResult | None = None,
    point_names=None,
    isolator_names=None,
    *,
    shock: ShockResult | None = None,
    ratings: RatingArrays | None = None,
    temperature_c: float | None = None,
    gradual: bool = False,
) -> list[LimitCheck]:
    """Every set limit that the given results can check, in the order of :data:`LIMITS`.

    A limit on a response that was not computed (e.g. a harmonic limit without
    harmonic excitation) is skipped. Names, when given, label the worst entry for
    unbatched results. ``gradual=True`` also computes :attr:`LimitCheck.gradual` for
    the limits that define one (the optimizer's penalties).
    """
    inputs = LimitInputs(modal, static, harmonic, random, point_names, isolator_names, shock, ratings, temperature_c)
    checks = []
    for spec, limit in limits.items():
        measured = spec.measure(inputs, limit)
        if measured is not None:
            checks.append(_check(spec, limit, measured, inputs, gradual))
    return checks


def _limits_from_values(values: dict) -> Limits:
    """:class:`Limits` from its SI values (unpickling)."""
    return Limits(**values)
