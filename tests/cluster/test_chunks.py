"""Chunked population evaluation (the optimizer's blocks on an executor): a batch is planned
whole (random-analysis grids, frequency groups) and cut into fixed chunks, so it scores the
same wherever the chunks run, and like one evaluation to rounding."""

import numpy as np
import pytest

from isolab.core.executor import InProcessExecutor, split_evenly
from isolab.io import EXAMPLES_DIR, load_project, parse_project
from isolab.optim import OptimizationProblem
from isolab.optim import objective
from isolab.optim.objective import CHUNK_SYSTEMS, Evaluator

CASE8 = EXAMPLES_DIR / "thesis_case8_continuous_free.isoproj"
NEOPRENE = EXAMPLES_DIR / "oh6a_neoprene_temperatures.isoproj"


def _temperatures_problem():
    """The neoprene example (three operating temperatures) with its orientation free, under
    the thesis' random vibration."""
    text = NEOPRENE.read_text()
    data = load_project(NEOPRENE).model.model_dump(mode="python", exclude_none=True)
    thesis = load_project(CASE8).model.model_dump(mode="python", exclude_none=True)
    data["excitation"]["random"] = thesis["excitation"]["random"]
    data["optimization"] = {"variables": {"orientation_deg": [-30, 30]},
                            "limits": {"static_deflection_mm": 3.0}}
    assert "temperatures_c" in text
    return OptimizationProblem.from_project(parse_project(data))


def _same(a, b):
    for field in ("X", "objective", "stable", "penalties", "violation", "score"):
        assert np.array_equal(getattr(a, field), getattr(b, field)), field
    assert a.grid_size == b.grid_size
    for c, d in zip(a.checks, b.checks, strict=True):
        assert c.name == d.name and np.array_equal(c.value, d.value)


def _close(a, b):
    for field in ("objective", "score"):
        x, y = getattr(a, field), getattr(b, field)
        assert np.allclose(x, y, rtol=1e-12, atol=0) and np.array_equal(np.isfinite(x), np.isfinite(y)), field


@pytest.mark.parametrize("max_grid", [None, 60], ids=["one-grid", "frequency-groups"])
def test_chunks_score_the_same_on_threads_and_like_one_evaluation(max_grid, monkeypatch):
    problem = OptimizationProblem.from_project(load_project(CASE8))
    rng = np.random.default_rng(5)
    S = CHUNK_SYSTEMS + 44  # two chunks
    X = problem.lower + rng.random((S, problem.size)) * (problem.upper - problem.lower)
    serial = Evaluator(problem, max_grid=max_grid).evaluate(X)
    with InProcessExecutor(3) as threads:
        chunked = Evaluator(problem, max_grid=max_grid, executor=threads)
        _same(serial, chunked.evaluate(X))
        # a fixed grid (the polish's) too
        grid = Evaluator(problem).grid_for(X[:1], density=1.0)
        _same(Evaluator(problem).evaluate(X, grid=grid), chunked.evaluate(X, grid=grid))
    # one evaluation of the whole batch: the same to rounding
    monkeypatch.setattr(objective, "CHUNK_SYSTEMS", 10 * S)
    _close(serial, Evaluator(problem, max_grid=max_grid).evaluate(X))


def test_chunks_at_several_temperatures():
    problem = _temperatures_problem()
    assert len(problem.temperatures_c) == 3
    rng = np.random.default_rng(1)
    X = problem.lower + rng.random((CHUNK_SYSTEMS + 20, problem.size)) * (problem.upper - problem.lower)
    with InProcessExecutor(2) as threads:
        _same(Evaluator(problem).evaluate(X), Evaluator(problem, executor=threads).evaluate(X))


def test_split_evenly():
    assert [list(r) for r in split_evenly(7, 3)] == [[0, 1, 2], [3, 4], [5, 6]]
    assert [list(r) for r in split_evenly(2, 5)] == [[0], [1]]


def test_montecarlo_on_threads_equals_one_after_the_other():
    """Blocks computed ahead (their results wait while the next block runs) keep their own arrays."""
    from isolab.core.montecarlo import run_montecarlo

    project = load_project(EXAMPLES_DIR / "oh6a_helicopter_sine_on_random.isoproj")
    settings = project.montecarlo_settings(samples=1200, seed=2)
    inputs = (project.system(), settings, project.harmonic(), project.random(), project.limits())
    one = run_montecarlo(*inputs, isolators=True)
    with InProcessExecutor(2) as threads:
        two = run_montecarlo(*inputs, isolators=True, executor=threads)
    for key in one.stats:
        assert np.array_equal(one.stats[key].median, two.stats[key].median, equal_nan=True), key
    for field in ("acceleration_min_g2_per_hz", "acceleration_median_g2_per_hz", "acceleration_max_g2_per_hz"):
        assert np.array_equal(getattr(one.psd_envelope, field), getattr(two.psd_envelope, field)), field


@pytest.mark.parametrize("max_grid", [None, 60], ids=["one-grid", "frequency-groups"])
def test_chunks_reuse_the_planned_modes_and_score_as_if_they_computed_them(max_grid, monkeypatch):
    """Robust Case 1 (every design over 64 samples): the matrices and modes that planned the grid go
    to the chunks, which then compute only the receptance; the scores are those of chunks that
    assemble and decompose their systems themselves, bit for bit."""
    from isolab.core.analysis import MountModel

    project = load_project(EXAMPLES_DIR / "thesis_case1_single_fixed.isoproj")
    data = project.model.model_dump(mode="python", exclude_none=True)
    data["optimization"]["robust"] = {"samples": 64, "statistic": "mean_plus_3sigma",
                                      "max_violation_probability": 0.05}
    problem = OptimizationProblem.from_project(project.with_model(type(project.model).model_validate(data)))
    rng = np.random.default_rng(3)
    X = problem.lower + rng.random((11, problem.size)) * (problem.upper - problem.lower)
    builds = []
    build = MountModel.build.__func__
    monkeypatch.setattr(MountModel, "build", classmethod(lambda cls, arrays, receptance=True: (
        builds.append(arrays.positions_m.shape[0]), build(cls, arrays, receptance))[1]))
    original = objective._evaluate_chunk
    in_chunks = []

    def counted(evaluator, item):
        before = len(builds)
        try:
            return original(evaluator, item)
        finally:
            in_chunks.append(len(builds) - before)

    monkeypatch.setattr(objective, "_evaluate_chunk", counted)
    monkeypatch.setattr(objective, "CHUNK_SYSTEMS", 256)  # 4 designs x 64 samples per chunk
    ev = Evaluator(problem, max_grid=max_grid)
    planned = ev.evaluate(X)
    assert ev.chunk_designs < 11 and len(in_chunks) >= 3
    assert builds[0] == 11 * 64 and in_chunks == [0] * len(in_chunks)  # the planning builds, no chunk

    def rebuilt(evaluator, item):
        k, Xc, grid, density, modes = item
        assert modes is not None
        return original(evaluator, (k, Xc, grid, density, None))

    monkeypatch.setattr(objective, "_evaluate_chunk", rebuilt)
    _same(planned, Evaluator(problem, max_grid=max_grid).evaluate(X))
