"""The Monte Carlo run: :func:`run_montecarlo`, in steps.

1. the nominal analysis and its limit checks (:class:`_Run`);
2. with random excitation, a first pass over the samples' natural frequencies for the
   common grid (:meth:`_Run.common_grid`);
3. the memory plan (:func:`~.budget.plan_memory`): batch size, exact or reservoir;
4. the second pass, batch by batch (:meth:`_Run.evaluate` → :class:`~.collector._Collector`);
5. the result (:meth:`_Run.finish`), also for a cancelled run.

The batches of both passes are computed by the pure block functions
:func:`_frequency_block` and :func:`_sample_block` over the read-only :class:`_Blocks`
through an :class:`~isolab.core.executor.Executor`: in this process one batch at a
time, or on a Dask cluster several consecutive batches per block. The results are
merged in sample order, and a batch's deviates depend only on the seed and the sample
indices (:mod:`.sampling`), so a run gives the same numbers wherever its batches run.
"""

from __future__ import annotations

import math
import threading
import time

import numpy as np

from ..analysis import AnalysisResult, MountModel, analyze, random_grid
from ..assembly import assemble
from ..cancel import report_progress
from ..errors import Cancelled, ModelError
from ..executor import Executor, InProcessExecutor
from ..excitation import HarmonicExcitation, RandomExcitation
from ..frequency_response import ModalReceptance
from ..limits import LimitCheck, Limits, evaluate_limits
from ..modal import modal_analysis
from ..model import STANDARD_GRAVITY, MountSystem
from ..random_response import isolation_performance_pct
from .budget import DEFAULT_MEMORY_BUDGET_BYTES, MIN_MEMORY_BUDGET_BYTES, MemoryPlan, plan_memory, row_width
from .collector import _Collector
from .engine import _harmonic_deflection, _nominal_psd, _quadrature, _random
from .quantities import quantity_shapes
from .result import MonteCarloResult, PsdEnvelope
from .sampling import BLOCK_SAMPLES, _deviate, _layout, _physical, _selection_uniforms
from .settings import MonteCarloSettings

__all__ = ["run_montecarlo", "keep_samples_limit"]

#: the first pass' results are kept for the second up to this much memory (and the plan's share)
_REUSE_BUDGET_BYTES = 64 * 2**20

#: share of the progress bar taken by the first pass (random excitation only)
_PASS1_SHARE = 0.15


def _first_pass_bytes(layout) -> int:
    """Bytes per sample of the deviated arrays, system matrices and modes of the first pass."""
    n, p = layout.n, layout.p
    return 8 * ((10 * n + 3 * p) + (72 + 9 * n + 18 * n) + (6 + 6 + 36 + 36) + 8)


def _whole(value, name, minimum=1) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or int(value) < minimum:
        raise ModelError(f"{name}: expected a whole number >= {minimum}, got {value!r}")
    return int(value)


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


class _Blocks:
    """The read-only inputs of every batch of samples: the context of the block functions.

    Picklable (sent to a cluster once per pass); the caches of the deviates and the
    random response's work arrays are per thread and never sent.
    """

    def __init__(self, run: "_Run"):
        self.arrays, self.points, self.settings, self.layout = run.arrays, run.points, run.settings, run.layout
        self.direct, self.harmonic, self.random, self.limits = run.direct, run.harmonic, run.random, run.limits
        self.isolators, self.rated_deflection = run.isolators, run.rated_deflection
        self.check_limits = bool(run.nominal_checks)
        self.temperature_c = run.system.temperature_c
        self.psd = run.limits.psd_envelope is not None
        self.grid = self.quadrature = None
        #: first-pass batches {start: (stop, arrays, points, matrices, modal)} kept for the second
        #: pass (in-process only: a cluster's workers compute them again)
        self.reuse = False
        self.kept: dict = {}
        #: every batch gets new work arrays when a block's results (views of them) may
        #: still wait (to be sent, to be merged) while the next block is computed
        self.fresh_work = run.executor.remote or run.executor.slots > 1
        self._local = threading.local()

    def __getstate__(self):
        state = dict(self.__dict__)
        state.pop("_local")
        state["kept"] = {}
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)
        self._local = threading.local()

    def on_grid(self, grid, quadrature) -> "_Blocks":
        """A copy for the second pass, on the common grid (a new object: an executor sends a
        context once per object); it shares the kept first-pass batches and the caches."""
        out = object.__new__(_Blocks)
        out.__dict__.update(self.__dict__)
        out.grid, out.quadrature = grid, quadrature
        return out

    def cache(self, name: str) -> dict:
        """A dict of this thread (the deviate blocks, the work arrays), kept from batch to batch."""
        got = getattr(self._local, name, None)
        if got is None:
            got = {}
            setattr(self._local, name, got)
        return got

    def deviate(self, start, stop):
        return _deviate(self.arrays, self.points, self.settings, self.layout, start, stop, self.cache("deviates"))

    def model(self, a, b):
        """The batch's deviated arrays, points and MountModel (from the first pass when kept)."""
        got = self.kept.pop(a, None)
        if got is not None and got[0] == b:
            _, batched, pts, matrices, modal = got
            return batched, pts, MountModel(batched, matrices, modal, ModalReceptance.from_matrices(matrices, modal))
        batched, pts = self.deviate(a, b)
        return batched, pts, MountModel.build(batched)

    def evaluate(self, model: MountModel, pts):
        """(values per quantity, |T|² (B, 3P, F) or None, LimitChecks) of one batch."""
        harmonic, random = self.harmonic, self.random
        static = model.static()
        values = {
            "frequencies_hz": model.modal.frequencies_hz,
            "static_deflection_m": static.isolator_deflection_m,
            "static_rotation_rad": static.rotation_rad,
        }
        h = r = None
        deflections = self.isolators and (harmonic is not None or random is not None)
        li = (model.modal_receptance.point_modal(model.arrays.positions_m)  # (B, n, 3, 6) at the isolators
              if deflections and model.direct is None else None)
        if harmonic is not None:
            h = model.harmonic(pts, harmonic, isolators=self.rated_deflection)
            values.update(harmonic_acceleration_g=h.acceleration_g, harmonic_displacement_m=h.displacement_m,
                          harmonic_acceleration_sum_g=h.acceleration_sum_g,
                          harmonic_displacement_sum_m=h.displacement_sum_m)
            if deflections:
                if self.rated_deflection:
                    defl = h.isolator_deflection_m
                elif model.direct is not None:
                    defl = model.direct.harmonic(pts, harmonic, deflection_only=True).isolator_deflection_m
                else:
                    defl = _harmonic_deflection(model, li, harmonic)
                values.update(harmonic_isolator_deflection_m=defl, harmonic_isolator_deflection_sum_m=defl.sum(axis=-3))
        if random is not None:
            with np.errstate(all="ignore"):  # invalid samples may overflow; they are masked
                r = _random(model, pts, random, self.grid, self.quadrature, self.cache("work"), li,
                            isolators=deflections)
            values.update(random_acceleration_grms=r.acceleration_grms, random_displacement_rms_m=r.displacement_rms_m,
                          isolation_performance_pct=isolation_performance_pct(
                              random.psd.grms(), random.mask, r.acceleration_grms))
            if self.isolators:
                values.update(random_isolator_deflection_rms_m=r.isolator_deflection_rms_m,
                              random_isolator_deflection_3sigma_m=3.0 * r.isolator_deflection_rms_m)
        rr = None if r is None else r.result(with_psd=self.psd)
        if r is not None and self.rated_deflection:
            with np.errstate(all="ignore"):
                rr = model.random(pts, random, self.grid, isolators=True)
        checks = []
        if self.check_limits:
            checks = evaluate_limits(self.limits, model.modal, static, h, rr, ratings=model.arrays.ratings,
                                     temperature_c=self.temperature_c)
        return values, None if r is None else r.power_kf, checks


def _frequency_block(blocks: _Blocks, batches) -> list:
    """First pass over consecutive batches [(a, b), ...]: per batch the valid samples'
    (lowest, highest) natural frequencies per mode and smallest loss factor, or None."""
    out: list = []
    for a, b in batches:
        batched, pts = blocks.deviate(a, b)
        if blocks.direct:  # self-consistent frequencies and the loss factors at them
            model = MountModel.build(batched)
            modal, eta_batch = model.modal, model.loss_factor_min
        else:
            matrices = assemble(batched)
            modal = modal_analysis(matrices.mass, matrices.stiffness)
            eta_batch = None
            if blocks.reuse:
                blocks.kept[a] = (b, batched, pts, matrices, modal)
        ok = modal.stable & _physical(batched)
        if np.any(ok):
            fr = modal.frequencies_hz[ok]
            eta = float(np.min(batched.loss_factor[ok])) if eta_batch is None else eta_batch
            out.append((fr.min(axis=0), fr.max(axis=0), eta))
        else:
            out.append(None)
    return out


def _sample_block(blocks: _Blocks, job) -> list:
    """Second pass over consecutive batches: ``job`` = ([(a, b), ...], PSD rows wanted for the median).

    Per batch (designs (arrays, points) or None, valid, values, |T|² summary or None,
    LimitChecks); the |T|² summary is (min, max, the first ``rows`` valid samples' |T|²).
    """
    batches, rows, keep = job
    out = []
    for i, (a, b) in enumerate(batches):
        if i or blocks.fresh_work:  # results sent later hold views of the work arrays: new ones
            blocks.cache("work").clear()
        batched, pts, model = blocks.model(a, b)
        valid = model.modal.stable & _physical(batched)
        values, power, checks = blocks.evaluate(model, pts)
        summary = None
        if power is not None and valid.any():
            good = power if valid.all() else power[valid]
            summary = (good.min(axis=0), good.max(axis=0), good[:rows])
            rows = max(rows - good.shape[0], 0)  # the batches before in this block take their share
        out.append(((batched, pts) if keep else None, valid, values, summary, checks))
    return out


class _Run:
    """One run's fixed inputs: the nominal analysis, the layout of the deviates, the sizes."""

    def __init__(self, system, settings, harmonic, random, limits, *, keep_samples, isolators, batch_size,
                 median_samples, memory_budget_bytes, executor=None):
        self.started = time.perf_counter()
        if settings.temperature_c is not None:
            system = system.at_temperature(settings.temperature_c)
        #: frequency-dependent isolators: every batch is a direct solve per frequency (no modal receptance)
        self.direct = system.arrays().frequency_dependence is not None
        self.system, self.settings, self.harmonic, self.random = system, settings, harmonic, random
        self.limits = limits or Limits()
        self.keep, self.isolators = bool(keep_samples), bool(isolators)
        self.batch_size, self.median_samples, self.budget = batch_size, median_samples, memory_budget_bytes
        self.executor: Executor = InProcessExecutor() if executor is None else executor
        self.nominal = nominal = analyze(system, harmonic, random)
        self.names, self.points = nominal.point_names, nominal.point_positions_m
        self.arrays = system.arrays()
        self.nominal_checks = nominal.check(self.limits)
        #: rating deflections need the dynamic isolator deflections along own axes: the full response
        self.rated_deflection = self.arrays.ratings is not None and any(
            s.key == "rating_deflection" for s in self.limits.specs())
        self.layout = _layout(system, self.points)
        self.tones = 0 if harmonic is None else len(harmonic.tones)
        self.shapes = quantity_shapes(self.layout.n, self.layout.p, self.tones, random is not None, self.isolators)
        self.width = row_width(self.shapes, len(self.nominal_checks))
        self.selection: dict = {}  # the reservoir's selection numbers of the current blocks
        self.blocks = _Blocks(self)
        # refuse what cannot fit before any sample is computed (the samples' grid is at
        # least about the nominal one)
        self.plan(0 if nominal.random is None else nominal.random.frequencies_hz.size)

    @property
    def samples(self) -> int:
        return self.settings.samples

    def plan(self, grid_size: int) -> MemoryPlan:
        return plan_memory(samples=self.samples, width=self.width, isolators=self.layout.n, points=self.layout.p,
                           tones=self.tones, grid=grid_size, psd_limit=self.limits.psd_envelope is not None,
                           keep_samples=self.keep, batch_size=self.batch_size, median_samples=self.median_samples,
                           budget_bytes=self.budget, first_pass_bytes=_first_pass_bytes(self.layout))

    def batches(self, size: int):
        return [(a, min(a + size, self.samples)) for a in range(0, self.samples, size)]

    def jobs(self, size: int) -> list:
        """The batches of ``size`` samples grouped into blocks for the executor: one batch per block
        in this process; on a cluster a few consecutive ones (up to a deviate block's samples),
        enough blocks to keep every worker busy."""
        batches = self.batches(size)
        if not self.executor.remote:
            return [[ab] for ab in batches]
        per = max(1, min(BLOCK_SAMPLES // size, math.ceil(len(batches) / (2 * self.executor.slots))))
        return [batches[i: i + per] for i in range(0, len(batches), per)]

    # ------------------------------------------------------------------ pass 1: the common grid

    def common_grid(self, progress, cancel):
        """The random grid from every sample's natural frequencies; the first pass' batches are
        kept for the second (``blocks.kept``) when the plan allows and the batches run here."""
        plan = self.plan(0)
        self.blocks.reuse = (plan.reuse_first_pass and not self.direct and not self.executor.remote
                             and self.samples * _first_pass_bytes(self.layout) <= _REUSE_BUDGET_BYTES)
        f_lo, f_hi, eta_min = np.full(6, np.inf), np.zeros(6), np.inf
        jobs = self.jobs(plan.batch_size)
        done = 0
        for results in self.executor.map(_frequency_block, self.blocks, jobs, cancel=cancel):
            for got in results:
                if got is not None:
                    lo, hi, eta = got
                    f_lo, f_hi, eta_min = np.minimum(f_lo, lo), np.maximum(f_hi, hi), min(eta_min, eta)
            b = jobs[done][-1][1]
            done += 1
            report_progress(progress, _PASS1_SHARE * b / self.samples, f"natural frequencies {b}/{self.samples}")
        if done < len(jobs):  # cancelled
            self.blocks.kept.clear()
            grid = self.nominal_grid()
            raise Cancelled("Monte Carlo cancelled", self.finish(self.collector(grid, self.plan(grid.size)), False))
        if not np.isfinite(eta_min):  # not one valid sample
            return self.nominal_grid()
        # only each mode's extremes over the samples shape the grid (see resolving_grid)
        return random_grid(self.random, np.stack([f_lo, f_hi]), eta_min)

    def nominal_grid(self):
        return random_grid(self.random, self.nominal.modal.frequencies_hz, self.nominal.model.loss_factor_min)

    # ------------------------------------------------------------------ pass 2: the samples

    def collector(self, grid, plan: MemoryPlan) -> _Collector:
        self.grid, self.memory_plan = grid, plan
        self.nominal_psd = None if grid is None else _nominal_psd(self.arrays, self.points, self.random, grid)
        self.blocks = self.blocks.on_grid(grid, None if grid is None else _quadrature(self.random, grid))
        return _Collector(self.samples, self.shapes, [c.name for c in self.nominal_checks], plan, keep=self.keep,
                          layout=self.layout, grid=grid, has_random=self.random is not None)

    def second_pass(self, collector: _Collector, progress, cancel) -> None:
        share = _PASS1_SHARE if self.random is not None else 0.0
        all_jobs = self.jobs(self.memory_plan.batch_size)

        def jobs():  # the PSD rows still wanted for the median when a block is handed out
            for batches in all_jobs:
                yield batches, max(collector.median_samples - collector.median_count, 0), self.keep

        done = 0
        for results in self.executor.map(_sample_block, self.blocks, jobs(), cancel=cancel):
            for (a, b), (designs, valid, values, summary, checks) in zip(all_jobs[done], results):
                selection = None if self.memory_plan.exact else _selection_uniforms(self.settings, a, b,
                                                                                    self.selection)
                collector.add(a, b, designs, valid, values, summary, checks, selection)
            b = all_jobs[done][-1][1]
            done += 1
            report_progress(progress, share + (1 - share) * b / self.samples, f"samples {b}/{self.samples}")
        if done < len(all_jobs):
            self.blocks.kept.clear()
            raise Cancelled("Monte Carlo cancelled", self.finish(collector, False))

    # ------------------------------------------------------------------ the result

    def envelope(self, collector: _Collector):
        """(PsdEnvelope, kept acceleration PSDs or None) from the collector's |T|² reductions."""
        f, nominal_psd = self.grid, self.nominal_psd
        assert f is not None and nominal_psd is not None  # with random excitation
        level = self.random.psd(f)[:, None, None]
        to_disp = ((STANDARD_GRAVITY / (2 * np.pi * f) ** 2) ** 2)[:, None, None]
        power = collector.median_power()
        kept = None
        if power is not None and power.shape[0]:
            # rounding far from resonance can leave |T|² at -1e-17: clip for log plots
            shape = nominal_psd.shape

            def fpi(a):  # (..., 3P, F) -> (..., F, P, 3)
                return np.swapaxes(a, -1, -2).reshape(a.shape[:-2] + shape)

            med = fpi(np.maximum(np.median(power, axis=0), 0.0)) * level
            lo = fpi(np.maximum(collector.psd_min, 0.0)) * level
            hi = fpi(np.maximum(collector.psd_max, 0.0)) * level
            if self.keep:
                kept = fpi(np.maximum(power, 0.0)) * level
            count = power.shape[0]
        else:
            med = lo = hi = np.full(nominal_psd.shape, np.nan)
            kept = np.zeros((0,) + nominal_psd.shape) if self.keep else None
            count = 0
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
            median_samples=int(count),
        )
        return envelope, kept

    def finish(self, collector: _Collector, complete: bool) -> MonteCarloResult:
        s = collector.done
        nominal_limits = {c.name: float(c.value) for c in self.nominal_checks}
        stats, limit_stats, method, kept_count = collector.statistics(_nominal_values(self.nominal), nominal_limits)
        index, per_sample, limit_values = collector.kept_samples(list(self.shapes) if self.keep else ["frequencies_hz"])
        designs = None if collector.designs is None else {k: v[:s] for k, v in collector.designs.items()}
        envelope = psd_samples = None
        if self.random is not None:
            envelope, psd_samples = self.envelope(collector)
        checks, probability = [], {}
        for nominal_check in self.nominal_checks:
            name = nominal_check.name
            meta = collector.limit_meta.get(name, nominal_check)  # no batch finished: the nominal's labels
            checks.append(LimitCheck(meta.name, meta.label, meta.unit, meta.scale, meta.sense, meta.limit,
                                     limit_values[name]))
            probability[name] = collector.exceed[name] / s if s else float("nan")
        plan = self.memory_plan
        return MonteCarloResult(
            settings=self.settings,
            samples=s,
            requested=self.samples,
            complete=complete,
            point_names=list(self.names),
            isolator_names=[iso.name for iso in self.system.isolators],
            tone_frequencies_hz=None if self.harmonic is None else self.harmonic.frequencies_hz,
            nominal=self.nominal,
            valid=collector.valid[:s],
            per_sample=per_sample,
            designs=designs,
            stats=stats,
            psd_envelope=envelope,
            psd_samples=psd_samples,
            limit_checks=checks,
            exceed_probability=probability,
            nominal_checks=self.nominal_checks,
            elapsed_s=time.perf_counter() - self.started,
            batch_size=plan.batch_size,
            sample_index=index,
            limit_stats=limit_stats,
            percentile_method=method,
            percentile_samples=kept_count,
            memory_budget_bytes=plan.budget_bytes,
        )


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
    memory_budget_bytes: int = DEFAULT_MEMORY_BUDGET_BYTES,
    executor: Executor | None = None,
) -> MonteCarloResult:
    """Monte Carlo tolerance analysis of a mount system, in memory bounded by ``memory_budget_bytes``.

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
    keep_samples : bool — keep every per-sample array and the deviated designs; refused
        (ModelError, before any sample is computed) when they would not fit the budget
        (:func:`keep_samples_limit` says how many fit)
    batch_size : int — samples per vectorised batch at most; cut further so that a
        batch's work arrays fit a quarter of the budget; results do not depend on it
    median_samples : int — the median PSD envelope is taken over the first this many
        valid samples (fewer when their PSDs would not fit an eighth of the budget;
        min and max are over all)
    isolators : bool — also compute the dynamic isolator deflections
        (:data:`ISOLATOR_QUANTITIES`: relative motion across each isolator, global axes:
        RMS and 3σ under random excitation, amplitude per tone and sum over tones);
        off by default because they cost about 14 % more time per sample; the CLI and
        the GUI turn them on
    memory_budget_bytes : int — what the run may hold besides the nominal analysis
        (see :mod:`.budget`): statistics are streamed; percentiles are exact while every
        sample's row fits half of what the envelopes leave, else from a uniform random
        reservoir of that many samples (``result.percentile_method``)
    executor : :class:`~isolab.core.executor.Executor`, optional — where the batches run
        (default: here, one after the other); a :class:`~isolab.core.executor.DaskExecutor`
        spreads blocks of consecutive batches over a cluster's workers. The results are
        merged in sample order: the same seed gives the same result wherever the batches
        run; progress and ``cancel`` work the same (a cancelled run's partial result holds
        the samples merged so far). The caller closes it.

    Raises
    ------
    UnstableLayoutError
        when the nominal design itself has a rigid-body mode.
    ModelError
        for bad arguments, and when the run cannot fit the budget (PSD envelopes over
        too many frequencies x points, or ``keep_samples`` for too many samples).
    """
    if not isinstance(settings, MonteCarloSettings):
        raise ModelError("settings: expected MonteCarloSettings")
    batch_size = _whole(batch_size, "batch_size")
    budget = _whole(memory_budget_bytes, "memory_budget_bytes", MIN_MEMORY_BUDGET_BYTES)
    run = _Run(system, settings, harmonic, random, limits, keep_samples=keep_samples, isolators=isolators,
               batch_size=batch_size, median_samples=max(int(median_samples), 1), memory_budget_bytes=budget,
               executor=executor)
    report_progress(progress, 0.0, "Monte Carlo: starting")
    grid = None if random is None else run.common_grid(progress, cancel)
    plan = run.plan(0 if grid is None else grid.size)
    collector = run.collector(grid, plan)
    run.second_pass(collector, progress, cancel)
    return run.finish(collector, True)


def keep_samples_limit(system: MountSystem, harmonic: HarmonicExcitation | None = None,
                       random: RandomExcitation | None = None, limits: Limits | None = None, *,
                       isolators: bool = False, memory_budget_bytes: int = DEFAULT_MEMORY_BUDGET_BYTES) -> int:
    """The most samples ``run_montecarlo(..., keep_samples=True)`` can keep within the budget.

    The PSD envelopes' share is taken on the nominal design's grid; the samples' common
    grid is a little larger, so near the limit a run may keep a few samples fewer.
    """
    budget = _whole(memory_budget_bytes, "memory_budget_bytes", MIN_MEMORY_BUDGET_BYTES)
    run = _Run(system, MonteCarloSettings(samples=1), harmonic, random, limits, keep_samples=False,
               isolators=isolators, batch_size=1, median_samples=1, memory_budget_bytes=budget)
    grid = 0 if run.nominal.random is None else run.nominal.random.frequencies_hz.size
    return run.plan(grid).keep_samples_max
