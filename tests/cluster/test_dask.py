"""Scale-out on Dask (SPEC §10): a local cluster on the loopback interface gives the
in-process results bit for bit; progress, cancel and bad addresses behave."""

import json
import subprocess
import sys
import time

import numpy as np
import pytest

from isolab.cli import main
from isolab.core import executor as executor_module
from isolab.core.cancel import CancelToken
from isolab.core.errors import Cancelled
from isolab.core.executor import ClusterError, DaskExecutor, InProcessExecutor, executor_for
from isolab.core.montecarlo import run_montecarlo
from isolab.io import EXAMPLES_DIR, load_project, save_project
from isolab.optim import OptimizationProblem, SolverSettings, objective, optimize

distributed = pytest.importorskip("distributed")

HELI = EXAMPLES_DIR / "oh6a_helicopter_sine_on_random.isoproj"
CASE3 = EXAMPLES_DIR / "thesis_case3_individual_fixed.isoproj"
CASE8 = EXAMPLES_DIR / "thesis_case8_continuous_free.isoproj"

#: nothing listens here (port 1 is reserved): connecting is refused
DEAD = "tcp://127.0.0.1:1"


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None, silence_logs=40) as local:
        yield local


@pytest.fixture(scope="module")
def dask_executor(cluster):
    with DaskExecutor(cluster.scheduler_address, where="test") as ex:
        yield ex


def _mc(executor=None, **kw):
    project = load_project(HELI)
    settings = project.montecarlo_settings(samples=kw.pop("samples", 1300), seed=kw.pop("seed", 7))
    return run_montecarlo(project.system(), settings, project.harmonic(), project.random(), project.limits(),
                          isolators=True, executor=executor, **kw)


def _same_montecarlo(a, b):
    assert a.samples == b.samples and a.complete == b.complete
    assert np.array_equal(a.valid, b.valid) and np.array_equal(a.sample_index, b.sample_index)
    assert a.stats.keys() == b.stats.keys()
    for key in a.stats:
        for field in ("minimum", "p5", "median", "p95", "maximum", "mean", "std"):
            assert np.array_equal(getattr(a.stats[key], field), getattr(b.stats[key], field), equal_nan=True), (key,
                                                                                                               field)
    assert a.exceed_probability == b.exceed_probability
    for name in a.limit_stats:
        assert np.array_equal(a.limit_stats[name].p95, b.limit_stats[name].p95, equal_nan=True)
    for key in a.per_sample:
        assert np.array_equal(a.per_sample[key], b.per_sample[key], equal_nan=True), key
    ea, eb = a.psd_envelope, b.psd_envelope
    assert np.array_equal(ea.frequencies_hz, eb.frequencies_hz)
    for field in ("acceleration_min_g2_per_hz", "acceleration_median_g2_per_hz", "acceleration_max_g2_per_hz"):
        assert np.array_equal(getattr(ea, field), getattr(eb, field)), field
    assert ea.median_samples == eb.median_samples


@pytest.mark.parametrize("kw", [{}, {"keep_samples": True, "samples": 600},
                                {"memory_budget_bytes": 4 * 2**20, "samples": 1100}],
                         ids=["exact", "keep_samples", "reservoir"])
def test_montecarlo_on_the_cluster_equals_in_process(dask_executor, kw):
    here = _mc(**dict(kw))
    there = _mc(dask_executor, **dict(kw))
    _same_montecarlo(here, there)
    if "memory_budget_bytes" in kw:
        assert there.percentile_method == "reservoir"
    if kw.get("keep_samples"):
        for key in here.designs:
            assert np.array_equal(here.designs[key], there.designs[key])


def _pair_sum(context, item):
    return context[0] + context[1] * item


def test_contexts_of_any_type_are_sent_whole(dask_executor):
    assert list(dask_executor.map(_pair_sum, (1, 10), [1, 2, 3])) == [11, 21, 31]
    assert list(dask_executor.map(_pair_sum, [2, 100], [1, 2])) == [102, 202]
    assert list(dask_executor.map(_pair_sum, {0: 5, 1: 1}, [7])) == [12]


def test_montecarlo_progress_and_cancel_on_the_cluster(dask_executor):
    calls = []
    token = CancelToken()

    def progress(fraction, message):
        calls.append(fraction)
        if message.startswith("samples"):
            token.cancel()  # Stop after the first merged block of the second pass

    t0 = time.perf_counter()
    with pytest.raises(Cancelled) as info:
        _mc(dask_executor, samples=2500, progress=progress, cancel=token)
    partial = info.value.partial
    assert time.perf_counter() - t0 < 30
    assert not partial.complete and 0 < partial.samples < 2500
    assert calls == sorted(calls) and 0.15 <= calls[-1] < 1.0
    # the samples merged so far are the in-process run's first samples
    here = _mc(samples=2500)
    assert np.array_equal(partial.valid, here.valid[: partial.samples])
    # the cluster is free again: a full run works at once
    _same_montecarlo(_mc(samples=300), _mc(dask_executor, samples=300))


def test_cancel_in_the_first_pass_gives_an_empty_partial(dask_executor):
    token = CancelToken()
    token.cancel()
    with pytest.raises(Cancelled) as info:
        _mc(dask_executor, samples=2000, cancel=token)
    assert info.value.partial.samples == 0 and not info.value.partial.complete


def _settings(**kw):
    return SolverSettings(seed=3, population=16, generations=6, stall_generations=6, time_limit_s=600.0,
                          polish_starts=1, **kw)


class _Counting:
    """An executor that counts the blocks it maps."""

    def __init__(self, inner):
        self.inner, self.blocks = inner, 0
        self.slots, self.remote = inner.slots, inner.remote

    def map(self, fn, context, items, *, cancel=None):
        items = list(items)
        self.blocks += len(items)
        return self.inner.map(fn, context, items, cancel=cancel)


def test_optimization_on_the_cluster_equals_in_process(dask_executor, monkeypatch):
    monkeypatch.setattr(objective, "CHUNK_SYSTEMS", 8)  # populations of 16 in two chunks
    problem = OptimizationProblem.from_project(load_project(CASE3))
    assert problem.random is not None  # the populations' random-analysis grids are planned whole
    here = optimize(problem, _settings())
    counting = _Counting(dask_executor)
    there = optimize(problem, _settings(), executor=counting)
    assert counting.blocks > 20
    assert np.array_equal(here.x, there.x)
    assert here.objective == there.objective and here.evaluations == there.evaluations
    assert [h["best_score"] for h in here.history] == [h["best_score"] for h in there.history]
    # threads in this process chunk the same way: also the same
    with InProcessExecutor(2) as threads:
        assert np.array_equal(optimize(problem, _settings(), executor=threads).x, here.x)


def test_optimization_stops_on_the_cluster(dask_executor, monkeypatch):
    monkeypatch.setattr(objective, "CHUNK_SYSTEMS", 8)
    problem = OptimizationProblem.from_project(load_project(CASE8))
    token = CancelToken()
    seen = []

    def on_best(snapshot):
        seen.append(snapshot)
        token.cancel()

    result = optimize(problem, SolverSettings(seed=1, population=16, generations=200, time_limit_s=600.0),
                      executor=dask_executor, cancel=token, on_best=on_best)
    assert result.cancelled and seen and result.nit < 200


def test_cli_scheduler_option_gives_the_in_process_json(cluster, tmp_path, capsys):
    here, there = tmp_path / "here.json", tmp_path / "there.json"
    assert main(["montecarlo", str(HELI), "--samples", "300", "--seed", "4", "--json", str(here), "--quiet"]) == 0
    assert main(["montecarlo", str(HELI), "--samples", "300", "--seed", "4", "--json", str(there), "--quiet",
                 "--scheduler", cluster.scheduler_address]) == 0
    a, b = _timeless(json.loads(here.read_text())), _timeless(json.loads(there.read_text()))
    assert a == b


def _timeless(data):
    """The JSON without wall times."""
    if isinstance(data, dict):
        return {k: _timeless(v) for k, v in data.items() if "elapsed" not in k}
    if isinstance(data, list):
        return [_timeless(v) for v in data]
    return data


# --------------------------------------------------------------------------- bad addresses


@pytest.fixture
def short_timeout(monkeypatch):
    monkeypatch.setattr(executor_module, "CONNECT_TIMEOUT_S", 1.0)


@pytest.mark.parametrize("command", ["montecarlo", "optimize"])
def test_unreachable_scheduler_exits_2_quickly(command, short_timeout, capsys):
    project = HELI if command == "montecarlo" else CASE8
    t0 = time.perf_counter()
    assert main([command, str(project), "--quiet", "--scheduler", DEAD]) == 2
    assert time.perf_counter() - t0 < 8
    err = capsys.readouterr().err
    assert "--scheduler" in err and "cannot reach the Dask scheduler" in err and "Traceback" not in err


@pytest.mark.parametrize("address", ["localhost:8786", "tcp://", "http://host:8786", "tcp://:8786"])
def test_malformed_scheduler_address_exits_2(address, capsys):
    assert main(["montecarlo", str(HELI), "--quiet", "--scheduler", address]) == 2
    assert "--scheduler: expected a scheduler address like tcp://host:8786" in capsys.readouterr().err


def test_project_scheduler_settings_are_named(short_timeout, tmp_path, capsys):
    model = load_project(CASE8).model
    data = model.model_dump(mode="python", exclude_none=True)
    data["montecarlo"] = {"samples": 50, "scheduler": DEAD}
    data["optimization"]["settings"]["scheduler"] = DEAD
    from isolab.io.project import Project  # noqa: F401 - the loader validates the file
    from isolab.io.schema import ProjectModel

    path = tmp_path / "cluster.isoproj"
    save_project(ProjectModel.model_validate(data), path)
    assert main(["montecarlo", str(path), "--quiet"]) == 2
    assert "montecarlo.scheduler: cannot reach" in capsys.readouterr().err
    assert main(["optimize", str(path), "--quiet"]) == 2
    assert "optimization.settings.scheduler: cannot reach" in capsys.readouterr().err
    bad = tmp_path / "bad.isoproj"
    bad.write_text(path.read_text().replace(DEAD, "nowhere", 1))
    assert main(["montecarlo", str(bad), "--quiet"]) == 2
    assert "scheduler" in capsys.readouterr().err


def test_missing_dask_is_a_clear_message(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed -> ImportError
    with pytest.raises(ClusterError, match=r"--scheduler: .*pip install 'isolab\[cluster\]'"):
        executor_for("tcp://127.0.0.1:8786", where="--scheduler")
    assert isinstance(executor_for(None, where="--scheduler"), InProcessExecutor)


def test_isolab_does_not_import_dask():
    code = ("import sys, isolab.core, isolab.core.montecarlo, isolab.optim, isolab.cli, isolab.cli.montecarlo, "
            "isolab.cli.optimize; print('distributed' in sys.modules or 'dask' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_robust_optimization_on_the_cluster_equals_in_process(dask_executor, monkeypatch):
    """Robust populations (every design x the same samples) and the fresh-sample check on the cluster."""
    monkeypatch.setattr(objective, "CHUNK_SYSTEMS", 64)  # 4 designs x 16 samples per chunk
    from isolab.io import parse_project

    data = load_project(CASE3).model.model_dump(mode="python", exclude_none=True)
    data["optimization"]["robust"] = {"samples": 16, "statistic": "mean_plus_3sigma", "max_violation_probability": 0.1,
                                      "check_samples": 256}
    problem = OptimizationProblem.from_project(parse_project(data))
    settings = SolverSettings(seed=2, population=10, generations=3, stall_generations=3, time_limit_s=600.0,
                              polish=False)
    here = optimize(problem, settings)
    counting = _Counting(dask_executor)
    there = optimize(problem, settings, executor=counting)
    assert counting.blocks > 10
    assert np.array_equal(here.x, there.x) and here.objective == there.objective
    assert here.robust == there.robust and here.robust["check_samples"] == 256


def test_a_trade_off_front_on_the_cluster_uses_one_connection_and_equals_in_process(cluster, monkeypatch):
    """Every point of the front is its own optimization; on the cluster they share one client."""
    from dataclasses import replace

    from isolab.optim import pareto

    monkeypatch.setattr(objective, "CHUNK_SYSTEMS", 8)
    project = load_project(EXAMPLES_DIR / "thesis_case1_single_fixed.isoproj")
    data = project.model.model_dump(mode="python", exclude_none=True)
    data["optimization"]["pareto"] = {"second": "static_deflection_mm", "points": 3}
    project = project.with_model(type(project.model).model_validate(data))
    problem = OptimizationProblem.from_project(project)
    front_settings = pareto.ParetoSettings.from_project(project)
    settings = SolverSettings(seed=1, population=10, generations=8, stall_generations=8, time_limit_s=600.0,
                              polish_starts=1)
    here = pareto.pareto_front(problem, settings, front_settings)
    opened = []
    real = pareto.executor_for

    def counting(address, **kw):
        opened.append(address)
        return real(address, **kw)

    monkeypatch.setattr(pareto, "executor_for", counting)
    there = pareto.pareto_front(problem, replace(settings, scheduler=cluster.scheduler_address), front_settings)
    assert opened == [cluster.scheduler_address]
    assert [(p.objective, p.second) for p in here.points] == [(p.objective, p.second) for p in there.points]
