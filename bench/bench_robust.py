"""Benchmark: sample x design evaluations per second inside robust optimization (issue 14).

Run: OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/bench_robust.py [--case 1] [--samples 64] [--population 30]
     [--time-limit S] [--workers N]

A thesis case (examples/thesis_case<N>_*.isoproj) with ``optimization.robust`` added
(samples M, mean + 3 sigma, 5 %) is optimised; every evaluation of a population of S
designs is one batched call on S x M deviated systems (common random numbers). Printed:
the timing of single population evaluations (S x M systems / wall time) and, for the
whole optimization, evaluations of designs x samples per second of wall time. Not a
test; the figures depend on what else the machine is doing.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from isolab.io import EXAMPLES_DIR, load_project
from isolab.optim import OptimizationProblem, SolverSettings, optimize
from isolab.optim.objective import Evaluator


def case_path(n):
    (path,) = EXAMPLES_DIR.glob(f"thesis_case{n}_*.isoproj")
    return path


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", type=int, default=1)
    ap.add_argument("--samples", type=int, default=64)
    ap.add_argument("--population", type=int, default=30)
    ap.add_argument("--time-limit", type=float, default=30.0)
    ap.add_argument("--workers", type=int, default=1)
    args = ap.parse_args(argv)
    project = load_project(case_path(args.case))
    data = project.model.model_dump(mode="python", exclude_none=True)
    data["optimization"]["robust"] = {"samples": args.samples, "statistic": "mean_plus_3sigma",
                                      "max_violation_probability": 0.05, "check_samples": 1000}
    project = project.with_model(type(project.model).model_validate(data))
    problem = OptimizationProblem.from_project(project)
    rng = np.random.default_rng(1)
    X = problem.lower + rng.random((args.population, problem.size)) * (problem.upper - problem.lower)
    ev = Evaluator(problem, workers=args.workers)
    ev.evaluate(X)
    times = []
    for _ in range(5):
        t0 = time.perf_counter()
        ev.evaluate(X)
        times.append(time.perf_counter() - t0)
    ev.close()
    systems = args.population * args.samples
    print(f"case {args.case}: {problem.size} variables, population {args.population} x {args.samples} samples "
          f"= {systems} systems per call, workers {args.workers}")
    print(f"population evaluation: best {min(times) * 1e3:.1f} ms, median {np.median(times) * 1e3:.1f} ms -> "
          f"{systems / min(times):,.0f} (best) / {systems / np.median(times):,.0f} (median) sample x design "
          "evaluations per second")
    settings = SolverSettings.from_model(project.model.optimization.settings, population=args.population,
                                         time_limit_s=args.time_limit, workers=args.workers)
    t0 = time.perf_counter()
    result = optimize(problem, settings)
    wall = time.perf_counter() - t0
    n = result.evaluations * args.samples
    print(f"robust optimization: {result.evaluations} designs x {args.samples} samples in {wall:.1f} s "
          f"(incl. the final analysis and the {result.robust['check_samples']}-sample check) -> {n / wall:,.0f} "
          "sample x design evaluations per second")
    print(f"  {result.message}")


if __name__ == "__main__":
    main()
