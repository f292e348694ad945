"""What a rated isolator type is checked against (SPEC §8): loads and deflections per isolator.

For isolator i with axial axis ``a`` (one of its own p, q, r) and radial axes ``b, c``:

.. math::

    F_{ax} = |f_{s,a}|, \\qquad F_{rad} = \\sqrt{f_{s,b}^2 + f_{s,c}^2}, \\qquad
    d_k = |u_{s,k}| + 3\\,\\sigma_k + \\sum_{tones} |\\delta_k| \\quad (k = p, q, r)

with ``f_s`` the static force and ``u_s`` the static deflection along the own axes, ``σ``
the random RMS and ``δ`` the harmonic amplitudes of the dynamic deflection along the
own axes (each term only when that excitation is analysed; a sine-on-random case adds
both, an upper bound of the combined peak like the sum over tones). The axial
deflection is ``d_a``, the radial one the larger of ``d_b, d_c``. The rating limits
(the lead's limit registry) compare ``F_ax`` with ``axial_load_n``, ``F_rad`` with
``radial_load_n`` and the deflections with ``max_deflection_m``; a shock peak adds to
``d`` the same way when the shock analysis exists.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ModelError
from .harmonic import HarmonicResult
from .isolator_types import AXIS_NAMES
from .random_response import RandomResult
from .static import StaticResult

__all__ = ["RatingQuantities", "rating_quantities", "RANDOM_SIGMA"]

#: random deflections enter the rating as this many standard deviations (3σ)
RANDOM_SIGMA = 3.0


@dataclass(frozen=True)
class RatingQuantities:
    """Per-isolator quantities of the rating checks (leading batch axes ``...``).

    Attributes
    ----------
    axial_load_n : (..., n) static load along the axial axis (magnitude) [N]
    radial_load_n : (..., n) static load across it (magnitude) [N]
    deflection_m : (..., n, 3) static + dynamic deflection along p, q, r [m]
    axial_deflection_m : (..., n) along the axial axis [m]
    radial_deflection_m : (..., n) the larger of the two radial axes [m]
    """

    axial_load_n: np.ndarray
    radial_load_n: np.ndarray
    deflection_m: np.ndarray
    axial_deflection_m: np.ndarray
    radial_deflection_m: np.ndarray


def rating_quantities(static: StaticResult, axial_axes, harmonic: HarmonicResult | None = None,
                      random: RandomResult | None = None) -> RatingQuantities:
    """Loads and deflections of every isolator for its rating.

    Parameters
    ----------
    static : StaticResult — at the operating temperature
    axial_axes : sequence of "p", "q", "r" — each isolator's axial axis (an unrated
        isolator may take any; its entries are then simply not checked)
    harmonic : HarmonicResult, optional — with isolator deflections
    random : RandomResult, optional — with isolator deflections
    """
    force = np.asarray(static.isolator_force_local_n)
    n = force.shape[-2]
    axes = list(axial_axes)
    if len(axes) != n:
        raise ModelError(f"axial_axes: expected one axis per isolator ({n}), got {len(axes)}")
    try:
        idx = np.array([AXIS_NAMES.index(str(a).lower()) for a in axes])
    except ValueError:
        raise ModelError(f"axial_axes: expected p, q or r for each isolator, got {axes}") from None
    onehot = np.eye(3, dtype=bool)[idx]  # (n, 3): the axial axis of each isolator
    deflection = np.abs(np.asarray(static.isolator_deflection_local_m))
    if random is not None:
        rms = np.asarray(random.isolator_deflection_local_rms_m)
        if rms.shape[-2] != n:
            raise ModelError("random: expected the isolator deflections (isolators=True)")
        deflection = deflection + RANDOM_SIGMA * rms
    if harmonic is not None:
        amp = np.asarray(harmonic.isolator_deflection_local_m)
        if amp.shape[-2] != n:
            raise ModelError("harmonic: expected the isolator deflections (isolators=True)")
        deflection = deflection + amp.sum(axis=-3)
    axial_load = np.abs(np.where(onehot, force, 0.0).sum(axis=-1))
    radial_load = np.sqrt(np.where(onehot, 0.0, force**2).sum(axis=-1))
    return RatingQuantities(
        axial_load_n=axial_load,
        radial_load_n=radial_load,
        deflection_m=deflection,
        axial_deflection_m=np.where(onehot, deflection, 0.0).sum(axis=-1),
        radial_deflection_m=np.where(onehot, 0.0, deflection).max(axis=-1),
    )
