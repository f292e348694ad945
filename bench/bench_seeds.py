"""Benchmark: how much the optimum of each thesis case depends on the seed.

Run: .venv/bin/python bench/bench_seeds.py [--cases 1 2 ...] [--seeds 1 2 3 4 5] [--time-limit S]

Every case of thesis §5.3 (examples/thesis_case*.isoproj) is optimised on its own (no
seeding from other cases' optima) with each seed; the table gives, per case, the best
objective of all seeds, the worst seed's distance from it [%], whether every run is
feasible, and the slowest run's wall time. The goal (issue 14): every seed within 0.1 %
of the best, within 30 s per case. Times are wall-clock on whatever else the machine is
doing; not a test.
"""

from __future__ import annotations

import argparse
import time

from isolab.io import EXAMPLES_DIR, load_project
from isolab.optim import optimize_project


def case_path(n):
    (path,) = EXAMPLES_DIR.glob(f"thesis_case{n}_*.isoproj")
    return path


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, nargs="*", default=list(range(1, 9)))
    ap.add_argument("--seeds", type=int, nargs="*", default=[1, 2, 3, 4, 5])
    ap.add_argument("--time-limit", type=float, default=None, help="override each case's time limit [s]")
    ap.add_argument("--rounds", type=int, default=None, help="override each case's settings.rounds")
    args = ap.parse_args(argv)
    print("| case | best [g-rms] | per seed [g-rms] | worst seed vs best [%] | all feasible | slowest [s] |")
    print("|---|---|---|---|---|---|")
    for n in args.cases:
        project = load_project(case_path(n))
        values, feasible, times = [], [], []
        for seed in args.seeds:
            t0 = time.perf_counter()
            r = optimize_project(project, seed=seed, time_limit_s=args.time_limit, rounds=args.rounds)
            times.append(time.perf_counter() - t0)
            values.append(float(r.objective))
            feasible.append(bool(r.feasible))
        best = min(values)
        worst = max((v - best) / best * 100.0 for v in values)
        print(f"| {n} | {best:.5f} | {' '.join(f'{v:.5f}' for v in values)} | {worst:.3f} | "
              f"{'yes' if all(feasible) else 'no'} | {max(times):.1f} |", flush=True)


if __name__ == "__main__":
    main()
