"""Kinds of design variables: each owns its columns, bounds, integrality, decode and encode.

A design is one vector ``x``; every :class:`VariableKind` claims some of its columns
(none when its value is fixed) and writes its part of the decoded design — the
batched per-isolator arrays of :class:`DesignArrays` — from them. Everything else (the
mount arrays an evaluation analyses, the isolators of a saved design, the scenario's
description) derives from :meth:`VariableKind.decode`, so a new kind of variable is
one class here, its key in the project schema, and its GUI editor.

Columns are allocated in two passes so that the order of the design vector is
stable: first every kind's shared columns (one value for all isolators), then, isolator
by isolator, every kind's own columns.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, replace
from types import SimpleNamespace

import numpy as np

from ..core.frequency_dependence import FrequencyDependence
from ..core.isolator_types import IsolatorType
from ..core.ratings import RatingArrays
from ..core.units import DEG_PER_RAD
from ..core.errors import ModelError
from .location import LocationSpace, location_space

__all__ = [
    "Variable", "DesignArrays", "VariableKind", "AxialStiffness", "AxialToRadial", "Orientation", "Location", "Part",
    "AXIS_INDEX", "column_values", "VARIABLE_KINDS", "variable_kinds",
]

AXIS_INDEX = {"p": 0, "q": 1, "r": 2}
_AXES = ("x", "y", "z")
_WHERE = "optimization.variables"


@dataclass(frozen=True)
class Variable:
    """One design variable.

    Attributes
    ----------
    name : str — e.g. ``k_axial[I2]`` [N/m], ``angle_x[I1]`` [deg], ``grid_x[I3]``
    lower, upper : float — bounds (inclusive; integers for integer variables)
    integer : bool — an index (region, grid step, candidate)
    unit : str
    """

    name: str
    lower: float
    upper: float
    integer: bool = False
    unit: str = ""


@dataclass
class DesignArrays:
    """The per-isolator arrays a decode writes, batch shape ``(...)``, SI units.

    stiffness_n_per_m (..., n, 3) along own axes; loss_factor (..., n);
    orientation_rad (..., n, 3); positions_m (..., n, 3); part_index (..., n) int or None —
    each isolator's part (an index into :attr:`Part.types`) when a part is chosen;
    type_names (n,) — the isolators' type names ("" for none) of a layout to encode.
    """

    stiffness_n_per_m: np.ndarray
    loss_factor: np.ndarray
    orientation_rad: np.ndarray
    positions_m: np.ndarray
    part_index: np.ndarray | None = None
    type_names: tuple = ()


class _Columns:
    """Hands out design-vector columns (see :meth:`VariableKind.allocate_shared`)."""

    def __init__(self):
        self.variables: list[Variable] = []

    def add(self, name, lower, upper, integer=False, unit="") -> int:
        self.variables.append(Variable(name, float(lower), float(upper), bool(integer), unit))
        return len(self.variables) - 1


def column_values(X, cols, default):
    """Values of columns ``cols`` of designs X (..., D) (-1 = ``default``), shape X.shape[:-1] + cols.shape."""
    cols = np.asarray(cols)
    out = np.broadcast_to(np.asarray(default, dtype=float), X.shape[:-1] + cols.shape).copy()
    mask = cols >= 0
    if np.any(mask):
        out[..., mask] = X[..., cols[mask]]
    return out


class VariableKind(ABC):
    """One kind of design variable (see the module docstring).

    Attributes
    ----------
    category : "parameters", "orientation" or "location" — for the scenario's name
    """

    category = "parameters"

    @classmethod
    @abstractmethod
    def from_settings(cls, settings, n_isolators: int, **context) -> "VariableKind | None":
        """The kind a project's ``optimization.variables`` asks for, or None when it does not use it.

        ``settings`` is the :class:`~isolab.io.schema.VariablesModel`; ``context`` holds what the
        project resolves beyond the section (``part_types``: the candidate parts as
        (file record, core IsolatorType) pairs). Raises ModelError naming the key of an
        inconsistent setting.
        """

    def allocate_shared(self, columns: _Columns) -> None:
        """Claim the columns shared by every isolator (default: none)."""

    def allocate_isolator(self, columns: _Columns, i: int, name: str) -> None:
        """Claim isolator ``i``'s own columns (default: none)."""

    @property
    @abstractmethod
    def free(self) -> bool:
        """True when the kind claims columns (its value is optimised)."""

    @abstractmethod
    def decode(self, X: np.ndarray, design: DesignArrays) -> None:
        """Write this kind's part of the designs X (..., D) into ``design``."""

    @abstractmethod
    def encode(self, x: np.ndarray, design: DesignArrays) -> None:
        """Write the columns nearest to one layout ``design`` (arrays (n, ...)) into ``x``."""


def _as_range(v):
    if isinstance(v, (list, tuple)):
        return (float(v[0]), float(v[1]))
    return (float(v), float(v))


class _PerIsolatorScalar(VariableKind):
    """A scalar per isolator within a range: shared (one column) or individual (n columns)."""

    label = ""
    unit = ""

    def __init__(self, value_range, n_isolators: int, shared: bool):
        self.range = _as_range(value_range)
        self.shared = shared
        self.cols = np.full(n_isolators, -1)

    @property
    def free(self) -> bool:
        return self.range[1] > self.range[0]

    def allocate_shared(self, columns):
        if self.free and self.shared:
            self.cols[:] = columns.add(self.label, *self.range, unit=self.unit)

    def allocate_isolator(self, columns, i, name):
        if self.free and not self.shared:
            self.cols[i] = columns.add(f"{self.label}[{name}]", *self.range, unit=self.unit)

    def values(self, X) -> np.ndarray:
        """(..., n) the scalar of every isolator (the fixed value where not a variable)."""
        return column_values(X, self.cols, np.full(self.cols.shape, self.range[0]))

    def encode_values(self, x, per_isolator) -> None:
        for c in np.unique(self.cols[self.cols >= 0]):
            x[c] = float(np.mean(per_isolator[self.cols == c]))


class AxialStiffness(_PerIsolatorScalar):
    """The axial stiffness k_a [N/m] along the isolator's own ``axial_axis`` (p, q or r).

    Decoding sets all three springs to k_a; :class:`AxialToRadial` (which follows it)
    then divides the two radial ones by the ratio.
    """

    label = "k_axial"
    unit = "N/m"

    def __init__(self, value_range, n_isolators, shared, axial_axis="q"):
        super().__init__(value_range, n_isolators, shared)
        self.axial_index = AXIS_INDEX[axial_axis]

    @classmethod
    def from_settings(cls, settings, n_isolators, **context):
        if settings.axial_stiffness_n_per_m is None:
            return None
        if getattr(settings, "part", None) is not None:
            raise ModelError(f"{_WHERE}.axial_stiffness_n_per_m: a part choice ({_WHERE}.part) sets the "
                             "stiffness of every isolator; remove axial_stiffness_n_per_m (or the part)")
        return cls(settings.axial_stiffness_n_per_m, n_isolators, settings.isolator_type == "single",
                   settings.axial_axis)

    def decode(self, X, design):
        design.stiffness_n_per_m = np.repeat(self.values(X)[..., None], 3, axis=-1)

    def encode(self, x, design):
        self.encode_values(x, design.stiffness_n_per_m[:, self.axial_index])


class AxialToRadial(_PerIsolatorScalar):
    """The axial-to-radial stiffness ratio r: radial springs = k_a / r (SPEC §1)."""

    label = "axial_to_radial"

    def __init__(self, value_range, n_isolators, shared, axial_axis="q"):
        super().__init__(value_range, n_isolators, shared)
        self.axial_index = AXIS_INDEX[axial_axis]
        self.radial = [a for a in range(3) if a != self.axial_index]

    @classmethod
    def from_settings(cls, settings, n_isolators, **context):
        ratio = cls(settings.axial_to_radial, n_isolators, settings.isolator_type == "single", settings.axial_axis)
        if settings.axial_stiffness_n_per_m is not None:
            return ratio
        if ratio.free and getattr(settings, "part", None) is not None:
            raise ModelError(f"{_WHERE}.axial_to_radial: a part choice ({_WHERE}.part) sets the stiffness "
                             "of every isolator; remove the ratio range (or the part)")
        if ratio.free:
            raise ModelError(
                f"{_WHERE}.axial_to_radial: an optimised ratio [min, max] needs "
                f"{_WHERE}.axial_stiffness_n_per_m (a number or [min, max]); the radial "
                "stiffness is the axial one divided by the ratio"
            )
        return None  # without an axial stiffness the project's own springs are kept

    def decode(self, X, design):
        k = design.stiffness_n_per_m
        axial = k[..., self.axial_index].copy()
        radial = axial / self.values(X)
        for a in self.radial:
            k[..., a] = radial

    def encode(self, x, design):
        k = design.stiffness_n_per_m
        self.encode_values(x, k[:, self.axial_index] / k[:, self.radial].mean(axis=1))


class Orientation(VariableKind):
    """The three angles (rx, ry, rz) [deg] of every isolator within one range."""

    category = "orientation"

    def __init__(self, angle_range_deg, n_isolators):
        self.range = _as_range(angle_range_deg)
        self.cols = np.full((n_isolators, 3), -1)
        if self.range[0] < -180 or self.range[1] > 180:
            raise ModelError(f"{_WHERE}.orientation_deg: expected bounds within [-180, 180] deg, got "
                             f"{list(self.range)}")

    @classmethod
    def from_settings(cls, settings, n_isolators, **context):
        if settings.orientation_deg is None:
            return None
        return cls(settings.orientation_deg, n_isolators)

    @property
    def free(self) -> bool:
        return self.range[1] > self.range[0]

    def allocate_isolator(self, columns, i, name):
        if self.free:
            for a in range(3):
                self.cols[i, a] = columns.add(f"angle_{_AXES[a]}[{name}]", *self.range, unit="deg")

    def decode(self, X, design):
        design.orientation_rad = np.radians(column_values(X, self.cols, np.full(self.cols.shape, self.range[0])))

    def encode(self, x, design):
        degrees = design.orientation_rad * DEG_PER_RAD
        for (i, a), c in np.ndenumerate(self.cols):
            if c >= 0:
                x[c] = degrees[i, a]


class Location(VariableKind):
    """Where each isolator sits, in a :class:`~isolab.optim.location.LocationSpace`.

    Per isolator: a region index (several regions, not for candidates), then one value
    per free axis (continuous: fraction of the region; discrete: grid index) or one
    candidate index.
    """

    category = "location"

    def __init__(self, space: LocationSpace, n_isolators: int):
        self.space = space
        self.region_cols = np.full(n_isolators, -1)
        n_loc = 1 if space.kind == "candidates" else len(space.free_axes)
        self.loc_cols = np.full((n_isolators, n_loc), -1)

    @classmethod
    def from_settings(cls, settings, n_isolators, **context):
        if settings.location is None:
            return None
        return cls(location_space(settings.location, n_isolators), n_isolators)

    @property
    def free(self) -> bool:
        return True

    def allocate_isolator(self, columns, i, name):
        space = self.space
        if space.kind != "candidates" and space.n_regions > 1:
            self.region_cols[i] = columns.add(f"region[{name}]", 0, space.n_regions - 1, integer=True)
        if space.kind == "continuous":
            for j, a in enumerate(space.free_axes):
                self.loc_cols[i, j] = columns.add(f"{_AXES[a]}[{name}]", 0.0, 1.0, unit="fraction of region")
        elif space.kind == "discrete":
            for j, a in enumerate(space.free_axes):
                self.loc_cols[i, j] = columns.add(f"grid_{_AXES[a]}[{name}]", 0, space.count_max[a] - 1, integer=True)
        else:
            self.loc_cols[i, 0] = columns.add(f"candidate[{name}]", 0, space.n_points - 1, integer=True)

    def choice(self, X):
        """(region (..., n) int, location values (..., n, A)) of designs X."""
        n = self.region_cols.size
        region = column_values(X, self.region_cols, np.zeros(n))
        region = np.clip(np.rint(region), 0, max(self.space.n_regions - 1, 0)).astype(int)
        return region, column_values(X, self.loc_cols, np.zeros(self.loc_cols.shape))

    def decode(self, X, design):
        design.positions_m = self.space.positions(*self.choice(X))

    def encode(self, x, design):
        for i, p in enumerate(design.positions_m):
            r, vals = self.space.encode(p)
            if self.region_cols[i] >= 0:
                x[self.region_cols[i]] = r
            for j, v in enumerate(vals):
                x[self.loc_cols[i, j]] = v


class Part(VariableKind):
    """Which catalog part (isolator type) every isolator is (SPEC §10): an integer variable.

    ``choose="single"``: one column, one part for all isolators; ``"individual"``: one
    column per isolator. Decoding writes each isolator's part index, its static stiffness
    (the type's, at its reference temperature) and loss-factor scale;
    :meth:`~isolab.optim.problem.OptimizationProblem.decode` then gathers the parts'
    frequency tables, temperature factors and ratings (:meth:`at_temperature`, :meth:`ratings`).

    Parameters
    ----------
    types : sequence of IsolatorType — the candidate parts, in the order of the index
    records : sequence of dict — their file records (what a saved design adds to the
        project's ``isolator_types``)
    n_isolators : int
    shared : bool — one part for all isolators
    """

    category = "part"

    def __init__(self, types, records, n_isolators: int, shared: bool):
        self.types: tuple[IsolatorType, ...] = tuple(types)
        self.records = tuple(records)
        if not self.types:
            raise ModelError(f"{_WHERE}.part.types: expected at least one part")
        self.names = [t.name for t in self.types]
        self.shared = shared
        self.cols = np.full(n_isolators, -1)
        self.stiffness = np.array([t.stiffness_n_per_m for t in self.types], dtype=float)  # (T, 3)
        self.loss = np.array([t.nominal_loss_factor for t in self.types])  # (T,)
        self.frequency_dependent = any(t.frequency_dependent for t in self.types)
        rated = RatingArrays.of_isolators([SimpleNamespace(isolator_type=t) for t in self.types])
        if rated is not None and np.unique(rated.axial_index).size > 1:
            raise ModelError(f"{_WHERE}.part.types: the parts' rated axial axes differ "
                             f"({', '.join(f'{n}: {a}' for n, a in zip(self.names, rated.axial_axes))}); "
                             "choose among parts loaded along the same own axis")
        self._ratings = rated
        self._at: dict = {}

    @classmethod
    def from_settings(cls, settings, n_isolators, **context):
        part = getattr(settings, "part", None)
        if part is None:
            return None
        pairs = context.get("part_types")
        if not pairs:
            raise ModelError(f"{_WHERE}.part.types: the candidate parts were not resolved (load the project "
                             "with isolab.io.load_project)")
        return cls([t for _, t in pairs], [r for r, _ in pairs], n_isolators, part.choose == "single")

    @property
    def free(self) -> bool:
        return len(self.types) > 1

    def allocate_shared(self, columns):
        if self.free and self.shared:
            self.cols[:] = columns.add("part", 0, len(self.types) - 1, integer=True)

    def allocate_isolator(self, columns, i, name):
        if self.free and not self.shared:
            self.cols[i] = columns.add(f"part[{name}]", 0, len(self.types) - 1, integer=True)

    def index(self, X) -> np.ndarray:
        """(..., n) int: every isolator's part of designs X."""
        idx = column_values(X, self.cols, np.zeros(self.cols.shape))
        return np.clip(np.rint(idx), 0, len(self.types) - 1).astype(int)

    def decode(self, X, design):
        idx = self.index(X)
        design.part_index = idx
        design.stiffness_n_per_m = self.stiffness[idx]
        design.loss_factor = self.loss[idx]

    def encode(self, x, design):
        n = self.cols.size
        names = design.type_names or ("",) * n
        axial = design.stiffness_n_per_m.mean(axis=-1)
        choice = np.empty(n, dtype=int)
        for i in range(n):
            if names[i] in self.names:
                choice[i] = self.names.index(names[i])
            else:  # the part nearest in (log) stiffness
                choice[i] = int(np.argmin(np.abs(np.log(self.stiffness.mean(axis=1) / axial[i]))))
        for c in np.unique(self.cols[self.cols >= 0]):
            x[c] = float(np.bincount(choice[self.cols == c]).argmax())

    # --- what the decode gathers per part ----------------------------------------------------------

    def at_temperature(self, temperature_c):
        """(static factor (T,), FrequencyDependence (T, N) or None) of the parts at a temperature [°C]."""
        key = None if temperature_c is None else float(temperature_c)
        if key not in self._at:
            factor = np.array([float(t.static_stiffness_factor(temperature_c)) for t in self.types])
            dependence = (FrequencyDependence.of_types(self.types, temperature_c)
                          if self.frequency_dependent else None)
            self._at[key] = (factor, dependence)
        return self._at[key]

    def dependence(self, index, temperature_c) -> FrequencyDependence | None:
        """The frequency tables of isolators with parts ``index`` (..., n) at a temperature (None: constant)."""
        _, dep = self.at_temperature(temperature_c)
        if dep is None:
            return None
        return FrequencyDependence(dep.log10_frequency_hz[index], dep.stiffness_ratio[index], dep.loss_shape[index])

    def static_factor(self, index, temperature_c) -> np.ndarray:
        """(..., n) static stiffness factor of the parts ``index`` at a temperature."""
        return self.at_temperature(temperature_c)[0][index]

    def ratings(self, index) -> RatingArrays | None:
        """The ratings of isolators with parts ``index`` (..., n); None when no part is rated."""
        r = self._ratings
        if r is None:
            return None
        n = index.shape[-1]
        gathered = {f: getattr(r, f)[index] for f in (
            "axial_load_min_n", "axial_load_max_n", "radial_load_max_n", "max_deflection_axial_m",
            "max_deflection_radial_m", "temperature_min_c", "temperature_max_c")}
        return replace(r, axial_index=np.full(n, int(r.axial_index[0])), type_names=("",) * n, **gathered)

    def names_of(self, x) -> list[str]:
        """The part of every isolator of one design x (D,)."""
        return [self.names[k] for k in self.index(np.asarray(x, dtype=float))]


#: every kind of design variable, in decoding order (the ratio follows the stiffness)
VARIABLE_KINDS: tuple[type[VariableKind], ...] = (Part, AxialStiffness, AxialToRadial, Orientation, Location)


def variable_kinds(settings, n_isolators: int, **context) -> list[VariableKind]:
    """The kinds a project's ``optimization.variables`` section asks for, in decoding order
    (``context``: see :meth:`VariableKind.from_settings`)."""
    kinds = (cls.from_settings(settings, n_isolators, **context) for cls in VARIABLE_KINDS)
    return [kind for kind in kinds if kind is not None]
