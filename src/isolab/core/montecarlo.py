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

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from .analysis import AnalysisResult, MountModel, analyze, random_grid, response_points
from .assembly import assemble, point_transfer
from .cancel import report_progress
from .errors import Cancelled, ModelError
from .excitation import HarmonicExcitation, RandomExcitation
from .frequency_response import ModalReceptance
from .limits import LimitCheck, Limits, evaluate_limits
from .modal import modal_analysis
from .model import STANDARD_GRAVITY, MountSystem
from .psd import quadrature_weights
from .random_response import RandomResult, isolation_performance_pct

__all__ = [
    "MonteCarloSettings",
    "MonteCarloResult",
    "SampleStatistics",
    "PsdEnvelope",
    "run_montecarlo",
    "sample_designs",
    "BLOCK_SAMPLES",
    "QUANTITIES",
    "QUANTITY_DISPLAY",
    "ISOLATOR_QUANTITIES",
    "PERCENTILES",
]

#: samples per block of random deviates (fixed: part of the reproducibility contract)
BLOCK_SAMPLES = 1024

#: percentiles reported besides min and max
PERCENTILES = (5.0, 50.0, 95.0)

#: the per-sample quantities: key -> (description, SI unit)
QUANTITIES = {
    "frequencies_hz": ("natural frequencies (6)", "Hz"),
    "static_deflection_m": ("static isolator deflection (isolator, global axis)", "m"),
    "static_rotation_rad": ("static body rotation (about x, y, z)", "rad"),
    "random_acceleration_grms": ("random RMS acceleration (point, axis)", "g-rms"),
    "random_displacement_rms_m": ("random RMS displacement (point, axis)", "m-rms"),
    "isolation_performance_pct": ("isolation performance, thesis Eq. 74 (point)", "%"),
    "random_isolator_deflection_rms_m": ("random RMS dynamic isolator deflection, relative motion "
                                         "(isolator, global axis)", "m-rms"),
    "random_isolator_deflection_3sigma_m": ("random dynamic isolator deflection, 3 x RMS (isolator, global axis)",
                                            "m"),
    "harmonic_acceleration_g": ("harmonic acceleration amplitude (tone, point, axis)", "g"),
    "harmonic_displacement_m": ("harmonic displacement amplitude (tone, point, axis)", "m"),
    "harmonic_acceleration_sum_g": ("harmonic acceleration, sum over tones (point, axis)", "g"),
    "harmonic_displacement_sum_m": ("harmonic displacement, sum over tones (point, axis)", "m"),
    "harmonic_isolator_deflection_m": ("harmonic dynamic isolator deflection amplitude, relative motion "
                                       "(tone, isolator, global axis)", "m"),
    "harmonic_isolator_deflection_sum_m": ("harmonic dynamic isolator deflection, sum over tones "
                                           "(isolator, global axis)", "m"),
}

#: the isolator quantities (dynamic deflections): computed with ``run_montecarlo(..., isolators=True)``
ISOLATOR_QUANTITIES = ("random_isolator_deflection_rms_m", "random_isolator_deflection_3sigma_m",
                       "harmonic_isolator_deflection_m", "harmonic_isolator_deflection_sum_m")

#: the same quantities for people: (title, display unit, SI -> display scale); used by
#: the JSON writer, the reports and the GUI so that they label and scale alike
QUANTITY_DISPLAY = {
    "frequencies_hz": ("natural frequency", "Hz", 1.0),
    "static_deflection_m": ("static isolator deflection", "mm", 1e3),
    "static_rotation_rad": ("static body rotation", "deg", 180.0 / np.pi),
    "random_acceleration_grms": ("random RMS acceleration", "g-rms", 1.0),
    "random_displacement_rms_m": ("random RMS displacement", "mm-rms", 1e3),
    "isolation_performance_pct": ("isolation performance (Eq. 74)", "%", 1.0),
    "random_isolator_deflection_rms_m": ("random RMS isolator deflection", "mm-rms", 1e3),
    "random_isolator_deflection_3sigma_m": ("random isolator deflection, 3-sigma", "mm", 1e3),
    "harmonic_acceleration_g": ("harmonic acceleration amplitude per tone", "g", 1.0),
    "harmonic_displacement_m": ("harmonic displacement amplitude per tone", "mm", 1e3),
    "harmonic_acceleration_sum_g": ("harmonic acceleration, sum over tones", "g", 1.0),
    "harmonic_displacement_sum_m": ("harmonic displacement, sum over tones", "mm", 1e3),
    "harmonic_isolator_deflection_m": ("harmonic isolator deflection amplitude per tone", "mm", 1e3),
    "harmonic_isolator_deflection_sum_m": ("harmonic isolator deflection, sum over tones", "mm", 1e3),
}

_DISTRIBUTIONS = ("uniform", "normal")


def _nonnegative(value, where):
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ModelError(f"{where}: expected a non-negative number, got {value!r}") from None
    if not (math.isfinite(x) and x >= 0):
        raise ModelError(f"{where}: expected a non-negative number, got {value!r}")
    return x


@dataclass(frozen=True)
class MonteCarloSettings:
    """How many samples and how far each parameter deviates (SI).

    Parameters
    ----------
    samples : int — number of samples (>= 1)
    seed : int — seed of the random deviates (>= 0)
    stiffness_pct : float — bound of each spring's stiffness deviation [%]
    loss_factor_pct : float — bound of each loss factor's deviation [%]
    position_m : float — bound of each isolator coordinate's deviation [m]
    orientation_rad : float — bound of each isolator angle's deviation [rad]
    point_m : float — bound of each point-of-interest coordinate's deviation [m]
    distribution : "uniform" (within ±bound) or "normal" (bound = 3σ)
    """

    samples: int = 250
    seed: int = 1
    stiffness_pct: float = 10.0
    loss_factor_pct: float = 10.0
    position_m: float = 0.002
    orientation_rad: float = math.radians(2.0)
    point_m: float = 0.0
    distribution: str = "uniform"

    def __post_init__(self):
        for key in ("samples", "seed"):
            v = getattr(self, key)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
                raise ModelError(f"montecarlo.{key}: expected a whole number, got {v!r}")
            object.__setattr__(self, key, int(v))
        if self.samples < 1:
            raise ModelError(f"montecarlo.samples: expected at least 1, got {self.samples}")
        if self.seed < 0:
            raise ModelError(f"montecarlo.seed: expected a non-negative whole number, got {self.seed}")
        for key in ("stiffness_pct", "loss_factor_pct"):
            v = _nonnegative(getattr(self, key), f"montecarlo.{key}")
            if v >= 100:
                raise ModelError(f"montecarlo.{key}: expected less than 100 %, got {v:g}")
            object.__setattr__(self, key, v)
        for key in ("position_m", "orientation_rad", "point_m"):
            object.__setattr__(self, key, _nonnegative(getattr(self, key), f"montecarlo.{key}"))
        if self.distribution not in _DISTRIBUTIONS:
            raise ModelError(f"montecarlo.distribution: expected 'uniform' or 'normal', got {self.distribution!r}")

    @property
    def zero(self) -> bool:
        """True when no parameter deviates (every sample is the nominal design)."""
        return not any((self.stiffness_pct, self.loss_factor_pct, self.position_m, self.orientation_rad, self.point_m))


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
        (all of them when the run is not larger); min and max are over all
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
    per_sample : dict key -> (S, ...) array, keys of :data:`QUANTITIES`; always
        ``frequencies_hz``, the rest with ``keep_samples=True``
    designs : dict or None — with ``keep_samples``: the deviated inputs
        ``stiffness_n_per_m`` (S, n, 3), ``loss_factor`` (S, n), ``positions_m`` (S, n, 3),
        ``orientation_rad`` (S, n, 3), ``points_m`` (S, P, 3)
    stats : dict key -> SampleStatistics, for every quantity computed
    psd_envelope : PsdEnvelope or None — with random excitation
    psd_samples : (K, F, P, 3) or None — with ``keep_samples``: the acceleration PSDs
        of the first K valid samples (those behind the median envelope) [g²/Hz]
    limit_checks : list of LimitCheck — each limit with ``value`` (S,) over the samples
    exceed_probability : dict limit name -> fraction of samples that violate it
    nominal_checks : list of LimitCheck — the nominal design
    elapsed_s : float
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

    @property
    def invalid_count(self) -> int:
        return int(np.count_nonzero(~self.valid))

    def exceed_standard_error(self, name) -> float:
        """Binomial standard error of :attr:`exceed_probability` [name] (fraction)."""
        p = self.exceed_probability[name]
        return float(math.sqrt(max(p * (1 - p), 0.0) / max(self.samples, 1)))


# --------------------------------------------------------------------------- deviates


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
    u = cache.get(block)
    if u is None:
        rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(settings.seed, spawn_key=(block,))))
        if settings.distribution == "uniform":
            u = rng.uniform(-1.0, 1.0, size=(BLOCK_SAMPLES, columns))
        else:
            u = rng.standard_normal(size=(BLOCK_SAMPLES, columns)) / 3.0
        if len(cache) >= 2:
            cache.pop(min(cache))
        cache[block] = u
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


def _deviate(arrays, points, settings, layout, start, stop, cache=None):
    """Deviated MountArrays and points for samples start..stop-1 (``cache``: see :func:`_block`)."""
    n = layout.n
    u = _unit_deviates(settings, layout.columns, start, stop, cache)
    b = stop - start
    u_k = u[:, 0: 3 * n].reshape(b, n, 3)
    u_eta = u[:, 3 * n: 4 * n]
    u_pos = u[:, 4 * n: 7 * n].reshape(b, n, 3)
    u_ori = u[:, 7 * n: 10 * n].reshape(b, n, 3)
    u_pts = u[:, 10 * n:].reshape(b, layout.moving.size, 3)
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


# --------------------------------------------------------------------------- random response, fast


def _power_batch(model: MountModel, points_m, excitation: RandomExcitation, f, work=None, isolator_modal=None,
                 w_isolator=None):
    """(B, 3P, F) response power per unit input level, ``diag(T S_in T^H) / S``, by partial fractions.

    With ``isolator_modal`` (B, n, 3, 6) (:func:`_isolator_modal`) and ``w_isolator`` (F,)
    (see :func:`_quadrature`) it also returns the (B, 3n) mean-square relative deflections
    across the isolators [m²], else None.

    With the modal receptance ``y_j(ω) = Σ_r M_rj g_r``, ``g_r = 1/(μ_r − ω²)`` and
    ``g_r ḡ_s = (g_r − ḡ_s) / (μ̄_s − μ_r)``, the diagonal of ``T S_in T^H`` per unit
    input level is

    .. math::

        \\sum_j |y_j|^2 = 2\\,\\mathrm{Re} \\sum_r c_r g_r(\\omega), \\qquad
        c_r = L_r \\sum_s \\bar L_s \\frac{C_{rs}}{\\bar\\mu_s - \\mu_r}, \\quad
        C_{rs} = \\sum_j R_{rj} \\bar R_{sj}

    (``C = r r^H`` with ``r = Σ_j R_j`` for coherent axes): per sample one real
    (3P × 12)·(12 × F) product instead of complex sums over the grid.

    Isolator deflections: the rigid body follows a static base, ``T(0) = Σ_r L_r R_r / μ_r = I``,
    so ``T(ω) − I = ω² Σ_r (L_r / μ_r) R_r g_r`` (no cancellation at low frequency) and
    ``|T − I|²`` is the same form with ``L_r / μ_r`` and a factor ω⁴ that goes into the
    quadrature weights. Only the RMS is needed: ``Σ_f w_f |T − I|²`` is the weights times
    ``Σ_f g(f) w_f``, one (12 × F)·(F) product per sample.
    """
    rec = model.receptance
    mu = rec.poles  # (B, 6)
    lp = rec.point_modal(points_m)  # (B, P, 3, 6)
    cols = np.flatnonzero(excitation.mask)
    right = rec.modal_right[..., :, cols]  # (B, 6, J)
    if excitation.correlation == "coherent":
        right = right.sum(axis=-1, keepdims=True)
    h = np.einsum("...rj,...sj->...rs", right, right.conj()) / (mu.conj()[..., None, :] - mu[..., :, None])
    b = mu.shape[0]
    # g = 1/(α − ω² + iβ) with t = (α − ω²)/β and q = 1/(1 + t²): g = (t q − i q)/β, and
    # 2 Re(c g) = (2 c.re/β) t q + (2 c.im/β) q; the 1/β goes into the weights
    inv_beta = 1.0 / mu.imag  # (B, 6), > 0 (damped poles)
    inv_beta2 = np.tile(inv_beta, 2)[:, None, :]

    def weights_of(left):  # (B, K, 12) weights of the power at the rows of ``left`` (B, P, 3, 6)
        c = (left * np.einsum("...pis,...rs->...pir", left.conj(), h)).reshape(b, -1, 6)
        return np.concatenate([2.0 * c.real, 2.0 * c.imag], axis=-1) * inv_beta2

    weights = weights_of(lp)
    k = weights.shape[1]
    w2 = (2 * np.pi * f) ** 2
    work = {} if work is None else work
    t = _buffer(work, "t", (b, 6, f.size))
    g = _buffer(work, "g", (b, 12, f.size))
    tq, q = g[:, :6], g[:, 6:]
    # t = α/β − ω²/β as one small product per sample: (6 × 2)·(2 × F)
    coef = np.stack([mu.real * inv_beta, -inv_beta], axis=-1)  # (B, 6, 2)
    np.matmul(coef, np.stack([np.ones_like(w2), w2]), out=t)
    np.multiply(t, t, out=q)
    q += 1.0
    np.divide(1.0, q, out=q)
    np.multiply(t, q, out=tq)
    power = np.matmul(weights, g, out=_buffer(work, "power", (b, k, f.size)))
    if isolator_modal is None:
        return power, None
    li = isolator_modal.reshape(b, -1, 6) / mu[:, None, :]  # (B, 3n, 6): L_r / μ_r
    c = li * np.matmul(li.conj(), np.swapaxes(h, -1, -2))
    wi = np.concatenate([2.0 * c.real, 2.0 * c.imag], axis=-1) * inv_beta2  # (B, 3n, 12)
    ms = np.matmul(wi, np.matmul(g, w_isolator)[..., None])[..., 0]  # (B, 3n)
    return power, ms


def _buffer(work: dict, name: str, shape) -> np.ndarray:
    """A work array reused from batch to batch (fresh large arrays cost page faults)."""
    arr = work.get(name)
    if arr is None or arr.shape != tuple(shape):
        arr = work[name] = np.empty(shape)
    return arr


def _quadrature(excitation, f):
    """(F, 2) weights of the mean-square acceleration [g²] and displacement [m²] per unit |T|², S(f), and
    (F,) weights of the mean-square isolator deflection [m²] per unit ``|T − I|² / ω⁴``.

    The core's quadrature: exact for the log-log input times |T|² (or |T − I|²) linear
    between grid points, as in :func:`~isolab.core.random_response.random_response`.
    """
    s = excitation.psd(f)
    w = np.stack([quadrature_weights(f, s),
                  quadrature_weights(f, s, extra_power=-4.0) * (STANDARD_GRAVITY / (2 * np.pi) ** 2) ** 2], axis=1)
    return w, s, w[:, 1] * (2 * np.pi * f) ** 4


class _RandomBatch:
    """Random results of a batch: |T|² per unit input (B, 3P, F), RMS values, PSDs on demand;
    ``isolator_deflection_rms_m`` (B, n, 3) when the isolators' mean squares (B, 3n) are given."""

    def __init__(self, excitation, f, power_kf, quadrature=None, isolator_ms=None):
        self.excitation, self.f, self.power_kf = excitation, f, power_kf
        w, self.s, _ = _quadrature(excitation, f) if quadrature is None else quadrature
        b, k, _ = power_kf.shape
        ms = np.matmul(power_kf, w)  # (B, K, 2)
        np.maximum(ms, 0.0, out=ms)
        self.acceleration_grms = np.sqrt(ms[..., 0]).reshape(b, k // 3, 3)
        self.displacement_rms_m = np.sqrt(ms[..., 1]).reshape(b, k // 3, 3)
        self.isolator_deflection_rms_m = (None if isolator_ms is None
                                          else np.sqrt(np.maximum(isolator_ms, 0.0)).reshape(b, -1, 3))

    @property
    def power(self) -> np.ndarray:
        """(B, F, P, 3) view."""
        b, k, f = self.power_kf.shape
        return np.swapaxes(self.power_kf, 1, 2).reshape(b, f, k // 3, 3)

    def result(self, with_psd=True) -> RandomResult:
        """A core RandomResult (no isolator quantities; PSDs only when asked)."""
        power = self.power
        b = power.shape[0]
        acc = power * self.s[:, None, None] if with_psd else np.zeros((b, 0) + power.shape[2:])
        to_disp = (STANDARD_GRAVITY / (2 * np.pi * self.f) ** 2) ** 2
        empty = np.zeros((b, 0, 3))
        return RandomResult(
            frequencies_hz=self.f,
            input_psd_g2_per_hz=self.s,
            input_grms=self.excitation.psd.grms(),
            excited_axes=self.excitation.mask,
            acceleration_psd_g2_per_hz=acc,
            displacement_psd_m2_per_hz=acc * to_disp[:, None, None] if with_psd else acc,
            acceleration_grms=self.acceleration_grms,
            displacement_rms_m=self.displacement_rms_m,
            isolator_deflection_rms_m=empty,
            isolator_deflection_local_rms_m=empty,
            isolator_force_rms_n=empty,
        )


def _random(model, points_m, excitation, f, quadrature=None, work=None, isolator_modal=None) -> _RandomBatch:
    """Random response of a batch; with ``isolator_modal`` (:func:`_isolator_modal`) also the
    RMS isolator deflections."""
    quadrature = _quadrature(excitation, f) if quadrature is None else quadrature
    isolators = isolator_modal is not None
    # the partial fractions need damped poles (Im μ > 0 for every mode); with a
    # (nearly) undamped mode use the transmissibility directly
    mu = model.receptance.poles
    if np.all(mu.imag > 1e-6 * np.abs(mu)):
        power, iso_ms = _power_batch(model, points_m, excitation, f, work, isolator_modal, quadrature[2])
    else:
        cols = np.flatnonzero(excitation.mask)

        def power_of(t):  # (B, F, P, 3, 3) -> (B, F, P, 3) power per unit input level
            t = t[..., cols]
            if excitation.correlation == "coherent":
                t = t.sum(axis=-1, keepdims=True)
            return (t.real**2 + t.imag**2).sum(axis=-1)

        power = power_of(model.transmissibility(points_m, f))
        power = np.ascontiguousarray(np.swapaxes(power.reshape(power.shape[0], f.size, -1), 1, 2))
        iso_ms = None
        if isolators:
            rel = power_of(model.receptance.relative_transmissibility(model.arrays.positions_m, f))  # (B, F, n, 3)
            iso_ms = np.einsum("bfni,f->bni", rel, quadrature[0][:, 1]).reshape(rel.shape[0], -1)
    return _RandomBatch(excitation, f, power, quadrature, iso_ms)


# --------------------------------------------------------------------------- isolator deflections


def _isolator_modal(model: MountModel) -> np.ndarray:
    """(B, n, 3, 6) ``L = T(a_i) Φ V`` at the isolators (as ``ModalReceptance.point_modal``, as one matmul)."""
    return np.matmul(point_transfer(model.arrays.positions_m), model.receptance.modal_left[..., None, :, :])


def _harmonic_deflection(model: MountModel, isolator_modal, excitation: HarmonicExcitation) -> np.ndarray:
    """(B, T, n, 3) amplitude of the relative displacement across each isolator [m].

    :func:`~isolab.core.harmonic.harmonic_response`'s ``isolator_deflection_m``,
    ``|(T_{a_i} − I) A e| g0 / ω²``, without the local axes and forces it also computes.
    """
    rec = model.receptance
    f = excitation.frequencies_hz
    base = excitation.amplitudes_g[:, None] * excitation.mask  # (T, 3) [g]
    gr = rec.modal_factor(f) * np.einsum("...rj,tj->...tr", rec.modal_right, base)  # (B, T, 6)
    b = gr.shape[0]
    y = np.matmul(isolator_modal.reshape(b, -1, 6), np.swapaxes(gr, -1, -2))  # (B, 3n, T)
    y = np.swapaxes(y, -1, -2).reshape(b, f.size, -1, 3) - base[:, None, :]
    return np.abs(y) * (STANDARD_GRAVITY / (2 * np.pi * f) ** 2)[:, None, None]


# --------------------------------------------------------------------------- the run


class _Collector:
    """Per-sample arrays and PSD reductions, filled batch by batch."""

    def __init__(self, s, layout, tones, has_random, limits_names, grid, median_samples, keep, isolators):
        n, p = layout.n, layout.p
        self.shapes = {"frequencies_hz": (6,), "static_deflection_m": (n, 3), "static_rotation_rad": (3,)}
        if has_random:
            self.shapes.update(random_acceleration_grms=(p, 3), random_displacement_rms_m=(p, 3),
                               isolation_performance_pct=(p,))
            if isolators:
                self.shapes.update(random_isolator_deflection_rms_m=(n, 3), random_isolator_deflection_3sigma_m=(n, 3))
        if tones:
            self.shapes.update(harmonic_acceleration_g=(tones, p, 3), harmonic_displacement_m=(tones, p, 3),
                               harmonic_acceleration_sum_g=(p, 3), harmonic_displacement_sum_m=(p, 3))
            if isolators:
                self.shapes.update(harmonic_isolator_deflection_m=(tones, n, 3),
                                   harmonic_isolator_deflection_sum_m=(n, 3))
        self.data = {k: np.full((s,) + shape, np.nan) for k, shape in self.shapes.items()}
        self.valid = np.zeros(s, dtype=bool)
        self.limit_values = {name: np.full(s, np.nan) for name in limits_names}
        self.limit_meta = {}
        self.keep = keep
        self.designs = None
        if keep:
            self.designs = {"stiffness_n_per_m": np.empty((s, n, 3)), "loss_factor": np.empty((s, n)),
                            "positions_m": np.empty((s, n, 3)), "orientation_rad": np.empty((s, n, 3)),
                            "points_m": np.empty((s, p, 3))}
        self.grid = grid
        self.psd_min = self.psd_max = None
        self.median_samples = median_samples
        self.reservoir = [] if has_random else None
        self.reservoir_count = 0
        self.done = 0

    def add(self, start, stop, arrays, points, valid, values, power, checks):
        sl = slice(start, stop)
        self.valid[sl] = valid
        bad = ~valid
        for key, v in values.items():
            self.data[key][sl] = v
            if bad.any():
                self.data[key][sl][bad] = np.nan
        for chk in checks:
            self.limit_values[chk.name][sl] = chk.value
            if bad.any():
                self.limit_values[chk.name][sl][bad] = np.nan
            self.limit_meta[chk.name] = chk
        if self.keep:
            self.designs["stiffness_n_per_m"][sl] = arrays.stiffness_n_per_m
            self.designs["loss_factor"][sl] = arrays.loss_factor
            self.designs["positions_m"][sl] = arrays.positions_m
            self.designs["orientation_rad"][sl] = arrays.orientation_rad
            self.designs["points_m"][sl] = points
        # envelopes of |T|² (the PSD is |T|² S with S >= 0 per frequency, so min,
        # median and max commute with the scaling applied at the end)
        if power is not None and valid.any():
            good = power if valid.all() else power[valid]
            lo, hi = good.min(axis=0), good.max(axis=0)
            self.psd_min = lo if self.psd_min is None else np.minimum(self.psd_min, lo)
            self.psd_max = hi if self.psd_max is None else np.maximum(self.psd_max, hi)
            room = self.median_samples - self.reservoir_count
            if room > 0:
                take = good[:room]
                self.reservoir.append(take.copy())
                self.reservoir_count += take.shape[0]
        self.done = stop


def _finish(collector, *, settings, system, nominal, names, harmonic, random, limits, nominal_checks,
            nominal_psd, complete, started, batch_size):
    s = collector.done
    valid = collector.valid[:s]
    nominal_values = _nominal_values(nominal)
    every = bool(valid.all())
    stats = {key: SampleStatistics.of(arr[:s] if every else arr[:s][valid], nominal_values[key])
             for key, arr in collector.data.items()}
    per_sample = {key: arr[:s] for key, arr in collector.data.items()}
    if not collector.keep:
        per_sample = {"frequencies_hz": per_sample["frequencies_hz"]}
    designs = None if collector.designs is None else {k: v[:s] for k, v in collector.designs.items()}
    envelope = psd_samples = None
    if random is not None:
        f = collector.grid
        level = random.psd(f)[:, None, None]
        to_disp = ((STANDARD_GRAVITY / (2 * np.pi * f) ** 2) ** 2)[:, None, None]
        if collector.reservoir:
            # rounding far from resonance can leave |T|² at -1e-17: clip for log plots
            shape = nominal_psd.shape

            def fpi(a):  # (..., 3P, F) -> (..., F, P, 3)
                return np.swapaxes(a, -1, -2).reshape(a.shape[:-2] + shape)

            kept = np.concatenate(collector.reservoir, axis=0)
            med = fpi(np.maximum(np.median(kept, axis=0), 0.0)) * level
            lo = fpi(np.maximum(collector.psd_min, 0.0)) * level
            hi = fpi(np.maximum(collector.psd_max, 0.0)) * level
            if collector.keep:
                kept = fpi(np.maximum(kept, 0.0)) * level
        else:
            kept = np.zeros((0,) + nominal_psd.shape)
            med = lo = hi = np.full(nominal_psd.shape, np.nan)
        envelope = PsdEnvelope(
            frequencies_hz=f,
            acceleration_min_g2_per_hz=lo,
            acceleration_median_g2_per_hz=med,
            acceleration_max_g2_per_hz=hi,
            displacement_min_m2_per_hz=lo * to_disp,
            displacement_median_m2_per_hz=med * to_disp,
            displacement_max_m2_per_hz=hi * to_disp,
            nominal_acceleration_g2_per_hz=nominal_psd,
            nominal_displacement_m2_per_hz=nominal_psd * to_disp,
            median_samples=int(kept.shape[0]),
        )
        psd_samples = kept if collector.keep else None
    checks, probability = [], {}
    for name, values in collector.limit_values.items():
        meta = collector.limit_meta.get(name)
        if meta is None:  # no batch finished: take the labels from the nominal check
            meta = next(c for c in nominal_checks if c.name == name)
        chk = LimitCheck(meta.name, meta.label, meta.unit, meta.scale, meta.sense, meta.limit, values[:s])
        checks.append(chk)
        probability[name] = float(np.mean(~chk.ok)) if s else float("nan")
    return MonteCarloResult(
        settings=settings,
        samples=s,
        requested=settings.samples,
        complete=complete,
        point_names=list(names),
        isolator_names=[iso.name for iso in system.isolators],
        tone_frequencies_hz=None if harmonic is None else harmonic.frequencies_hz,
        nominal=nominal,
        valid=valid,
        per_sample=per_sample,
        designs=designs,
        stats=stats,
        psd_envelope=envelope,
        psd_samples=psd_samples,
        limit_checks=checks,
        exceed_probability=probability,
        nominal_checks=nominal_checks,
        elapsed_s=time.perf_counter() - started,
        batch_size=batch_size,
    )


def _nominal_values(nominal: AnalysisResult) -> dict:
    out = {
        "frequencies_hz": nominal.modal.frequencies_hz,
        "static_deflection_m": nominal.static.isolator_deflection_m,
        "static_rotation_rad": nominal.static.rotation_rad,
    }
    r = nominal.random
    if r is not None:
        out.update(random_acceleration_grms=r.acceleration_grms, random_displacement_rms_m=r.displacement_rms_m,
                   isolation_performance_pct=r.isolation_performance_pct,
                   random_isolator_deflection_rms_m=r.isolator_deflection_rms_m,
                   random_isolator_deflection_3sigma_m=3.0 * r.isolator_deflection_rms_m)
    h = nominal.harmonic
    if h is not None:
        out.update(harmonic_acceleration_g=h.acceleration_g, harmonic_displacement_m=h.displacement_m,
                   harmonic_acceleration_sum_g=h.acceleration_sum_g, harmonic_displacement_sum_m=h.displacement_sum_m,
                   harmonic_isolator_deflection_m=h.isolator_deflection_m,
                   harmonic_isolator_deflection_sum_m=h.isolator_deflection_m.sum(axis=-3))
    return out


def _nominal_psd(arrays, points, random, grid):
    """(F, P, 3) acceleration PSD of the nominal design on the common grid [g²/Hz]."""
    one = replace(arrays, positions_m=arrays.positions_m[None], stiffness_n_per_m=arrays.stiffness_n_per_m[None],
                  loss_factor=arrays.loss_factor[None], orientation_rad=arrays.orientation_rad[None])
    power = _random(MountModel.build(one), points[None], random, grid).power[0]
    return np.maximum(power, 0.0) * random.psd(grid)[:, None, None]


#: the first pass' results are kept for the second up to this much memory
_REUSE_BUDGET_BYTES = 64 * 2**20


def _first_pass_bytes(layout) -> int:
    """Bytes per sample of the deviated arrays, system matrices and modes of the first pass."""
    n, p = layout.n, layout.p
    return 8 * ((10 * n + 3 * p) + (72 + 9 * n + 18 * n) + (6 + 6 + 36 + 36) + 8)


def _physical(arrays):
    return np.all(arrays.stiffness_n_per_m > 0, axis=(-2, -1)) & np.all(arrays.loss_factor >= 0, axis=-1)


def run_montecarlo(
    system: MountSystem,
    settings: MonteCarloSettings,
    harmonic: HarmonicExcitation | None = None,
    random: RandomExcitation | None = None,
    limits: Limits | None = None,
    *,
    progress=None,
    cancel=None,
    keep_samples: bool = False,
    batch_size: int = 256,
    median_samples: int = 1000,
    isolators: bool = False,
) -> MonteCarloResult:
    """Monte Carlo tolerance analysis of a mount system.

    Parameters
    ----------
    system : MountSystem — the nominal design
    settings : MonteCarloSettings
    harmonic, random : the excitation (either, both or none)
    limits : Limits, optional — the probability of exceeding each is reported
    progress : callable ``progress(fraction, message)``, optional
    cancel : CancelToken, optional — checked between batches; on cancel
        :class:`~isolab.core.errors.Cancelled` is raised with ``partial`` = the
        MonteCarloResult of the samples completed so far
    keep_samples : bool — keep every per-sample array and the deviated designs
    batch_size : int — samples per vectorised batch (memory ≈ 0.3 MB per sample of
        batch for a 500-point grid and two points); results do not depend on it
    median_samples : int — the median PSD envelope is taken over the first this
        many valid samples (min and max over all)
    isolators : bool — also compute the dynamic isolator deflections
        (:data:`ISOLATOR_QUANTITIES`: relative motion across each isolator, global axes:
        RMS and 3σ under random excitation, amplitude per tone and sum over tones);
        off by default because they cost about 14 % more time per sample (OH-6A bench,
        4 isolators, 8 tones, 20 000 samples: 66 instead of 58 µs; about half of it is
        the percentiles of the 132 more entries); the CLI and the GUI turn them on

    Raises
    ------
    UnstableLayoutError
        when the nominal design itself has a rigid-body mode.
    """
    if not isinstance(settings, MonteCarloSettings):
        raise ModelError("settings: expected MonteCarloSettings")
    if isinstance(batch_size, bool) or int(batch_size) < 1:
        raise ModelError(f"batch_size: expected a whole number >= 1, got {batch_size!r}")
    batch_size = int(batch_size)
    median_samples = max(int(median_samples), 1)
    limits = limits or Limits()
    started = time.perf_counter()
    nominal = analyze(system, harmonic, random)
    names, points = nominal.point_names, nominal.point_positions_m
    isolator_names = [iso.name for iso in system.isolators]
    nominal_checks = evaluate_limits(limits, nominal.modal, nominal.static, nominal.harmonic, nominal.random,
                                     names, isolator_names)
    arrays = system.arrays()
    layout = _layout(system, points)
    s = settings.samples
    starts = list(range(0, s, batch_size))
    pass1_share = 0.15 if random is not None else 0.0
    report_progress(progress, 0.0, "Monte Carlo: starting")

    tones = 0 if harmonic is None else len(harmonic.tones)

    def finish(collector, complete, nominal_psd):
        return _finish(collector, settings=settings, system=system, nominal=nominal, names=names,
                       harmonic=harmonic, random=random, limits=limits, nominal_checks=nominal_checks,
                       nominal_psd=nominal_psd, complete=complete, started=started, batch_size=batch_size)

    def collector_for(grid):
        return _Collector(s, layout, tones, random is not None, [c.name for c in nominal_checks],
                          grid, median_samples, keep_samples, isolators)

    # pass 1 (random only): the natural frequencies of every sample, for the common grid
    grid = nominal_psd = quadrature = None
    blocks = {}  # unit deviates of the current blocks
    work = {}  # work arrays of the random response, reused from batch to batch
    # small runs keep the first pass' matrices and modes for the second (the same numbers
    # MountModel.build would compute again); large runs recompute them to bound the memory
    reuse = s * _first_pass_bytes(layout) <= _REUSE_BUDGET_BYTES
    first_pass = {}
    if random is not None:
        f_lo, f_hi, eta_min = np.full(6, np.inf), np.zeros(6), np.inf
        for a in starts:
            if cancel is not None and cancel.cancelled:
                grid = random_grid(random, nominal.modal.frequencies_hz, float(np.min(arrays.loss_factor)))
                psd = _nominal_psd(arrays, points, random, grid)
                raise Cancelled("Monte Carlo cancelled", finish(collector_for(grid), False, psd))
            b = min(a + batch_size, s)
            batched, pts = _deviate(arrays, points, settings, layout, a, b, blocks)
            matrices = assemble(batched)
            modal = modal_analysis(matrices.mass, matrices.stiffness)
            if reuse:
                first_pass[a] = (batched, pts, matrices, modal)
            ok = modal.stable & _physical(batched)
            if np.any(ok):
                fr = modal.frequencies_hz[ok]
                f_lo = np.minimum(f_lo, fr.min(axis=0))
                f_hi = np.maximum(f_hi, fr.max(axis=0))
                eta_min = min(eta_min, float(np.min(batched.loss_factor[ok])))
            report_progress(progress, pass1_share * b / s, f"natural frequencies {b}/{s}")
        if not np.isfinite(eta_min):  # not one valid sample
            f_lo = f_hi = nominal.modal.frequencies_hz
            eta_min = float(np.min(arrays.loss_factor))
        # only each mode's extremes over the samples shape the grid (see resolving_grid)
        grid = random_grid(random, np.stack([f_lo, f_hi]), eta_min)
        nominal_psd = _nominal_psd(arrays, points, random, grid)
        quadrature = _quadrature(random, grid)

    collector = collector_for(grid)
    for a in starts:
        if cancel is not None and cancel.cancelled:
            raise Cancelled("Monte Carlo cancelled", finish(collector, False, nominal_psd))
        b = min(a + batch_size, s)
        if a in first_pass:
            batched, pts, matrices, modal = first_pass.pop(a)
            model = MountModel(batched, matrices, modal, ModalReceptance.from_matrices(matrices, modal))
        else:
            batched, pts = _deviate(arrays, points, settings, layout, a, b, blocks)
            model = MountModel.build(batched)
        valid = model.modal.stable & _physical(batched)
        static = model.static()
        values = {
            "frequencies_hz": model.modal.frequencies_hz,
            "static_deflection_m": static.isolator_deflection_m,
            "static_rotation_rad": static.rotation_rad,
        }
        h = r = None
        li = _isolator_modal(model) if isolators and (harmonic is not None or random is not None) else None
        if harmonic is not None:
            h = model.harmonic(pts, harmonic, isolators=False)
            values.update(harmonic_acceleration_g=h.acceleration_g, harmonic_displacement_m=h.displacement_m,
                          harmonic_acceleration_sum_g=h.acceleration_sum_g,
                          harmonic_displacement_sum_m=h.displacement_sum_m)
            if li is not None:
                defl = _harmonic_deflection(model, li, harmonic)
                values.update(harmonic_isolator_deflection_m=defl, harmonic_isolator_deflection_sum_m=defl.sum(axis=-3))
        if random is not None:
            with np.errstate(all="ignore"):  # invalid samples may overflow; they are masked
                r = _random(model, pts, random, grid, quadrature, work, li)
            values.update(random_acceleration_grms=r.acceleration_grms, random_displacement_rms_m=r.displacement_rms_m,
                          isolation_performance_pct=isolation_performance_pct(
                              random.psd.grms(), random.mask, r.acceleration_grms))
            if isolators:
                values.update(random_isolator_deflection_rms_m=r.isolator_deflection_rms_m,
                              random_isolator_deflection_3sigma_m=3.0 * r.isolator_deflection_rms_m)
        rr = None if r is None else r.result(with_psd=limits.psd_envelope is not None)
        checks = evaluate_limits(limits, model.modal, static, h, rr) if nominal_checks else []
        collector.add(a, b, batched, pts, valid, values, None if r is None else r.power_kf, checks)
        report_progress(progress, pass1_share + (1 - pass1_share) * b / s, f"samples {b}/{s}")
    return finish(collector, True, nominal_psd)
