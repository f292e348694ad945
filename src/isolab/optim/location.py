"""Where isolators may go: continuous boxes, a discrete grid in boxes, or candidate points.

A :class:`LocationSpace` maps location design variables to positions and back:
per isolator a region index (when there are several regions) and, per axis along
which the regions extend, a normalised coordinate in [0, 1] (continuous) or an
integer grid index (discrete); candidate points are one integer index per isolator.
"""

from __future__ import annotations

import numpy as np

from ..core.errors import ModelError
from ..core.units import M_PER_MM

__all__ = ["LocationSpace", "location_space"]

_WHERE = "optimization.variables"


def _axis_points(lo, hi, step):
    """Grid coordinates from lo to hi with the given step, both ends included [m]."""
    if hi - lo <= 1e-12:
        return np.array([lo])
    n = int(np.floor((hi - lo) / step + 1e-9))
    pts = lo + step * np.arange(n + 1)
    if hi - pts[-1] > 1e-9 * max(step, 1e-12) + 1e-12:
        pts = np.append(pts, hi)
    return pts


class LocationSpace:
    """Where the isolators may go: boxes (continuous or gridded) or candidate points.

    All coordinates are relative to the CG [m].
    """

    def __init__(self, kind, boxes_m=(), grid_step_m=None, candidates_m=()):
        self.kind = kind
        self.boxes = [(np.asarray(lo, float), np.asarray(hi, float)) for lo, hi in boxes_m]
        self.candidates = np.asarray(candidates_m, dtype=float).reshape(-1, 3)
        self.grid_step = grid_step_m
        if kind in ("continuous", "discrete"):
            widths = np.array([hi - lo for lo, hi in self.boxes])
            if kind == "continuous":
                #: axes along which some region extends
                self.free_axes = [a for a in range(3) if np.any(widths[:, a] > 1e-12)]
            else:
                self.axis_points = [[_axis_points(lo[a], hi[a], grid_step_m) for a in range(3)] for lo, hi in self.boxes]
                self.counts = np.array([[len(p) for p in pts] for pts in self.axis_points])  # (R, 3)
                self.count_max = self.counts.max(axis=0)
                self.free_axes = [a for a in range(3) if self.count_max[a] > 1]
                self.n_points = int(np.prod(self.counts, axis=1).sum())
                # flat numbering of every grid point, region-major then x, y, z
                self._offsets = np.concatenate(([0], np.cumsum(np.prod(self.counts, axis=1))))[:-1]
                self.points = np.concatenate(
                    [np.stack(np.meshgrid(*pts, indexing="ij"), axis=-1).reshape(-1, 3) for pts in self.axis_points]
                )
        else:
            self.free_axes = []
            self.n_points = len(self.candidates)
            self.points = self.candidates

    @property
    def n_regions(self) -> int:
        return len(self.boxes)

    # --- decoding ---------------------------------------------------------------------------------

    def grid_indices(self, region, values):
        """Per-axis grid index of each region from the (shared) integer variables, (..., 3)."""
        counts = self.counts[region]  # (..., 3)
        idx = np.zeros(region.shape + (3,), dtype=int)
        for j, a in enumerate(self.free_axes):
            i = np.clip(np.rint(values[..., j]), 0, self.count_max[a] - 1)
            if np.all(self.counts[:, a] == self.count_max[a]):
                idx[..., a] = i.astype(int)
            else:
                # regions with fewer grid points along this axis: scale the index
                scaled = np.rint(i * (counts[..., a] - 1) / (self.count_max[a] - 1))
                idx[..., a] = scaled.astype(int)
        return idx

    def flat_index(self, region, values):
        """Number of the grid point / candidate chosen, (...,)."""
        if self.kind == "candidates":
            return np.clip(np.rint(values[..., 0]), 0, self.n_points - 1).astype(int)
        return self.point_number(region, self.grid_indices(region, values))

    def point_number(self, region, idx):
        """Number of the grid point of per-axis grid indices ``idx`` (..., 3) in ``region`` (...)."""
        idx = np.asarray(idx)
        counts = self.counts[region]
        flat = (idx[..., 0] * counts[..., 1] + idx[..., 1]) * counts[..., 2] + idx[..., 2]
        return self._offsets[region] + flat

    def positions(self, region, values):
        """Positions (..., 3) [m] from region indices (...) and location variables (..., A)."""
        if self.kind == "continuous":
            lo = np.array([b[0] for b in self.boxes])[region]
            hi = np.array([b[1] for b in self.boxes])[region]
            t = np.full(region.shape + (3,), 0.5)
            for j, a in enumerate(self.free_axes):
                # not clipped: the polish's finite differences step just past a region's edge
                t[..., a] = values[..., j]
            return lo + t * (hi - lo)
        return self.points[self.flat_index(region, values)]

    # --- encoding ---------------------------------------------------------------------------------

    def encode(self, position_m):
        """(region, location values) nearest to a position [m]."""
        p = np.asarray(position_m, dtype=float)
        if self.kind == "candidates":
            return 0, [float(np.argmin(np.linalg.norm(self.candidates - p, axis=1)))]
        if self.kind == "continuous":
            dist = [np.linalg.norm(np.clip(p, lo, hi) - p) for lo, hi in self.boxes]
            r = int(np.argmin(dist))
            lo, hi = self.boxes[r]
            vals = []
            for a in self.free_axes:
                w = hi[a] - lo[a]
                vals.append(float(np.clip((p[a] - lo[a]) / w, 0, 1)) if w > 1e-12 else 0.5)
            return r, vals
        k = int(np.argmin(np.linalg.norm(self.points - p, axis=1)))
        return self.encode_flat(k)

    def encoded_points(self):
        """(regions (N,), location values (N, A)) of every grid point / candidate, in their numbering
        (:meth:`encode_flat` of each; computed once)."""
        cached = getattr(self, "_encoded", None)
        if cached is None:
            pairs = [self.encode_flat(k) for k in range(self.n_points)]
            cached = self._encoded = (np.array([r for r, _ in pairs], dtype=int),
                                      np.array([v for _, v in pairs], dtype=float).reshape(self.n_points, -1))
        return cached

    def encode_flat(self, k):
        """(region, location values) of grid point / candidate number k."""
        if self.kind == "candidates":
            return 0, [float(k)]
        r = int(np.searchsorted(self._offsets, k, side="right") - 1)
        local = k - self._offsets[r]
        c = self.counts[r]
        idx = [local // (c[1] * c[2]), (local // c[2]) % c[1], local % c[2]]
        vals = []
        for a in self.free_axes:
            if c[a] == self.count_max[a] or c[a] == 1:
                vals.append(float(idx[a]))
            else:
                vals.append(float(np.rint(idx[a] * (self.count_max[a] - 1) / (c[a] - 1))))
        return r, vals



def location_space(loc, n_isolators) -> LocationSpace:
    """The :class:`LocationSpace` of a project's ``optimization.variables.location`` record."""
    w = f"{_WHERE}.location"
    if loc.kind == "candidates":
        if loc.regions:
            raise ModelError(f"{w}.regions: not used with kind candidates (give candidates_mm only)")
        if loc.grid_mm is not None:
            raise ModelError(f"{w}.grid_mm: not used with kind candidates")
        cands = np.array(loc.candidates_mm, dtype=float) * M_PER_MM
        if len(cands) < n_isolators:
            raise ModelError(
                f"{w}.candidates_mm: {len(cands)} candidate points for {n_isolators} isolators; "
                "each point takes at most one isolator"
            )
        _, first = np.unique(np.round(cands, 12), axis=0, return_index=True)
        if len(first) < len(cands):
            dup = sorted(set(range(len(cands))) - set(first.tolist()))
            raise ModelError(f"{w}.candidates_mm[{dup[0]}]: the same point is listed twice")
        return LocationSpace("candidates", candidates_m=cands)
    if loc.candidates_mm:
        raise ModelError(f"{w}.candidates_mm: only used with kind candidates, not {loc.kind}")
    boxes = []
    for i, r in enumerate(loc.regions):
        lo = np.array([r.x_mm[0], r.y_mm[0], r.z_mm[0]]) * M_PER_MM
        hi = np.array([r.x_mm[1], r.y_mm[1], r.z_mm[1]]) * M_PER_MM
        boxes.append((lo, hi))
    if loc.kind == "continuous":
        if loc.grid_mm is not None:
            raise ModelError(f"{w}.grid_mm: only used with kind discrete (continuous regions have no grid)")
        return LocationSpace("continuous", boxes)
    space = LocationSpace("discrete", boxes, grid_step_m=loc.grid_mm * M_PER_MM)
    if space.n_points < n_isolators:
        raise ModelError(
            f"{w}.grid_mm: the grid has {space.n_points} points for {n_isolators} isolators; "
            "use a finer grid or larger regions"
        )
    return space
