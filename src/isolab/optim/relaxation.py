"""The grid designs around a design of the continuous relaxation of a grid location problem.

A ``discrete`` location problem puts every isolator on a grid in boxes;
:meth:`~isolab.optim.problem.OptimizationProblem.relaxed` lets them go anywhere in the same
boxes. The relaxed optimum bounds the grid's from below, and the grid's optimum is usually
among the roundings of it: every isolator, along every axis, to the grid coordinate just
below or just above its relaxed one. Rounding to the nearest point alone is not enough: a
move changes the isolators' loads, and which neighbour is best shows only once the
continuous variables are polished again.
"""

from __future__ import annotations

import itertools

import numpy as np

__all__ = ["MAX_ROUNDINGS", "roundings"]

#: at most this many roundings of a relaxed design (2 per isolator and free axis, all combinations
#: up to this number; beyond it the nearest rounding and a random sample of the others)
MAX_ROUNDINGS = 1024


def _bracket(points, value):
    """Indices of the grid coordinates ``points`` just below and just above ``value`` (one when on a point)."""
    near = int(np.argmin(np.abs(points - value)))
    if abs(points[near] - value) <= 1e-9:  # [m]: on a grid point
        return [near]
    k = int(np.searchsorted(points, value))
    return sorted({min(max(k - 1, 0), points.size - 1), min(k, points.size - 1)})


def roundings(problem, relaxed, x, rng=None, limit=MAX_ROUNDINGS) -> np.ndarray:
    """(N, D) designs of ``problem`` (a grid location problem) around design ``x`` of its relaxation
    ``relaxed``: the roundings of every isolator's position to the grid, repaired (no point used
    twice), without repeats; the nearest rounding first.

    The columns other than the location ones are taken from ``x`` (the two problems share
    their column layout). With more than ``limit`` combinations, the nearest rounding and a
    sample of the others (``rng``, a :class:`numpy.random.Generator`) are returned.
    """
    space = problem.location
    lay, lay_r = problem.layout, relaxed.layout
    x = np.asarray(x, dtype=float)
    region, values = lay_r.choice(x[None, :])
    positions = relaxed.location.positions(region, values)[0]  # (n, 3) [m]
    options = []  # per isolator: flat grid point numbers around its relaxed position
    nearest = []
    for i, r in enumerate(region[0]):
        per_axis = [_bracket(space.axis_points[r][a], positions[i, a]) for a in range(3)]
        idx = np.array(list(itertools.product(*per_axis)), dtype=int)
        options.append(np.asarray(space.point_number(np.full(len(idx), r), idx), dtype=int))
        d = np.linalg.norm(space.points[options[-1]] - positions[i], axis=1)
        nearest.append(int(options[-1][np.argmin(d)]))
    total = int(np.prod([o.size for o in options], dtype=float))
    if total <= limit:
        combos = np.array(list(itertools.product(*options)), dtype=int).reshape(-1, len(options))
    else:
        rng = rng if rng is not None else np.random.default_rng(0)
        picks = np.stack([o[rng.integers(0, o.size, size=limit - 1)] for o in options], axis=1)
        combos = np.concatenate([np.array([nearest]), picks])
    first = np.flatnonzero(np.all(combos == np.array(nearest), axis=1))
    order = np.concatenate([first[:1], np.setdiff1d(np.arange(combos.shape[0]), first[:1])])
    combos = combos[order]
    enc_region, enc_values = space.encoded_points()
    X = np.repeat(x[None, :], combos.shape[0], axis=0)
    for i in range(problem.n_isolators):
        if lay.region_cols[i] >= 0:
            X[:, lay.region_cols[i]] = enc_region[combos[:, i]]
        X[:, lay.loc_cols[i]] = enc_values[combos[:, i]]
    X = problem.repair(X)
    _, keep = np.unique(np.rint(X[:, problem.integrality]).astype(int), axis=0, return_index=True)
    return X[np.sort(keep)]
