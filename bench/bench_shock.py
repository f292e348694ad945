"""Benchmark: the shock analysis (SPEC §9) for one design and for optimizer populations.

Run: .venv/bin/python bench/bench_shock.py

1. One analysis of the OH-6A unit (examples/oh6a_instrument_panel.isoproj): a 20 g
   11 ms terminal-peak sawtooth on x, y, z with both polarities (6 cases), 3 points
   (CG, Lens and a connector added here), 4 isolators, the 8 corners of the body box:
   peaks only; with 2000-sample time histories; with the SRS at 67 frequencies.
2. The batched cost per design-case for optimizer-sized populations decoded from the
   §5.4 problem (examples/oh6a_optimization.isoproj: stiffness and discrete
   locations free), the model build included.

Prints median wall times; they depend on whatever else the machine is doing. Not a test.
"""

from __future__ import annotations

import os
import time

import numpy as np

from isolab.core import MountModel, response_points
from isolab.core.pulses import preset_pulse, shock_cases
from isolab.core.shock import analyze_shock, box_corners, shock_response
from isolab.core.srs import srs_frequencies_hz
from isolab.core.units import M_PER_MM as MM
from isolab.io import EXAMPLES_DIR, load_project
from isolab.optim import OptimizationProblem



def timeit(fn, repeat=7):
    fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def main():
    print(f"BLAS threads: OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', 'unset')}, "
          f"{os.cpu_count()} CPUs")
    project = load_project(EXAMPLES_DIR / "oh6a_instrument_panel.isoproj")
    system = project.system()
    body = project.model.body
    size = np.array(body.dimensions_mm) * MM
    centre = np.array(getattr(body, "box_center_mm", None) or (0.0, 0.0, 0.0)) * MM
    corners = box_corners(size, centre)
    names, points = response_points(system)
    points = np.vstack([points, [[0.12, 0.05, 0.1]]])  # a connector, the third point
    cases = shock_cases(preset_pulse("functional_20g_11ms_sawtooth", "FS-20g"))
    srs = srs_frequencies_hz(1.0, 2000.0, 6)

    def one(**kw):
        model = MountModel.build(system.arrays())
        return shock_response(model, cases, points, corners, **kw)

    r = one()
    print(f"\nOH-6A, {len(cases)} cases, {points.shape[0]} points, {len(system.isolators)} isolators, 8 box corners")
    print(f"  window {r.window_s.max() * 1e3:.0f} ms, pulse step {r.time_step_s.max() * 1e6:.0f} us, "
          f"complete: {bool(r.window_complete.all())}")
    print(f"  peaks only:                 {timeit(one) * 1e3:8.2f} ms")
    print(f"  + 2000-sample histories:    {timeit(lambda: one(history_samples=2000)) * 1e3:8.2f} ms")
    print(f"  + SRS at {srs.size} frequencies:     {timeit(lambda: one(srs_frequencies_hz=srs), repeat=3) * 1e3:8.2f} ms")
    print(f"  analyze_shock() (object API, CG + Lens, histories): "
          f"{timeit(lambda: analyze_shock(system, cases, size, centre)) * 1e3:.2f} ms")
    peak = r.acceleration_g.max(axis=(-1, -2))
    print("  peak |a| per case [g]: " + ", ".join(f"{c.name} {p:.2f}" for c, p in zip(cases, peak)))
    print("  clearance per case [mm]: " + ", ".join(f"{c.name} {np.max(x) / MM:.2f}"
                                                    for c, x in zip(cases, r.clearance_m)))

    problem = OptimizationProblem.from_project(load_project(EXAMPLES_DIR / "oh6a_optimization.isoproj"))
    rng = np.random.default_rng(0)
    print("\npopulations of the §5.4 problem (stiffness + discrete locations), 6 cases, 3 points, box corners")
    print(f"{'designs':>8} {'total [ms]':>11} {'per design-case [ms]':>21} {'modal range [Hz]':>18}")
    for population in (1, 15, 60, 240):
        x = problem.repair(problem.lower + rng.random((population, problem.size)) * (problem.upper - problem.lower))
        arrays = problem.decode(x)

        def batch():
            model = MountModel.build(arrays)
            return shock_response(model, cases, points, corners)

        t = timeit(batch, repeat=5)
        f = MountModel.build(arrays).modal.frequencies_hz
        print(f"{population:>8} {t * 1e3:>11.2f} {t / (population * len(cases)) * 1e3:>21.3f} "
              f"{f.min():>8.1f}-{f.max():.1f}")


if __name__ == "__main__":
    main()
