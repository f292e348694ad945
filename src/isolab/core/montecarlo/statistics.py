"""Statistics of the per-sample quantities over the valid samples, streamed batch by batch.

Each valid sample contributes one row of ``W`` numbers (every entry of every quantity
and every limit value). Memory does not grow with the number of samples:

- count, minimum and maximum are exact;
- mean and standard deviation are exact up to rounding: the rows are merged in fixed
  chunks of samples (by sample index: :data:`MOMENT_CHUNK`, fewer for wide rows so
  that a chunk holds at most :data:`MOMENT_CHUNK_NUMBERS` numbers; the rounding does
  not depend on the batch size) with Chan, Golub and LeVeque's pairwise update of the
  mean and the sum of squared deviations ``M2``:

  .. math::

      \\delta = \\bar x_B - \\bar x_A, \\quad n = n_A + n_B, \\quad
      \\bar x = \\bar x_A + \\delta \\frac{n_B}{n}, \\quad
      M_2 = M_{2,A} + M_{2,B} + \\delta^2 \\frac{n_A n_B}{n}, \\quad
      s = \\sqrt{M_2 / (n - 1)}

- the percentiles p5, median and p95 are exact (``numpy.percentile``, linear
  interpolation) while every row fits the memory budget (:class:`SampleStore`);
  beyond it they are the same percentiles of a uniform random subset of the valid
  samples of fixed size ``R`` (:class:`Reservoir`, Vitter's algorithm R with seeded
  selection numbers, so it is reproducible and independent of the batch size). The
  rank of a reservoir p-quantile then errs by about ``sqrt(p (1 - p) / R)`` in
  probability (0.07 % for p = 5 % and R = 100 000).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["SampleStatistics", "PERCENTILES", "MOMENT_CHUNK", "StreamingMoments", "SampleStore", "Reservoir",
           "percentiles"]

#: percentiles reported besides min and max
PERCENTILES = (5.0, 50.0, 95.0)

#: samples per chunk of the streamed mean and variance (fixed: the merge order does not depend on batching)
MOMENT_CHUNK = 256

#: numbers a chunk holds at most (wide rows make shorter chunks; 16 MB)
MOMENT_CHUNK_NUMBERS = 2**21


@dataclass(frozen=True)
class SampleStatistics:
    """Statistics of one quantity over the valid samples; every array has the quantity's shape.

    Attributes
    ----------
    nominal : the nominal design's value
    minimum, p5, median, p95, maximum : order statistics (percentiles interpolate linearly)
    mean, std : sample mean and standard deviation (ddof = 1)
    count : number of samples used (min, max, mean, std: always all valid samples)
    percentile_method : "exact" (over all valid samples) or "reservoir" (over a uniform
        random subset of them, see the module docstring)
    percentile_samples : the number of samples the percentiles are over (== count when exact)
    """

    nominal: np.ndarray
    minimum: np.ndarray
    p5: np.ndarray
    median: np.ndarray
    p95: np.ndarray
    maximum: np.ndarray
    mean: np.ndarray
    std: np.ndarray
    count: int
    percentile_method: str = "exact"
    percentile_samples: int = -1

    def __post_init__(self):
        if self.percentile_samples < 0:
            object.__setattr__(self, "percentile_samples", int(self.count))

    @classmethod
    def of(cls, values, nominal) -> "SampleStatistics":
        """Exact statistics of ``values`` (S, ...) over the first axis."""
        values = np.asarray(values, dtype=float)
        nominal = np.asarray(nominal, dtype=float)
        n = values.shape[0]
        if n == 0:
            nan = np.full(values.shape[1:], np.nan)
            return cls(nominal, nan, nan, nan, nan, nan, nan, nan, 0)
        p5, p50, p95 = np.percentile(values, PERCENTILES, axis=0)
        return cls(
            nominal=nominal,
            minimum=values.min(axis=0),
            p5=p5,
            median=p50,
            p95=p95,
            maximum=values.max(axis=0),
            mean=values.mean(axis=0),
            std=values.std(axis=0, ddof=1) if n > 1 else np.zeros(values.shape[1:]),
            count=n,
        )

    @property
    def deviation_pct(self) -> tuple:
        """(below, above): how far min and max lie from the nominal, in % of the nominal (thesis Table 5.45)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return (
                (self.nominal - self.minimum) / np.abs(self.nominal) * 100.0,
                (self.maximum - self.nominal) / np.abs(self.nominal) * 100.0,
            )


class StreamingMoments:
    """Exact count, min and max and the chunk-merged mean and M2 of rows of ``width`` numbers."""

    def __init__(self, width: int):
        self.chunk = int(min(MOMENT_CHUNK, max(1, MOMENT_CHUNK_NUMBERS // max(width, 1))))
        self.n = 0
        self.mean = np.zeros(width)
        self.m2 = np.zeros(width)
        self.minimum = np.full(width, np.inf)
        self.maximum = np.full(width, -np.inf)
        self._chunk = 0  # index of the chunk being gathered
        self._pending: list = []  # its valid rows so far

    def add(self, start: int, rows: np.ndarray, valid: np.ndarray) -> None:
        """Rows (B, W) of samples ``start..start+B-1`` (consecutive, in order); only ``valid`` rows count."""
        good = rows if valid.all() else rows[valid]
        if good.shape[0]:
            np.minimum(self.minimum, good.min(axis=0), out=self.minimum)
            np.maximum(self.maximum, good.max(axis=0), out=self.maximum)
        stop = start + rows.shape[0]
        a = start
        size = self.chunk
        while a < stop:  # one step per chunk boundary the batch crosses
            end = min(stop, (a // size + 1) * size)
            part = slice(a - start, end - start)
            self._pending.append(rows[part][valid[part]])
            if end % size == 0:
                self.n, self.mean, self.m2 = self._merged()
                self._pending = []
            a = end

    def _merged(self):
        """(n, mean, M2) with the pending rows merged in (nothing is changed)."""
        x = np.concatenate(self._pending) if self._pending else np.zeros((0, self.mean.size))
        nb = x.shape[0]
        if nb == 0:
            return self.n, self.mean, self.m2
        mean_b = x.mean(axis=0)
        m2_b = ((x - mean_b) ** 2).sum(axis=0)
        if self.n == 0:
            return nb, mean_b, m2_b
        n = self.n + nb
        delta = mean_b - self.mean
        return n, self.mean + delta * (nb / n), self.m2 + m2_b + delta**2 * (self.n * nb / n)

    def result(self):
        """(count, minimum, maximum, mean, std) over every valid row added (NaN when none)."""
        n, mean, m2 = self._merged()
        width = self.mean.size
        if n == 0:
            nan = np.full(width, np.nan)
            return 0, nan, nan, nan, nan
        std = np.sqrt(m2 / (n - 1)) if n > 1 else np.zeros(width)
        return n, self.minimum.copy(), self.maximum.copy(), mean, std


class SampleStore:
    """Every sample's row (NaN rows for invalid samples): exact percentiles and the per-sample arrays."""

    method = "exact"

    def __init__(self, samples: int, width: int):
        self.rows = np.full((samples, width), np.nan)

    def add(self, start: int, rows: np.ndarray, valid: np.ndarray, selection=None) -> None:
        self.rows[start: start + rows.shape[0]] = rows

    def kept(self, done: int, valid: np.ndarray, cols) -> tuple:
        """(index (K,), rows (K, len(cols))) of the kept samples: here all ``done`` of them, in order."""
        return np.arange(done), self.rows[:done, cols]

    def percentile_rows(self, done: int, valid: np.ndarray, cols: slice) -> np.ndarray:
        """The valid samples' values in ``cols`` (the rows the percentiles are over; a view or a copy of ``cols``)."""
        block = self.rows[:done, cols]
        return block if valid[:done].all() else block[valid[:done]]


class Reservoir:
    """A uniform random subset of at most ``size`` valid samples' rows (algorithm R).

    The k-th valid sample (k = 0, 1, ...) fills slot k while there is room; later it
    replaces slot ``floor(u (k + 1))`` when that is below ``size``, with ``u`` its own
    seeded selection number. Every valid sample ends up in the reservoir with the same
    probability ``size / K``; the decisions depend on the sample index only.
    """

    method = "reservoir"

    def __init__(self, size: int, width: int):
        self.size = int(size)
        self.rows = np.full((self.size, width), np.nan)
        self.index = np.full(self.size, -1, dtype=np.int64)
        self.seen = 0  # valid samples offered so far

    def add(self, start: int, rows: np.ndarray, valid: np.ndarray, selection: np.ndarray) -> None:
        pos = np.flatnonzero(valid)  # the valid rows, in sample order
        rank = self.seen + np.arange(pos.size)
        self.seen += pos.size
        fill = rank < self.size
        late = pos[~fill]
        slot = np.floor(selection[late] * (rank[~fill] + 1)).astype(np.int64)
        enter = slot < self.size
        slots = np.concatenate([rank[fill], slot[enter]])
        source = np.concatenate([pos[fill], late[enter]])
        if slots.size == 0:
            return
        # in sample order a later sample overwrites an earlier one in the same slot: keep the last
        last_slots, first = np.unique(slots[::-1], return_index=True)
        source = source[::-1][first]
        self.rows[last_slots] = rows[source]
        self.index[last_slots] = start + source

    def kept(self, done: int, valid: np.ndarray, cols) -> tuple:
        """(index (K,), rows (K, len(cols))) of the reservoir's samples, in sample order (copies ``cols`` only)."""
        filled = min(self.seen, self.size)
        order = np.argsort(self.index[:filled], kind="stable")
        return self.index[:filled][order], self.rows[:filled, cols][order]

    def percentile_rows(self, done: int, valid: np.ndarray, cols: slice) -> np.ndarray:
        return self.rows[: min(self.seen, self.size), cols]


#: numbers per step of the percentile computation (bounds its temporary copies)
PERCENTILE_STEP_NUMBERS = 2**21


def percentiles(store, done: int, valid: np.ndarray, cols: slice):
    """(p5, p50, p95) flat arrays over the store's rows in ``cols``, a few columns at a time
    (``numpy.percentile`` copies and partitions what it is given), and the row count."""
    width = cols.stop - cols.start
    out = np.full((len(PERCENTILES), width), np.nan)
    count = 0
    rows_hint = max(int(np.count_nonzero(valid[:done])), 1)
    step = max(1, PERCENTILE_STEP_NUMBERS // rows_hint)
    for a in range(0, width, step):
        part = slice(cols.start + a, cols.start + min(a + step, width))
        rows = store.percentile_rows(done, valid, part)
        count = rows.shape[0]
        if count:
            out[:, a: a + part.stop - part.start] = np.percentile(rows, PERCENTILES, axis=0)
    return out, count
