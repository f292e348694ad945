"""How a Monte Carlo run fits its memory budget: what is kept, how big a batch is.

The budget (``memory_budget_bytes``, default :data:`DEFAULT_MEMORY_BUDGET_BYTES`)
bounds what grows with the problem, not with the number of samples:

- the PSD envelopes (min, max, median and nominal, acceleration and displacement, and
  the running min/max): ten arrays of ``3 P F`` numbers for P points on an F-point
  grid. A run whose envelopes alone need more than half the budget is refused;
- of the rest, half holds the samples' statistics rows (``8 W`` bytes for W numbers
  per sample, :func:`row_width`): every sample while they fit (exact percentiles,
  and what ``keep_samples`` needs), else a reservoir of that many rows;
- a quarter bounds the work arrays of a batch: the batch size is cut so that a
  batch's response arrays fit (results do not depend on the batch size);
- an eighth holds the PSDs behind the median envelope, an eighth the first pass'
  matrices and modes when they are kept for the second pass.

The peak resident memory of a run is therefore about the interpreter and libraries
(~50 MB) plus the nominal analysis plus at most the budget, whatever the number of
samples.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import ModelError

__all__ = ["DEFAULT_MEMORY_BUDGET_BYTES", "MemoryPlan", "plan_memory", "row_width"]

#: the default memory budget of a run [bytes]
DEFAULT_MEMORY_BUDGET_BYTES = 512 * 2**20

#: the smallest budget accepted [bytes]
MIN_MEMORY_BUDGET_BYTES = 2**20

_ENVELOPE_ARRAYS = 10  # 3 curves x (acceleration, displacement), 2 nominal, running min and max


def row_width(shapes: dict, limits: int) -> int:
    """Numbers per sample in a statistics row: every entry of every quantity, and one per limit."""
    return sum(math.prod(shape) for shape in shapes.values()) + int(limits)


@dataclass(frozen=True)
class MemoryPlan:
    """What a run keeps, planned from its sizes and its memory budget.

    Attributes
    ----------
    budget_bytes : int — the budget [bytes]
    row_bytes : int — one sample's statistics row [bytes]
    keep_row_bytes : int — one sample with ``keep_samples`` (row and deviated design) [bytes]
    exact : bool — every sample's row is kept: exact percentiles
    store_rows : int — rows kept: the number of samples (exact) or the reservoir size
    keep_samples_max : int — the most samples ``keep_samples=True`` can keep
    batch_size : int — samples per vectorised batch
    median_samples : int — valid samples whose PSDs make the median envelope
    reuse_first_pass : bool — the first pass' matrices and modes are kept for the second
    """

    budget_bytes: int
    row_bytes: int
    keep_row_bytes: int
    exact: bool
    store_rows: int
    keep_samples_max: int
    batch_size: int
    median_samples: int
    reuse_first_pass: bool


def plan_memory(*, samples: int, width: int, isolators: int, points: int, tones: int, grid: int,
                psd_limit: bool, keep_samples: bool, batch_size: int, median_samples: int,
                budget_bytes: int, first_pass_bytes: int = 0) -> MemoryPlan:
    """Plan a run (see the module docstring); raises ModelError when it cannot fit.

    Parameters
    ----------
    samples : S; width : W numbers per statistics row (:func:`row_width`)
    isolators, points, tones : n, P (CG included), T
    grid : F, frequencies of the common random grid (0 without random excitation)
    psd_limit : a PSD envelope limit is checked (its batch arrays are larger)
    keep_samples, batch_size, median_samples : as asked of :func:`run_montecarlo`
    budget_bytes : the memory budget [bytes]
    first_pass_bytes : bytes per sample of the first pass' matrices and modes
    """
    n, p, f = isolators, points, grid
    budget = int(budget_bytes)
    envelope = 8 * _ENVELOPE_ARRAYS * 3 * p * f
    if envelope > budget // 2:
        raise ModelError(
            f"Monte Carlo: the response PSD envelopes on {f} frequencies x {p} points need "
            f"{envelope / 2**20:.0f} MB, more than half the memory budget ({budget / 2**20:.0f} MB): "
            "use fewer points or a PSD with fewer breakpoints, or raise memory_budget_bytes")
    rest = budget - envelope
    row_bytes = 8 * width
    keep_row_bytes = row_bytes + 8 * (10 * n + 3 * p)
    store = rest // 2
    keep_max = max(store // keep_row_bytes, 0)
    if keep_samples and samples > keep_max:
        raise ModelError(
            f"keep_samples: {samples} samples x {keep_row_bytes / 1024:.1f} kB of per-sample arrays need "
            f"{samples * keep_row_bytes / 2**20:.0f} MB, more than the memory budget allows "
            f"({store / 2**20:.0f} MB of {budget / 2**20:.0f} MB); keep at most {keep_max} samples, "
            "or run without keeping them (the statistics are streamed)")
    exact = samples * (keep_row_bytes if keep_samples else row_bytes) <= store
    store_rows = samples if exact else max(store // row_bytes, 1)
    # one sample's work arrays in a batch: |T|² (3P x F) and its valid copy, the PSDs and
    # ratios of a PSD-limit check, the modal factors, harmonic responses and the rows
    psd = 3 * p * f
    per_sample = 8 * (psd * (7 if psd_limit else 2) + 18 * f + 24 * tones * (p + n) * 3 + 4 * width + 4096)
    batch = max(1, min(int(batch_size), (rest // 4) // per_sample))
    median = min(int(median_samples), (rest // 8) // (8 * psd)) if psd else int(median_samples)
    reuse = first_pass_bytes > 0 and samples * first_pass_bytes <= rest // 8
    return MemoryPlan(budget, row_bytes, keep_row_bytes, bool(exact), int(store_rows), int(keep_max), int(batch),
                      max(int(median), 1), bool(reuse))
