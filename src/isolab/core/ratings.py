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
from typing import TYPE_CHECKING

from .isolator_types import AXIS_NAMES

if TYPE_CHECKING:  # annotations only: model.py imports this module before the analyses exist
    from .harmonic import HarmonicResult
    from .random_response import RandomResult
    from .static import StaticResult

__all__ = ["RatingQuantities", "rating_quantities", "RANDOM_SIGMA", "RatingArrays", "shock_rating_deflection"]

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


@dataclass(frozen=True)
class RatingArrays:
    """The ratings of the isolators as arrays (..., n); an entry without a rating is NaN.

    Attributes
    ----------
    axial_index : (n,) int — each isolator's axial own axis (0, 1, 2 for p, q, r)
    axial_load_min_n, axial_load_max_n : (..., n) rated static load range along it [N]
    radial_load_max_n : (..., n) largest rated static load across it [N]
    max_deflection_axial_m, max_deflection_radial_m : (..., n) largest deflection [m]
    temperature_min_c, temperature_max_c : (..., n) rated temperature range [°C]
    type_names : (n,) the isolators' type names (labels of the checks)
    """

    axial_index: np.ndarray
    axial_load_min_n: np.ndarray
    axial_load_max_n: np.ndarray
    radial_load_max_n: np.ndarray
    max_deflection_axial_m: np.ndarray
    max_deflection_radial_m: np.ndarray
    temperature_min_c: np.ndarray
    temperature_max_c: np.ndarray
    type_names: tuple = ()

    @classmethod
    def of_isolators(cls, isolators) -> "RatingArrays | None":
        """From core Isolators (their types' ratings); None when no isolator is rated."""
        ratings = [None if i.isolator_type is None else i.isolator_type.rating for i in isolators]
        if all(r is None for r in ratings):
            return None
        nan = float("nan")
        rows = []
        for iso, r in zip(isolators, ratings):
            t = iso.isolator_type
            axis = (r.axial_index if r is not None and r.axial_axis is not None
                    else (AXIS_NAMES.index(t.axial_axis) if t is not None and t.axial_axis else 1))
            load = r.axial_load_n if r is not None and r.axial_load_n is not None else (nan, nan)
            radial = r.radial_load_n if r is not None and r.radial_load_n is not None else nan
            defl = r.max_deflection_m if r is not None and r.max_deflection_m is not None else (nan, nan)
            temp = r.temperature_c if r is not None and r.temperature_c is not None else (nan, nan)
            rows.append((axis, *load, radial, *defl, *temp))
        a = np.array(rows, dtype=float)
        return cls(axial_index=a[:, 0].astype(int), axial_load_min_n=a[:, 1], axial_load_max_n=a[:, 2],
                   radial_load_max_n=a[:, 3], max_deflection_axial_m=a[:, 4], max_deflection_radial_m=a[:, 5],
                   temperature_min_c=a[:, 6], temperature_max_c=a[:, 7],
                   type_names=tuple("" if i.isolator_type is None else i.isolator_type.name for i in isolators))

    def onehot(self) -> np.ndarray:
        """(n, 3) True at each isolator's axial axis."""
        return np.eye(3, dtype=bool)[self.axial_index]

    @property
    def axial_axes(self) -> list:
        return [AXIS_NAMES[k] for k in self.axial_index]


def shock_rating_deflection(static: StaticResult, shock) -> np.ndarray:
    """(..., n, 3) largest |static + shock| deflection along own axes over the load cases [m].

    The shock peaks are signed extremes over time (:class:`~isolab.core.shock.ShockExtremes`),
    so the worst total is the static sag plus the extreme of the same sign.
    """
    u = np.asarray(static.isolator_deflection_local_m)[..., None, :, :]
    ext = shock.isolator_deflection
    return np.maximum(np.abs(u + ext.maximum), np.abs(u + ext.minimum)).max(axis=-3)
