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
from dataclasses import dataclass

import numpy as np

from ..core.units import DEG_PER_RAD
from ..core.errors import ModelError
from .location import LocationSpace, location_space

__all__ = [
    "Variable", "DesignArrays", "VariableKind", "AxialStiffness", "AxialToRadial", "Orientation", "Location",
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
    orientation_rad (..., n, 3); positions_m (..., n, 3).
    """

    stiffness_n_per_m: np.ndarray
    loss_factor: np.ndarray
    orientation_rad: np.ndarray
    positions_m: np.ndarray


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
    def from_settings(cls, settings, n_isolators: int) -> "VariableKind | None":
        """The kind a project's ``optimization.variables`` asks for, or None when it does not use it.

        ``settings`` is the :class:`~isolab.io.schema.VariablesModel`; raises ModelError
        naming the key of an inconsistent setting.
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
    def from_settings(cls, settings, n_isolators):
        if settings.axial_stiffness_n_per_m is None:
            return None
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
    def from_settings(cls, settings, n_isolators):
        ratio = cls(settings.axial_to_radial, n_isolators, settings.isolator_type == "single", settings.axial_axis)
        if settings.axial_stiffness_n_per_m is not None:
            return ratio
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
    def from_settings(cls, settings, n_isolators):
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
    def from_settings(cls, settings, n_isolators):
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


#: every kind of design variable, in decoding order (the ratio follows the stiffness)
VARIABLE_KINDS: tuple[type[VariableKind], ...] = (AxialStiffness, AxialToRadial, Orientation, Location)


def variable_kinds(settings, n_isolators: int) -> list[VariableKind]:
    """The kinds a project's ``optimization.variables`` section asks for, in decoding order."""
    kinds = (cls.from_settings(settings, n_isolators) for cls in VARIABLE_KINDS)
    return [kind for kind in kinds if kind is not None]
