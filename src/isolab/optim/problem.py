"""The design space of an optimization: every scenario of thesis Table 2.1.

A project's ``optimization.variables`` section chooses what is optimised:

=====================  ==============================================================
parameters             ``axial_stiffness_n_per_m`` a number (fixed) or [min, max];
                       ``axial_to_radial`` a number (fixed) or [min, max]; radial
                       stiffness = axial / ratio, the axial spring along the
                       isolator's own ``axial_axis`` (p, q or r).
                       ``isolator_type: single`` shares one stiffness and ratio,
                       ``individual`` gives every isolator its own.
orientation            ``orientation_deg: [min, max]`` frees the three angles of
                       every isolator (fixed orientation when absent).
location               ``location.kind``: ``continuous`` (anywhere in the boxes of
                       ``regions``), ``discrete`` (a grid of step ``grid_mm`` in the
                       boxes, ends included) or ``candidates`` (the points
                       ``candidates_mm``, each used at most once).
=====================  ==============================================================

The number of isolators and their loss factors are the project's. A design is one
vector ``x``; :meth:`OptimizationProblem.decode` turns a population ``(S, D)`` into
batched :class:`~isolab.core.model.MountArrays`. Location variables per isolator:
a region index (when there are several regions) and, per axis along which the
regions extend, a normalised coordinate in [0, 1] (continuous) or an integer grid
index (discrete); candidate points are one integer index per isolator.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..core.analysis import response_points
from ..core.errors import ModelError
from ..core.excitation import HarmonicExcitation, RandomExcitation
from ..core.limits import Limits
from ..core.model import STANDARD_GRAVITY, MountArrays, MountSystem
from ..core.units import M_PER_MM

__all__ = ["Variable", "LocationSpace", "OptimizationProblem", "SCENARIOS"]

AXIS_INDEX = {"p": 0, "q": 1, "r": 2}
_AXES = ("x", "y", "z")
_WHERE = "optimization.variables"

#: the rows of thesis Table 2.1 and the keys that select them
SCENARIOS = (
    "parameters, single isolator type, fixed orientation",
    "parameters, single isolator type, free orientation",
    "parameters, individual isolator types, fixed orientation",
    "parameters, individual isolator types, free orientation",
    "continuous location, fixed parameters",
    "continuous location, free parameters",
    "discrete location, fixed parameters",
    "discrete location, free parameters",
    "candidate points, fixed parameters",
    "candidate points, free parameters",
)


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


def _axis_points(lo, hi, step):
    """Grid coordinates from lo to hi with the given step, both ends included [m]."""
    if hi - lo <= 1e-12:
        return np.array([lo])
    n = int(np.floor((hi - lo) / step + 1e-9))
    pts = lo + step * np.arange(n + 1)
    if hi - pts[-1] > 1e-9 * max(step, 1e-12) + 1e-12:
        pts = np.append(pts, hi)
    return pts


class LocationSpace:
    """Where the isolators may go: boxes (continuous or gridded) or candidate points.

    All coordinates are relative to the CG [m].
    """

    def __init__(self, kind, boxes_m=(), grid_step_m=None, candidates_m=()):
        self.kind = kind
        self.boxes = [(np.asarray(lo, float), np.asarray(hi, float)) for lo, hi in boxes_m]
        self.candidates = np.asarray(candidates_m, dtype=float).reshape(-1, 3)
        self.grid_step = grid_step_m
        if kind in ("continuous", "discrete"):
            widths = np.array([hi - lo for lo, hi in self.boxes])
            if kind == "continuous":
                #: axes along which some region extends
                self.free_axes = [a for a in range(3) if np.any(widths[:, a] > 1e-12)]
            else:
                self.axis_points = [[_axis_points(lo[a], hi[a], grid_step_m) for a in range(3)] for lo, hi in self.boxes]
                self.counts = np.array([[len(p) for p in pts] for pts in self.axis_points])  # (R, 3)
                self.count_max = self.counts.max(axis=0)
                self.free_axes = [a for a in range(3) if self.count_max[a] > 1]
                self.n_points = int(np.prod(self.counts, axis=1).sum())
                # flat numbering of every grid point, region-major then x, y, z
                self._offsets = np.concatenate(([0], np.cumsum(np.prod(self.counts, axis=1))))[:-1]
                self.points = np.concatenate(
                    [np.stack(np.meshgrid(*pts, indexing="ij"), axis=-1).reshape(-1, 3) for pts in self.axis_points]
                )
        else:
            self.free_axes = []
            self.n_points = len(self.candidates)
            self.points = self.candidates

    @property
    def n_regions(self) -> int:
        return len(self.boxes)

    # --- decoding ---------------------------------------------------------------------------------

    def grid_indices(self, region, values):
        """Per-axis grid index of each region from the (shared) integer variables, (..., 3)."""
        counts = self.counts[region]  # (..., 3)
        idx = np.zeros(region.shape + (3,), dtype=int)
        for j, a in enumerate(self.free_axes):
            i = np.clip(np.rint(values[..., j]), 0, self.count_max[a] - 1)
            if np.all(self.counts[:, a] == self.count_max[a]):
                idx[..., a] = i.astype(int)
            else:
                # regions with fewer grid points along this axis: scale the index
                scaled = np.rint(i * (counts[..., a] - 1) / (self.count_max[a] - 1))
                idx[..., a] = scaled.astype(int)
        return idx

    def flat_index(self, region, values):
        """Number of the grid point / candidate chosen, (...,)."""
        if self.kind == "candidates":
            return np.clip(np.rint(values[..., 0]), 0, self.n_points - 1).astype(int)
        idx = self.grid_indices(region, values)
        counts = self.counts[region]
        flat = (idx[..., 0] * counts[..., 1] + idx[..., 1]) * counts[..., 2] + idx[..., 2]
        return self._offsets[region] + flat

    def positions(self, region, values):
        """Positions (..., 3) [m] from region indices (...) and location variables (..., A)."""
        if self.kind == "continuous":
            lo = np.array([b[0] for b in self.boxes])[region]
            hi = np.array([b[1] for b in self.boxes])[region]
            t = np.full(region.shape + (3,), 0.5)
            for j, a in enumerate(self.free_axes):
                # not clipped: the polish's finite differences step just past a region's edge
                t[..., a] = values[..., j]
            return lo + t * (hi - lo)
        return self.points[self.flat_index(region, values)]

    # --- encoding ---------------------------------------------------------------------------------

    def encode(self, position_m):
        """(region, location values) nearest to a position [m]."""
        p = np.asarray(position_m, dtype=float)
        if self.kind == "candidates":
            return 0, [float(np.argmin(np.linalg.norm(self.candidates - p, axis=1)))]
        if self.kind == "continuous":
            dist = [np.linalg.norm(np.clip(p, lo, hi) - p) for lo, hi in self.boxes]
            r = int(np.argmin(dist))
            lo, hi = self.boxes[r]
            vals = []
            for a in self.free_axes:
                w = hi[a] - lo[a]
                vals.append(float(np.clip((p[a] - lo[a]) / w, 0, 1)) if w > 1e-12 else 0.5)
            return r, vals
        k = int(np.argmin(np.linalg.norm(self.points - p, axis=1)))
        return self.encode_flat(k)

    def encode_flat(self, k):
        """(region, location values) of grid point / candidate number k."""
        if self.kind == "candidates":
            return 0, [float(k)]
        r = int(np.searchsorted(self._offsets, k, side="right") - 1)
        local = k - self._offsets[r]
        c = self.counts[r]
        idx = [local // (c[1] * c[2]), (local // c[2]) % c[1], local % c[2]]
        vals = []
        for a in self.free_axes:
            if c[a] == self.count_max[a] or c[a] == 1:
                vals.append(float(idx[a]))
            else:
                vals.append(float(np.rint(idx[a] * (self.count_max[a] - 1) / (c[a] - 1))))
        return r, vals


@dataclass(frozen=True)
class _Layout:
    """Column numbers of each kind of variable in the design vector (-1 = not a variable)."""

    k_cols: np.ndarray  # (n,) column of each isolator's axial stiffness
    ratio_cols: np.ndarray  # (n,)
    angle_cols: np.ndarray  # (n, 3)
    region_cols: np.ndarray  # (n,)
    loc_cols: np.ndarray  # (n, A)


class OptimizationProblem:
    """Objective, limits and design variables of one optimization (SI inside).

    Build it with :meth:`from_project`; the optimizer (:func:`isolab.optim.optimize`)
    and the evaluator (:class:`isolab.optim.objective.Evaluator`) work on it.

    Attributes
    ----------
    system : MountSystem — the project's system (body, points, gravity, isolators)
    harmonic, random : excitations (either may be None)
    limits : Limits (SI)
    quantity : "acceleration" or "displacement"; excitation : "random" or "harmonic"
    point_names : list — CG first (the points of Eq. 70/71)
    point_positions_m : (P, 3) [m]
    weights : (P,) — the K_j of Eq. 70/71, normalised to sum 1
    variables : tuple of Variable
    scenario : str — the row of thesis Table 2.1
    """

    def __init__(self, system: MountSystem, *, harmonic=None, random=None, limits=None,
                 quantity="acceleration", excitation="random", weights=None,
                 isolator_type="single", axial_axis="q", axial_stiffness=None, axial_to_radial=1.0,
                 orientation_deg=None, location: LocationSpace | None = None):
        self.system = system
        self.harmonic: HarmonicExcitation | None = harmonic
        self.random: RandomExcitation | None = random
        self.limits = limits if limits is not None else Limits()
        self.quantity = quantity
        self.excitation = excitation
        self.point_names, self.point_positions_m = response_points(system)
        self.isolator_names = [iso.name for iso in system.isolators]
        self.base = system.arrays()
        self.n_isolators = n = len(system.isolators)
        self.isolator_type = isolator_type
        self.axial_axis = axial_axis
        self.axial_index = AXIS_INDEX[axial_axis]
        self.location = location
        self._check_excitation()
        self.weights = self._weights(weights)

        def as_range(v):
            if v is None:
                return None
            if isinstance(v, (list, tuple)):
                return (float(v[0]), float(v[1]))
            return (float(v), float(v))

        self.k_range = as_range(axial_stiffness)
        self.ratio_range = as_range(axial_to_radial)
        self.angle_range = as_range(orientation_deg)
        free_k = self.k_range is not None and self.k_range[1] > self.k_range[0]
        free_ratio = self.ratio_range[1] > self.ratio_range[0]
        free_angles = self.angle_range is not None and self.angle_range[1] > self.angle_range[0]
        if free_ratio and self.k_range is None:
            raise ModelError(
                f"{_WHERE}.axial_to_radial: an optimised ratio [min, max] needs "
                f"{_WHERE}.axial_stiffness_n_per_m (a number or [min, max]); the radial "
                "stiffness is the axial one divided by the ratio"
            )
        if self.angle_range is not None and (self.angle_range[0] < -180 or self.angle_range[1] > 180):
            raise ModelError(f"{_WHERE}.orientation_deg: expected bounds within [-180, 180] deg, got "
                             f"{list(self.angle_range)}")
        variables = []
        shared = isolator_type == "single"
        names = self.isolator_names
        k_cols = np.full(n, -1)
        ratio_cols = np.full(n, -1)
        angle_cols = np.full((n, 3), -1)
        region_cols = np.full(n, -1)
        n_loc = 0 if location is None else (1 if location.kind == "candidates" else len(location.free_axes))
        loc_cols = np.full((n, n_loc), -1)

        def add(name, lo, hi, integer=False, unit=""):
            variables.append(Variable(name, float(lo), float(hi), integer, unit))
            return len(variables) - 1

        if shared:
            if free_k:
                k_cols[:] = add("k_axial", *self.k_range, unit="N/m")
            if free_ratio:
                ratio_cols[:] = add("axial_to_radial", *self.ratio_range)
        for i, name in enumerate(names):
            if not shared and free_k:
                k_cols[i] = add(f"k_axial[{name}]", *self.k_range, unit="N/m")
            if not shared and free_ratio:
                ratio_cols[i] = add(f"axial_to_radial[{name}]", *self.ratio_range)
            if free_angles:
                for a in range(3):
                    angle_cols[i, a] = add(f"angle_{_AXES[a]}[{name}]", *self.angle_range, unit="deg")
            if location is not None:
                if location.kind != "candidates" and location.n_regions > 1:
                    region_cols[i] = add(f"region[{name}]", 0, location.n_regions - 1, integer=True)
                if location.kind == "continuous":
                    for j, a in enumerate(location.free_axes):
                        loc_cols[i, j] = add(f"{_AXES[a]}[{name}]", 0.0, 1.0, unit="fraction of region")
                elif location.kind == "discrete":
                    for j, a in enumerate(location.free_axes):
                        loc_cols[i, j] = add(f"grid_{_AXES[a]}[{name}]", 0, location.count_max[a] - 1, integer=True)
                else:
                    loc_cols[i, 0] = add(f"candidate[{name}]", 0, location.n_points - 1, integer=True)
        if not variables:
            raise ModelError(
                f"{_WHERE}: nothing to optimise; give a stiffness or ratio range "
                "(axial_stiffness_n_per_m / axial_to_radial: [min, max]), orientation_deg "
                "or a location"
            )
        self.variables = tuple(variables)
        self.layout = _Layout(k_cols, ratio_cols, angle_cols, region_cols, loc_cols)
        self.lower = np.array([v.lower for v in variables])
        self.upper = np.array([v.upper for v in variables])
        self.integrality = np.array([v.integer for v in variables])
        self.scenario = self._scenario(free_k or free_ratio, free_angles)

    # --- construction -----------------------------------------------------------------------------

    @classmethod
    def from_project(cls, project) -> "OptimizationProblem":
        """From an :class:`isolab.io.Project` (its ``optimization:`` section).

        Raises
        ------
        ModelError
            naming the key of an invalid or inconsistent setting.
        """
        opt = project.model.optimization
        if opt is None:
            raise ModelError("optimization: the project has no optimization section; add one (SPEC §6.1)")
        var = opt.variables
        location = None
        if var.location is not None:
            location = _location_space(var.location, len(project.model.isolators))
        return cls(
            project.system(),
            harmonic=project.harmonic(),
            random=project.random(),
            limits=project.limits(),
            quantity=opt.objective.quantity,
            excitation=opt.objective.excitation,
            weights=dict(opt.objective.weights),
            isolator_type=var.isolator_type,
            axial_axis=var.axial_axis,
            axial_stiffness=var.axial_stiffness_n_per_m,
            axial_to_radial=var.axial_to_radial,
            orientation_deg=var.orientation_deg,
            location=location,
        )

    def _check_excitation(self):
        if self.excitation == "random" and self.random is None:
            raise ModelError("optimization.objective.excitation: 'random' needs excitation.random in the project")
        if self.excitation == "harmonic" and self.harmonic is None:
            raise ModelError("optimization.objective.excitation: 'harmonic' needs excitation.harmonic in the project")
        available = {"random": self.random, "harmonic": self.harmonic}
        for spec in self.limits.specs():
            if spec.needs is not None and available.get(spec.needs) is None:
                raise ModelError(
                    f"optimization.limits.{spec.key}: this limit needs excitation.{spec.needs} in the project "
                    "(remove the limit or add the excitation)"
                )

    def _weights(self, weights):
        names = self.point_names
        if not weights:
            w = np.ones(len(names))
        else:
            w = np.zeros(len(names))
            for key, value in weights.items():
                if key not in names:
                    raise ModelError(
                        f"optimization.objective.weights.{key}: no such point; the points are "
                        + ", ".join(names)
                    )
                w[names.index(key)] = float(value)
        if not np.any(w > 0):
            raise ModelError("optimization.objective.weights: at least one point needs a positive weight")
        return w / w.sum()

    def _scenario(self, free_params, free_angles):
        if self.location is None:
            kind = "single isolator type" if self.isolator_type == "single" else "individual isolator types"
            return f"parameters, {kind}, {'free' if free_angles else 'fixed'} orientation"
        kind = {"continuous": "continuous location", "discrete": "discrete location",
                "candidates": "candidate points"}[self.location.kind]
        text = f"{kind}, {'free' if free_params else 'fixed'} parameters"
        if free_angles:
            text += ", free orientation"
        return text

    # --- sizes and units --------------------------------------------------------------------------

    @property
    def size(self) -> int:
        return len(self.variables)

    @property
    def continuous(self) -> np.ndarray:
        return ~self.integrality

    @property
    def has_discrete_location(self) -> bool:
        return self.location is not None and self.location.kind in ("discrete", "candidates")

    @property
    def objective_unit(self) -> str:
        if self.quantity == "acceleration":
            return "g-rms" if self.excitation == "random" else "g"
        return "mm-rms" if self.excitation == "random" else "mm"

    @property
    def bounds(self):
        return list(zip(self.lower, self.upper))

    # --- decoding ---------------------------------------------------------------------------------

    def _column(self, X, cols, default):
        """Values of columns ``cols`` (-1 = use ``default``), broadcast over the batch."""
        cols = np.asarray(cols)
        out = np.broadcast_to(np.asarray(default, dtype=float), X.shape[:-1] + cols.shape).copy()
        mask = cols >= 0
        if np.any(mask):
            out[..., mask] = X[..., cols[mask]]
        return out

    def round_integers(self, X):
        """Integer variables rounded and clipped into their bounds."""
        X = np.array(X, dtype=float)
        if np.any(self.integrality):
            ii = self.integrality
            X[..., ii] = np.clip(np.rint(X[..., ii]), self.lower[ii], self.upper[ii])
        return X

    def decode(self, X) -> MountArrays:
        """Batched mount arrays for designs X (..., D); duplicates are repaired first."""
        X = self.repair(X)
        lay = self.layout
        n = self.n_isolators
        base = self.base
        batch = X.shape[:-1]
        if self.k_range is None:
            stiffness = np.broadcast_to(base.stiffness_n_per_m, batch + (n, 3)).copy()
        else:
            k = self._column(X, lay.k_cols, np.full(n, self.k_range[0]))
            ratio = self._column(X, lay.ratio_cols, np.full(n, self.ratio_range[0]))
            stiffness = np.repeat((k / ratio)[..., None], 3, axis=-1)
            stiffness[..., self.axial_index] = k
        if self.angle_range is None:
            orientation = np.broadcast_to(base.orientation_rad, batch + (n, 3)).copy()
        else:
            orientation = np.radians(self._column(X, lay.angle_cols, np.full((n, 3), self.angle_range[0])))
        if self.location is None:
            positions = np.broadcast_to(base.positions_m, batch + (n, 3)).copy()
        else:
            region = self._column(X, lay.region_cols, np.zeros(n))
            region = np.clip(np.rint(region), 0, max(self.location.n_regions - 1, 0)).astype(int)
            values = self._column(X, lay.loc_cols, np.zeros(lay.loc_cols.shape))
            positions = self.location.positions(region, values)
        return replace(
            base,
            positions_m=positions,
            stiffness_n_per_m=stiffness,
            loss_factor=np.broadcast_to(base.loss_factor, batch + (n,)).copy(),
            orientation_rad=orientation,
        )

    def repair(self, X):
        """Designs with integers rounded and every discrete location used at most once.

        An isolator whose grid point or candidate is already taken by an earlier one
        moves to the nearest free point (deterministic, so a design vector always
        means the same layout).
        """
        X = self.round_integers(np.asarray(X, dtype=float))
        if not self.has_discrete_location:
            return X
        loc = self.location
        lay = self.layout
        flat2d = X.reshape(-1, X.shape[-1])
        region = self._column(flat2d, lay.region_cols, np.zeros(self.n_isolators)).astype(int)
        values = self._column(flat2d, lay.loc_cols, np.zeros(lay.loc_cols.shape))
        chosen = loc.flat_index(region, values)  # (S, n)
        dup = np.zeros(chosen.shape, dtype=bool)
        for j in range(1, self.n_isolators):
            dup[:, j] = np.any(chosen[:, :j] == chosen[:, j : j + 1], axis=1)
        if not np.any(dup):
            return X
        if loc.n_points < self.n_isolators:  # guarded at construction; keep decode total
            return X
        out = flat2d.copy()
        for s in np.flatnonzero(dup.any(axis=1)):
            used = []
            for j in range(self.n_isolators):
                k = int(chosen[s, j])
                if k in used:
                    d = np.linalg.norm(loc.points - loc.points[k], axis=1)
                    d[used] = np.inf
                    k = int(np.argmin(d))
                    r, vals = loc.encode_flat(k)
                    if lay.region_cols[j] >= 0:
                        out[s, lay.region_cols[j]] = r
                    out[s, lay.loc_cols[j]] = vals
                used.append(k)
        return out.reshape(X.shape)

    def discrete_key(self, x):
        """A hashable key of the discrete part of a design (region, grid, candidate choice)."""
        x = self.repair(np.asarray(x, dtype=float))
        return tuple(np.rint(x[self.integrality]).astype(int).tolist())

    # --- encoding ---------------------------------------------------------------------------------

    def encode(self, isolators) -> np.ndarray:
        """The design vector nearest to a layout (clipped into the bounds).

        Parameters
        ----------
        isolators : sequence of :class:`~isolab.core.model.Isolator`, of
            :class:`~isolab.io.schema.IsolatorModel`, or of mappings with the
            project-file keys ``position_mm``, ``stiffness_n_per_m``,
            ``orientation_deg`` — one per isolator of the project, in order.
        """
        isolators = list(isolators)
        if len(isolators) != self.n_isolators:
            raise ModelError(f"design: expected {self.n_isolators} isolators, got {len(isolators)}")
        pos, stiff, ang = [], [], []
        for iso in isolators:
            if hasattr(iso, "position_m"):
                pos.append(np.asarray(iso.position_m, float))
                stiff.append(np.asarray(iso.stiffness_n_per_m, float))
                ang.append(np.degrees(np.asarray(iso.orientation_rad, float)))
            else:
                get = iso.get if isinstance(iso, dict) else (lambda k, d=None, _i=iso: getattr(_i, k, d))
                pos.append(np.asarray(get("position_mm"), float) * M_PER_MM)
                stiff.append(np.asarray(get("stiffness_n_per_m"), float))
                ang.append(np.asarray(get("orientation_deg", [0.0, 0.0, 0.0]) or [0.0, 0.0, 0.0], float))
        pos, stiff, ang = np.array(pos), np.array(stiff), np.array(ang)
        x = np.zeros(self.size)
        lay = self.layout
        axial = stiff[:, self.axial_index]
        radial = np.delete(stiff, self.axial_index, axis=1).mean(axis=1)
        ratio = axial / radial
        for cols, vals in ((lay.k_cols, axial), (lay.ratio_cols, ratio)):
            for c in np.unique(cols[cols >= 0]):
                x[c] = float(np.mean(vals[cols == c]))
        for i in range(self.n_isolators):
            for a in range(3):
                if lay.angle_cols[i, a] >= 0:
                    x[lay.angle_cols[i, a]] = ang[i, a]
            if self.location is not None:
                r, vals = self.location.encode(pos[i])
                if lay.region_cols[i] >= 0:
                    x[lay.region_cols[i]] = r
                for j, v in enumerate(vals):
                    x[lay.loc_cols[i, j]] = v
        x = np.clip(x, self.lower, self.upper)
        return self.repair(x)

    # --- designs as project isolators ---------------------------------------------------------------

    def isolator_dicts(self, x) -> list[dict]:
        """The design as project-file isolators (mm, N/m, deg), names and loss factors kept."""
        arrays = self.decode(np.asarray(x, dtype=float))
        out = []
        for i, iso in enumerate(self.system.isolators):
            out.append({
                "name": iso.name,
                "position_mm": [_clean(v) for v in arrays.positions_m[i] / M_PER_MM],
                "stiffness_n_per_m": [_clean(v) for v in arrays.stiffness_n_per_m[i]],
                "loss_factor": float(iso.loss_factor),
                "orientation_deg": [_clean(v) for v in np.degrees(arrays.orientation_rad[i])],
            })
        return out

    def system_for(self, x) -> MountSystem:
        """The mount system of one design (for :func:`isolab.core.analyze`)."""
        from ..core.model import Isolator

        arrays = self.decode(np.asarray(x, dtype=float))
        isolators = [
            Isolator(iso.name, arrays.positions_m[i], arrays.stiffness_n_per_m[i], iso.loss_factor,
                     arrays.orientation_rad[i])
            for i, iso in enumerate(self.system.isolators)
        ]
        return self.system.with_isolators(isolators)

    def unisolated_objective(self) -> float:
        """The objective of a rigidly mounted body (every point moves with the base).

        The natural scale of the objective: the penalty of a violated limit.
        """
        exc = self.random if self.excitation == "random" else self.harmonic
        n_axes = float(np.sum(exc.mask))
        if self.excitation == "random":
            psd = exc.psd
            if self.quantity == "acceleration":
                return n_axes * psd.grms()
            from ..core.psd import loglog_integrate

            f = np.geomspace(psd.f_min, psd.f_max, 4000)
            f = np.unique(np.concatenate([f, psd.frequencies_hz]))
            disp = psd(f) * (STANDARD_GRAVITY / (2 * np.pi * f) ** 2) ** 2
            return n_axes * float(np.sqrt(loglog_integrate(f, disp))) / M_PER_MM
        amp = exc.amplitudes_g
        if self.quantity == "acceleration":
            return n_axes * float(amp.sum())
        w2 = (2 * np.pi * exc.frequencies_hz) ** 2
        return n_axes * float((amp * STANDARD_GRAVITY / w2).sum()) / M_PER_MM

    def describe(self) -> str:
        """One line per variable: name, bounds, kind."""
        lines = [f"{self.scenario}: {self.size} variables"]
        for v in self.variables:
            kind = "integer" if v.integer else "continuous"
            lines.append(f"  {v.name}: [{v.lower:g}, {v.upper:g}] {v.unit} ({kind})")
        return "\n".join(lines)


def _clean(v) -> float:
    """A float without binary noise (file values: mm, N/m, deg to 1e-9)."""
    return float(np.round(float(v), 9)) + 0.0


def _location_space(loc, n_isolators) -> LocationSpace:
    w = f"{_WHERE}.location"
    if loc.kind == "candidates":
        if loc.regions:
            raise ModelError(f"{w}.regions: not used with kind candidates (give candidates_mm only)")
        if loc.grid_mm is not None:
            raise ModelError(f"{w}.grid_mm: not used with kind candidates")
        cands = np.array(loc.candidates_mm, dtype=float) * M_PER_MM
        if len(cands) < n_isolators:
            raise ModelError(
                f"{w}.candidates_mm: {len(cands)} candidate points for {n_isolators} isolators; "
                "each point takes at most one isolator"
            )
        _, first = np.unique(np.round(cands, 12), axis=0, return_index=True)
        if len(first) < len(cands):
            dup = sorted(set(range(len(cands))) - set(first.tolist()))
            raise ModelError(f"{w}.candidates_mm[{dup[0]}]: the same point is listed twice")
        return LocationSpace("candidates", candidates_m=cands)
    if loc.candidates_mm:
        raise ModelError(f"{w}.candidates_mm: only used with kind candidates, not {loc.kind}")
    boxes = []
    for i, r in enumerate(loc.regions):
        lo = np.array([r.x_mm[0], r.y_mm[0], r.z_mm[0]]) * M_PER_MM
        hi = np.array([r.x_mm[1], r.y_mm[1], r.z_mm[1]]) * M_PER_MM
        boxes.append((lo, hi))
    if loc.kind == "continuous":
        if loc.grid_mm is not None:
            raise ModelError(f"{w}.grid_mm: only used with kind discrete (continuous regions have no grid)")
        return LocationSpace("continuous", boxes)
    space = LocationSpace("discrete", boxes, grid_step_m=loc.grid_mm * M_PER_MM)
    if space.n_points < n_isolators:
        raise ModelError(
            f"{w}.grid_mm: the grid has {space.n_points} points for {n_isolators} isolators; "
            "use a finer grid or larger regions"
        )
    return space
