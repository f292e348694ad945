"""Frequency grids that resolve every resonance peak.

A hysteretically damped mode r has a half-power bandwidth of about ``η f_r``. The
grid is a geometric base grid plus, around each natural frequency, a band of
``±band_halfwidths · η`` sampled with ``points_per_bandwidth`` points per ``η f_r``,
plus every breakpoint the caller gives (PSD corners, so that power-law segments
integrate exactly). Natural frequencies may carry batch axes: the band of each mode
then spans all members, so one grid serves a whole Monte Carlo batch or population.
"""

from __future__ import annotations

import numpy as np

__all__ = ["resolving_grid", "log_grid", "RESOLVED_LOSS_FACTOR_MIN"]

#: the smallest loss factor whose peaks the grid resolves (below it, see random_grid's refusal)
RESOLVED_LOSS_FACTOR_MIN = 1e-4

#: the dense bands reach at least this far in loss factors (their edge meets the base grid's step)
_BAND_LOSS_FACTOR = 2e-3


def log_grid(f_lo, f_hi, step):
    """Geometric grid from f_lo to f_hi (both included) with d(ln f) <= step."""
    n = max(2, int(np.ceil(np.log(f_hi / f_lo) / step)) + 1)
    return np.geomspace(f_lo, f_hi, n)


def resolving_grid(
    f_lo,
    f_hi,
    natural_hz=(),
    loss_factor=0.1,
    breakpoints=(),
    *,
    base_step=0.01,
    points_per_bandwidth=24,
    band_halfwidths=5.0,
):
    """A sorted frequency grid [Hz] on [f_lo, f_hi] that resolves the resonances.

    Parameters
    ----------
    f_lo, f_hi : float — range [Hz], 0 < f_lo < f_hi
    natural_hz : array (..., modes) — natural frequencies [Hz]; zeros are ignored
    loss_factor : float — smallest loss factor of the system [-]; peaks are resolved down to
        :data:`RESOLVED_LOSS_FACTOR_MIN` (a smaller one is treated as that)
    breakpoints : iterable of float — frequencies that must be grid points [Hz]
    base_step : float — d(ln f) of the base grid
    points_per_bandwidth : int — samples per half-power bandwidth η f_r
    band_halfwidths : float — half width of each dense band, in bandwidths
    """
    eta = max(float(loss_factor), RESOLVED_LOSS_FACTOR_MIN)
    fine = min(base_step, eta / points_per_bandwidth)
    # the band spans ±band_halfwidths bandwidths, and at least as far as the base grid's
    # step matches the fine one's, so that the peak's skirts are resolved too
    widen = 1.0 + band_halfwidths * max(eta, _BAND_LOSS_FACTOR)
    bands = []
    nat = np.asarray(natural_hz, dtype=float)
    if nat.size:
        nat = nat.reshape(-1, nat.shape[-1]) if nat.ndim > 1 else nat.reshape(1, -1)
        for r in range(nat.shape[1]):
            col = nat[:, r]
            col = col[np.isfinite(col) & (col > 0)]
            if col.size:
                lo, hi = max(f_lo, col.min() / widen), min(f_hi, col.max() * widen)
                if hi > lo:
                    bands.append([lo, hi])
    bands.sort()
    merged = []
    for lo, hi in bands:
        if merged and lo <= merged[-1][1]:
            merged[-1][1] = max(merged[-1][1], hi)
        else:
            merged.append([lo, hi])
    parts, edge = [], f_lo
    for lo, hi in merged:
        if lo > edge:
            parts.append(log_grid(edge, lo, base_step))
        parts.append(log_grid(lo, hi, fine))
        edge = hi
    if edge < f_hi:
        parts.append(log_grid(edge, f_hi, base_step))
    bp = np.asarray(list(breakpoints), dtype=float)
    if bp.size:
        parts.append(bp[(bp >= f_lo) & (bp <= f_hi)])
    grid = np.unique(np.concatenate(parts))
    # drop near-duplicates where segments meet or a breakpoint lands next to a sample
    keep = np.concatenate(([True], np.diff(np.log(grid)) > min(1e-6, 0.25 * fine)))
    keep[-1] = True
    return grid[keep]
