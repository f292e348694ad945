"""Random (PSD) base-excitation response at points and across isolators.

.. math::

    S_{out}(f) = T(f)\\, S_{in}(f)\\, T(f)^H, \\qquad
    S_{in} = S(f)\\,\\mathrm{diag}(e) \\ \\text{(uncorrelated)} \\ \\text{or}\\ S(f)\\, e e^T
    \\ \\text{(coherent)}

evaluated in the modal domain (:class:`ModalReceptance`). RMS values integrate the
response PSD over the input's range with :func:`quadrature_weights` (exact for the
log-log input times a response linear between grid points); displacement PSD = acceleration PSD · (g0 / ω²)².
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .assembly import rotation_matrix
from .excitation import RandomExcitation
from .frequency_response import ModalReceptance
from .units import STANDARD_GRAVITY
from .psd import quadrature_weights

__all__ = ["RandomResult", "random_response", "isolation_performance_pct"]


@dataclass(frozen=True)
class RandomResult:
    """Random response (leading batch axes ``...``).

    Attributes
    ----------
    frequencies_hz : (F,) analysis grid [Hz]
    input_psd_g2_per_hz : (F,) input level on each excited axis [g²/Hz]
    input_grms : float — input RMS per excited axis [g-rms]
    excited_axes : (3,) mask of the excited axes
    acceleration_psd_g2_per_hz : (..., F, P, 3) response acceleration PSD [g²/Hz]
    displacement_psd_m2_per_hz : (..., F, P, 3) response displacement PSD [m²/Hz]
    acceleration_grms : (..., P, 3) [g-rms]
    displacement_rms_m : (..., P, 3) [m-rms]
    isolator_deflection_rms_m : (..., n, 3) relative displacement RMS, global [m]
    isolator_deflection_local_rms_m : (..., n, 3) the same along p, q, r [m]
    isolator_force_rms_n : (..., n, 3) dynamic force RMS, global [N]
    """

    frequencies_hz: np.ndarray
    input_psd_g2_per_hz: np.ndarray
    input_grms: float
    excited_axes: np.ndarray
    acceleration_psd_g2_per_hz: np.ndarray
    displacement_psd_m2_per_hz: np.ndarray
    acceleration_grms: np.ndarray
    displacement_rms_m: np.ndarray
    isolator_deflection_rms_m: np.ndarray
    isolator_deflection_local_rms_m: np.ndarray
    isolator_force_rms_n: np.ndarray

    @property
    def isolation_performance_pct(self) -> np.ndarray:
        """Thesis Eq. 74 per point, (..., P) [%]."""
        return isolation_performance_pct(self.input_grms, self.excited_axes, self.acceleration_grms)


def isolation_performance_pct(input_grms, excited_axes, acceleration_grms):
    """Thesis Eq. 74: ``(a_in √n − |a_out|) / (a_in √n) · 100`` with n excited axes.

    For three excited axes this is the thesis' formula; with fewer axes the input
    norm counts only the axes that are excited.
    """
    a_in = float(input_grms) * np.sqrt(float(np.sum(excited_axes)))
    a_out = np.sqrt(np.sum(np.asarray(acceleration_grms) ** 2, axis=-1))
    return (a_in - a_out) / a_in * 100.0


def _modal_sum(lp, g, right):
    """y[..., f, p, i, j] = sum_r lp[..., p, i, r] g[..., f, r] right[..., r, j] as one batched matmul."""
    c = lp[..., :, :, None, :] * np.swapaxes(right, -1, -2)[..., None, None, :, :]  # (..., P, 3, J, 6)
    shape = c.shape
    c = np.swapaxes(c.reshape(shape[:-4] + (-1, 6)), -1, -2)  # (..., 6, P*3*J)
    y = np.matmul(g, c)  # (..., F, P*3*J)
    return y.reshape(y.shape[:-1] + shape[-4:-1])


def _power(y):
    return y.real**2 + y.imag**2


def _output_power(lp, g, right, mask, correlation, subtract_identity=False):
    """Diagonal of T S_in T^H per unit input level, (..., F, P, 3), and the complex T columns."""
    cols = np.flatnonzero(mask)
    if correlation == "coherent":
        right = right[..., :, cols].sum(axis=-1, keepdims=True)  # (..., 6, 1)
        identity = mask[:, None]
    else:
        right = right[..., :, cols]
        identity = np.eye(3)[:, cols]
    y = _modal_sum(lp, g, right)
    if subtract_identity:
        y = y - identity
    return _power(y).sum(axis=-1), y


def random_response(
    receptance: ModalReceptance,
    points_m,
    excitation: RandomExcitation,
    frequencies_hz,
    isolator_positions_m=None,
    isolator_stiffness=None,
    loss_factor=None,
    orientation_rad=None,
) -> RandomResult:
    """Response PSDs and RMS values on the given frequency grid.

    Parameters
    ----------
    receptance : ModalReceptance
    points_m : (P, 3) or (..., P, 3) [m]
    excitation : RandomExcitation
    frequencies_hz : (F,) grid covering the PSD's range; see :func:`resolving_grid` [Hz]
    isolator_positions_m, isolator_stiffness, loss_factor, orientation_rad :
        as in :func:`harmonic_response`, for the isolator deflections and forces
    """
    f = np.asarray(frequencies_hz, dtype=float)
    s = excitation.psd(f)
    mask = excitation.mask
    w2 = (2 * np.pi * f) ** 2
    to_disp = (STANDARD_GRAVITY / w2) ** 2  # g²/Hz -> m²/Hz
    g = receptance.modal_factor(f)
    lp = receptance.point_modal(points_m)
    power, _ = _output_power(lp, g, receptance.modal_right, mask, excitation.correlation)
    acc_psd = power * s[:, None, None]
    disp_psd = acc_psd * to_disp[:, None, None]
    # exact for the power-law input times |T|² linear between grid points
    w_acc = quadrature_weights(f, s)
    w_disp = quadrature_weights(f, s, extra_power=-4.0) * (STANDARD_GRAVITY / (2 * np.pi) ** 2) ** 2
    acc_rms = np.sqrt(np.einsum("...fpi,f->...pi", power, w_acc))
    disp_rms = np.sqrt(np.einsum("...fpi,f->...pi", power, w_disp))
    n_shape = acc_rms.shape[:-2] + (0, 3)
    defl = defl_local = force = np.zeros(n_shape)
    if isolator_positions_m is not None:
        li = receptance.point_modal(isolator_positions_m)
        _, y = _output_power(li, g, receptance.modal_right, mask, excitation.correlation, subtract_identity=True)
        rot = rotation_matrix(orientation_rad)
        kc = isolator_stiffness * (1 + 1j * np.asarray(loss_factor))[..., None, None]
        y_local = np.einsum("...nik,...fnkj->...fnij", rot, y)
        y_force = np.einsum("...nik,...fnkj->...fnij", kc, y)

        def rms(cols):
            return np.sqrt(np.einsum("...fni,f->...ni", _power(cols).sum(axis=-1), w_disp))

        defl, defl_local, force = rms(y), rms(y_local), rms(y_force)
    return RandomResult(
        frequencies_hz=f,
        input_psd_g2_per_hz=s,
        input_grms=excitation.psd.grms(),
        excited_axes=mask,
        acceleration_psd_g2_per_hz=acc_psd,
        displacement_psd_m2_per_hz=disp_psd,
        acceleration_grms=acc_rms,
        displacement_rms_m=disp_rms,
        isolator_deflection_rms_m=defl,
        isolator_deflection_local_rms_m=defl_local,
        isolator_force_rms_n=force,
    )
