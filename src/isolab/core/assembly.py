"""System matrices: rotations, isolator stiffness, point transfer, K, K_eta, B.

All functions broadcast over leading batch axes ``...`` (Monte Carlo samples,
optimizer populations).

.. math::

    K = \\sum_i T(a_i)^T K_{g,i} T(a_i), \\qquad
    K_\\eta = \\sum_i \\eta_i T(a_i)^T K_{g,i} T(a_i), \\qquad
    B = (K + i K_\\eta)_{[:, 0:3]}

with ``T(P) = [I3 | -skew(P)]`` (a point P moves by ``x + theta × P``) and
``K_g = R^T diag(kp, kq, kr) R``, ``R = Rx Ry Rz``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .model import MountArrays

__all__ = [
    "rotation_matrix",
    "skew",
    "point_transfer",
    "isolator_global_stiffness",
    "SystemMatrices",
    "assemble",
]


def rotation_matrix(angles_rad) -> np.ndarray:
    """R = Rx(rx) @ Ry(ry) @ Rz(rz) for angles (..., 3) [rad]; returns (..., 3, 3)."""
    a = np.asarray(angles_rad, dtype=float)
    cx, cy, cz = np.cos(a[..., 0]), np.cos(a[..., 1]), np.cos(a[..., 2])
    sx, sy, sz = np.sin(a[..., 0]), np.sin(a[..., 1]), np.sin(a[..., 2])
    r = np.empty(a.shape[:-1] + (3, 3))
    # product Rx @ Ry @ Rz written out
    r[..., 0, 0] = cy * cz
    r[..., 0, 1] = -cy * sz
    r[..., 0, 2] = sy
    r[..., 1, 0] = sx * sy * cz + cx * sz
    r[..., 1, 1] = -sx * sy * sz + cx * cz
    r[..., 1, 2] = -sx * cy
    r[..., 2, 0] = -cx * sy * cz + sx * sz
    r[..., 2, 1] = cx * sy * sz + sx * cz
    r[..., 2, 2] = cx * cy
    return r


def skew(p) -> np.ndarray:
    """Cross-product matrix of vectors (..., 3): skew(p) @ v == p × v."""
    p = np.asarray(p, dtype=float)
    s = np.zeros(p.shape[:-1] + (3, 3))
    s[..., 0, 1] = -p[..., 2]
    s[..., 0, 2] = p[..., 1]
    s[..., 1, 0] = p[..., 2]
    s[..., 1, 2] = -p[..., 0]
    s[..., 2, 0] = -p[..., 1]
    s[..., 2, 1] = p[..., 0]
    return s


def point_transfer(points_m) -> np.ndarray:
    """T(P) = [I3 | -skew(P)] for points (..., 3) [m]; returns (..., 3, 6).

    ``u_P = T(P) @ q`` is the small-motion translation of point P.
    """
    p = np.asarray(points_m, dtype=float)
    t = np.zeros(p.shape[:-1] + (3, 6))
    t[..., :, :3] = np.eye(3)
    t[..., :, 3:] = -skew(p)
    return t


def isolator_global_stiffness(stiffness_n_per_m, orientation_rad, rotation=None) -> np.ndarray:
    """Kg = R.T @ diag(k) @ R for (..., 3) stiffness and angles (or their ``rotation`` R); returns (..., 3, 3) [N/m]."""
    r = rotation_matrix(orientation_rad) if rotation is None else rotation
    k = np.asarray(stiffness_n_per_m, dtype=float)
    return (np.swapaxes(r, -1, -2) * k[..., None, :]) @ r


def _skew_products(kg, p, kg_s, s_kg_s):
    """``Kg S`` and ``S Kg S`` with ``S = skew(p)`` for (..., 3, 3) Kg and (..., 3) p, into the given
    (..., 3, 3) arrays: written out by columns and rows (batched 3×3 products cost a BLAS call each).

    ``S e_j = p × e_j``: the columns of Kg S are ``p2 k1 − p1 k2``, ``p0 k2 − p2 k0``, ``p1 k0 − p0 k1``
    (k_j the columns of Kg); the rows of S M are ``p1 m2 − p2 m1``, ``p2 m0 − p0 m2``, ``p0 m1 − p1 m0``
    (m_i the rows of M = Kg S).
    """
    p0, p1, p2 = (p[..., i, None] for i in range(3))
    k0, k1, k2 = kg[..., :, 0], kg[..., :, 1], kg[..., :, 2]
    for j, (a, u, b, v) in enumerate(((p2, k1, p1, k2), (p0, k2, p2, k0), (p1, k0, p0, k1))):
        np.multiply(a, u, out=kg_s[..., :, j])
        kg_s[..., :, j] -= b * v
    m0, m1, m2 = kg_s[..., 0, :], kg_s[..., 1, :], kg_s[..., 2, :]
    for i, (a, u, b, v) in enumerate(((p1, m2, p2, m1), (p2, m0, p0, m2), (p0, m1, p1, m0))):
        np.multiply(a, u, out=s_kg_s[..., i, :])
        s_kg_s[..., i, :] -= b * v


@dataclass(frozen=True)
class SystemMatrices:
    """Assembled matrices, with leading batch axes.

    Attributes
    ----------
    mass : (6, 6) [kg, kg·m²]
    stiffness : (..., 6, 6) real K [N/m, N, N·m]
    damping_stiffness : (..., 6, 6) K_eta = sum eta_i K_i (the imaginary part of K*)
    isolator_stiffness : (..., n, 3, 3) Kg of every isolator [N/m]
    isolator_transfer : (..., n, 3, 6) T(a_i)
    isolator_rotation : (..., n, 3, 3) R of every isolator (global to its p, q, r axes)
    """

    mass: np.ndarray
    stiffness: np.ndarray
    damping_stiffness: np.ndarray
    isolator_stiffness: np.ndarray
    isolator_transfer: np.ndarray
    isolator_rotation: np.ndarray

    def rows(self, rows) -> "SystemMatrices":
        """The matrices of batch members ``rows`` (an index or slice of the first batch axis)."""
        mass = self.mass if self.mass.ndim == 2 else self.mass[rows]
        return SystemMatrices(mass, self.stiffness[rows], self.damping_stiffness[rows],
                              self.isolator_stiffness[rows], self.isolator_transfer[rows],
                              self.isolator_rotation[rows])

    @property
    def complex_stiffness(self) -> np.ndarray:
        """K* = K + i K_eta, (..., 6, 6)."""
        return self.stiffness + 1j * self.damping_stiffness

    @property
    def base_coupling(self) -> np.ndarray:
        """B = sum (1 + i eta_i) T(a_i)^T Kg_i, (..., 6, 3): body force per unit base translation."""
        return self.complex_stiffness[..., :, :3]


def assemble(arrays: MountArrays) -> SystemMatrices:
    """Assemble K, K_eta and the per-isolator pieces for (batched) mount arrays.

    With ``S = skew(a)`` the isolator term is ``T^T Kg T = [[Kg, -Kg S], [S Kg, -S Kg S]]``
    (``S Kg = -(Kg S)^T`` as Kg is symmetric): Kg S and S Kg S written out (:func:`_skew_products`).
    """
    rotation = rotation_matrix(arrays.orientation_rad)
    kg = isolator_global_stiffness(arrays.stiffness_n_per_m, arrays.orientation_rad, rotation)
    # K = Σ T^T Kg T and K_eta = Σ η T^T Kg T: both sums over the isolators as one product
    # (weights 1 and η) of the three blocks of every isolator, (..., 2, n) x (..., n, 27)
    positions = np.asarray(arrays.positions_m, dtype=float)
    lead = np.broadcast_shapes(kg.shape[:-2], positions.shape[:-1])  # (..., n)
    blocks = np.empty(lead + (3, 9))
    blocks[..., :3] = kg
    _skew_products(kg, positions, blocks[..., 3:6], blocks[..., 6:])
    blocks = blocks.reshape(lead + (27,))
    batch = lead[:-1]
    eta = np.broadcast_to(np.asarray(arrays.loss_factor, dtype=float), lead)
    weights = np.stack([np.ones_like(eta), eta], axis=-2)
    sums = np.moveaxis((weights @ blocks).reshape(batch + (2, 3, 9)), -3, 0)
    a, b, c = sums[..., :3], sums[..., 3:6], sums[..., 6:]
    out = np.empty((2,) + batch + (6, 6))  # K and K_eta, each contiguous
    out[..., :3, :3] = a
    out[..., :3, 3:] = -b
    out[..., 3:, :3] = -np.swapaxes(b, -1, -2)
    out[..., 3:, 3:] = -c
    out = 0.5 * (out + np.swapaxes(out, -1, -2))  # exactly symmetric for eigh / Cholesky

    return SystemMatrices(
        mass=np.asarray(arrays.mass_matrix, dtype=float),
        stiffness=out[0],
        damping_stiffness=out[1],
        isolator_stiffness=kg,
        isolator_transfer=point_transfer(arrays.positions_m),
        isolator_rotation=np.broadcast_to(rotation, lead + (3, 3)),
    )
