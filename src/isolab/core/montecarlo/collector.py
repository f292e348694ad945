"""What a run keeps of each batch: streamed statistics, kept rows, exceedance counts, PSD envelopes."""

from __future__ import annotations

import numpy as np

from ..limits import LimitCheck
from .statistics import Reservoir, SampleStatistics, SampleStore, StreamingMoments, percentiles

__all__: list[str] = []


class _Collector:
    """Batch-by-batch reductions of a run, in memory bounded by its :class:`~.budget.MemoryPlan`.

    Each sample becomes one row: the entries of every quantity (``shapes``, C order),
    then one value per limit. The rows feed :class:`~.statistics.StreamingMoments`
    (all valid samples) and a :class:`~.statistics.SampleStore` (every sample, exact
    percentiles) or a :class:`~.statistics.Reservoir` (a uniform random subset).
    """

    def __init__(self, samples, shapes, limit_names, plan, *, keep, layout, grid, has_random):
        self.shapes = dict(shapes)
        self.columns = {}
        col = 0
        for key, shape in self.shapes.items():
            size = int(np.prod(shape))
            self.columns[key] = slice(col, col + size)
            col += size
        self.limit_columns = {name: col + i for i, name in enumerate(limit_names)}
        self.width = col + len(limit_names)
        self.moments = StreamingMoments(self.width)
        self.store = SampleStore(samples, self.width) if plan.exact else Reservoir(plan.store_rows, self.width)
        self.valid = np.zeros(samples, dtype=bool)
        self.exceed = dict.fromkeys(limit_names, 0)
        self.limit_meta: dict = {}
        self.keep = keep
        self.designs = None
        if keep:
            n, p = layout.n, layout.p
            self.designs = {"stiffness_n_per_m": np.empty((samples, n, 3)), "loss_factor": np.empty((samples, n)),
                            "positions_m": np.empty((samples, n, 3)), "orientation_rad": np.empty((samples, n, 3)),
                            "points_m": np.empty((samples, p, 3))}
        self.grid = grid
        self.psd_min = self.psd_max = None
        self.median_samples = plan.median_samples
        self.median_rows = None  # (K, 3P, F) |T|² of the first K valid samples
        self.median_count = 0
        self.has_random = has_random
        self.done = 0

    def add(self, start, stop, designs, valid, values, power, checks, selection):
        """One batch of samples start..stop-1: the deviated ``designs`` (arrays, points; with
        ``keep`` only), quantities ``values``, the |T|² summary ``power`` (min (3P, F), max,
        the first valid samples' |T|² (K, 3P, F), of the valid samples) or None, the batch's
        LimitChecks, the selection numbers of the reservoir."""
        b = stop - start
        rows = np.empty((b, self.width))
        for key, cols in self.columns.items():
            rows[:, cols] = np.reshape(values[key], (b, -1))
        for chk in checks:
            rows[:, self.limit_columns[chk.name]] = chk.value
            self.limit_meta[chk.name] = chk
        bad = ~valid
        if bad.any():
            rows[bad] = np.nan  # an invalid sample has no values; it violates every limit
        for chk in checks:
            value = rows[:, self.limit_columns[chk.name]]
            ok = LimitCheck(chk.name, chk.label, chk.unit, chk.scale, chk.sense, chk.limit, value).ok
            self.exceed[chk.name] += int(np.count_nonzero(~ok))
        self.valid[start:stop] = valid
        self.moments.add(start, rows, valid)
        self.store.add(start, rows, valid, selection)
        if self.keep:
            arrays, points = designs
            sl = slice(start, stop)
            self.designs["stiffness_n_per_m"][sl] = arrays.stiffness_n_per_m
            self.designs["loss_factor"][sl] = arrays.loss_factor
            self.designs["positions_m"][sl] = arrays.positions_m
            self.designs["orientation_rad"][sl] = arrays.orientation_rad
            self.designs["points_m"][sl] = points
        # envelopes of |T|² (the PSD is |T|² S with S >= 0 per frequency, so min,
        # median and max commute with the scaling applied at the end)
        if power is not None:
            lo, hi, head = power
            self.psd_min = lo if self.psd_min is None else np.minimum(self.psd_min, lo)
            self.psd_max = hi if self.psd_max is None else np.maximum(self.psd_max, hi)
            room = self.median_samples - self.median_count
            if room > 0:
                take = head[:room]
                if self.median_rows is None:
                    self.median_rows = np.empty((self.median_samples,) + head.shape[1:])
                self.median_rows[self.median_count: self.median_count + take.shape[0]] = take
                self.median_count += take.shape[0]
        self.done = stop

    # ------------------------------------------------------------------ results

    def statistics(self, nominal_values: dict, limit_nominal: dict):
        """(stats per quantity, stats per limit): SampleStatistics over the valid samples."""
        s = self.done
        valid = self.valid[:s]
        count, lo, hi, mean, std = self.moments.result()
        method = self.store.method
        kept = 0

        def stats(cols, shape, nominal):
            nonlocal kept
            q, kept = percentiles(self.store, s, valid, cols)
            p5, p50, p95 = (row.reshape(shape) for row in q)
            return SampleStatistics(
                nominal=np.asarray(nominal, dtype=float), minimum=lo[cols].reshape(shape), p5=p5, median=p50,
                p95=p95, maximum=hi[cols].reshape(shape), mean=mean[cols].reshape(shape),
                std=std[cols].reshape(shape), count=int(count), percentile_method=method, percentile_samples=kept)

        quantities = {key: stats(cols, self.shapes[key], nominal_values[key]) for key, cols in self.columns.items()}
        limits = {name: stats(slice(c, c + 1), (), limit_nominal.get(name, np.nan))
                  for name, c in self.limit_columns.items()}
        return quantities, limits, method, (kept if self.columns else 0)

    def kept_samples(self, keys):
        """(sample index (K,), arrays (K, ...) of the quantities ``keys``, per-limit values (K,)) of the kept samples."""
        index = np.arange(0)
        per_sample = {}
        for key in keys:
            index, rows = self.store.kept(self.done, self.valid, self.columns[key])
            per_sample[key] = rows.reshape((index.size,) + self.shapes[key])
        limit_values = {}
        for name, c in self.limit_columns.items():
            index, limit_values[name] = self.store.kept(self.done, self.valid, c)
        if not keys and not limit_values:
            index, _ = self.store.kept(self.done, self.valid, slice(0, 0))
        return index, per_sample, limit_values

    def median_power(self):
        """(K, 3P, F) |T|² of the valid samples behind the median envelope (K may be 0)."""
        if self.median_rows is None:
            return None
        return self.median_rows[: self.median_count]
