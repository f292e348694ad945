"""Benchmark: optimizer throughput and the thesis' optimization cases (§5.3 Cases 1-8, §5.4).

Run: .venv/bin/python bench/bench_optim.py [--quick] [--seed S] [--skip-cases] [--helicopter-seeds N]

1. Designs scored per second: one batched evaluation of a whole population (objective
   and every limit), against scoring the same designs one at a time.
2. Cases 1-8 of thesis §5.3 (examples/thesis_case*.isoproj) with their own settings,
   each richer case seeded with the optima of the cases whose freedom it includes, so
   that it can never end worse (4 ⊇ 2, 3; 3 ⊇ 1; 6 ⊇ 5; 7 ⊇ 5; 8 ⊇ 3, 6, 7). Printed
   as a Markdown table next to thesis Table 5.38.
3. §5.4 (examples/oh6a_optimization.isoproj, 9512 grid points) with several seeds.

Times are wall-clock on whatever else the machine is doing; not a test.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from isolab.io import EXAMPLES_DIR, load_project
from isolab.optim import Evaluator, OptimizationProblem, optimize_project

#: thesis Table 5.38: objective (g-rms) of attempts 1-3; (P) = penalised (static limit exceeded)
THESIS = {1: "1.81 / 1.75 / 1.76", 2: "1.56 / 1.64 / 1.56", 3: "1.60 / 1.58 / 1.61", 4: "1.41 / 1.57 / 1.45",
          5: "1.40 / 1.17 / 0.90 (P)", 6: "1.27 / 0.90 (P) / 1.15", 7: "1.17 / 1.17 / 1.18",
          8: "1.28 / 1.09 / 1.11"}
THESIS_BEST = {1: 1.75, 2: 1.56, 3: 1.58, 4: 1.41, 5: 1.17, 6: 1.15, 7: 1.17, 8: 1.09}
#: which optima seed which case (the seed's design space is inside the case's)
SEEDED_BY = {1: [], 2: [], 3: [1], 4: [2, 3], 5: [], 6: [5], 7: [5], 8: [3, 6, 7]}


def case_path(n):
    (path,) = EXAMPLES_DIR.glob(f"thesis_case{n}_*.isoproj")
    return path


def throughput(path, population=60, repeat=5):
    problem = OptimizationProblem.from_project(load_project(path))
    ev = Evaluator(problem)
    rng = np.random.default_rng(0)
    X = problem.repair(problem.lower + rng.random((population * repeat, problem.size)) * (problem.upper - problem.lower))
    ev.evaluate(X[:population])
    t0 = time.perf_counter()
    for i in range(repeat):
        ev.evaluate(X[i * population:(i + 1) * population])
    batched = population * repeat / (time.perf_counter() - t0)
    n_single = min(60, population)
    t0 = time.perf_counter()
    for x in X[:n_single]:
        ev.evaluate(x)
    single = n_single / (time.perf_counter() - t0)
    return problem, batched, single


def time_to_solution(result):
    """Seconds until the search first held a feasible design within 0.1 % of the final objective."""
    for h in result.history:
        if h["violated"] == 0 and h["best_objective"] <= result.objective * (1 + 1e-3):
            return h["elapsed_s"]
    return result.elapsed_s


def run_cases(seed, quick):
    results = {}
    rows = []
    for n in range(1, 9):
        project = load_project(case_path(n))
        over = {"seed": seed}
        if quick:
            over.update(time_limit_s=15.0, generations=60)
        initial = [results[m] for m in SEEDED_BY[n]]
        t0 = time.perf_counter()
        r = optimize_project(project, initial=initial, **over)
        wall = time.perf_counter() - t0
        results[n] = r
        rows.append((n, r, wall))
        print(f"  case {n}: {r.objective:.4f} {r.objective_unit} feasible={r.feasible} "
              f"{wall:.1f} s, {r.evaluations} designs", flush=True)
    print()
    print("| case | scenario | variables | objective [g-rms] | feasible | active limits | time [s] "
          "| to 0.1 % [s] | designs | thesis Table 5.38 attempts 1/2/3 [g-rms] |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for n, r, wall in rows:
        print(f"| {n} | {r.problem.scenario} | {r.problem.size} | {r.objective:.4f} | {'yes' if r.feasible else 'NO'} | "
              f"{', '.join(r.active) or '-'} | {wall:.1f} | {time_to_solution(r):.1f} | {r.evaluations} | {THESIS[n]} |")
    print()
    order = [(2, 1), (3, 1), (4, 2), (4, 3), (6, 5), (7, 5), (8, 3), (8, 6), (8, 7)]
    for a, b in order:
        ok = results[a].objective <= results[b].objective * (1 + 1e-12)
        print(f"  case {a} <= case {b}: {results[a].objective:.5f} <= {results[b].objective:.5f}  "
              f"{'ok' if ok else 'VIOLATED'}")
    best1 = results[1]
    print(f"\n  case 1 stiffness {best1.x[0]:.2f} N/m (static limit binds; thesis GA 13 323 N/m)")
    return results


def run_helicopter(seeds):
    project = load_project(EXAMPLES_DIR / "oh6a_optimization.isoproj")
    print("| seed | objective [g] | feasible | active limits | time [s] | to 0.1 % [s] | designs | generations |")
    print("|---|---|---|---|---|---|---|---|")
    for s in seeds:
        r = optimize_project(project, seed=s)
        print(f"| {s} | {r.objective:.4f} | {'yes' if r.feasible else 'NO'} | {', '.join(r.active) or '-'} | "
              f"{r.elapsed_s:.1f} | {time_to_solution(r):.1f} | {r.evaluations} | {r.nit} |", flush=True)
    print("  thesis Table 5.40: 2.78 / 2.79 / 2.99 g (attempt 1 recomputed here: 2.7819 g, "
          "1.5008 mm static sag, just over the limit)")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="short time limits (a smoke run)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--skip-cases", action="store_true")
    ap.add_argument("--helicopter-seeds", type=int, default=5)
    args = ap.parse_args()

    print("Designs scored per second (objective + every limit), population of 60")
    print(f"{'project':<40} {'variables':>9} {'batched [1/s]':>14} {'one by one [1/s]':>17}")
    for path in (case_path(1), case_path(4), case_path(8), EXAMPLES_DIR / "oh6a_optimization.isoproj"):
        problem, batched, single = throughput(path)
        print(f"{path.name:<40} {problem.size:>9} {batched:>14.0f} {single:>17.0f}", flush=True)
    print()
    if not args.skip_cases:
        print("Thesis §5.3 Cases 1-8 (C-130B, reconstructed PSD)")
        run_cases(args.seed, args.quick)
        print()
    if args.helicopter_seeds:
        print("Thesis §5.4 (OH-6A, parameter + discrete location on 9512 grid points)")
        run_helicopter(range(1, args.helicopter_seeds + 1))


if __name__ == "__main__":
    main()
