"""Monte Carlo tolerance analysis: nominal equivalence, reproducibility, statistics, cancel."""

import dataclasses
import math

import numpy as np
import pytest

from isolab.core import (
    AccelerationPsd,
    CancelToken,
    Cancelled,
    HarmonicExcitation,
    Limits,
    ModelError,
    MountModel,
    RandomExcitation,
    Tone,
    analyze,
)
from isolab.core.montecarlo import BLOCK_SAMPLES, MonteCarloSettings, run_montecarlo, sample_designs
from isolab.io import EXAMPLES_DIR, load_project

ZERO = dict(stiffness_pct=0.0, loss_factor_pct=0.0, position_m=0.0, orientation_rad=0.0, point_m=0.0)


@pytest.fixture(scope="module")
def oh6a():
    project = load_project(EXAMPLES_DIR / "oh6a_instrument_panel.isoproj")
    c130 = load_project(EXAMPLES_DIR / "c130b_propeller.isoproj")
    return project.system(), project.harmonic(), c130.random(), project.limits()


def _same(a, b):
    assert a.keys() == b.keys()
    for key in a:
        assert np.array_equal(a[key], b[key], equal_nan=True), key


@pytest.mark.parametrize("correlation", ["uncorrelated", "coherent"])
def test_zero_deviations_reproduce_the_nominal_analysis(oh6a, correlation):
    system, harmonic, random, limits = oh6a
    random = RandomExcitation(random.psd, ("x", "y", "z"), correlation)
    mc = run_montecarlo(system, MonteCarloSettings(samples=7, **ZERO), harmonic, random, limits, keep_samples=True,
                        batch_size=3, isolators=True)
    nominal = analyze(system, harmonic, random)
    ps = mc.per_sample
    s = 7
    assert np.array_equal(ps["frequencies_hz"], np.broadcast_to(nominal.modal.frequencies_hz, (s, 6)))
    assert np.array_equal(ps["static_deflection_m"], np.broadcast_to(nominal.static.isolator_deflection_m, (s, 4, 3)))
    assert np.array_equal(ps["harmonic_acceleration_g"], np.broadcast_to(nominal.harmonic.acceleration_g, (s, 8, 2, 3)))
    assert np.array_equal(ps["harmonic_displacement_m"], np.broadcast_to(nominal.harmonic.displacement_m, (s, 8, 2, 3)))
    # the common grid is the nominal analysis' grid ...
    env = mc.psd_envelope
    assert np.array_equal(env.frequencies_hz, nominal.random.frequencies_hz)
    # ... and the partial-fraction |T|² agrees with the core's modal sum to rounding
    for key, ref in (("random_acceleration_grms", nominal.random.acceleration_grms),
                     ("random_displacement_rms_m", nominal.random.displacement_rms_m)):
        np.testing.assert_allclose(ps[key], np.broadcast_to(ref, (s, 2, 3)), rtol=1e-12, atol=0)
    # dynamic isolator deflections (relative motion): the core's values to rounding
    rms = nominal.random.isolator_deflection_rms_m
    np.testing.assert_allclose(ps["random_isolator_deflection_rms_m"], np.broadcast_to(rms, (s, 4, 3)), rtol=1e-12)
    np.testing.assert_allclose(ps["random_isolator_deflection_3sigma_m"], np.broadcast_to(3 * rms, (s, 4, 3)),
                               rtol=1e-12)
    amp = nominal.harmonic.isolator_deflection_m
    np.testing.assert_allclose(ps["harmonic_isolator_deflection_m"], np.broadcast_to(amp, (s, 8, 4, 3)), rtol=1e-13)
    np.testing.assert_allclose(ps["harmonic_isolator_deflection_sum_m"], np.broadcast_to(amp.sum(axis=0), (s, 4, 3)),
                               rtol=1e-13)
    for key, ref in (("random_isolator_deflection_rms_m", rms), ("harmonic_isolator_deflection_m", amp)):
        st = mc.stats[key]
        assert np.array_equal(st.nominal, ref) and st.count == s
        np.testing.assert_allclose(st.median, ref, rtol=1e-12)
    for curve in (env.acceleration_min_g2_per_hz, env.acceleration_median_g2_per_hz, env.acceleration_max_g2_per_hz,
                  env.nominal_acceleration_g2_per_hz):
        np.testing.assert_allclose(curve, nominal.random.acceleration_psd_g2_per_hz, rtol=1e-9,
                                   atol=1e-12 * nominal.random.acceleration_psd_g2_per_hz.max())
    np.testing.assert_allclose(env.displacement_max_m2_per_hz, nominal.random.displacement_psd_m2_per_hz, rtol=1e-9,
                               atol=1e-12 * nominal.random.displacement_psd_m2_per_hz.max())
    stats = mc.stats["frequencies_hz"]
    assert np.array_equal(stats.minimum, stats.maximum) and np.array_equal(stats.nominal, stats.median)
    assert mc.exceed_probability == {c.name: float(not c.ok) for c in mc.nominal_checks}


def test_same_seed_same_results_and_batch_size_does_not_matter(oh6a):
    system, harmonic, random, limits = oh6a
    settings = MonteCarloSettings(samples=150, seed=11, point_m=0.003)
    a = run_montecarlo(system, settings, harmonic, random, limits, keep_samples=True, batch_size=64)
    b = run_montecarlo(system, settings, harmonic, random, limits, keep_samples=True, batch_size=64)
    c = run_montecarlo(system, settings, harmonic, random, limits, keep_samples=True, batch_size=37)
    for other in (b, c):
        _same(a.per_sample, other.per_sample)
        _same(a.designs, other.designs)
        for key in a.stats:
            for field in ("minimum", "p5", "median", "p95", "maximum", "mean", "std"):
                assert np.array_equal(getattr(a.stats[key], field), getattr(other.stats[key], field)), (key, field)
        assert np.array_equal(a.psd_envelope.acceleration_max_g2_per_hz, other.psd_envelope.acceleration_max_g2_per_hz)
        assert np.array_equal(a.psd_envelope.acceleration_median_g2_per_hz,
                              other.psd_envelope.acceleration_median_g2_per_hz)
        assert a.exceed_probability == other.exceed_probability
    d = run_montecarlo(system, dataclasses.replace(settings, seed=12), harmonic, random, limits)
    assert not np.array_equal(a.per_sample["frequencies_hz"], d.per_sample["frequencies_hz"])


def test_a_shorter_run_is_a_prefix_of_a_longer_one(oh6a):
    system = oh6a[0]
    n = BLOCK_SAMPLES + 5  # crosses a block of deviates
    long = sample_designs(system, MonteCarloSettings(samples=n, seed=3))
    short = sample_designs(system, MonteCarloSettings(samples=40, seed=3))
    assert np.array_equal(long[0].stiffness_n_per_m[:40], short[0].stiffness_n_per_m)
    part = sample_designs(system, MonteCarloSettings(samples=n, seed=3), start=BLOCK_SAMPLES - 2, stop=n)
    assert np.array_equal(long[0].positions_m[BLOCK_SAMPLES - 2:], part[0].positions_m)


def test_deviations_follow_the_distribution(oh6a):
    system = oh6a[0]
    n = 4000
    for dist, sigma in (("uniform", 1 / math.sqrt(3)), ("normal", 1 / 3)):
        settings = MonteCarloSettings(samples=n, seed=5, distribution=dist, point_m=0.004)
        arrays, points = sample_designs(system, settings)
        base = system.arrays()
        u = (arrays.stiffness_n_per_m / base.stiffness_n_per_m - 1) / 0.10  # unit deviates
        eta = (arrays.loss_factor / base.loss_factor - 1) / 0.10
        pos = (arrays.positions_m - base.positions_m) / 0.002
        ang = (arrays.orientation_rad - base.orientation_rad) / math.radians(2)
        pts = (points[:, 1:] - system.point_positions_m) / 0.004
        assert np.all(points[:, 0] == 0)  # the CG is the frame origin: it does not move
        for x in (u, eta, pos, ang, pts):
            x = x.reshape(n, -1)
            # every column's mean is 0 within 4 standard errors, its spread as the distribution says
            assert np.all(np.abs(x.mean(axis=0)) < 4 * sigma / math.sqrt(n))
            assert np.all(np.abs(x.std(axis=0) / sigma - 1) < 0.06)
            if dist == "uniform":
                assert np.all(np.abs(x) <= 1)
        # the total stiffness, a linear quantity, averages to the nominal one within its standard error
        total = arrays.stiffness_n_per_m.sum(axis=(1, 2))
        se = total.std(ddof=1) / math.sqrt(n)
        assert abs(total.mean() - base.stiffness_n_per_m.sum()) < 4 * se
        assert total.std() == pytest.approx(0.10 * sigma * 10000 * math.sqrt(12), rel=0.06)


def test_mean_square_response_under_point_scatter_matches_its_exact_expectation(oh6a):
    # Only the lens position deviates: the body motion is that of the nominal design and the
    # lens mean square is a quadratic q(d) of the offset d, so E q = q(0) + sigma² Σ_k H_kk
    # with H_kk from central differences (exact for a quadratic).
    system, _, random, _ = oh6a
    e, n = 0.150, 2000  # large offsets make the quadratic term stand out of the sampling noise
    settings = MonteCarloSettings(samples=n, seed=2, **{**ZERO, "point_m": e})
    mc = run_montecarlo(system, settings, None, random, keep_samples=True)
    lens = system.points[0].position_m
    h = 0.004
    shifted = [lens + s * h * np.eye(3)[k] for k in range(3) for s in (1, -1)]
    points = type(system.points[0])
    probe = system.__class__(system.body, system.isolators, system.gravity_ms2,
                             (system.points[0],) + tuple(points(f"P{i}", p) for i, p in enumerate(shifted)))
    ref = analyze(probe, None, random).random
    ms = ref.acceleration_grms**2  # (1 + 1 + 6, 3): CG, Lens, shifts
    curvature = sum((ms[2 + 2 * k] + ms[3 + 2 * k] - 2 * ms[1]) / (2 * h * h) for k in range(3))
    expected = ms[1] + e * e / 3 * curvature
    samples = mc.per_sample["random_acceleration_grms"][:, 1] ** 2
    se = samples.std(axis=0, ddof=1) / math.sqrt(n)
    assert np.all(np.abs(samples.mean(axis=0) - expected) < 4 * se)
    # the scatter raises the mean square well beyond the noise: the test can tell a wrong spread
    assert np.all(curvature > 0) and np.all(expected - ms[1] > 8 * se)
    # the CG does not move: its response is the nominal one in every sample
    np.testing.assert_allclose(mc.per_sample["random_acceleration_grms"][:, 0], np.broadcast_to(np.sqrt(ms[0]), (n, 3)),
                               rtol=1e-12)


def test_samples_agree_with_the_core_random_response_on_the_same_grid(oh6a):
    system, harmonic, random, _ = oh6a
    for rnd in (random, RandomExcitation(random.psd, ("y",)), RandomExcitation(random.psd, ("x", "z"), "coherent")):
        settings = MonteCarloSettings(samples=6, seed=9, point_m=0.002)
        mc = run_montecarlo(system, settings, harmonic, rnd, keep_samples=True)
        arrays, points = sample_designs(system, settings)
        model = MountModel.build(arrays)
        core = model.random(points, rnd, mc.psd_envelope.frequencies_hz, isolators=False)
        np.testing.assert_allclose(mc.per_sample["random_acceleration_grms"], core.acceleration_grms, rtol=1e-10)
        np.testing.assert_allclose(mc.per_sample["random_displacement_rms_m"], core.displacement_rms_m, rtol=1e-10)
        np.testing.assert_allclose(mc.psd_samples, core.acceleration_psd_g2_per_hz, rtol=1e-8,
                                   atol=1e-12 * core.acceleration_psd_g2_per_hz.max())
        hc = model.harmonic(points, harmonic, isolators=False)
        assert np.array_equal(mc.per_sample["harmonic_acceleration_g"], hc.acceleration_g)
        assert not any(k.startswith(("random_isolator", "harmonic_isolator")) for k in mc.per_sample)  # off by default
        iso = run_montecarlo(system, settings, harmonic, rnd, keep_samples=True, isolators=True).per_sample
        core = model.random(points, rnd, mc.psd_envelope.frequencies_hz, isolators=True)
        np.testing.assert_allclose(iso["random_isolator_deflection_rms_m"], core.isolator_deflection_rms_m, rtol=1e-10)
        np.testing.assert_allclose(iso["harmonic_isolator_deflection_m"],
                                   model.harmonic(points, harmonic).isolator_deflection_m, rtol=1e-12)
        assert np.array_equal(iso["random_acceleration_grms"], mc.per_sample["random_acceleration_grms"])
        np.testing.assert_allclose(mc.psd_envelope.acceleration_max_g2_per_hz,
                                   core.acceleration_psd_g2_per_hz.max(axis=0), rtol=1e-8,
                                   atol=1e-12 * core.acceleration_psd_g2_per_hz.max())


def test_undamped_isolators_use_the_direct_path(oh6a):
    system = oh6a[0]
    undamped = system.with_isolators([dataclasses.replace(i, loss_factor=0.0) for i in system.isolators])
    random = RandomExcitation(AccelerationPsd([30.0, 300.0], [0.01, 0.01]))  # above the resonances
    mc = run_montecarlo(undamped, MonteCarloSettings(samples=3, **ZERO), None, random, keep_samples=True,
                        isolators=True)
    nominal = analyze(undamped, None, random)
    np.testing.assert_allclose(mc.per_sample["random_acceleration_grms"],
                               np.broadcast_to(nominal.random.acceleration_grms, (3, 2, 3)), rtol=1e-12)
    np.testing.assert_allclose(mc.per_sample["random_isolator_deflection_rms_m"],
                               np.broadcast_to(nominal.random.isolator_deflection_rms_m, (3, 4, 3)), rtol=1e-12)


def test_thesis_5_4_2_shape_first_frequency_within_a_few_percent(oh6a):
    system, harmonic, _, _ = oh6a
    settings = load_project(EXAMPLES_DIR / "oh6a_instrument_panel.isoproj").montecarlo_settings()
    assert (settings.samples, settings.stiffness_pct, settings.position_m) == (100, 10.0, 0.002)
    assert settings.orientation_rad == pytest.approx(math.radians(2))
    mc = run_montecarlo(system, settings, harmonic)
    f = mc.stats["frequencies_hz"]
    below, above = f.deviation_pct
    # thesis Table 5.45: first mode -2.5/+2.5 %, the others within 4.7 %; the §5.2 design
    # scatters a little more, every mode stays within a few percent, on both sides
    assert np.all((below > 0.5) & (below < 7)) and np.all((above > 0.5) & (above < 7))
    # static sag of the isolators scatters by about ±10 % (thesis Table 5.47: 7-12 %)
    s = mc.stats["static_deflection_m"]
    dev = np.abs(s.maximum[:, 1] - s.nominal[:, 1]) / np.abs(s.nominal[:, 1]) * 100
    assert np.all((dev > 3) & (dev < 20))
    # harmonic amplitudes at the first tone deviate by a few percent (thesis Table 5.48)
    a = mc.stats["harmonic_acceleration_g"]
    rel = a.maximum[0] / a.nominal[0] - 1
    assert np.all((rel > 0.005) & (rel < 0.15))


def test_exceed_probability_uses_the_limit_evaluation(oh6a):
    system, harmonic, random, _ = oh6a
    settings = MonteCarloSettings(samples=200, seed=4)
    probe = run_montecarlo(system, settings, harmonic)
    first = probe.per_sample["frequencies_hz"][:, 0]
    limit = float(np.median(first))
    rms_limit = 0.3
    mc = run_montecarlo(system, settings, harmonic, random,
                        Limits(stability_min_hz=limit, random_acceleration_grms=rms_limit, harmonic_acceleration_g=0.5),
                        keep_samples=True)
    assert mc.exceed_probability["stability_min_hz"] == pytest.approx(np.mean(first < limit - 1e-9 * limit))
    worst = mc.per_sample["random_acceleration_grms"].reshape(200, -1).max(axis=1)
    assert mc.exceed_probability["random_acceleration_grms"] == pytest.approx(np.mean(worst > rms_limit * (1 + 1e-9)))
    amp = mc.per_sample["harmonic_acceleration_g"].reshape(200, -1).max(axis=1)
    assert mc.exceed_probability["harmonic_acceleration_g"] == pytest.approx(np.mean(amp > 0.5 * (1 + 1e-9)))
    assert 0 < mc.exceed_probability["harmonic_acceleration_g"] < 1
    check = next(c for c in mc.limit_checks if c.name == "random_acceleration_grms")
    assert check.value.shape == (200,) and np.array_equal(check.value, worst)
    assert {c.name for c in mc.nominal_checks} == set(mc.exceed_probability)


def test_psd_envelope_limit_probability(oh6a):
    system, _, random, _ = oh6a
    nominal = analyze(system, None, random).random
    level = float(nominal.acceleration_psd_g2_per_hz.max())
    envelope = AccelerationPsd([random.psd.f_min, random.psd.f_max], [level, level])
    mc = run_montecarlo(system, MonteCarloSettings(samples=60, seed=1), None, random, Limits(psd_envelope=envelope))
    p = mc.exceed_probability["psd_envelope_g2_per_hz"]
    assert 0 < p < 1
    peak = mc.psd_envelope.acceleration_max_g2_per_hz.max()
    assert peak > level  # some sample exceeds the nominal peak, so some probability is expected


def test_cancel_keeps_what_is_done(oh6a):
    system, harmonic, random, limits = oh6a
    settings = MonteCarloSettings(samples=300, seed=8)
    full = run_montecarlo(system, settings, harmonic, random, limits, keep_samples=True, batch_size=50)
    token = CancelToken()
    seen = []

    def progress(fraction, message):
        seen.append((fraction, message))
        if message.startswith("samples 100/"):
            token.cancel()

    with pytest.raises(Cancelled) as info:
        run_montecarlo(system, settings, harmonic, random, limits, progress=progress, cancel=token,
                       keep_samples=True, batch_size=50)
    part = info.value.partial
    assert part.samples == 100 and part.requested == 300 and not part.complete
    for key in part.per_sample:
        assert np.array_equal(part.per_sample[key], full.per_sample[key][:100])
    assert part.stats["frequencies_hz"].count == 100
    assert np.array_equal(part.stats["frequencies_hz"].maximum, full.per_sample["frequencies_hz"][:100].max(axis=0))
    assert part.psd_envelope is not None and np.all(np.isfinite(part.psd_envelope.acceleration_max_g2_per_hz))
    fractions = [f for f, _ in seen]
    assert fractions == sorted(fractions) and 0 < fractions[-1] < 1
    # cancelled before anything: an empty partial result
    token2 = CancelToken()
    token2.cancel()
    with pytest.raises(Cancelled) as info:
        run_montecarlo(system, settings, harmonic, random, cancel=token2)
    assert info.value.partial.samples == 0 and info.value.partial.stats["frequencies_hz"].count == 0


def test_progress_reaches_one(oh6a):
    system, harmonic, random, _ = oh6a
    seen = []
    run_montecarlo(system, MonteCarloSettings(samples=40), harmonic, random, progress=lambda f, m: seen.append(f),
                   batch_size=16)
    assert seen[0] == 0.0 and seen[-1] == 1.0 and seen == sorted(seen)


def test_unphysical_samples_are_excluded_and_count_as_violations(oh6a):
    system, harmonic, _, _ = oh6a
    # normal deviates with a 99 % bound (3 sigma) drive some spring stiffness below zero
    settings = MonteCarloSettings(samples=600, seed=1, stiffness_pct=99.0, distribution="normal")
    mc = run_montecarlo(system, settings, harmonic, None, Limits(harmonic_acceleration_g=100.0), keep_samples=True)
    arrays, _ = sample_designs(system, settings)
    bad = np.any(arrays.stiffness_n_per_m <= 0, axis=(1, 2))
    assert bad.any() and np.all(~mc.valid[bad])
    assert mc.stats["frequencies_hz"].count == mc.valid.sum() < 600
    assert np.all(np.isnan(mc.per_sample["harmonic_acceleration_g"][~mc.valid]))
    assert mc.exceed_probability["harmonic_acceleration_g"] == pytest.approx(np.mean(~mc.valid))


def test_without_excitation_only_modes_and_sag():
    project = load_project(EXAMPLES_DIR / "thesis_ch3_inclined.isoproj")
    mc = run_montecarlo(project.system(), MonteCarloSettings(samples=20), keep_samples=True)
    assert set(mc.stats) == {"frequencies_hz", "static_deflection_m", "static_rotation_rad"}
    assert mc.psd_envelope is None and mc.tone_frequencies_hz is None and mc.limit_checks == []


def test_harmonic_per_axis_excitation(oh6a):
    system = oh6a[0]
    harmonic = HarmonicExcitation((Tone(15.0, 0.9),), ("y",))
    mc = run_montecarlo(system, MonteCarloSettings(samples=10, **ZERO), harmonic)
    assert np.array_equal(mc.stats["harmonic_displacement_m"].median, analyze(system, harmonic).harmonic.displacement_m)


@pytest.mark.parametrize(
    "kwargs, match",
    [(dict(samples=0), "montecarlo.samples: expected at least 1"),
     (dict(samples=2.5), "montecarlo.samples: expected a whole number"),
     (dict(seed=-1), "montecarlo.seed"),
     (dict(stiffness_pct=100), "montecarlo.stiffness_pct: expected less than 100"),
     (dict(loss_factor_pct=-1), "montecarlo.loss_factor_pct: expected a non-negative number"),
     (dict(position_m=math.nan), "montecarlo.position_m"),
     (dict(distribution="gaussian"), "montecarlo.distribution: expected 'uniform' or 'normal'")],
)
def test_bad_settings_name_the_field(kwargs, match):
    with pytest.raises(ModelError, match=match):
        MonteCarloSettings(**kwargs)


def test_bad_batch_size(oh6a):
    with pytest.raises(ModelError, match="batch_size"):
        run_montecarlo(oh6a[0], MonteCarloSettings(samples=2), batch_size=0)


def test_reusing_the_first_pass_changes_nothing(oh6a, monkeypatch):
    import isolab.core.montecarlo as mc_module

    system, harmonic, random, limits = oh6a
    settings = MonteCarloSettings(samples=90, seed=21)
    kept = run_montecarlo(system, settings, harmonic, random, limits, keep_samples=True, batch_size=32)
    monkeypatch.setattr(mc_module.driver, "_REUSE_BUDGET_BYTES", 0)
    again = run_montecarlo(system, settings, harmonic, random, limits, keep_samples=True, batch_size=32)
    _same(kept.per_sample, again.per_sample)
    assert np.array_equal(kept.psd_samples, again.psd_samples)


def test_isolator_deflection_statistics(oh6a):
    system, harmonic, random, _ = oh6a
    settings = MonteCarloSettings(samples=120, seed=6)
    mc = run_montecarlo(system, settings, harmonic, random, keep_samples=True, isolators=True, batch_size=50)
    shapes = {"random_isolator_deflection_rms_m": (4, 3), "random_isolator_deflection_3sigma_m": (4, 3),
              "harmonic_isolator_deflection_m": (8, 4, 3), "harmonic_isolator_deflection_sum_m": (4, 3)}
    for key, shape in shapes.items():
        v = mc.per_sample[key]
        assert v.shape == (120,) + shape and np.all(v > 0)
        st = mc.stats[key]
        assert st.count == 120 and st.minimum.shape == shape
        assert np.all(st.minimum <= st.p5) and np.all(st.p5 <= st.median) and np.all(st.median <= st.p95)
        assert np.all(st.p95 <= st.maximum)
        assert np.array_equal(st.maximum, v.max(axis=0)) and np.array_equal(st.median, np.median(v, axis=0))
        # the deviations spread the deflections around the nominal design
        assert np.all(st.minimum < st.nominal) and np.all(st.nominal < st.maximum)
    np.testing.assert_allclose(mc.per_sample["random_isolator_deflection_3sigma_m"],
                               3 * mc.per_sample["random_isolator_deflection_rms_m"], rtol=1e-15)
    np.testing.assert_allclose(mc.per_sample["harmonic_isolator_deflection_sum_m"],
                               mc.per_sample["harmonic_isolator_deflection_m"].sum(axis=1), rtol=1e-15)
