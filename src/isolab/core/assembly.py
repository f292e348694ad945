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
    "point_transfer",
    "isolator_global_stiffness",
    "SystemMatrices",
    "assemble",
]


def rotation_matrix(angles_rad) -> np.ndarray:
    """R = Rx(rx) @ Ry(ry) @ Rz(rz) for angles (..., 3) [rad]; returns (..., 3, 3)."""
    return _matrices(_rotation_components(angles_rad))


def _rotation_components(angles_rad) -> np.ndarray:
    """R of :func:`rotation_matrix` component-major, (3, 3, ...): ``r[i, j]`` the (...) array of R_ij."""
    a = np.asarray(angles_rad, dtype=float)
    cx, cy, cz = np.cos(a[..., 0]), np.cos(a[..., 1]), np.cos(a[..., 2])
    sx, sy, sz = np.sin(a[..., 0]), np.sin(a[..., 1]), np.sin(a[..., 2])
    r = np.empty((3, 3) + a.shape[:-1])
    # product Rx @ Ry @ Rz written out
    r[0, 0] = cy * cz
    r[0, 1] = -cy * sz
    r[0, 2] = sy
    r[1, 0] = sx * sy * cz + cx * sz
    r[1, 1] = -sx * sy * sz + cx * cz
    r[1, 2] = -sx * cy
    r[2, 0] = -cx * sy * cz + sx * sz
    r[2, 1] = cx * sy * sz + sx * cz
    r[2, 2] = cx * cy
    return r


def _isolator_matrices(components) -> np.ndarray:
    """Component-major, isolator-major (3, 3, n, ...) arrays as contiguous (..., n, 3, 3) matrices."""
    return np.ascontiguousarray(np.moveaxis(components, (0, 1, 2), (-2, -1, -3)))


def _matrices(components) -> np.ndarray:
    """Component-major (a, b, ...) arrays as contiguous (..., a, b) matrices."""
    return np.ascontiguousarray(np.moveaxis(components, (0, 1), (-2, -1)))


def point_transfer(points_m) -> np.ndarray:
    """T(P) = [I3 | -skew(P)] for points (..., 3) [m]; returns (..., 3, 6).

    ``u_P = T(P) @ q`` is the small-motion translation of point P.
    """
    p = np.asarray(points_m, dtype=float)
    t = np.zeros(p.shape[:-1] + (3, 6))
    t[..., 0, 0] = t[..., 1, 1] = t[..., 2, 2] = 1.0
    # −skew(P), entry by entry (assigning whole blocks broadcasts slowly over a batch)
    t[..., 0, 4], t[..., 0, 5] = p[..., 2], -p[..., 1]
    t[..., 1, 3], t[..., 1, 5] = -p[..., 2], p[..., 0]
    t[..., 2, 3], t[..., 2, 4] = p[..., 1], -p[..., 0]
    return t


def isolator_global_stiffness(stiffness_n_per_m, orientation_rad) -> np.ndarray:
    """Kg = R.T @ diag(k) @ R for (..., 3) stiffness and angles; returns (..., 3, 3) [N/m]."""
    k, a = np.broadcast_arrays(np.asarray(stiffness_n_per_m, dtype=float), np.asarray(orientation_rad, dtype=float))
    return _matrices(_global_stiffness_components(np.moveaxis(k, -1, 0), _rotation_components(a)))


def _global_stiffness_components(k, r) -> np.ndarray:
    """Kg component-major (3, 3, ...) from the stiffness k (3, ...) and R (3, 3, ...), component-major:
    ``Kg_ij = Σ_l R_li k_l R_lj``, element-wise over the batch (a batched 3×3 product is a BLAS call per matrix)."""
    rk = r * k[:, None]  # R_li k_l
    kg = rk[0][:, None] * r[0][None, :]
    for row in (1, 2):
        kg += rk[row][:, None] * r[row][None, :]
    return kg


def _skew_products(kg, p):
    """``Kg S`` and ``S Kg S`` with ``S = skew(p)``, component-major: Kg (3, 3, ...) and p (3, ...) to
    (2, 3, 3, ...), element-wise over the batch.

    ``S e_j = p × e_j``: the columns of M = Kg S are ``p2 k1 − p1 k2``, ``p0 k2 − p2 k0``, ``p1 k0 − p0 k1``
    (k_j the columns of Kg); the rows of S M are ``p1 m2 − p2 m1``, ``p2 m0 − p0 m2``, ``p0 m1 − p1 m0``
    (m_i the rows of M).
    """
    out = np.empty((2,) + kg.shape)
    m, sm = out[0], out[1]
    for j, (a, u, b, v) in enumerate(((2, 1, 1, 2), (0, 2, 2, 0), (1, 0, 0, 1))):
        np.multiply(p[a], kg[:, u], out=m[:, j])
        m[:, j] -= p[b] * kg[:, v]
    for i, (a, u, b, v) in enumerate(((1, 2, 2, 1), (2, 0, 0, 2), (0, 1, 1, 0))):
        np.multiply(p[a], m[u], out=sm[i])
        sm[i] -= p[b] * m[v]
    return out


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
    (``S Kg = -(Kg S)^T`` as Kg is symmetric). Everything is computed component-major,
    (3, 3, n, ...) arrays whose components are contiguous batch arrays: the 3×3 algebra is
    element-wise over the batch (:func:`_skew_products`), not a small product per isolator.
    """
    # every isolator array on the batch's shape (..., n), component-major and isolator-major:
    # (3, n, ...), so that the 3×3 algebra runs over contiguous batch rows and the sums over the
    # isolators add whole rows
    stiffness, orientation, positions = (np.ascontiguousarray(np.moveaxis(a, (-1, -2), (0, 1))) for a in np.broadcast_arrays(
        *(np.asarray(a, dtype=float) for a in (arrays.stiffness_n_per_m, arrays.orientation_rad, arrays.positions_m))))
    r = _rotation_components(np.moveaxis(orientation, 0, -1))  # (3, 3, n, ...)
    kg = _global_stiffness_components(stiffness, r)
    kg_s, s_kg_s = _skew_products(kg, positions)
    # K = Σ T^T Kg T and K_eta = Σ η T^T Kg T: the three blocks summed over the isolators, weights 1 and η
    eta = np.moveaxis(np.broadcast_to(np.asarray(arrays.loss_factor, dtype=float), stiffness.shape[2:] +
                                      stiffness.shape[1:2]), -1, 0)  # (n, ...)
    batch = stiffness.shape[2:]
    out = np.empty((2, 6, 6) + batch)  # component-major K and K_eta
    for block, rows, cols in ((kg, slice(0, 3), slice(0, 3)), (kg_s, slice(0, 3), slice(3, 6)),
                              (s_kg_s, slice(3, 6), slice(3, 6))):
        np.sum(block, axis=2, out=out[0, rows, cols])
        np.sum(block * eta, axis=2, out=out[1, rows, cols])
    np.negative(out[:, :, 3:], out=out[:, :, 3:])  # −Kg S and −S Kg S
    out[:, 3:, :3] = np.swapaxes(out[:, :3, 3:], 1, 2)
    out += np.swapaxes(out, 1, 2)  # exactly symmetric for eigh / Cholesky
    out *= 0.5
    matrices = np.ascontiguousarray(np.moveaxis(out, (1, 2), (-2, -1)))  # (2, ..., 6, 6): K and K_eta, each contiguous

    return SystemMatrices(
        mass=np.asarray(arrays.mass_matrix, dtype=float),
        stiffness=matrices[0],
        damping_stiffness=matrices[1],
        isolator_stiffness=_isolator_matrices(kg),
        isolator_transfer=point_transfer(np.moveaxis(positions, (0, 1), (-1, -2))),
        isolator_rotation=_isolator_matrices(r),
    )
