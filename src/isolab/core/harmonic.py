"""Harmonic (sine-tone) base-excitation response at points and across isolators.

Every excited axis moves in phase with the tone's amplitude ``A`` (thesis Tables
5.8/5.9), so the base acceleration vector is ``A e`` with ``e`` the axis mask and

.. math::

    a_P = T_P(\\omega)\\, A e, \\qquad d_P = a_P / \\omega^2, \\qquad
    \\delta_i = (T_{a_i}(\\omega) - I)\\, A e / \\omega^2

``δ_i`` is the motion of isolator i's body end relative to its base end (sway
space); the dynamic force across it is ``(1 + iη_i) K_{g,i} δ_i``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .assembly import rotation_matrix
from .excitation import HarmonicExcitation
from .frequency_response import ModalReceptance
from .units import STANDARD_GRAVITY

__all__ = ["HarmonicResult", "harmonic_response"]


@dataclass(frozen=True)
class HarmonicResult:
    """Amplitudes per tone (leading batch axes ``...``).

    Attributes
    ----------
    frequencies_hz : (T,) tone frequencies [Hz]
    input_acceleration_g : (T,) tone amplitudes [g]
    acceleration_g : (..., T, P, 3) acceleration amplitude at each point and axis [g]
    displacement_m : (..., T, P, 3) displacement amplitude [m]
    isolator_deflection_m : (..., T, n, 3) relative displacement amplitude, global axes [m]
    isolator_deflection_local_m : (..., T, n, 3) the same along p, q, r [m]
    isolator_force_n : (..., T, n, 3) dynamic force amplitude, global axes [N]
    """

    frequencies_hz: np.ndarray
    input_acceleration_g: np.ndarray
    acceleration_g: np.ndarray
    displacement_m: np.ndarray
    isolator_deflection_m: np.ndarray
    isolator_deflection_local_m: np.ndarray
    isolator_force_n: np.ndarray

    @property
    def acceleration_sum_g(self) -> np.ndarray:
        """Sum over tones of the acceleration amplitudes, (..., P, 3) [g] (an upper bound of the peak)."""
        return self.acceleration_g.sum(axis=-3)

    @property
    def displacement_sum_m(self) -> np.ndarray:
        """Sum over tones of the displacement amplitudes, (..., P, 3) [m]."""
        return self.displacement_m.sum(axis=-3)


def harmonic_response(
    receptance: ModalReceptance,
    points_m,
    excitation: HarmonicExcitation,
    isolator_positions_m=None,
    isolator_stiffness=None,
    loss_factor=None,
    orientation_rad=None,
) -> HarmonicResult:
    """Tone-by-tone response amplitudes.

    Parameters
    ----------
    receptance : ModalReceptance — of the (batched) system
    points_m : (P, 3) or (..., P, 3) — points relative to the CG [m]
    excitation : HarmonicExcitation
    isolator_positions_m : (..., n, 3) [m], optional — for isolator deflections
    isolator_stiffness : (..., n, 3, 3) Kg [N/m], needed with isolator positions
    loss_factor : (..., n) [-]
    orientation_rad : (..., n, 3) [rad]
    """
    f = excitation.frequencies_hz
    amp = excitation.amplitudes_g
    w2 = (2 * np.pi * f) ** 2
    base = amp[:, None] * excitation.mask  # (T, 3) [g]
    g = receptance.modal_factor(f)  # (..., T, 6)
    r_in = np.einsum("...rj,tj->...tr", receptance.modal_right, base)  # (..., T, 6)
    lp = receptance.point_modal(points_m)
    acc = np.einsum("...pir,...tr,...tr->...tpi", lp, g, r_in, optimize=True)
    acc_amp = np.abs(acc)
    disp = acc_amp * (STANDARD_GRAVITY / w2)[:, None, None]
    shape_iso = acc_amp.shape[:-3] + (len(f), 0, 3)
    defl = defl_local = force = np.zeros(shape_iso)
    if isolator_positions_m is not None:
        li = receptance.point_modal(isolator_positions_m)
        rel = np.einsum("...pir,...tr,...tr->...tpi", li, g, r_in, optimize=True) - base[:, None, :]
        rel_m = -rel * (STANDARD_GRAVITY / w2)[:, None, None]  # complex relative displacement
        rot = rotation_matrix(orientation_rad)
        kc = isolator_stiffness * (1 + 1j * np.asarray(loss_factor))[..., None, None]
        defl = np.abs(rel_m)
        defl_local = np.abs(np.einsum("...nij,...tnj->...tni", rot, rel_m))
        force = np.abs(np.einsum("...nij,...tnj->...tni", kc, rel_m))
    return HarmonicResult(
        frequencies_hz=f,
        input_acceleration_g=amp,
        acceleration_g=acc_amp,
        displacement_m=disp,
        isolator_deflection_m=defl,
        isolator_deflection_local_m=defl_local,
        isolator_force_n=force,
    )
