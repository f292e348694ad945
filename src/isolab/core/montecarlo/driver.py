"""The Monte Carlo run: :func:`run_montecarlo`."""

from __future__ import annotations

import time

import numpy as np

from ..analysis import AnalysisResult, MountModel, analyze, random_grid
from ..assembly import assemble
from ..cancel import report_progress
from ..errors import Cancelled, ModelError
from ..excitation import HarmonicExcitation, RandomExcitation
from ..frequency_response import ModalReceptance
from ..limits import LimitCheck, Limits, evaluate_limits
from ..modal import modal_analysis
from ..model import STANDARD_GRAVITY, MountSystem
from ..random_response import isolation_performance_pct
from .engine import _harmonic_deflection, _isolator_modal, _nominal_psd, _quadrature, _random
from .result import MonteCarloResult, PsdEnvelope
from .sampling import _deviate, _layout, _physical
from .settings import MonteCarloSettings
from .statistics import SampleStatistics

__all__ = ["run_montecarlo"]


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


#: the first pass' results are kept for the second up to this much memory
_REUSE_BUDGET_BYTES = 64 * 2**20


def _first_pass_bytes(layout) -> int:
    """Bytes per sample of the deviated arrays, system matrices and modes of the first pass."""
    n, p = layout.n, layout.p
    return 8 * ((10 * n + 3 * p) + (72 + 9 * n + 18 * n) + (6 + 6 + 36 + 36) + 8)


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
    blocks: dict = {}  # unit deviates of the current blocks
    work: dict = {}  # work arrays of the random response, reused from batch to batch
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
