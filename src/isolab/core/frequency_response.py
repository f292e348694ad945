"""Base-excitation frequency response in the modal domain: transmissibility.

.. math::

    T_P(\\omega) = T(P)\\,(K + iK_\\eta - \\omega^2 M)^{-1} B

With the real mass-normalised modes Φ (``Φ^T K Φ = Λ``, ``Φ^T M Φ = I``) the
modal dynamic stiffness is ``D - ω² I`` with ``D = Λ + i Φ^T K_η Φ``. ``D`` is
diagonal when every isolator has the same loss factor (thesis §2.4.3.2); otherwise
it is diagonalised once, ``D = V diag(μ) V^{-1}`` (complex symmetric and nearly
diagonal: :mod:`~isolab.core.complex_symmetric`), so that for any frequency

.. math::

    T_P(\\omega) = \\sum_r \\frac{L_{P,r} R_r}{\\mu_r - \\omega^2},
    \\quad L_P = T(P) Φ V, \\quad R = V^{-1} Φ^T B

which is exact for hysteretic damping (K* does not depend on frequency) and costs a
few multiply-adds per frequency instead of a 6×6 solve. Everything broadcasts over
leading batch axes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .assembly import SystemMatrices, point_transfer
from .complex_symmetric import eig_nearly_diagonal_symmetric
from .modal import ModalResult

__all__ = ["ModalReceptance", "direct_transmissibility"]

#: above this condition number of V the modal diagonalisation is not trusted
_CONDITION_LIMIT = 1e8


@dataclass(frozen=True)
class ModalReceptance:
    """Pre-factorised base-excitation receptance of a (batched) mount system.

    Attributes
    ----------
    poles : (..., 6) complex μ_r [rad²/s²]
    modal_left : (..., 6, 6) Φ V (maps modal coordinates to q)
    modal_right : (..., 6, 3) V⁻¹ Φ^T B (modal force per unit base translation)
    """

    poles: np.ndarray
    modal_left: np.ndarray
    modal_right: np.ndarray

    @classmethod
    def from_matrices(cls, matrices: SystemMatrices, modal: ModalResult) -> "ModalReceptance":
        phi = modal.shapes
        phit = np.ascontiguousarray(np.swapaxes(phi, -1, -2))  # a product with a transposed view is slower
        pk_eta = phit @ matrices.damping_stiffness  # Φ^T K_η
        c = pk_eta @ phi  # Φ^T K_η Φ, real
        d = c * 1j
        idx = np.arange(6)
        d[..., idx, idx] += modal.eigenvalues
        off = np.abs(c)
        off[..., idx, idx] = 0.0
        scale = np.abs(d[..., idx, idx]).max(axis=-1)
        diagonal = off.max(axis=(-1, -2)) <= 1e-13 * scale
        if np.all(diagonal):
            mu = d[..., idx, idx]
            v = np.broadcast_to(np.eye(6, dtype=complex), d.shape)
            v_inv = v
        else:
            mu, v, v_inv, general = eig_nearly_diagonal_symmetric(d)
            if np.any(general):  # decomposed by numpy.linalg.eig: check the condition of V
                cond = np.ones(np.shape(general))
                norms = np.linalg.norm(v[general], axis=(-2, -1)), np.linalg.norm(v_inv[general], axis=(-2, -1))
                cond[general] = norms[0] * norms[1]
                bad = general & (~np.isfinite(cond) | (cond > _CONDITION_LIMIT))
                if np.any(bad):
                    # nearly defective modal damping (non-generic): fall back to solving
                    # the 6x6 modal problem exactly through a Schur-free path
                    mu, v, v_inv = _repair_defective(d, mu, v, v_inv, bad)
        left = _real_times_complex(phi, v)
        # Φ^T B with B = (K + i K_η)[:, :3] (SystemMatrices.base_coupling), from the real products
        pk = phit @ matrices.stiffness
        right = v_inv @ (pk[..., :3] + 1j * pk_eta[..., :3])
        return cls(poles=mu, modal_left=left, modal_right=right)

    def point_modal(self, points_m) -> np.ndarray:
        """L_P = T(P) Φ V for points (..., P, 3) [m]; returns (..., P, 3, 6).

        T(P) = [I | −skew(P)] is real: one real product with Φ V seen as floats (its real and
        imaginary parts interleaved, (..., 6, 12)) gives L_P's parts interleaved in the same way
        (a real-by-complex product over a batch is slow).
        """
        t = point_transfer(points_m)  # (..., P, 3, 6)
        p = t.shape[-3]
        out = _real_times_complex(t.reshape(t.shape[:-3] + (3 * p, 6)), self.modal_left)  # (..., 3P, 6)
        return out.reshape(out.shape[:-2] + (p, 3, 6))

    def modal_factor(self, frequencies_hz) -> np.ndarray:
        """1 / (μ_r − ω²) for frequencies (F,) [Hz]; returns (..., F, 6)."""
        w2 = (2 * np.pi * np.asarray(frequencies_hz, dtype=float)) ** 2
        return 1.0 / (self.poles[..., None, :] - w2[:, None])

    def transmissibility(self, points_m, frequencies_hz) -> np.ndarray:
        """Complex 3×3 transmissibility base → point, (..., F, P, 3, 3).

        Parameters
        ----------
        points_m : (P, 3) or (..., P, 3) — points relative to the CG [m]
        frequencies_hz : (F,) — frequencies [Hz]
        """
        lp = self.point_modal(points_m)
        g = self.modal_factor(frequencies_hz)
        return np.einsum("...pir,...fr,...rj->...fpij", lp, g, self.modal_right, optimize=True)

    def relative_transmissibility(self, points_m, frequencies_hz) -> np.ndarray:
        """T_P − I: point motion relative to the base, (..., F, P, 3, 3)."""
        t = self.transmissibility(points_m, frequencies_hz)
        return t - np.eye(3)


def _real_times_complex(a, z) -> np.ndarray:
    """``a @ z`` for real a (..., m, k) and complex z (..., k, n): one real product with z seen as
    interleaved floats (..., k, 2n) (a real-by-complex product over a batch is slow)."""
    z = np.ascontiguousarray(z, dtype=complex)
    return np.ascontiguousarray(a @ z.view(float)).view(complex)


def _repair_defective(d, mu, v, v_inv, bad):
    """Replace the decomposition of ill-conditioned members by a perturbed one.

    A defective D (a double pole with one eigenvector) does not occur for real
    isolator data but can be produced by hand; a relative perturbation of 1e-9 on
    the diagonal splits the pole and leaves the response unchanged to ~1e-9.
    """
    d = np.array(d)
    mu = np.array(mu)
    v = np.array(v)
    v_inv = np.array(v_inv)
    idx = np.arange(6)
    for pos in zip(*np.nonzero(bad)) if bad.ndim else [()]:
        member = d[pos].copy()
        member[idx, idx] *= 1 + 1e-9 * np.arange(1, 7)
        m_mu, m_v = np.linalg.eig(member)
        mu[pos], v[pos], v_inv[pos] = m_mu, m_v, np.linalg.inv(m_v)
    return mu, v, v_inv


def direct_transmissibility(matrices: SystemMatrices, points_m, frequencies_hz) -> np.ndarray:
    """Transmissibility by a batched direct 6×6 solve at every frequency (reference).

    Same layout as :meth:`ModalReceptance.transmissibility`; used to check the modal
    path and for single-system plots where clarity beats speed.
    """
    w2 = (2 * np.pi * np.asarray(frequencies_hz, dtype=float)) ** 2
    kc = matrices.complex_stiffness
    dyn = kc[..., None, :, :] - w2[:, None, None] * matrices.mass
    b = np.broadcast_to(matrices.base_coupling[..., None, :, :], dyn.shape[:-2] + (6, 3))
    h = np.linalg.solve(dyn, b)
    t = point_transfer(points_m)
    return np.einsum("...pik,...fkj->...fpij", t, h)
