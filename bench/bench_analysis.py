"""Benchmark: a full analysis (modal, static, harmonic, random, transmissibility) vs grid size.

Run: .venv/bin/python bench/bench_analysis.py
Prints the median wall time of repeated runs; not a test.
"""

from __future__ import annotations

import time

import numpy as np

from isolab.core import MountModel, analyze, direct_transmissibility
from isolab.io import EXAMPLES_DIR, load_project


def timeit(fn, repeat=7):
    fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def main():
    project = load_project(EXAMPLES_DIR / "c130b_propeller.isoproj")
    system = project.system()
    random = project.random()
    oh6a = load_project(EXAMPLES_DIR / "oh6a_instrument_panel.isoproj")
    harmonic = oh6a.harmonic()
    rng = np.random.default_rng(0)
    points = np.vstack([np.zeros(3), rng.uniform(-0.1, 0.1, (4, 3))])  # CG + 4 points

    t = timeit(lambda: analyze(system, harmonic, random))
    r = analyze(system, harmonic, random)
    print(f"analyze(): C-130B PSD + 8 OH-6A tones, {len(r.point_names)} points, "
          f"{r.random.frequencies_hz.size} adaptive frequencies: {t * 1e3:.2f} ms")

    print("\nfull analysis on a fixed grid, 5 points (build + static + harmonic + random + isolators)")
    print(f"{'frequencies':>12} {'total [ms]':>11} {'per freq [us]':>14} {'direct T only [ms]':>19}")
    model = MountModel.build(system.arrays())
    for n in (500, 1000, 2000, 4000, 8000, 16000):
        grid = np.geomspace(15, 2000, n)

        def full():
            m = MountModel.build(system.arrays())
            m.static()
            m.harmonic(points, harmonic)
            m.random(points, random, grid=grid)

        tf = timeit(full)
        td = timeit(lambda: direct_transmissibility(model.matrices, points, grid), repeat=3)
        print(f"{n:>12} {tf * 1e3:>11.2f} {tf / n * 1e6:>14.2f} {td * 1e3:>19.2f}")


if __name__ == "__main__":
    main()
