"""Scale-out benchmark: wall time in-process against a 2-worker local Dask cluster.

Starts ``distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True)`` on
127.0.0.1 and times, each in this process and on the cluster (best of ``--repeat``, the
cluster warmed up first; every cluster result is checked to equal the in-process one):

1. Monte Carlo of the OH-6A helicopter example (sine on random, isolator deflections);
2. optimization of thesis Case 8 (continuous location, 20 variables): the global search
   with a large population (no polish), and the whole method (global + polish);
3. robust optimization (``optimization.robust``, issue 14 item 2) when the project
   schema has it; else it says so;
4. the cost of one round trip (a trivial block) on the cluster.

BLAS runs single-threaded (OPENBLAS_NUM_THREADS=1, set here before numpy loads), in this
process and on the workers. The machine is shared: a 2-worker cluster can at best halve
the time on 2 free cores. Not a test.

    .venv/bin/python bench/bench_cluster.py [--samples N] [--population P] [--repeat R] [--quick]
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402


def _best(fn, repeat):
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def _row(what, here, there, same):
    speed = here / there if there > 0 else float("nan")
    print(f"| {what} | {here:.2f} | {there:.2f} | {speed:.2f} | {'yes' if same else 'NO'} |")


def _same_mc(a, b):
    return all(np.array_equal(getattr(a.stats[k], f), getattr(b.stats[k], f), equal_nan=True)
               for k in a.stats for f in ("minimum", "median", "maximum", "mean", "std")) and \
        a.exceed_probability == b.exceed_probability


def _noop(context, item):
    return item


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=20000, help="Monte Carlo samples")
    ap.add_argument("--population", type=int, default=1024,
                    help="population of the global-search timing (chunks of CHUNK_SYSTEMS = 512 designs)")
    ap.add_argument("--generations", type=int, default=6, help="generations of the optimization timings")
    ap.add_argument("--repeat", type=int, default=2, help="timed runs of each; the best is reported")
    ap.add_argument("--quick", action="store_true", help="small sizes (a smoke run)")
    args = ap.parse_args(argv)
    if args.quick:
        args.samples, args.population, args.generations, args.repeat = 2000, 300, 3, 1

    from distributed import LocalCluster

    from isolab.core.executor import DaskExecutor
    from isolab.core.montecarlo import run_montecarlo
    from isolab.io import EXAMPLES_DIR, load_project
    from isolab.optim import OptimizationProblem, SolverSettings, optimize

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                           dashboard_address=None, silence_logs=40)
    try:
        with DaskExecutor(cluster.scheduler_address, where="bench") as ex:
            print(f"cluster: {cluster.scheduler_address}, {ex.slots} worker threads; "
                  f"this machine: {os.cpu_count()} cores; OPENBLAS_NUM_THREADS=1\n")
            print("| run | in-process [s] | 2-worker cluster [s] | speed-up | same result |")
            print("|---|---|---|---|---|")

            # ---------------------------------------------------------------- Monte Carlo
            heli = load_project(EXAMPLES_DIR / "oh6a_helicopter_sine_on_random.isoproj")
            settings = heli.montecarlo_settings(samples=args.samples, seed=1)
            inputs = (heli.system(), settings, heli.harmonic(), heli.random(), heli.limits())

            def mc(executor=None):
                return run_montecarlo(*inputs, isolators=True, executor=executor)

            run_montecarlo(*inputs[:1], heli.montecarlo_settings(samples=300, seed=1), *inputs[2:], executor=ex)
            here_t, here = _best(mc, args.repeat)
            there_t, there = _best(lambda: mc(ex), args.repeat)
            _row(f"Monte Carlo, OH-6A sine on random, {args.samples} samples", here_t, there_t, _same_mc(here, there))

            # ---------------------------------------------------------------- optimization
            problem = OptimizationProblem.from_project(load_project(EXAMPLES_DIR / "thesis_case8_continuous_free.isoproj"))
            for label, kw in ((f"Case 8 global search, population {args.population}, {args.generations} generations",
                               dict(population=args.population, polish=False)),
                              (f"Case 8 whole method, population 30, {args.generations} generations",
                               dict(population=30, polish=True, polish_starts=2))):
                s = SolverSettings(seed=1, generations=args.generations, stall_generations=args.generations,
                                   time_limit_s=3600.0, **kw)
                here_t, a = _best(lambda: optimize(problem, s), args.repeat)
                there_t, b = _best(lambda: optimize(problem, s, executor=ex), args.repeat)
                _row(f"{label} ({a.evaluations} designs)", here_t, there_t,
                     np.array_equal(a.x, b.x) and a.objective == b.objective)

            # ---------------------------------------------------------------- robust optimization
            from isolab.io.schema import OptimizationModel

            if "robust" in OptimizationModel.model_fields:
                _robust(problem_path=EXAMPLES_DIR / "thesis_case3_individual_fixed.isoproj", ex=ex, args=args)
            else:
                print("| robust optimization | - | - | - | not in this build yet (issue 14 item 2) |")

            # ---------------------------------------------------------------- round trip
            n = 200
            t0 = time.perf_counter()
            for i in range(n):
                list(ex.map(_noop, None, [i]))
            print(f"\none round trip of a trivial block on the cluster: {(time.perf_counter() - t0) / n * 1e3:.1f} ms")
    finally:
        cluster.close()


def _robust(problem_path, ex, args):
    """Robust optimization of a thesis case in-process and on the cluster (once item 2 is in)."""
    from isolab.io import load_project
    from isolab.optim import OptimizationProblem, SolverSettings, optimize

    project = load_project(problem_path)
    data = project.model.model_dump(mode="python", exclude_none=True)
    data["optimization"]["robust"] = {"samples": 64, "statistic": "mean_plus_3sigma", "check_samples": 1000}
    from isolab.io import parse_project

    problem = OptimizationProblem.from_project(parse_project(data))
    s = SolverSettings(seed=1, population=30, generations=args.generations, stall_generations=args.generations,
                       time_limit_s=3600.0, polish=False)
    here_t, a = _best(lambda: optimize(problem, s), args.repeat)
    there_t, b = _best(lambda: optimize(problem, s, executor=ex), args.repeat)
    _row(f"robust Case 3, 64 samples, population 30, {args.generations} generations, no polish "
         f"({a.evaluations} designs x 64 samples + 1000-sample check)", here_t, there_t,
         np.array_equal(a.x, b.x) and a.objective == b.objective)


if __name__ == "__main__":
    main()
