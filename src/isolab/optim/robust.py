"""Robust optimization (SPEC §10): every design scored over the same Monte Carlo samples.

Each design of a population is deviated by the same M unit deviates (common random
numbers; the tolerances and seed of the project's ``montecarlo`` section, SPEC §4, the
deviates of samples ``0..M-1`` of :func:`isolab.core.montecarlo.sample_designs`), and the
S x M systems are analysed as one batch. Over the samples of a design:

- the **objective** is a statistic of the sampled Eq. 70/71 values: the mean, the mean
  plus three standard deviations (ddof = 1) or the 99th percentile (linear
  interpolation between order statistics);
- every **limit** becomes a chance constraint: violation probability at most
  ``max_violation_probability`` α. On the fixed sample at most k of the M samples may
  violate it, k the largest count with ``P(Binomial(M, α) <= k) <= 1 - confidence``: a
  design whose true probability were α would show more than k violations with the given
  confidence (default 90 %), so that the sample's optimism (the optimizer seeks designs
  just meeting the sample) does not carry over to fresh samples; at least k = 0 (every
  sample meets the limit). It is scored through its *quantile margin*, the (k+1)-th
  smallest sampled margin, non-negative exactly when at most k samples violate the
  limit, and unlike the count it is continuous and
  piecewise smooth in the design (on a fixed sample each sampled margin is smooth, and
  the order statistic switches continuously from one sample to another). The global
  search penalises it like any margin, and the SLSQP polish — on the same fixed sample —
  constrains it: the smooth surrogate of the probability constraint.

A design counts as stable only when every sample is. The final design is checked on
fresh samples (``M..M+check_samples-1``, independent of the fixed ones): the statistic
and each limit's violation probability with its standard error.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy.stats import binom

from ..core.errors import ModelError
from ..core.montecarlo import MonteCarloSettings, deviate_population

__all__ = ["RobustSettings", "STATISTICS", "statistic_of", "quantile_checks", "violation_probability"]

#: statistic key -> label
STATISTICS = {"mean": "mean", "mean_plus_3sigma": "mean + 3 sigma", "p99": "99th percentile"}


@dataclass(frozen=True)
class RobustSettings:
    """``optimization.robust`` in core form.

    Attributes
    ----------
    samples : int — M, the fixed samples every design is scored on
    statistic : "mean", "mean_plus_3sigma" or "p99"
    max_violation_probability : float — α, per limit
    check_samples : int — fresh samples of the final check
    montecarlo : MonteCarloSettings — tolerances, distribution and seed (SPEC §4)
    confidence : float — of the chance constraints (see the module docstring)
    """

    samples: int = 64
    statistic: str = "mean_plus_3sigma"
    max_violation_probability: float = 0.05
    check_samples: int = 1000
    montecarlo: MonteCarloSettings = MonteCarloSettings()
    confidence: float = 0.9

    def __post_init__(self):
        if self.statistic not in STATISTICS:
            raise ModelError(f"optimization.robust.statistic: expected one of {', '.join(STATISTICS)}, "
                             f"got {self.statistic!r}")
        if int(self.samples) < 2:
            raise ModelError(f"optimization.robust.samples: expected at least 2, got {self.samples}")
        if not 0 < float(self.confidence) < 1:
            raise ModelError(f"optimization.robust.confidence: expected a number in (0, 1), got {self.confidence}")
        if not 0 <= float(self.max_violation_probability) < 1:
            raise ModelError("optimization.robust.max_violation_probability: expected a number in [0, 1), got "
                             f"{self.max_violation_probability}")

    @classmethod
    def from_project(cls, project) -> "RobustSettings | None":
        """From a project's ``optimization.robust`` and ``montecarlo`` sections; None without robust."""
        opt = project.model.optimization
        robust = None if opt is None else opt.robust
        if robust is None:
            return None
        return cls(robust.samples, robust.statistic, float(robust.max_violation_probability), robust.check_samples,
                   project.montecarlo_settings(), float(robust.confidence))

    @cached_property
    def allowed_violations(self) -> int:
        """k: samples of the fixed set that may violate a limit (see the module docstring); computed once
        (every chunk of every population asks)."""
        counts = np.arange(self.samples)
        ok = binom.cdf(counts, self.samples, self.max_violation_probability) <= 1.0 - self.confidence
        return int(counts[ok].max()) if np.any(ok) else 0

    @property
    def label(self) -> str:
        return STATISTICS[self.statistic]

    def deviate(self, arrays, points, start=0, stop=None):
        """The designs (S, ...) at samples start..stop-1 (default: the fixed sample): a flat batch (S * M, ...)."""
        stop = self.samples if stop is None else stop
        return deviate_population(arrays, points, self.montecarlo, start, stop, self._deviate_cache())

    @cached_property
    def _per_thread(self) -> threading.local:
        return threading.local()

    def __getstate__(self):  # the caches stay behind (sent to a cluster's workers)
        return {k: v for k, v in self.__dict__.items() if k != "_per_thread"}

    def _deviate_cache(self) -> dict:
        """This thread's cache of unit-deviate blocks (``deviate_population``'s): every population chunk
        is scored on the same fixed sample, whose block is then drawn once, not per chunk."""
        cache = getattr(self._per_thread, "blocks", None)
        if cache is None:
            cache = self._per_thread.blocks = {}
        return cache

    @property
    def fresh(self) -> tuple[int, int]:
        """(start, stop) of the fresh samples of the final check."""
        return self.samples, self.samples + self.check_samples


def statistic_of(values, statistic: str) -> np.ndarray:
    """The statistic over the last axis of sampled values (S, M): (S,); inf where a sample is not finite."""
    v = np.asarray(values, dtype=float)
    finite = np.all(np.isfinite(v), axis=-1)
    w = np.where(np.isfinite(v), v, 0.0)
    if statistic == "mean":
        out = w.mean(axis=-1)
    elif statistic == "mean_plus_3sigma":
        out = w.mean(axis=-1) + 3.0 * w.std(axis=-1, ddof=1)
    else:
        out = np.percentile(w, 99.0, axis=-1)
    return np.where(finite, out, np.inf)


def violation_probability(margins, tolerance) -> np.ndarray:
    """Share of the samples (last axis) whose margin is below ``-tolerance`` (NaN counts as violated)."""
    m = np.asarray(margins, dtype=float)
    return np.mean(~(m >= -tolerance), axis=-1)


def quantile_checks(checks, S: int, M: int, k: int) -> list:
    """Per limit, the check whose value is the sampled value at the (k+1)-th smallest margin: (S,).

    ``checks`` are LimitChecks of a flat batch (S * M,), design-major.
    """
    out = []
    for c in checks:
        value = np.asarray(c.value, dtype=float).reshape(S, M)
        order = -value if c.sense == "max" else value  # ascending margin
        order = np.where(np.isfinite(order), order, -np.inf)
        j = np.argpartition(order, k, axis=-1)[:, k]
        picked = value[np.arange(S), j]
        gradual = None
        if c.gradual is not None:
            g = np.asarray(c.gradual, dtype=float).reshape(S, M)
            gradual = -np.partition(-np.nan_to_num(g, nan=np.inf), k, axis=-1)[:, k]
        out.append(c.with_values(picked, picked[:, None], gradual=gradual))
    return out
