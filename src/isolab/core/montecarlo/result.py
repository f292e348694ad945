"""What a Monte Carlo run returns: :class:`MonteCarloResult` and :class:`PsdEnvelope`."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..analysis import AnalysisResult
from .settings import MonteCarloSettings

__all__ = ["MonteCarloResult", "PsdEnvelope"]


@dataclass(frozen=True)
class PsdEnvelope:
    """Response PSD envelopes over the samples on the common grid.

    Attributes
    ----------
    frequencies_hz : (F,) common grid [Hz]
    acceleration_min/median/max_g2_per_hz : (F, P, 3) [g²/Hz]
    displacement_min/median/max_m2_per_hz : (F, P, 3) [m²/Hz]
    nominal_acceleration_g2_per_hz, nominal_displacement_m2_per_hz : (F, P, 3)
        the nominal design on the same grid
    median_samples : int — the median is over the first this many valid samples
        (all of them when the run is not larger; at most ``run_montecarlo``'s
        ``median_samples`` and what the memory budget holds); min and max are over all
    """

    frequencies_hz: np.ndarray
    acceleration_min_g2_per_hz: np.ndarray
    acceleration_median_g2_per_hz: np.ndarray
    acceleration_max_g2_per_hz: np.ndarray
    displacement_min_m2_per_hz: np.ndarray
    displacement_median_m2_per_hz: np.ndarray
    displacement_max_m2_per_hz: np.ndarray
    nominal_acceleration_g2_per_hz: np.ndarray
    nominal_displacement_m2_per_hz: np.ndarray
    median_samples: int


@dataclass(frozen=True)
class MonteCarloResult:
    """What :func:`run_montecarlo` found (SI units, like the rest of the core).

    Attributes
    ----------
    settings : MonteCarloSettings
    samples : int — samples completed (== requested unless cancelled)
    requested : int — samples asked for
    complete : bool
    point_names : list of str — CG first (:func:`~isolab.core.analysis.response_points`)
    isolator_names : list of str
    tone_frequencies_hz : (T,) or None — the harmonic tones
    nominal : AnalysisResult — :func:`~isolab.core.analysis.analyze` of the nominal design
    valid : (S,) bool — the sample is stable and physical (all stiffness > 0, loss >= 0);
        only valid samples enter the statistics and envelopes; an invalid sample
        counts as violating every limit
    per_sample : dict key -> (K, ...) array of the kept samples (see ``sample_index``),
        keys of :data:`QUANTITIES`; always ``frequencies_hz``, the rest with
        ``keep_samples=True`` (then K == S: every sample, NaN rows for invalid ones)
    sample_index : (K,) int — which samples the rows of ``per_sample`` and of the limit
        values are: ``arange(S)`` when every sample is kept (``percentile_method ==
        "exact"``), else the reservoir's samples in sample order (all valid)
    designs : dict or None — with ``keep_samples``: the deviated inputs
        ``stiffness_n_per_m`` (S, n, 3), ``loss_factor`` (S, n), ``positions_m`` (S, n, 3),
        ``orientation_rad`` (S, n, 3), ``points_m`` (S, P, 3)
    stats : dict key -> SampleStatistics, for every quantity computed
    psd_envelope : PsdEnvelope or None — with random excitation
    psd_samples : (K, F, P, 3) or None — with ``keep_samples``: the acceleration PSDs
        of the first K valid samples (those behind the median envelope) [g²/Hz]
    limit_checks : list of LimitCheck — each limit with ``value`` (K,) over the kept samples
    exceed_probability : dict limit name -> fraction of samples that violate it (an
        exact count over all S samples, streamed)
    nominal_checks : list of LimitCheck — the nominal design
    elapsed_s : float
    limit_stats : dict limit name -> SampleStatistics of the limit's value over the valid
        samples (exact min/max/mean/std; percentiles as ``percentile_method``)
    percentile_method : "exact" — every valid sample was kept (the run fits the memory
        budget) — or "reservoir" — the percentiles are those of a uniform random subset
        of ``percentile_samples`` valid samples (see :mod:`.statistics`)
    percentile_samples : int — the number of valid samples the percentiles are over
    memory_budget_bytes : int — the budget the run was planned with
    """

    settings: MonteCarloSettings
    samples: int
    requested: int
    complete: bool
    point_names: list
    isolator_names: list
    tone_frequencies_hz: np.ndarray | None
    nominal: AnalysisResult
    valid: np.ndarray
    per_sample: dict
    designs: dict | None
    stats: dict
    psd_envelope: PsdEnvelope | None
    psd_samples: np.ndarray | None
    limit_checks: list
    exceed_probability: dict
    nominal_checks: list
    elapsed_s: float = 0.0
    batch_size: int = field(default=0, compare=False)
    sample_index: np.ndarray | None = field(default=None, compare=False)
    limit_stats: dict = field(default_factory=dict, compare=False)
    percentile_method: str = "exact"
    percentile_samples: int = -1
    memory_budget_bytes: int = field(default=0, compare=False)

    def __post_init__(self):
        if self.sample_index is None:
            kept = next(iter(self.per_sample.values())).shape[0] if self.per_sample else self.samples
            object.__setattr__(self, "sample_index", np.arange(kept))
        if self.percentile_samples < 0:
            object.__setattr__(self, "percentile_samples", int(np.count_nonzero(self.valid)))

    @property
    def retained_valid(self) -> np.ndarray:
        """(K,) bool: validity of the kept samples (the rows of ``per_sample``)."""
        return np.asarray(self.valid)[self.sample_index]

    @property
    def valid_count(self) -> int:
        return int(np.count_nonzero(self.valid))

    @property
    def invalid_count(self) -> int:
        return int(np.count_nonzero(~self.valid))

    def exceed_standard_error(self, name) -> float:
        """Binomial standard error of :attr:`exceed_probability` [name] (fraction)."""
        p = self.exceed_probability[name]
        return float(math.sqrt(max(p * (1 - p), 0.0) / max(self.samples, 1)))
