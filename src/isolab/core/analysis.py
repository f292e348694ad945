"""One call for a complete analysis of a mount system: the object API.

:func:`analyze` runs modal, static, harmonic and random analyses on one
:class:`MountSystem` through the same batched array functions that Monte Carlo and
the optimizer use, so that their nominal results are identical.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .assembly import SystemMatrices, assemble
from .excitation import HarmonicExcitation, RandomExcitation
from .frequency_response import ModalReceptance
from .errors import ModelError
from .grid import RESOLVED_LOSS_FACTOR_MIN, resolving_grid
from .harmonic import HarmonicResult, harmonic_response
from .modal import ModalResult, modal_analysis
from .model import MountArrays, MountSystem
from .random_response import RandomResult, random_response
from .static import StaticResult, static_deflection

__all__ = ["AnalysisResult", "analyze", "response_points", "random_grid", "MountModel"]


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
                f"random excitation: the smallest isolator loss factor is {float(loss_factor_min):g}, below "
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
    """A (batched) mount system, its matrices, modes and receptance, computed once."""

    arrays: MountArrays
    matrices: SystemMatrices
    modal: ModalResult
    receptance: ModalReceptance

    @classmethod
    def build(cls, arrays: MountArrays) -> "MountModel":
        matrices = assemble(arrays)
        modal = modal_analysis(matrices.mass, matrices.stiffness)
        receptance = ModalReceptance.from_matrices(matrices, modal)
        return cls(arrays, matrices, modal, receptance)

    def static(self) -> StaticResult:
        return static_deflection(self.arrays, self.matrices)

    def _isolator_args(self):
        return dict(
            isolator_positions_m=self.arrays.positions_m,
            isolator_stiffness=self.matrices.isolator_stiffness,
            loss_factor=self.arrays.loss_factor,
            orientation_rad=self.arrays.orientation_rad,
        )

    def harmonic(self, points_m, excitation: HarmonicExcitation, isolators=True) -> HarmonicResult:
        extra = self._isolator_args() if isolators else {}
        return harmonic_response(self.receptance, points_m, excitation, **extra)

    def random(self, points_m, excitation: RandomExcitation, grid=None, isolators=True, progress=None) -> RandomResult:
        if grid is None:
            grid = random_grid(excitation, self.modal.frequencies_hz, float(np.min(self.arrays.loss_factor)))
        extra = self._isolator_args() if isolators else {}
        return random_response(self.receptance, points_m, excitation, grid, progress=progress, **extra)

    def transmissibility(self, points_m, frequencies_hz) -> np.ndarray:
        """(…, F, P, 3, 3) complex transmissibility."""
        return self.receptance.transmissibility(points_m, frequencies_hz)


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
    model : MountModel — for further transmissibility evaluations
    """

    system: MountSystem
    point_names: list
    point_positions_m: np.ndarray
    modal: ModalResult
    static: StaticResult
    harmonic: HarmonicResult | None
    random: RandomResult | None
    model: MountModel

    def transmissibility(self, frequencies_hz=None, range_hz=(1.0, 2000.0)):
        """(F,) grid and (F, P, 3, 3) complex transmissibility at the reported points.

        Without ``frequencies_hz`` a grid over ``range_hz`` that resolves the peaks.
        """
        if frequencies_hz is None:
            frequencies_hz = resolving_grid(
                range_hz[0], range_hz[1], self.modal.frequencies_hz, float(np.min(self.model.arrays.loss_factor))
            )
        f = np.asarray(frequencies_hz, dtype=float)
        return f, self.model.transmissibility(self.point_positions_m, f)


def analyze(system: MountSystem, harmonic: HarmonicExcitation | None = None,
            random: RandomExcitation | None = None, *, progress=None) -> AnalysisResult:
    """Modal, static, harmonic and random analysis of one mount system.

    ``progress(fraction, message)`` is called while a large random analysis runs (per
    chunk of its frequency grid).

    Raises
    ------
    UnstableLayoutError
        when the isolators leave a rigid-body mode (singular stiffness matrix).
    """
    model = MountModel.build(system.arrays())
    model.modal.require_stable()
    names, positions = response_points(system)
    return AnalysisResult(
        system=system,
        point_names=names,
        point_positions_m=positions,
        modal=model.modal,
        static=model.static(),
        harmonic=model.harmonic(positions, harmonic) if harmonic is not None else None,
        random=model.random(positions, random, progress=progress) if random is not None else None,
        model=model,
    )
