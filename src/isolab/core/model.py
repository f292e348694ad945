"""Model objects: the rigid body, its isolators, points of interest, the mount system.

Everything here is SI (m, kg, kg·m², N/m, rad, m/s²); the names carry the unit so
that callers at the edges (files, GUI, reports) convert explicitly.

Conventions (SPEC §1): the global frame sits at the centre of mass; products of
inertia are the positive integrals ``Ixy = ∫ x y dm`` and enter the inertia tensor
with a minus sign; an isolator's orientation angles ``(rx, ry, rz)`` give
``R = Rx(rx) @ Ry(ry) @ Rz(rz)`` and its global stiffness ``Kg = R.T @ diag(k) @ R``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import ModelError
from .frequency_dependence import FrequencyDependence
from .isolator_types import IsolatorType
from .ratings import RatingArrays
from .units import STANDARD_GRAVITY

__all__ = [
    "RigidBody",
    "Isolator",
    "PointOfInterest",
    "MountSystem",
    "MountArrays",
    "STANDARD_GRAVITY",
]



def _vector3(value, name, *, positive=False, nonnegative=False):
    try:
        arr = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ModelError(f"{name}: expected 3 numbers, got {value!r}") from None
    if arr.size != 3:
        raise ModelError(f"{name}: expected 3 numbers, got {arr.size}")
    if not np.all(np.isfinite(arr)):
        raise ModelError(f"{name}: expected finite numbers, got {arr.tolist()}")
    if positive and np.any(arr <= 0):
        raise ModelError(f"{name}: expected 3 positive numbers, got {arr.tolist()}")
    if nonnegative and np.any(arr < 0):
        raise ModelError(f"{name}: expected 3 non-negative numbers, got {arr.tolist()}")
    arr.setflags(write=False)
    return arr


def _scalar(value, name, *, positive=False, nonnegative=False):
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ModelError(f"{name}: expected a number, got {value!r}") from None
    if not np.isfinite(x):
        raise ModelError(f"{name}: expected a finite number, got {value!r}")
    if positive and x <= 0:
        raise ModelError(f"{name}: expected a positive number, got {x:g}")
    if nonnegative and x < 0:
        raise ModelError(f"{name}: expected a non-negative number, got {x:g}")
    return x


@dataclass(frozen=True)
class RigidBody:
    """The isolated equipment, a rigid body.

    Parameters
    ----------
    mass_kg : float — mass [kg]
    ixx, iyy, izz : float — moments of inertia about the CG [kg·m²]
    ixy, ixz, iyz : float — products of inertia ``∫xy dm`` etc. about the CG [kg·m²]
    """

    mass_kg: float
    ixx: float
    iyy: float
    izz: float
    ixy: float = 0.0
    ixz: float = 0.0
    iyz: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "mass_kg", _scalar(self.mass_kg, "body.mass_kg", positive=True))
        for key in ("ixx", "iyy", "izz"):
            object.__setattr__(self, key, _scalar(getattr(self, key), f"body.inertia_kgm2.{key}", positive=True))
        for key in ("ixy", "ixz", "iyz"):
            object.__setattr__(self, key, _scalar(getattr(self, key), f"body.inertia_kgm2.{key}"))
        eig = np.linalg.eigvalsh(self.inertia_tensor)
        if eig[0] <= 0:
            raise ModelError(
                "body.inertia_kgm2: the inertia tensor is not positive definite "
                f"(principal moments {', '.join(f'{e:.4g}' for e in eig)} kg·m²); "
                "check the products of inertia"
            )
        if eig[0] + eig[1] < eig[2] * (1 - 1e-9):
            raise ModelError(
                "body.inertia_kgm2: the principal moments "
                f"{', '.join(f'{e:.4g}' for e in eig)} kg·m² violate the triangle inequality "
                "(no physical body has them)"
            )

    @property
    def inertia_tensor(self) -> np.ndarray:
        """3×3 inertia tensor about the CG [kg·m²], products with a minus sign (thesis Eq. 18)."""
        return np.array(
            [
                [self.ixx, -self.ixy, -self.ixz],
                [-self.ixy, self.iyy, -self.iyz],
                [-self.ixz, -self.iyz, self.izz],
            ]
        )

    @property
    def mass_matrix(self) -> np.ndarray:
        """6×6 mass matrix [kg, kg·m²] in q = [x, y, z, rx, ry, rz]."""
        m = np.zeros((6, 6))
        m[:3, :3] = self.mass_kg * np.eye(3)
        m[3:, 3:] = self.inertia_tensor
        return m


@dataclass(frozen=True)
class Isolator:
    """One elastomeric isolator: three orthogonal springs and a loss factor.

    Parameters
    ----------
    name : str
    position_m : (3,) — attachment point relative to the CG [m]
    stiffness_n_per_m : (3,) — kp, kq, kr along the isolator's own axes [N/m]
    loss_factor : float — hysteretic loss factor eta [-] (required: 0 is undamped, which a
        random analysis refuses near the PSD's range, see :func:`~isolab.core.analysis.random_grid`)
    orientation_rad : (3,) — angles (rx, ry, rz), R = Rx Ry Rz [rad]
    isolator_type : IsolatorType, optional — the catalogue part (SPEC §8). Then
        ``stiffness_n_per_m`` is the static stiffness at the type's reference
        temperature and ``loss_factor`` the loss-factor scale (the type's
        :attr:`~IsolatorType.nominal_loss_factor`); :meth:`of_type` fills both. An
        optimizer or the GUI may change them: the type's static-factor and dynamic
        tables then scale what is given.
    """

    name: str
    position_m: np.ndarray
    stiffness_n_per_m: np.ndarray
    loss_factor: float
    orientation_rad: np.ndarray = field(default_factory=lambda: np.zeros(3))
    where: str = field(default="isolator", compare=False, repr=False)
    isolator_type: IsolatorType | None = None

    @classmethod
    def of_type(cls, name, position_m, isolator_type: IsolatorType, orientation_rad=(0.0, 0.0, 0.0),
                where="isolator") -> "Isolator":
        """An isolator of a catalogue type: its stiffness and loss factor come from the type."""
        if not isinstance(isolator_type, IsolatorType):
            raise ModelError(f"{where}.type: expected an IsolatorType, got {isolator_type!r}")
        return cls(name, position_m, np.array(isolator_type.stiffness_n_per_m), isolator_type.nominal_loss_factor,
                   orientation_rad, where, isolator_type)

    def __post_init__(self):
        w = self.where
        if not isinstance(self.name, str) or not self.name.strip():
            raise ModelError(f"{w}.name: expected a non-empty name, got {self.name!r}")
        object.__setattr__(self, "position_m", _vector3(self.position_m, f"{w}.position"))
        object.__setattr__(
            self, "stiffness_n_per_m", _vector3(self.stiffness_n_per_m, f"{w}.stiffness_n_per_m", positive=True)
        )
        object.__setattr__(self, "loss_factor", _scalar(self.loss_factor, f"{w}.loss_factor", nonnegative=True))
        if self.loss_factor > 2:
            raise ModelError(f"{w}.loss_factor: expected a value between 0 and 2, got {self.loss_factor:g}")
        object.__setattr__(self, "orientation_rad", _vector3(self.orientation_rad, f"{w}.orientation"))
        if self.isolator_type is not None and not isinstance(self.isolator_type, IsolatorType):
            raise ModelError(f"{w}.type: expected an IsolatorType, got {self.isolator_type!r}")


@dataclass(frozen=True)
class PointOfInterest:
    """A point on the body whose motion matters.

    Parameters
    ----------
    name : str
    position_m : (3,) — position relative to the CG [m]
    """

    name: str
    position_m: np.ndarray
    where: str = field(default="point", compare=False, repr=False)

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name.strip():
            raise ModelError(f"{self.where}.name: expected a non-empty name, got {self.name!r}")
        object.__setattr__(self, "position_m", _vector3(self.position_m, f"{self.where}.position"))


@dataclass(frozen=True)
class MountArrays:
    """The mount system as stacked arrays; leading batch axes ``...`` allowed.

    This is the form every analysis works on, so that Monte Carlo samples and
    optimizer populations are one array call.

    Attributes
    ----------
    mass_matrix : (6, 6) [kg, kg·m²]
    positions_m : (..., n, 3) [m]
    stiffness_n_per_m : (..., n, 3) [N/m]
    loss_factor : (..., n) [-]
    orientation_rad : (..., n, 3) [rad]
    gravity_ms2 : (3,) [m/s²]
    frequency_dependence : FrequencyDependence or None — the isolators' frequency
        tables (SPEC §8). None (the default) is the thesis model: constant stiffness
        and loss factor. With it, ``stiffness_n_per_m`` is the static stiffness at the
        analysis temperature and ``loss_factor`` each isolator's loss-factor scale, and
        :class:`~isolab.core.analysis.MountModel` solves directly per frequency.
    ratings : RatingArrays or None — the rated loads, deflections and temperatures of
        the isolators' types (SPEC §8); None when no isolator is rated
    """

    mass_matrix: np.ndarray
    positions_m: np.ndarray
    stiffness_n_per_m: np.ndarray
    loss_factor: np.ndarray
    orientation_rad: np.ndarray
    gravity_ms2: np.ndarray
    frequency_dependence: FrequencyDependence | None = None
    ratings: RatingArrays | None = None

    @property
    def batch_shape(self) -> tuple:
        return self.positions_m.shape[:-2]

    @property
    def mass_kg(self) -> float:
        return float(self.mass_matrix[0, 0])


@dataclass(frozen=True)
class MountSystem:
    """A rigid body on isolators, with gravity and points of interest.

    Parameters
    ----------
    body : RigidBody
    isolators : sequence of Isolator (at least one)
    gravity_ms2 : (3,) — gravity vector [m/s²], default (0, -9.80665, 0)
    points : sequence of PointOfInterest — the CG is always analysed in addition
    corners_m : (K, 3) or None — the body's outline (the 8 corners of its box, from the
        CG) [m], whose excursion relative to the base is the clearance a shock needs;
        None: the isolator attachment points stand for it
    temperature_c : float or None — operating temperature [°C] at which isolators of a
        type (SPEC §8) are evaluated; None: each type at its reference temperature.
        Isolators without a type do not depend on it.
    """

    body: RigidBody
    isolators: tuple
    gravity_ms2: np.ndarray = field(default_factory=lambda: np.array([0.0, -STANDARD_GRAVITY, 0.0]))
    points: tuple = ()
    corners_m: np.ndarray | None = None
    temperature_c: float | None = None

    def __post_init__(self):
        if not isinstance(self.body, RigidBody):
            raise ModelError("body: expected a RigidBody")
        isolators = tuple(self.isolators)
        if not isolators:
            raise ModelError("isolators: expected at least one isolator, got none")
        for i, iso in enumerate(isolators):
            if not isinstance(iso, Isolator):
                raise ModelError(f"isolators[{i}]: expected an Isolator")
        _unique([iso.name for iso in isolators], "isolators")
        points = tuple(self.points)
        for i, p in enumerate(points):
            if not isinstance(p, PointOfInterest):
                raise ModelError(f"points[{i}]: expected a PointOfInterest")
        _unique([p.name for p in points], "points")
        object.__setattr__(self, "isolators", isolators)
        object.__setattr__(self, "points", points)
        object.__setattr__(self, "gravity_ms2", _vector3(self.gravity_ms2, "gravity_ms2"))
        if self.corners_m is not None:
            corners = np.asarray(self.corners_m, dtype=float).reshape(-1, 3)
            if not np.all(np.isfinite(corners)):
                raise ModelError("body.dimensions_mm: expected finite box corners")
            corners.setflags(write=False)
            object.__setattr__(self, "corners_m", corners)
        if self.temperature_c is not None:
            t = _scalar(self.temperature_c, "temperature_c")
            object.__setattr__(self, "temperature_c", t)
            for iso in isolators:
                if iso.isolator_type is not None:
                    iso.isolator_type.check_temperature(t, "temperature_c")

    @property
    def frequency_dependent(self) -> bool:
        """True when any isolator's type has a dynamic table."""
        return any(i.isolator_type is not None and i.isolator_type.frequency_dependent for i in self.isolators)

    def arrays(self) -> MountArrays:
        """The system as stacked arrays (no batch axis), at :attr:`temperature_c`.

        Isolators of a type get their static stiffness at the temperature; when any
        type is frequency-dependent the arrays carry the tables
        (:class:`~isolab.core.frequency_dependence.FrequencyDependence`).
        """
        types = [i.isolator_type for i in self.isolators]
        stiffness = np.array([i.stiffness_n_per_m for i in self.isolators])
        factor = np.array([1.0 if t is None else float(t.static_stiffness_factor(self.temperature_c)) for t in types])
        return MountArrays(
            mass_matrix=self.body.mass_matrix,
            positions_m=np.array([i.position_m for i in self.isolators]),
            stiffness_n_per_m=stiffness * factor[:, None],
            loss_factor=np.array([i.loss_factor for i in self.isolators]),
            orientation_rad=np.array([i.orientation_rad for i in self.isolators]),
            gravity_ms2=np.array(self.gravity_ms2),
            frequency_dependence=(FrequencyDependence.of_types(types, self.temperature_c)
                                  if self.frequency_dependent else None),
            ratings=RatingArrays.of_isolators(self.isolators),
        )

    def at_temperature(self, temperature_c) -> "MountSystem":
        """The same system at another operating temperature [°C] (None: the types' reference)."""
        return MountSystem(self.body, self.isolators, self.gravity_ms2, self.points, self.corners_m, temperature_c)

    @property
    def point_positions_m(self) -> np.ndarray:
        """(P, 3) positions of the project's points of interest [m] (CG not included)."""
        return np.array([p.position_m for p in self.points]).reshape(-1, 3)

    def with_isolators(self, isolators) -> "MountSystem":
        return MountSystem(self.body, tuple(isolators), self.gravity_ms2, self.points, self.corners_m,
                           self.temperature_c)


def _unique(names, where):
    seen = set()
    for i, n in enumerate(names):
        if n in seen:
            raise ModelError(f"{where}[{i}].name: the name {n!r} is used twice; names must be unique")
        seen.add(n)
