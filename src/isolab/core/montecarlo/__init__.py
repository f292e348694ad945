"""Monte Carlo tolerance analysis: how the scatter of real isolators and their mounting
spreads the natural frequencies, sag and vibration (thesis §2.5, §5.2.3, §5.4.2).

Every sample deviates, independently, each spring stiffness of each isolator and each
loss factor by up to ±p %, each isolator coordinate by up to ±d, each orientation
angle by up to ±a and each point-of-interest coordinate by up to ±e:

.. math::

    k = k_0 (1 + \\tfrac{p_k}{100} u), \\quad \\eta = \\eta_0 (1 + \\tfrac{p_\\eta}{100} u), \\quad
    a = a_0 + d\\,u, \\quad \\theta = \\theta_0 + a\\,u, \\quad P = P_0 + e\\,u

with ``u`` uniform on [−1, 1] (default) or normal with the bound as 3σ
(``u ~ N(0, 1/9)``, not truncated).

Reproducibility: the unit deviates ``u`` come in fixed blocks of
:data:`BLOCK_SAMPLES` samples, block ``j`` from
``numpy.random.Generator(PCG64(SeedSequence(seed, spawn_key=(j,))))``, so a sample's
deviations depend only on the seed and its index: results do not depend on the
batch size, and the first N samples of a longer run are the same N samples.

Vectorisation: a batch of samples is one batched :class:`~isolab.core.analysis.MountModel`.
The random response uses the modal receptance with a partial-fraction form of
``|T|²`` (see :func:`_power_batch`), which is exact and costs two small real matrix
products per sample; it agrees with :func:`~isolab.core.random_response.random_response`
to rounding (1e-12 on RMS values; the tests check 1e-10). Invalid samples (see
:attr:`MonteCarloResult.valid`) never enter statistics or envelopes.

Frequency grid: all samples share one grid (needed for the PSD envelopes). It is the
grid of :func:`~isolab.core.analysis.random_grid` built from the natural frequencies
of *every* sample, which a cheap first pass computes (system matrices and modes; a run
of up to about 25 000 samples keeps them for the second pass instead of computing them
again); with all deviations zero it is the nominal analysis' grid, so the samples
reproduce :func:`~isolab.core.analysis.analyze`.

Memory: response PSDs are reduced per batch (running min/max, and the first
``median_samples`` samples kept for the median envelope). The per-sample scalar
results (frequencies, sag, RMS values, tone amplitudes, limit values:
≈ 8·(9 + 3n + 13P + 6TP + L) bytes per sample for n isolators, P points, T tones
and L limits: 1.2 kB for the OH-6A example; with ``isolators=True`` another
8·(9n + 3Tn) bytes for the dynamic isolator deflections) are
collected for exact percentiles; the result keeps the frequencies and limit values
always and the rest only with ``keep_samples=True``.
"""

from . import driver  # noqa: F401 - the module, for tests that tune its budgets
from .budget import DEFAULT_MEMORY_BUDGET_BYTES, MemoryPlan
from .driver import keep_samples_limit, run_montecarlo
from .engine import batch_random_response
from .quantities import ISOLATOR_QUANTITIES, QUANTITIES, QUANTITY_DISPLAY
from .result import MonteCarloResult, PsdEnvelope
from .sampling import BLOCK_SAMPLES, deviate_population, sample_designs
from .settings import MonteCarloSettings
from .statistics import PERCENTILES, SampleStatistics

__all__ = [
    "deviate_population",
    "batch_random_response",
    "MonteCarloSettings",
    "MonteCarloResult",
    "SampleStatistics",
    "PsdEnvelope",
    "run_montecarlo",
    "keep_samples_limit",
    "DEFAULT_MEMORY_BUDGET_BYTES",
    "MemoryPlan",
    "sample_designs",
    "BLOCK_SAMPLES",
    "QUANTITIES",
    "QUANTITY_DISPLAY",
    "ISOLATOR_QUANTITIES",
    "PERCENTILES",
]
