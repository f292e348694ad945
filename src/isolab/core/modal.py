"""Modal analysis: natural frequencies, mass-normalised shapes, kinetic-energy distribution.

.. math::

    K \\phi = \\omega^2 M \\phi, \\qquad \\phi^T M \\phi = 1

Solved by Cholesky reduction ``M = L L^T`` to a standard symmetric problem so that
a whole batch (Monte Carlo samples, optimizer population) is one ``numpy.linalg.eigh``
call.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .errors import UnstableLayoutError

__all__ = ["ModalResult", "modal_analysis", "RIGID_BODY_TOLERANCE", "DOF_NAMES"]

DOF_NAMES = ("x", "y", "z", "rx", "ry", "rz")

#: an eigenvalue below this fraction of the largest one is a rigid-body mode
RIGID_BODY_TOLERANCE = 1e-9


@dataclass(frozen=True)
class ModalResult:
    """Result of :func:`modal_analysis` (leading batch axes ``...``).

    Attributes
    ----------
    eigenvalues : (..., 6) omega² [rad²/s²], ascending
    frequencies_hz : (..., 6) natural frequencies [Hz]; a rigid-body mode is 0
    shapes : (..., 6, 6) mass-normalised mode shapes, one per column
    stable : (...) bool — False where the layout has a rigid-body mode
    mass : (6, 6) or (..., 6, 6) the mass matrix [kg, kg·m²]
    kinetic_energy_fraction : (..., 6, 6) [mode, dof] share of each mode's kinetic
        energy in x, y, z, rx, ry, rz; each row sums to one (computed when first asked:
        a batch that is only scored never needs it)
    """

    eigenvalues: np.ndarray
    frequencies_hz: np.ndarray
    shapes: np.ndarray
    stable: np.ndarray
    mass: np.ndarray

    @cached_property
    def kinetic_energy_fraction(self) -> np.ndarray:
        phi = self.shapes
        with np.errstate(invalid="ignore", divide="ignore"):
            energy = np.swapaxes(phi * (self.mass @ phi), -1, -2)  # [mode, dof]; rows sum to phi^T M phi = 1
            return energy / energy.sum(axis=-1, keepdims=True)

    def rows(self, rows) -> "ModalResult":
        """The modes of batch members ``rows`` (an index or slice of the first batch axis)."""
        mass = self.mass if np.ndim(self.mass) == 2 else self.mass[rows]
        return ModalResult(self.eigenvalues[rows], self.frequencies_hz[rows], self.shapes[rows],
                           np.asarray(self.stable)[rows], mass)

    def require_stable(self):
        """Raise :class:`UnstableLayoutError` unless every system in the batch is stable."""
        if not np.all(self.stable):
            n = int(np.sum(self.eigenvalues <= RIGID_BODY_TOLERANCE * self.eigenvalues[..., -1:]))
            raise UnstableLayoutError(
                "isolators: rigid-body mode / unstable mount layout: the isolators leave "
                f"{n} mode(s) without stiffness; add isolators or spread them out "
                "so that they resist all three translations and rotations"
            )


def modal_analysis(mass, stiffness) -> ModalResult:
    """Undamped modes of M (6, 6) and K (..., 6, 6).

    Parameters
    ----------
    mass : (6, 6) or (..., 6, 6) — mass matrix [kg, kg·m²]
    stiffness : (..., 6, 6) — real stiffness matrix [N/m, N, N·m]
    """
    m = np.asarray(mass, dtype=float)
    k = np.asarray(stiffness, dtype=float)
    l_inv = np.linalg.inv(np.linalg.cholesky(m))
    l_inv_t = np.ascontiguousarray(np.swapaxes(l_inv, -1, -2))  # products with transposed views are slower
    a = l_inv @ k @ l_inv_t
    a = 0.5 * (a + np.swapaxes(a, -1, -2))
    lam, y = np.linalg.eigh(a)
    phi = l_inv_t @ y
    scale = np.maximum(np.abs(lam[..., -1:]), np.finfo(float).tiny)
    rigid = lam <= RIGID_BODY_TOLERANCE * scale
    stable = ~np.any(rigid, axis=-1)
    freq = np.sqrt(np.where(rigid, 0.0, lam)) / (2 * np.pi)
    # fix the sign of each shape: largest component positive, for reproducible output
    idx = np.argmax(np.abs(phi), axis=-2)[..., None, :]
    sign = np.sign(np.take_along_axis(phi, idx, axis=-2))
    phi = phi * np.where(sign == 0, 1.0, sign)
    return ModalResult(eigenvalues=lam, frequencies_hz=freq, shapes=phi, stable=stable, mass=m)
