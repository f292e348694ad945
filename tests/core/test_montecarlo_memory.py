"""Monte Carlo in bounded memory: streamed moments, the reservoir, the memory plan, keep_samples refusal."""

import math

import numpy as np
import pytest

from isolab.core import ModelError, PointOfInterest
from isolab.core.montecarlo import (DEFAULT_MEMORY_BUDGET_BYTES, MonteCarloSettings, keep_samples_limit,
                                    run_montecarlo)
from isolab.core.montecarlo.budget import plan_memory
from isolab.core.montecarlo.statistics import MOMENT_CHUNK, Reservoir, StreamingMoments
from isolab.io import EXAMPLES_DIR, load_project


@pytest.fixture(scope="module")
def oh6a():
    project = load_project(EXAMPLES_DIR / "oh6a_instrument_panel.isoproj")
    c130 = load_project(EXAMPLES_DIR / "c130b_propeller.isoproj")
    return project.system(), project.harmonic(), c130.random(), project.limits()


def _budget_for_rows(run_rows, width):
    """A budget whose store holds about ``run_rows`` rows of ``width`` numbers (no random: no envelopes)."""
    return int(run_rows * 8 * width * 2) + 1


# --------------------------------------------------------------------------- the building blocks


def test_streamed_moments_match_numpy_and_do_not_depend_on_batching():
    rng = np.random.default_rng(3)
    n, w = 3 * MOMENT_CHUNK + 77, 5
    rows = rng.normal(10.0, 3.0, size=(n, w)) * np.array([1, 1e-3, 1e3, 1, 1])
    valid = rng.uniform(size=n) > 0.1
    results = []
    for sizes in ((n,), (37,) * (n // 37) + (n % 37,), (1,) * 50 + (n - 50,), (MOMENT_CHUNK, n - MOMENT_CHUNK)):
        m = StreamingMoments(w)
        start = 0
        for size in sizes:
            m.add(start, rows[start:start + size], valid[start:start + size])
            start += size
        results.append(m.result())
    good = rows[valid]
    count, lo, hi, mean, std = results[0]
    assert count == good.shape[0]
    assert np.array_equal(lo, good.min(axis=0)) and np.array_equal(hi, good.max(axis=0))
    np.testing.assert_allclose(mean, good.mean(axis=0), rtol=1e-14)
    np.testing.assert_allclose(std, good.std(axis=0, ddof=1), rtol=1e-12)
    for other in results[1:]:  # bit-identical whatever the batches
        for a, b in zip(results[0], other):
            assert np.array_equal(a, b)
    # wide rows merge in shorter chunks (bounded memory), still independent of the batches
    import isolab.core.montecarlo.statistics as statistics

    assert StreamingMoments(2**20).chunk == 2 and StreamingMoments(5).chunk == MOMENT_CHUNK
    old = statistics.MOMENT_CHUNK_NUMBERS
    statistics.MOMENT_CHUNK_NUMBERS = 40  # 8 rows of 5
    try:
        short = []
        for sizes in ((n,), (3,) * (n // 3) + (n % 3,)):
            m = StreamingMoments(w)
            assert m.chunk == 8
            start = 0
            for size in sizes:
                m.add(start, rows[start:start + size], valid[start:start + size])
                start += size
            short.append(m.result())
    finally:
        statistics.MOMENT_CHUNK_NUMBERS = old
    for a, b in zip(*short):
        assert np.array_equal(a, b)
    np.testing.assert_allclose(short[0][3], good.mean(axis=0), rtol=1e-14)
    # a constant column has zero spread
    m = StreamingMoments(1)
    m.add(0, np.full((600, 1), 0.1), np.ones(600, bool))
    assert m.result()[4][0] < 1e-15


def test_reservoir_is_a_uniform_subset_and_does_not_depend_on_batching():
    n, size, trials = 2000, 100, 400
    hits = np.zeros(n)
    for t in range(trials):
        sel = np.random.default_rng(t).random(n)
        res = Reservoir(size, 1)
        rows = np.arange(n, dtype=float)[:, None]
        res.add(0, rows, np.ones(n, bool), sel)
        index, kept = res.kept(n, None, slice(0, 1))
        assert index.size == size and np.array_equal(kept[:, 0], index) and np.all(np.diff(index) > 0)
        hits[index] += 1
        if t < 3:  # the same selection numbers in other batches give the same reservoir
            again = Reservoir(size, 1)
            for a in range(0, n, 37):
                again.add(a, rows[a:a + 37], np.ones(min(37, n - a), bool), sel[a:a + 37])
            assert np.array_equal(again.kept(n, None, slice(0, 1))[0], index)
    # every sample is kept with probability size / n: the early ones as often as the late ones
    p = size / n
    expected, se = trials * p, math.sqrt(trials * p * (1 - p))
    for part in np.split(hits, 10):  # 200 samples per part
        assert abs(part.mean() - expected) < 4 * se / math.sqrt(part.size)
    assert abs(hits.mean() - expected) < 1e-9  # exactly `size` kept per trial


def test_invalid_samples_never_enter_the_reservoir():
    n = 500
    valid = np.arange(n) % 3 != 0
    res = Reservoir(50, 1)
    res.add(0, np.arange(n, dtype=float)[:, None], valid, np.random.default_rng(1).random(n))
    index, _ = res.kept(n, valid, slice(0, 1))
    assert np.all(valid[index]) and res.seen == valid.sum()


# --------------------------------------------------------------------------- whole runs


def test_reservoir_run_has_exact_extremes_counts_and_close_percentiles(oh6a):
    system, harmonic, _, limits = oh6a
    settings = MonteCarloSettings(samples=3000, seed=7)
    exact = run_montecarlo(system, settings, harmonic, None, limits, isolators=True)
    assert exact.percentile_method == "exact" and exact.percentile_samples == 3000
    width = sum(v.minimum.size for v in exact.stats.values()) + len(exact.limit_stats)
    budget = _budget_for_rows(400, width)
    a = run_montecarlo(system, settings, harmonic, None, limits, isolators=True, memory_budget_bytes=budget,
                       batch_size=64)
    b = run_montecarlo(system, settings, harmonic, None, limits, isolators=True, memory_budget_bytes=budget,
                       batch_size=37)
    assert a.percentile_method == "reservoir" and 300 < a.percentile_samples <= 400
    assert a.sample_index.shape == (a.percentile_samples,) and np.all(np.diff(a.sample_index) > 0)
    assert a.per_sample["frequencies_hz"].shape == (a.percentile_samples, 6)
    assert np.all(a.retained_valid)
    # the reservoir's rows are those samples' values
    np.testing.assert_array_equal(a.per_sample["frequencies_hz"], exact.per_sample["frequencies_hz"][a.sample_index])
    assert a.exceed_probability == exact.exceed_probability  # exact counts over all samples
    for key, ex in exact.stats.items():
        st = a.stats[key]
        assert st.count == ex.count == 3000 and st.percentile_method == "reservoir"
        assert np.array_equal(st.minimum, ex.minimum) and np.array_equal(st.maximum, ex.maximum)
        np.testing.assert_allclose(st.mean, ex.mean, rtol=1e-12)
        np.testing.assert_allclose(st.std, ex.std, rtol=1e-9)
        # a reservoir quantile's rank errs by ~ sqrt(p (1-p) / R): check in rank terms, 5 sigma
        values = exact.per_sample["frequencies_hz"] if key == "frequencies_hz" else None
        if values is not None:
            for q, got in ((0.05, st.p5), (0.5, st.median), (0.95, st.p95)):
                rank = (values <= got).mean(axis=0)
                assert np.all(np.abs(rank - q) < 5 * math.sqrt(q * (1 - q) / a.percentile_samples))
        for field in ("minimum", "p5", "median", "p95", "maximum", "mean", "std"):
            assert np.array_equal(getattr(st, field), getattr(b.stats[key], field)), (key, field)
    for name, ls in a.limit_stats.items():
        ex = exact.limit_stats[name]
        assert ls.maximum == ex.maximum and ls.minimum == ex.minimum
    check = next(c for c in a.limit_checks if c.name == "stability_min_hz")
    assert check.value.shape == (a.percentile_samples,)
    np.testing.assert_array_equal(check.value, a.per_sample["frequencies_hz"][:, 0])


def test_limit_statistics_are_the_checks_values(oh6a):
    system, harmonic, random, limits = oh6a
    mc = run_montecarlo(system, MonteCarloSettings(samples=50, seed=2), harmonic, random, limits, keep_samples=True)
    for c in mc.limit_checks:
        st = mc.limit_stats[c.name]
        assert st.maximum == np.max(c.value) and st.minimum == np.min(c.value)
        assert st.median == np.median(c.value) and st.count == 50
        assert st.nominal == next(n.value for n in mc.nominal_checks if n.name == c.name)


def test_keep_samples_beyond_the_budget_is_refused(oh6a):
    system, harmonic, random, limits = oh6a
    most = keep_samples_limit(system, harmonic, None, limits, isolators=True, memory_budget_bytes=2**22)
    assert 100 < most < 5000
    run_montecarlo(system, MonteCarloSettings(samples=most), harmonic, None, limits, isolators=True,
                   keep_samples=True, memory_budget_bytes=2**22)
    with pytest.raises(ModelError, match=rf"keep_samples: {most + 1} samples .* keep at most {most} samples"):
        run_montecarlo(system, MonteCarloSettings(samples=most + 1), harmonic, None, limits, isolators=True,
                       keep_samples=True, memory_budget_bytes=2**22)
    # no excitation, no limits: 21 numbers per sample (6 frequencies, 4 x 3 sag, 3 rotations) and a
    # 46-number design (10 per isolator, 3 per point): half the default budget over 67 x 8 bytes
    assert keep_samples_limit(system) == (DEFAULT_MEMORY_BUDGET_BYTES // 2) // (8 * (21 + 10 * 4 + 3 * 2))


def test_the_batch_is_cut_to_the_budget_and_results_stay_the_same(oh6a):
    system, harmonic, random, limits = oh6a
    settings = MonteCarloSettings(samples=40, seed=5)
    full = run_montecarlo(system, settings, harmonic, random, limits, keep_samples=True)
    small = run_montecarlo(system, settings, harmonic, random, limits, keep_samples=True, memory_budget_bytes=2**21)
    assert full.batch_size == 256 and small.batch_size < 40
    for key in full.per_sample:
        assert np.array_equal(full.per_sample[key], small.per_sample[key]), key
    assert np.array_equal(full.psd_envelope.acceleration_max_g2_per_hz, small.psd_envelope.acceleration_max_g2_per_hz)


def test_many_points_are_bounded(oh6a):
    system, harmonic, random, limits = oh6a
    rng = np.random.default_rng(0)
    pts = tuple(PointOfInterest(f"P{i}", rng.uniform(-0.1, 0.1, 3)) for i in range(300))
    many = type(system)(system.body, system.isolators, system.gravity_ms2, pts)
    plan = plan_memory(samples=1000, width=300 * 60, isolators=4, points=301, tones=8, grid=600, psd_limit=False,
                       keep_samples=False, batch_size=256, median_samples=1000, budget_bytes=DEFAULT_MEMORY_BUDGET_BYTES)
    assert plan.batch_size < 256 and plan.median_samples < 1000
    mc = run_montecarlo(many, MonteCarloSettings(samples=12, seed=1), harmonic, random, limits,
                        memory_budget_bytes=2**27)
    assert mc.psd_envelope.median_samples <= 12 and mc.batch_size < 12
    assert mc.stats["random_acceleration_grms"].count == 12
    with pytest.raises(ModelError, match="PSD envelopes on .* frequencies x 301 points need"):
        run_montecarlo(many, MonteCarloSettings(samples=2), None, random, memory_budget_bytes=2**22)


def test_bad_budget(oh6a):
    with pytest.raises(ModelError, match="memory_budget_bytes"):
        run_montecarlo(oh6a[0], MonteCarloSettings(samples=2), memory_budget_bytes=10)
