"""Seeded unit deviates in fixed blocks, and the deviated designs they make.

Reproducibility contract: the unit deviates come in fixed blocks of
:data:`BLOCK_SAMPLES` samples, block ``j`` from
``numpy.random.Generator(PCG64(SeedSequence(seed, spawn_key=(j,))))``, so a sample's
deviations depend only on the seed and its index: results do not depend on the batch
size, and the first N samples of a longer run are the same N samples. The reservoir
of the streamed percentiles draws its selection numbers from a separate stream per
block (``spawn_key=(j, 1)``), so it never changes the deviates.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..analysis import response_points
from ..errors import ModelError
from ..model import MountSystem
from .settings import MonteCarloSettings

__all__ = ["BLOCK_SAMPLES", "sample_designs", "deviate_population"]

#: the spawn-key suffix of the reservoir's selection stream (the deviates use ``(block,)``)
_SELECTION_STREAM = 1

#: samples per block of random deviates (fixed: part of the reproducibility contract)
BLOCK_SAMPLES = 1024


@dataclass(frozen=True)
class _Layout:
    n: int  # isolators
    p: int  # reported points, CG included
    moving: np.ndarray  # indices of the points that deviate (not the CG)

    @property
    def columns(self) -> int:
        return 10 * self.n + 3 * self.moving.size


def _layout(system: MountSystem, point_positions) -> _Layout:
    return _Layout(len(system.isolators), point_positions.shape[0], np.arange(1, point_positions.shape[0]))


def _block(settings: MonteCarloSettings, columns: int, block: int, cache: dict) -> np.ndarray:
    """(BLOCK_SAMPLES, columns) unit deviates of one block; ``cache`` keeps the last few (batches share blocks)."""
    key = (block, columns)
    u = cache.get(key)
    if u is None:
        rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(settings.seed, spawn_key=(block,))))
        if settings.distribution == "uniform":
            u = rng.uniform(-1.0, 1.0, size=(BLOCK_SAMPLES, columns))
        else:
            u = rng.standard_normal(size=(BLOCK_SAMPLES, columns)) / 3.0
        if len(cache) >= 2:
            cache.pop(min(cache))
        cache[key] = u
    return u


def _unit_deviates(settings: MonteCarloSettings, columns: int, start: int, stop: int, cache=None) -> np.ndarray:
    """(stop - start, columns) unit deviates of samples start..stop-1, independent of batching."""
    cache = {} if cache is None else cache
    out = np.empty((stop - start, columns))
    first, last = start // BLOCK_SAMPLES, (stop - 1) // BLOCK_SAMPLES
    for block in range(first, last + 1):
        u = _block(settings, columns, block, cache)
        b0 = block * BLOCK_SAMPLES
        lo, hi = max(start, b0), min(stop, b0 + BLOCK_SAMPLES)
        out[lo - start: hi - start] = u[lo - b0: hi - b0]
    return out


def _selection_uniforms(settings: MonteCarloSettings, start: int, stop: int, cache: dict) -> np.ndarray:
    """(stop - start,) uniforms on [0, 1) of samples start..stop-1 for the reservoir, independent of batching."""
    out = np.empty(stop - start)
    for block in range(start // BLOCK_SAMPLES, (stop - 1) // BLOCK_SAMPLES + 1):
        u = cache.get(block)
        if u is None:
            seq = np.random.SeedSequence(settings.seed, spawn_key=(block, _SELECTION_STREAM))
            u = np.random.Generator(np.random.PCG64(seq)).random(BLOCK_SAMPLES)
            if len(cache) >= 2:
                cache.pop(min(cache))
            cache[block] = u
        b0 = block * BLOCK_SAMPLES
        lo, hi = max(start, b0), min(stop, b0 + BLOCK_SAMPLES)
        out[lo - start: hi - start] = u[lo - b0: hi - b0]
    return out


def _columns(u, n, moving):
    """The unit deviates (B, columns) of n isolators and ``moving`` points split by what they
    scatter: stiffness (B, n, 3), loss factor (B, n), position (B, n, 3), orientation (B, n, 3),
    point positions (B, moving, 3)."""
    b = u.shape[0]
    return (u[:, 0: 3 * n].reshape(b, n, 3), u[:, 3 * n: 4 * n], u[:, 4 * n: 7 * n].reshape(b, n, 3),
            u[:, 7 * n: 10 * n].reshape(b, n, 3), u[:, 10 * n:].reshape(b, moving, 3))


def _deviate(arrays, points, settings, layout, start, stop, cache=None):
    """Deviated MountArrays and points for samples start..stop-1 (``cache``: see :func:`_block`)."""
    n = layout.n
    u = _unit_deviates(settings, layout.columns, start, stop, cache)
    b = stop - start
    u_k, u_eta, u_pos, u_ori, u_pts = _columns(u, n, layout.moving.size)
    batched = replace(
        arrays,
        stiffness_n_per_m=arrays.stiffness_n_per_m * (1.0 + settings.stiffness_pct / 100.0 * u_k),
        loss_factor=arrays.loss_factor * (1.0 + settings.loss_factor_pct / 100.0 * u_eta),
        positions_m=arrays.positions_m + settings.position_m * u_pos,
        orientation_rad=arrays.orientation_rad + settings.orientation_rad * u_ori,
    )
    pts = np.broadcast_to(points, (b,) + points.shape).copy()
    if layout.moving.size:
        pts[:, layout.moving] += settings.point_m * u_pts
    return batched, pts


def sample_designs(system: MountSystem, settings: MonteCarloSettings, start: int = 0, stop: int | None = None):
    """The deviated designs of samples ``start..stop-1`` (exactly those :func:`run_montecarlo` analyses).

    Returns
    -------
    arrays : MountArrays with a leading batch axis (S, ...)
    points_m : (S, P, 3) reported points, CG first [m]
    """
    stop = settings.samples if stop is None else stop
    if not 0 <= start < stop:
        raise ModelError(f"sample_designs: expected 0 <= start < stop, got {start}, {stop}")
    _, points = response_points(system)
    return _deviate(system.arrays(), points, settings, _layout(system, points), start, stop)


def deviate_population(arrays, points, settings: MonteCarloSettings, start: int, stop: int, cache=None):
    """Every design of a population with the same deviates (common random numbers): samples start..stop-1.

    Parameters
    ----------
    arrays : MountArrays with a leading batch axis (S, ...) — the designs (their frequency
        tables and ratings may be batched (S, ...) too, e.g. a part choice)
    points : (P, 3) reported points, CG first [m]
    settings : MonteCarloSettings — the tolerances (§4) and the seed; the deviates of
        sample j are those of :func:`sample_designs` (the same blocks), whatever the design

    Returns
    -------
    arrays : MountArrays with the batch (S * M, ...), design-major (row ``s * M + j``)
    points_m : (S * M, P, 3) [m]
    """
    n = arrays.positions_m.shape[-2]
    S = arrays.positions_m.shape[0]
    layout = _Layout(n, points.shape[0], np.arange(1, points.shape[0]))
    u = _unit_deviates(settings, layout.columns, start, stop, cache)
    m = stop - start
    u_k, u_eta, u_pos, u_ori, u_pts = _columns(u, n, layout.moving.size)

    def flat(a):  # (S, M, ...) -> (S * M, ...)
        return a.reshape((S * m,) + a.shape[2:])

    def per_sample(a, tail):  # a design array (S, ...) to every sample of its design; shared ones stay
        a = np.asarray(a)
        return a if a.ndim == tail else flat(np.broadcast_to(a[:, None], (S, m) + a.shape[1:]))

    dep = arrays.frequency_dependence
    if dep is not None:
        dep = type(dep)(*(per_sample(getattr(dep, k), 2) for k in
                          ("log10_frequency_hz", "stiffness_ratio", "loss_shape")))
    ratings = arrays.ratings
    if ratings is not None:
        fields = ("axial_load_min_n", "axial_load_max_n", "radial_load_max_n", "max_deflection_axial_m",
                  "max_deflection_radial_m", "temperature_min_c", "temperature_max_c")
        ratings = replace(ratings, **{f: per_sample(getattr(ratings, f), 1) for f in fields})
    batched = replace(
        arrays,
        stiffness_n_per_m=flat(arrays.stiffness_n_per_m[:, None] * (1.0 + settings.stiffness_pct / 100.0 * u_k)),
        loss_factor=flat(arrays.loss_factor[:, None] * (1.0 + settings.loss_factor_pct / 100.0 * u_eta)),
        positions_m=flat(arrays.positions_m[:, None] + settings.position_m * u_pos),
        orientation_rad=flat(arrays.orientation_rad[:, None] + settings.orientation_rad * u_ori),
        frequency_dependence=dep,
        ratings=ratings,
    )
    pts = np.broadcast_to(points, (m,) + points.shape).copy()
    if layout.moving.size:
        pts[:, layout.moving] += settings.point_m * u_pts
    return batched, flat(np.broadcast_to(pts[None], (S,) + pts.shape))


def _physical(arrays):
    return np.all(arrays.stiffness_n_per_m > 0, axis=(-2, -1)) & np.all(arrays.loss_factor >= 0, axis=-1)
