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
vector ``x``; each kind of variable (:mod:`isolab.optim.variables`) owns some of its
columns, and :meth:`OptimizationProblem.decode` turns a population ``(S, D)`` into
batched :class:`~isolab.core.model.MountArrays` by letting every kind write its part.
The mount system of a design, its project-file isolators and the description of the
scenario all derive from that one decode.
"""

from __future__ import annotations

from copy import deepcopy
from dataclasses import replace

import numpy as np

from ..core.analysis import response_points
from ..core.errors import ModelError
from ..core.excitation import HarmonicExcitation, RandomExcitation
from ..core.limits import Limits
from ..core.model import Isolator, MountArrays, MountSystem
from ..core.shock import ShockExcitation
from ..core.units import M_PER_MM, MM_PER_M, STANDARD_GRAVITY
from .location import LocationSpace
from .robust import RobustSettings
from .variables import (AXIS_INDEX, AxialStiffness, DesignArrays, Location, Part, Variable, VariableKind, _Columns,
                        variable_kinds)

__all__ = ["Variable", "LocationSpace", "OptimizationProblem", "SCENARIOS", "AXIS_INDEX"]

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


class _NoLocation:
    """The location columns of a problem without location variables (none)."""

    def __init__(self, region_cols, loc_cols):
        self.region_cols, self.loc_cols = region_cols, loc_cols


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

    def __init__(self, system: MountSystem, kinds, *, harmonic=None, random=None, limits=None,
                 quantity="acceleration", excitation="random", weights=None, shock=None, temperatures_c=None,
                 robust=None):
        self.system = system
        self._arguments = dict(harmonic=harmonic, random=random, limits=limits, quantity=quantity,
                               excitation=excitation, weights=weights, shock=shock,
                               temperatures_c=temperatures_c, robust=robust)
        #: RobustSettings (isolab.optim.robust) or None: score every design over Monte Carlo samples
        self.robust = robust
        #: the operating temperatures [°C] every design is scored at (the worst counts); [None]: the
        #: types' reference temperatures
        self.temperatures_c: list = list(temperatures_c) if temperatures_c else [None]
        self._at_temperature = [self._temperature_state(t) for t in self.temperatures_c]
        self.harmonic: HarmonicExcitation | None = harmonic
        self.random: RandomExcitation | None = random
        #: the shock load cases (peaks only: no spectra or histories in the search)
        self.shock: ShockExcitation | None = None if shock is None else shock.peaks_only()
        self.limits = limits if limits is not None else Limits()
        self.quantity = quantity
        self.excitation = excitation
        self.point_names, self.point_positions_m = response_points(system)
        self.isolator_names = [iso.name for iso in system.isolators]
        self.base = system.arrays()
        self.n_isolators = len(system.isolators)
        self._check_excitation()
        self.weights = self._weights(weights)
        #: the variable kinds, in decoding order (see isolab.optim.variables)
        self.kinds: list[VariableKind] = list(kinds)
        location = self.kind(Location)
        self.location: LocationSpace | None = None if location is None else location.space
        columns = _Columns()
        for kind in self.kinds:
            kind.allocate_shared(columns)
        for i, name in enumerate(self.isolator_names):
            for kind in self.kinds:
                kind.allocate_isolator(columns, i, name)
        if not columns.variables:
            raise ModelError(
                f"{_WHERE}: nothing to optimise; give a stiffness or ratio range "
                "(axial_stiffness_n_per_m / axial_to_radial: [min, max]), orientation_deg "
                "or a location"
            )
        self.variables = tuple(columns.variables)
        self.lower = np.array([v.lower for v in self.variables])
        self.upper = np.array([v.upper for v in self.variables])
        self.integrality = np.array([v.integer for v in self.variables])
        self.scenario = self._scenario()

    def relaxed(self) -> "OptimizationProblem | None":
        """The continuous relaxation of a grid (``discrete``) location problem: the same problem with
        every isolator anywhere in the boxes of its grid; None for other problems.

        Its optimum bounds the grid's from below, and the grid points around it are where the
        grid's optimum is to be looked for. The columns are the same, in the same order; only
        the location values are fractions of the region instead of grid indices.
        """
        if self.location is None or self.location.kind != "discrete":
            return None
        kinds = [Location(LocationSpace("continuous", self.location.boxes), self.n_isolators)
                 if isinstance(kind, Location) else deepcopy(kind) for kind in self.kinds]
        relaxed = type(self)(self.system, kinds, **self._arguments)
        if relaxed.size != self.size:  # a box narrower than the grid step: no column of its own on the grid
            return None
        return relaxed

    def _temperature_state(self, temperature_c):
        """(static factor (n,), frequency dependence) of the isolators at a temperature."""
        at = self.system.at_temperature(temperature_c).arrays()
        factor = np.array([1.0 if iso.isolator_type is None else float(iso.isolator_type.static_stiffness_factor(
            temperature_c)) for iso in self.system.isolators])
        return factor, at.frequency_dependence

    def kind(self, cls):
        """The variable kind of this class in the problem, or None."""
        return next((k for k in self.kinds if isinstance(k, cls)), None)

    @property
    def layout(self):
        """Columns of the location variables: ``region_cols`` (n,), ``loc_cols`` (n, A); -1 = none."""
        loc = self.kind(Location)
        if loc is None:
            return _NoLocation(np.full(self.n_isolators, -1), np.zeros((self.n_isolators, 0), dtype=int))
        return loc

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
        context = {}
        if opt.variables.part is not None:
            context["part_types"] = project.part_types()
        return cls(
            project.system(),
            variable_kinds(opt.variables, len(project.model.isolators), **context),
            harmonic=project.harmonic(),
            random=project.random(),
            shock=project.shock(),
            limits=project.limits(),
            temperatures_c=project.temperatures_c,
            quantity=opt.objective.quantity,
            excitation=opt.objective.excitation,
            weights=dict(opt.objective.weights),
            robust=RobustSettings.from_project(project),
        )

    def _check_excitation(self):
        available = {"random": self.random, "harmonic": self.harmonic, "shock": self.shock}
        if available.get(self.excitation) is None:
            raise ModelError(f"optimization.objective.excitation: {self.excitation!r} needs "
                             f"excitation.{self.excitation} in the project")
        if self.excitation == "shock" and self.quantity != "acceleration":
            raise ModelError("optimization.objective.quantity: a shock objective is the peak acceleration; "
                             "limit the sway space with shock_clearance_mm or shock_isolator_deflection_mm")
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

    def _scenario(self):
        text = self._scenario_row()
        part = self.kind(Part)
        if part is not None and part.free:
            text += f", part choice ({'one part' if part.shared else 'a part per isolator'} of {len(part.types)})"
        return text

    def _scenario_row(self):
        free = {kind.category for kind in self.kinds if kind.free}
        free_params, free_angles = "parameters" in free, "orientation" in free
        if self.location is None:
            stiffness = self.kind(AxialStiffness)
            shared = stiffness is None or stiffness.shared
            kind = "single isolator type" if shared else "individual isolator types"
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
            return "g-rms" if self.excitation == "random" else "g"  # harmonic: sum of tones; shock: peak
        return "mm-rms" if self.excitation == "random" else "mm"

    @property
    def bounds(self):
        return list(zip(self.lower, self.upper))

    # --- decoding ---------------------------------------------------------------------------------

    def round_integers(self, X):
        """Integer variables rounded and clipped into their bounds."""
        X = np.array(X, dtype=float)
        if np.any(self.integrality):
            ii = self.integrality
            X[..., ii] = np.clip(np.rint(X[..., ii]), self.lower[ii], self.upper[ii])
        return X

    def decode(self, X, temperature: int | None = None) -> MountArrays:
        """Batched mount arrays for designs X (..., D); duplicates are repaired first.

        ``temperature`` (an index into :attr:`temperatures_c`) gives the arrays at that
        operating temperature (isolator types' static factor and shifted tables); None:
        the design as defined, at the types' reference temperature.
        """
        X = self.repair(X)
        batch = X.shape[:-1]
        base = self.base

        def broadcast(a, tail):
            return np.broadcast_to(a, batch + tail).copy()

        n = self.n_isolators
        design = DesignArrays(broadcast(base.stiffness_n_per_m, (n, 3)), broadcast(base.loss_factor, (n,)),
                              broadcast(base.orientation_rad, (n, 3)), broadcast(base.positions_m, (n, 3)))
        for kind in self.kinds:
            kind.decode(X, design)
        arrays = replace(base, positions_m=design.positions_m, stiffness_n_per_m=design.stiffness_n_per_m,
                         loss_factor=design.loss_factor, orientation_rad=design.orientation_rad)
        part = self.kind(Part)
        if part is not None and design.part_index is not None:
            idx = design.part_index
            t = None if temperature is None else self.temperatures_c[temperature]
            factor = 1.0 if temperature is None else part.static_factor(idx, t)[..., None]
            return replace(arrays, stiffness_n_per_m=arrays.stiffness_n_per_m * factor,
                           frequency_dependence=part.dependence(idx, t), ratings=part.ratings(idx))
        if temperature is None:
            return arrays
        factor, dependence = self._at_temperature[temperature]
        return replace(arrays, stiffness_n_per_m=arrays.stiffness_n_per_m * factor[:, None],
                       frequency_dependence=dependence)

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
        chosen = loc.flat_index(*lay.choice(flat2d))  # (S, n)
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
            project-file keys — one per isolator of the project, in order.
        """
        from ..io.records import isolator_from_record

        isolators = list(isolators)
        if len(isolators) != self.n_isolators:
            raise ModelError(f"design: expected {self.n_isolators} isolators, got {len(isolators)}")
        isolators = [iso if isinstance(iso, Isolator) else isolator_from_record(iso, f"design[{i}]")
                     for i, iso in enumerate(isolators)]
        layout = DesignArrays(
            stiffness_n_per_m=np.array([iso.stiffness_n_per_m for iso in isolators]),
            loss_factor=np.array([iso.loss_factor for iso in isolators]),
            orientation_rad=np.array([iso.orientation_rad for iso in isolators]),
            positions_m=np.array([iso.position_m for iso in isolators]),
            type_names=tuple("" if iso.isolator_type is None else iso.isolator_type.name for iso in isolators),
        )
        x = np.zeros(self.size)
        for kind in self.kinds:
            kind.encode(x, layout)
        x = np.clip(x, self.lower, self.upper)
        return self.repair(x)

    # --- designs as project isolators ---------------------------------------------------------------

    def system_for(self, x) -> MountSystem:
        """The mount system of one design (for :func:`isolab.core.analyze`): the decode, as isolators."""
        x = np.asarray(x, dtype=float)
        arrays = self.decode(x)
        part = self.kind(Part)
        types = ([iso.isolator_type for iso in self.system.isolators] if part is None
                 else [part.types[k] for k in part.index(self.repair(x))])
        isolators = [
            Isolator(name=iso.name, position_m=arrays.positions_m[i], stiffness_n_per_m=arrays.stiffness_n_per_m[i],
                     loss_factor=arrays.loss_factor[i], orientation_rad=arrays.orientation_rad[i],
                     where=f"design[{i}]", isolator_type=types[i])
            for i, iso in enumerate(self.system.isolators)
        ]
        return self.system.with_isolators(isolators)

    def isolator_dicts(self, x) -> list[dict]:
        """The design as project-file isolators (mm, N/m, deg): :meth:`system_for`'s, as records."""
        from ..io.records import isolator_record

        return [isolator_record(iso) for iso in self.system_for(x).isolators]

    def part_names(self, x) -> list[str] | None:
        """The part number (type name) of every isolator of design x; None without a part choice."""
        part = self.kind(Part)
        return None if part is None else part.names_of(self.repair(np.asarray(x, dtype=float)))

    def type_records(self) -> list:
        """The file records of the candidate parts (a design applied to the project adds the ones it uses)."""
        part = self.kind(Part)
        return [] if part is None else list(part.records)

    @property
    def rated(self) -> bool:
        """True when some isolator of some design has a rating (the rating checks apply)."""
        part = self.kind(Part)
        return self.base.ratings is not None if part is None else part.ratings(np.zeros(1, dtype=int)) is not None

    @property
    def loss_factor_floor(self) -> float:
        """The smallest (constant) loss factor any design can have [-]: the random grid's resolution."""
        part = self.kind(Part)
        losses = [float(np.min(self.base.loss_factor))] if self.base.loss_factor.size else []
        if part is not None:
            losses = [float(np.min(part.loss))]
        return min(losses) if losses else 0.1

    def objective(self, random, harmonic, shock=None) -> np.ndarray:
        """Eq. 70/71 of (batched) results, (...): the weighted mean over points of x + y + z.

        Random: RMS; harmonic: sum over tones; shock: the peak acceleration, worst case
        over the load cases. Accelerations in g, displacements in mm.
        """
        if self.excitation == "random":
            r = random.acceleration_grms if self.quantity == "acceleration" else random.displacement_rms_m * MM_PER_M
        elif self.excitation == "harmonic":
            r = harmonic.acceleration_sum_g if self.quantity == "acceleration" else harmonic.displacement_sum_m * MM_PER_M
        else:
            r = shock.acceleration_g.max(axis=-3)
        return np.einsum("...pi,p->...", r, self.weights)

    def unisolated_objective(self) -> float:
        """The objective of a rigidly mounted body (every point moves with the base).

        The natural scale of the objective: the penalty of a violated limit.
        """
        if self.shock is not None and self.excitation == "shock":
            # every point moves with the base: the largest pulse on each axis
            peak = np.zeros(3)
            for case in self.shock.cases:
                peak[case.axis] = max(peak[case.axis], abs(float(case.pulse.peak_g)))
            return float(peak.sum())
        if self.excitation == "random":
            assert self.random is not None  # the problem's excitation exists (checked when it was built)
            n_axes = float(np.sum(self.random.mask))
            psd = self.random.psd
            if self.quantity == "acceleration":
                return n_axes * psd.grms()
            from ..core.psd import loglog_integrate

            f = np.geomspace(psd.f_min, psd.f_max, 4000)
            f = np.unique(np.concatenate([f, psd.frequencies_hz]))
            disp = psd(f) * (STANDARD_GRAVITY / (2 * np.pi * f) ** 2) ** 2
            return n_axes * float(np.sqrt(loglog_integrate(f, disp))) / M_PER_MM
        assert self.harmonic is not None
        n_axes = float(np.sum(self.harmonic.mask))
        amp = self.harmonic.amplitudes_g
        if self.quantity == "acceleration":
            return n_axes * float(amp.sum())
        w2 = (2 * np.pi * self.harmonic.frequencies_hz) ** 2
        return n_axes * float((amp * STANDARD_GRAVITY / w2).sum()) / M_PER_MM

    def describe(self) -> str:
        """One line per variable: name, bounds, kind."""
        lines = [f"{self.scenario}: {self.size} variables"]
        for v in self.variables:
            kind = "integer" if v.integer else "continuous"
            lines.append(f"  {v.name}: [{v.lower:g}, {v.upper:g}] {v.unit} ({kind})")
        return "\n".join(lines)
