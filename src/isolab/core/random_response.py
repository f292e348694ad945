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
from .cancel import report_progress
from .errors import ModelError
from .excitation import RandomExcitation
from .frequency_response import ModalReceptance
from .units import STANDARD_GRAVITY
from .psd import quadrature_weights

__all__ = ["RandomResult", "random_response", "isolation_performance_pct", "RESPONSE_PSD_MAX_NUMBERS"]

#: the most numbers one stored response PSD may hold (batch x F x P x 3): 512 MB each for the
#: acceleration and the displacement PSD; larger analyses are refused with the sizes named
RESPONSE_PSD_MAX_NUMBERS = 2**26

#: complex numbers of modal sums per frequency chunk (bounds the work arrays: ~ 6 x 16 bytes each)
_CHUNK_NUMBERS = 2**20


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
    progress=None,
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
    progress : callable ``progress(fraction, message)``, optional — called per chunk

    The work runs in chunks of the grid so that its temporary arrays stay bounded
    (about 100 MB); the stored response PSDs are limited to
    :data:`RESPONSE_PSD_MAX_NUMBERS` numbers each.

    Raises
    ------
    ModelError
        when the response PSDs (frequencies x points x 3) would exceed that limit.
    """
    f = np.asarray(frequencies_hz, dtype=float)
    s = excitation.psd(f)
    mask = excitation.mask
    w2 = (2 * np.pi * f) ** 2
    to_disp = (STANDARD_GRAVITY / w2) ** 2  # g²/Hz -> m²/Hz
    lp = receptance.point_modal(points_m)
    batch = np.broadcast_shapes(lp.shape[:-3], receptance.poles.shape[:-1])
    p = lp.shape[-3]
    numbers = int(np.prod(batch, dtype=np.int64)) * f.size * p * 3
    if numbers > RESPONSE_PSD_MAX_NUMBERS:
        raise ModelError(
            f"random response: {f.size} frequencies x {p} points{' x ' + str(batch) + ' designs' if batch else ''} "
            f"make response PSDs of {numbers:.3g} numbers ({2 * 8 * numbers / 2**30:.1f} GB for acceleration and "
            f"displacement), more than the {RESPONSE_PSD_MAX_NUMBERS:.3g} allowed: use fewer points, or a PSD with "
            "fewer breakpoints (e.g. a measured spectrum averaged into 1/24-octave bands)")
    # exact for the power-law input times |T|² linear between grid points
    w_acc = quadrature_weights(f, s)
    w_disp = quadrature_weights(f, s, extra_power=-4.0) * (STANDARD_GRAVITY / (2 * np.pi) ** 2) ** 2
    acc_psd = np.empty(batch + (f.size, p, 3))
    isolators = isolator_positions_m is not None
    if isolators:
        li = receptance.point_modal(isolator_positions_m)
        rot = rotation_matrix(orientation_rad)
        kc = isolator_stiffness * (1 + 1j * np.asarray(loss_factor))[..., None, None]
        n = li.shape[-3]
        iso_ms = np.zeros((3,) + np.broadcast_shapes(batch, li.shape[:-3]) + (n, 3))
    else:
        n = 0
    per_frequency = max(int(np.prod(batch, dtype=np.int64)), 1) * (p + n) * 9
    chunk = max(1, _CHUNK_NUMBERS // per_frequency)
    ms_acc = ms_disp = 0.0
    for a in range(0, f.size, chunk):
        c = slice(a, min(a + chunk, f.size))
        g = receptance.modal_factor(f[c])
        power, _ = _output_power(lp, g, receptance.modal_right, mask, excitation.correlation)
        acc_psd[..., c, :, :] = power * s[c, None, None]
        ms_acc = ms_acc + np.einsum("...fpi,f->...pi", power, w_acc[c])
        ms_disp = ms_disp + np.einsum("...fpi,f->...pi", power, w_disp[c])
        if isolators:
            _, y = _output_power(li, g, receptance.modal_right, mask, excitation.correlation, subtract_identity=True)
            y_local = np.einsum("...nik,...fnkj->...fnij", rot, y)
            y_force = np.einsum("...nik,...fnkj->...fnij", kc, y)
            for k, cols in enumerate((y, y_local, y_force)):
                iso_ms[k] += np.einsum("...fni,f->...ni", _power(cols).sum(axis=-1), w_disp[c])
        if f.size > chunk:
            report_progress(progress, c.stop / f.size, f"random response: frequencies {c.stop}/{f.size}")
    disp_psd = acc_psd * to_disp[:, None, None]
    acc_rms = np.sqrt(ms_acc)
    disp_rms = np.sqrt(ms_disp)
    if isolators:
        defl, defl_local, force = np.sqrt(iso_ms)
    else:
        defl = defl_local = force = np.zeros(acc_rms.shape[:-2] + (0, 3))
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
