"""Statistics of the per-sample quantities over the valid samples."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["SampleStatistics", "PERCENTILES"]

#: percentiles reported besides min and max
PERCENTILES = (5.0, 50.0, 95.0)


@dataclass(frozen=True)
class SampleStatistics:
    """Statistics of one quantity over the valid samples; every array has the quantity's shape.

    Attributes
    ----------
    nominal : the nominal design's value
    minimum, p5, median, p95, maximum : order statistics (percentiles interpolate linearly)
    mean, std : sample mean and standard deviation (ddof = 1)
    count : number of samples used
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

    @classmethod
    def of(cls, values, nominal) -> "SampleStatistics":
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
