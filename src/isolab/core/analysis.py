"""One call for a complete analysis of a mount system: the object API.

:func:`analyze` runs modal, static, harmonic and random analyses on one
:class:`MountSystem` through the same batched array functions that Monte Carlo and
the optimizer use, so that their nominal results are identical.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, is_dataclass, replace

import numpy as np

from .assembly import SystemMatrices, assemble
from .direct_response import DirectReceptance
from .dynamic_modal import DynamicModalResult, self_consistent_modal
from .excitation import HarmonicExcitation, RandomExcitation
from .frequency_response import ModalReceptance
from .errors import ModelError
from .grid import RESOLVED_LOSS_FACTOR_MIN, resolving_grid
from .harmonic import HarmonicResult, harmonic_response
from .limits import LimitCheck, Limits, evaluate_limits, worst_over_temperatures
from .modal import ModalResult, modal_analysis
from .model import MountArrays, MountSystem
from .random_response import RandomResult, random_response
from .shock import ShockExcitation, ShockModes, ShockResult, shock_response
from .static import StaticResult, static_deflection

__all__ = ["AnalysisResult", "analyze", "response_points", "random_grid", "MountModel", "require_finite"]


def response_points(system: MountSystem):
    """Names and positions (P, 3) [m] of the reported points: the CG first, then the project's.

    The CG is named ``CG`` unless one of the project's points sits at the origin,
    in which case that point stands for it and is not repeated.
    """
    names, positions = [], []
    at_origin = [p for p in system.points if np.allclose(p.position_m, 0.0)]
    names.append(at_origin[0].name if at_origin else "CG")
    positions.append(np.zeros(3))
    for p in system.points:
        if at_origin and p is at_origin[0]:
            continue
        names.append(p.name)
        positions.append(np.asarray(p.position_m))
    return names, np.array(positions)


#: an undamped resonance this close to the PSD's range (relative) is refused too
_UNDAMPED_MARGIN = 0.2


def random_grid(excitation: RandomExcitation, natural_hz, loss_factor_min, density=1.0):
    """The random-analysis grid: the PSD's range, its breakpoints, resolved resonances.

    ``density`` scales the number of points (2.0 halves every step), for convergence
    checks. Peaks are resolved for loss factors down to
    :data:`~isolab.core.grid.RESOLVED_LOSS_FACTOR_MIN` (1e-4: RMS values then change by
    less than 0.1 % when the density is raised 8-fold). Below it (in particular
    undamped isolators, η = 0) a natural frequency within 20 % of the PSD's range is
    refused: the RMS response would depend on the grid, not on the design (undamped,
    it is unbounded); further away the response is smooth and is computed.

    Raises
    ------
    ModelError
        for a loss factor below 1e-4 with a natural frequency in or near the PSD's range.
    """
    psd = excitation.psd
    if float(loss_factor_min) < RESOLVED_LOSS_FACTOR_MIN:
        nat = np.asarray(natural_hz, dtype=float).reshape(-1)
        nat = nat[np.isfinite(nat) & (nat > 0)]
        near = nat[(nat >= psd.f_min / (1 + _UNDAMPED_MARGIN)) & (nat <= psd.f_max * (1 + _UNDAMPED_MARGIN))]
        if near.size:
            raise ModelError(
                f"isolators[*].loss_factor and excitation.random.psd_g2_per_hz: the smallest isolator loss factor "
                f"is {float(loss_factor_min):g}, below "
                f"{RESOLVED_LOSS_FACTOR_MIN:g}, and a natural frequency ({float(near.min()):.4g} Hz) lies in or near "
                f"the PSD's range {psd.f_min:g}-{psd.f_max:g} Hz: the resonance cannot be resolved (undamped it "
                "is unbounded); give every isolator a loss factor of at least 1e-4 (elastomers: about 0.05-0.3)")
    return resolving_grid(
        psd.f_min,
        psd.f_max,
        natural_hz,
        loss_factor_min,
        psd.frequencies_hz,
        base_step=0.01 / density,
        points_per_bandwidth=int(round(24 * density)),
    )


@dataclass(frozen=True)
class MountModel:
    """A (batched) mount system, its matrices, modes and receptance, computed once.

    Constant isolators use the modal receptance. When the arrays carry frequency
    dependence (SPEC §8) ``receptance`` is None, ``direct`` solves per frequency, and
    ``modal`` is a :class:`~isolab.core.dynamic_modal.DynamicModalResult` (self-consistent
    frequencies, static-stiffness ones beside them).
    """

    arrays: MountArrays
    matrices: SystemMatrices
    modal: ModalResult
    receptance: ModalReceptance | None
    direct: DirectReceptance | None = None

    @classmethod
    def build(cls, arrays: MountArrays, receptance: bool = True) -> "MountModel":
        """The model of ``arrays``; ``receptance=False``: modes only (what a frequency grid needs),
        without the modal receptance of constant isolators."""
        matrices = assemble(arrays)
        modal = modal_analysis(matrices.mass, matrices.stiffness)
        if arrays.frequency_dependence is not None:
            direct = DirectReceptance.from_arrays(arrays, matrices, modal)
            dynamic = self_consistent_modal(matrices.mass, direct.isolator_matrices, arrays.frequency_dependence,
                                            arrays.loss_factor, modal)
            return cls(arrays, matrices, dynamic, None, direct)
        return cls(arrays, matrices, modal, ModalReceptance.from_matrices(matrices, modal) if receptance else None)

    @classmethod
    def from_modes(cls, arrays: MountArrays, matrices: SystemMatrices, modal: ModalResult) -> "MountModel":
        """The model of constant isolators ``arrays`` from their matrices and modes computed before
        (a planned batch's rows): only the modal receptance is computed."""
        return cls(arrays, matrices, modal, ModalReceptance.from_matrices(matrices, modal))

    @property
    def modal_receptance(self) -> ModalReceptance:
        """The modal receptance of constant isolators (frequency-dependent ones have :attr:`direct`)."""
        if self.receptance is None:
            if self.direct is None:
                raise ModelError("this model was built for its modes only (MountModel.build(receptance=False))")
            raise ModelError("the modal receptance needs constant isolators; this model solves directly per frequency")
        return self.receptance

    @property
    def loss_factor_min(self) -> float:
        """The smallest isolator loss factor [-]: what sets the frequency grid's resolution.

        With frequency-dependent isolators, the smallest loss factor any isolator has at
        any natural frequency: a peak's half-power bandwidth is about ``η_r f_r`` with the
        modal loss factor ``η_r``, which is never below the isolators' smallest at f_r.
        """
        dep = self.arrays.frequency_dependence
        if dep is None:
            return float(np.min(self.arrays.loss_factor))
        return dep.min_loss_factor(self.arrays.loss_factor, self.modal.frequencies_hz)

    def static(self) -> StaticResult:
        # the undamped modes of K solve it (frequency-dependent isolators: their modes are not K's)
        return static_deflection(self.arrays, self.matrices, self.modal if self.direct is None else None)

    def _isolator_args(self):
        return dict(
            isolator_positions_m=self.arrays.positions_m,
            isolator_stiffness=self.matrices.isolator_stiffness,
            loss_factor=self.arrays.loss_factor,
            orientation_rad=self.arrays.orientation_rad,
        )

    def harmonic(self, points_m, excitation: HarmonicExcitation, isolators=True) -> HarmonicResult:
        if self.direct is not None:
            return self.direct.harmonic(points_m, excitation, isolators=isolators)
        extra = self._isolator_args() if isolators else {}
        return harmonic_response(self.modal_receptance, points_m, excitation, **extra)

    def random(self, points_m, excitation: RandomExcitation, grid=None, isolators=True, progress=None) -> RandomResult:
        if grid is None:
            grid = random_grid(excitation, self.modal.frequencies_hz, self.loss_factor_min)
        if self.direct is not None:
            return self.direct.random(points_m, excitation, grid, isolators=isolators)
        extra = self._isolator_args() if isolators else {}
        return random_response(self.modal_receptance, points_m, excitation, grid, progress=progress, **extra)

    def shock(self, points_m, excitation: ShockExcitation, corners_m=None) -> ShockResult:
        """Peak shock responses of the (batched) model; ``corners_m`` default: the isolator points.

        With frequency-dependent isolators each mode has the stiffness and loss factor of
        its own (self-consistent) frequency (:meth:`ShockModes.from_loss_factors`).
        """
        modes = None
        if self.direct is not None:
            m = self.modal
            assert isinstance(m, DynamicModalResult)
            modes = ShockModes.from_loss_factors(m.frequencies_hz, m.loss_factor, m.shapes, self.matrices.mass, m.stable)
        return shock_response(self, excitation.cases, points_m, corners_m, modes=modes,
                              srs_frequencies_hz=excitation.srs_frequencies_hz, q=excitation.q,
                              history_samples=excitation.history_samples)

    def transmissibility(self, points_m, frequencies_hz) -> np.ndarray:
        """(…, F, P, 3, 3) complex transmissibility."""
        if self.direct is not None:
            return self.direct.transmissibility(points_m, frequencies_hz)
        return self.modal_receptance.transmissibility(points_m, frequencies_hz)


@dataclass(frozen=True)
class AnalysisResult:
    """Everything :func:`analyze` computes for one system.

    Attributes
    ----------
    system : MountSystem
    point_names : list of str — CG first (see :func:`response_points`)
    point_positions_m : (P, 3) [m]
    modal, static : ModalResult, StaticResult
    harmonic : HarmonicResult or None
    random : RandomResult or None
    shock : ShockResult or None — the shock load cases (names of points and isolators filled in)
    model : MountModel — for further transmissibility evaluations
    checks : list of LimitCheck — every limit given to :func:`analyze` that these
        results can check (empty without limits); with several operating temperatures
        the worst over all of them, ``where`` naming the temperature
    temperature_c : float or None — the operating temperature of these results [°C]
        (None: every isolator type at its reference temperature)
    by_temperature : tuple of AnalysisResult — one per operating temperature when
        :func:`analyze` was given several (the first is these results), else empty
    """

    system: MountSystem
    point_names: list
    point_positions_m: np.ndarray
    modal: ModalResult
    static: StaticResult
    harmonic: HarmonicResult | None
    random: RandomResult | None
    model: MountModel
    checks: list[LimitCheck] = field(default_factory=list)
    shock: ShockResult | None = None
    temperature_c: float | None = None
    by_temperature: tuple = ()

    @property
    def isolator_names(self) -> list[str]:
        return [iso.name for iso in self.system.isolators]

    def check(self, limits: Limits) -> list[LimitCheck]:
        """Every limit of ``limits`` that these results can check (named worst entries)."""
        if len(self.by_temperature) > 1:
            return worst_over_temperatures([r.check(limits) for r in self.by_temperature],
                                           [r.temperature_c for r in self.by_temperature])
        return evaluate_limits(limits, self.modal, self.static, self.harmonic, self.random, self.point_names,
                               self.isolator_names, shock=self.shock, ratings=self.model.arrays.ratings,
                               temperature_c=self.temperature_c)

    def transmissibility(self, frequencies_hz=None, range_hz=(1.0, 2000.0)):
        """(F,) grid and (F, P, 3, 3) complex transmissibility at the reported points.

        Without ``frequencies_hz`` a grid over ``range_hz`` that resolves the peaks.
        """
        if frequencies_hz is None:
            frequencies_hz = resolving_grid(
                range_hz[0], range_hz[1], self.modal.frequencies_hz, self.model.loss_factor_min
            )
        f = np.asarray(frequencies_hz, dtype=float)
        return f, self.model.transmissibility(self.point_positions_m, f)


def analyze(system: MountSystem, harmonic: HarmonicExcitation | None = None,
            random: RandomExcitation | None = None, limits: Limits | None = None,
            shock: ShockExcitation | None = None, temperatures_c=None, *, progress=None) -> AnalysisResult:
    """Modal, static, harmonic, random and shock analysis of one mount system, and its limit checks.

    This is the one analysis entry point: the command line, the GUI, the reports, the
    optimizer's final check and Monte Carlo's nominal design all call it.

    Parameters
    ----------
    system : MountSystem
    harmonic, random, shock : the excitation (each optional)
    limits : Limits, optional — checked on the results (``result.checks``)
    temperatures_c : sequence of float, optional — operating temperatures [°C]: the
        analysis runs at each (isolator types change with temperature, SPEC §8); the
        result holds the first and ``by_temperature`` all of them, and the checks are
        the worst over all. None: the system's own temperature.
    progress : callable ``progress(fraction, message)``, optional — called while a large random
        analysis runs (per chunk of its frequency grid)

    Raises
    ------
    UnstableLayoutError
        when the isolators leave a rigid-body mode (singular stiffness matrix).
    """
    temps = None if temperatures_c is None else [float(t) for t in temperatures_c]
    if not temps:
        return _analyze_at(system, harmonic, random, limits, shock, progress)
    results = tuple(_analyze_at(system.at_temperature(t), harmonic, random, None, shock, progress) for t in temps)
    result = replace(results[0], by_temperature=results)
    if limits is None:
        return result
    return replace(result, checks=result.check(limits))


#: the inputs each stage of an analysis depends on, as the project file names them (a stage whose
#: result is not finite, or whose linear algebra fails, names these)
_STAGE_INPUTS = {
    "modal analysis": "body.mass_kg, body.inertia_kgm2 and the isolators' stiffness_n_per_m, position_mm, "
                      "orientation_deg",
    "static deflection": "gravity_ms2 and the isolators' stiffness_n_per_m",
    "harmonic response": "excitation.harmonic.tones (frequency_hz, acceleration_g, displacement_mm) and the "
                         "isolators' loss_factor",
    "random response": "excitation.random.psd_g2_per_hz and the isolators' loss_factor",
    "shock response": "excitation.shock (peak_g, duration_ms, time_history) and analysis.frequency_range_hz",
}


def require_finite(stage: str, result) -> None:
    """Raise ModelError naming the inputs of ``stage`` when a float array of ``result`` (an array or a
    result dataclass, its nested dataclasses too) holds NaN or an infinity: a non-finite number never
    leaves the core's analysis."""
    bad = _non_finite_field(result, "")
    if bad is not None:
        raise ModelError(f"{_STAGE_INPUTS[stage]}: the {stage} is not finite{f' ({bad})' if bad else ''}: an "
                         "overflow from inputs of extreme magnitude (check their values and units)")


def _non_finite_field(value, name: str, depth: int = 0):
    if isinstance(value, np.ndarray):
        return name if value.dtype.kind in "fc" and not np.all(np.isfinite(value)) else None
    if isinstance(value, float):
        return None if np.isfinite(value) else name
    if is_dataclass(value) and not isinstance(value, type) and depth < 3:
        for f in fields(value):
            found = _non_finite_field(getattr(value, f.name), f"{name}.{f.name}" if name else f.name, depth + 1)
            if found is not None:
                return found
    return None


def _analyze_at(system, harmonic, random, limits, shock, progress=None) -> AnalysisResult:
    """:func:`analyze` at the system's own temperature; a stage whose numbers overflow or whose
    eigen-solver fails is a ModelError naming the inputs of that stage."""
    stage = "modal analysis"
    try:
        model = MountModel.build(system.arrays())
        model.modal.require_stable()
        require_finite(stage, model.modal)
        names, positions = response_points(system)
        stage = "static deflection"
        static = model.static()
        require_finite(stage, static)
        harmonic_result = random_result = shock_result = None
        if harmonic is not None:
            stage = "harmonic response"
            harmonic_result = model.harmonic(positions, harmonic)
            require_finite(stage, harmonic_result)
        if random is not None:
            stage = "random response"
            random_result = model.random(positions, random, progress=progress)
            require_finite(stage, random_result)
        if shock is not None:
            stage = "shock response"
            shock_result = replace(model.shock(positions, shock, system.corners_m), point_names=tuple(names),
                                   isolator_names=tuple(iso.name for iso in system.isolators))
            require_finite(stage, shock_result)
    except (np.linalg.LinAlgError, FloatingPointError, OverflowError) as exc:
        raise ModelError(f"{_STAGE_INPUTS[stage]}: the {stage} failed ({exc}): inputs of extreme magnitude "
                         "(check their values and units)") from None
    result = AnalysisResult(
        system=system,
        point_names=names,
        point_positions_m=positions,
        modal=model.modal,
        static=static,
        harmonic=harmonic_result,
        random=random_result,
        model=model,
        shock=shock_result,
        temperature_c=system.temperature_c,
    )
    if limits is None:
        return result
    return replace(result, checks=result.check(limits))
