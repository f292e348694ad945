"""Static deflection under gravity.

.. math::

    q_s = K^{-1} F_s, \\qquad F_s = [m g, 0, 0, 0], \\qquad u_i = T(a_i) q_s

The deflection of an isolator is the displacement of its attachment point (the base
is fixed); the force is what the isolator exerts on the body, ``f_i = -K_{g,i} u_i``,
so the isolator forces together carry the weight: ``sum f_i = -m g``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .assembly import SystemMatrices
from .modal import ModalResult
from .model import MountArrays

__all__ = ["StaticResult", "static_deflection"]


@dataclass(frozen=True)
class StaticResult:
    """Static equilibrium under gravity (leading batch axes ``...``).

    Attributes
    ----------
    q : (..., 6) CG translation [m] and rotation [rad]
    isolator_deflection_m : (..., n, 3) attachment-point displacement, global axes [m]
    isolator_deflection_local_m : (..., n, 3) the same along each isolator's p, q, r [m]
    isolator_force_n : (..., n, 3) force of each isolator on the body, global [N]
    isolator_force_local_n : (..., n, 3) the same along p, q, r [N]
    """

    q: np.ndarray
    isolator_deflection_m: np.ndarray
    isolator_deflection_local_m: np.ndarray
    isolator_force_n: np.ndarray
    isolator_force_local_n: np.ndarray

    @property
    def cg_translation_m(self) -> np.ndarray:
        return self.q[..., :3]

    @property
    def rotation_rad(self) -> np.ndarray:
        return self.q[..., 3:]


def static_deflection(arrays: MountArrays, matrices: SystemMatrices, modes: ModalResult | None = None) -> StaticResult:
    """Gravity sag of a (batched) mount system.

    With the undamped ``modes`` of K (every member stable) ``q = Φ Λ⁻¹ Φ^T F`` (two small
    products instead of a 6×6 solve per member); otherwise K is solved. A singular K gives
    non-finite values; check :attr:`ModalResult.stable` first (the object API in
    :mod:`isolab.core.analysis` does).
    """
    k = matrices.stiffness
    weight = arrays.mass_kg * np.asarray(arrays.gravity_ms2, dtype=float)  # (3,) [N]
    if modes is not None and np.all(modes.stable):
        phi = modes.shapes
        modal_force = np.tensordot(weight, phi[..., :3, :], axes=([0], [-2]))  # Φ^T F, (..., 6)
        q = (phi @ (modal_force / modes.eigenvalues)[..., None])[..., 0]
    else:
        force = np.zeros(k.shape[:-1])
        force[..., :3] = weight
        with np.errstate(all="ignore"):
            try:
                q = np.linalg.solve(k, force[..., None])[..., 0]
            except np.linalg.LinAlgError:
                q = _solve_each(k, force)
    u = np.einsum("...nij,...j->...ni", matrices.isolator_transfer, q)
    f = -np.einsum("...nij,...nj->...ni", matrices.isolator_stiffness, u)
    r = matrices.isolator_rotation
    return StaticResult(
        q=q,
        isolator_deflection_m=u,
        isolator_deflection_local_m=np.einsum("...nij,...nj->...ni", r, u),
        isolator_force_n=f,
        isolator_force_local_n=np.einsum("...nij,...nj->...ni", r, f),
    )


def _solve_each(k, force):
    """Solve per batch member, NaN for the singular ones."""
    flat_k = k.reshape(-1, 6, 6)
    flat_f = force.reshape(-1, 6)
    out = np.full_like(flat_f, np.nan)
    for i in range(flat_k.shape[0]):
        try:
            out[i] = np.linalg.solve(flat_k[i], flat_f[i])
        except np.linalg.LinAlgError:
            pass
    return out.reshape(force.shape)
