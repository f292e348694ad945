"""Frequency- and temperature-dependent isolators (SPEC §8): analysis time and batch cost per sample.

The OH-6A unit (examples/oh6a_instrument_panel.isoproj: 4 isolators, points CG and
Lens, the 8 tones of thesis Table 5.2) with the C-130B random PSD (SPEC §3, x, y, z
uncorrelated) on a typical neoprene-like type (isolab.core.typical_isolators: static
10 kN/m per spring at 23 °C, stiffness ratio 1.2 -> 1.8 and loss factor 0.10 -> 0.18
over 1-1000 Hz, a shift table and a static-factor table for -40 / 23 / 71 °C; typical
values, no vendor's data).

1. One full analysis (``core.analyze``: self-consistent modes, static, harmonic, random
   with isolator deflections) at each of the three temperatures, against the
   constant-isolator analysis.
2. The cost per sample of a batch of deviated designs (Monte Carlo deviations: 10 %
   stiffness and loss factor, 2 mm, 2 deg; batch 256) through the batched engine
   (``MountModel.build`` + static + harmonic + random on the batch's common grid), the
   path the optimizer's population and a frequency-dependent Monte Carlo take:
   constant isolators (modal path) against frequency-dependent ones (direct solve per
   frequency; and the exact common-factor shortcut when the loss factors are not
   deviated). For reference also ``run_montecarlo`` with constant isolators (its own
   partial-fraction fast path for |T|²).

Each figure is the best of several runs (the machine is shared).

    .venv/bin/python bench/bench_frequency_dependent.py [--samples N] [--repeat R]
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import time

import numpy as np

from isolab.core import MountModel, analyze, random_grid
from isolab.core.montecarlo import MonteCarloSettings, run_montecarlo, sample_designs
from isolab.core.typical_isolators import typical_neoprene
from isolab.io import EXAMPLES_DIR, load_project

TEMPERATURES_C = (-40.0, 23.0, 71.0)


def best(fn, repeat):
    fn()
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def batch_cost(system, settings, harmonic, random, isolators, repeat):
    """Seconds per sample of one batch through MountModel, and the grid size."""
    arrays, points = sample_designs(system, settings)
    grid_size = []

    def run():
        model = MountModel.build(arrays)
        model.static()
        model.harmonic(points, harmonic, isolators=isolators)
        grid = random_grid(random, model.modal.frequencies_hz[model.modal.stable], model.loss_factor_min)
        grid_size.append(grid.size)
        model.random(points, random, grid, isolators=isolators)

    return best(run, repeat) / settings.samples, grid_size[-1]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=256, help="samples per batch")
    ap.add_argument("--repeat", type=int, default=5, help="timed runs of each; the best is reported")
    args = ap.parse_args(argv)

    oh6a = load_project(EXAMPLES_DIR / "oh6a_instrument_panel.isoproj")
    c130 = load_project(EXAMPLES_DIR / "c130b_propeller.isoproj")
    constant, harmonic, random = oh6a.system(), oh6a.harmonic(), c130.random()
    neoprene = typical_neoprene(constant.isolators[0].stiffness_n_per_m)
    typed = constant.with_isolators([dataclasses.replace(iso, isolator_type=neoprene,
                                                         loss_factor=neoprene.nominal_loss_factor)
                                     for iso in constant.isolators])

    print(f"OH-6A unit, {len(constant.isolators)} isolators, {len(harmonic.tones)} tones + C-130B PSD; "
          f"isolator type {neoprene.name!r}")
    print("\n1. one analysis (modal, static, harmonic, random with isolator deflections)")
    t_const = best(lambda: analyze(constant, harmonic, random), args.repeat)
    r = analyze(constant, harmonic, random)
    print(f"  constant isolators    : {t_const * 1e3:7.2f} ms  grid {r.random.frequencies_hz.size:4d}  "
          f"f = {np.array2string(r.modal.frequencies_hz, precision=2)} Hz")
    total = 0.0
    for temp in TEMPERATURES_C:
        system = typed.at_temperature(temp)
        t = best(lambda s=system: analyze(s, harmonic, random), args.repeat)
        total += t
        r = analyze(system, harmonic, random)
        lens = r.random.acceleration_grms[1]
        print(f"  neoprene at {temp:5.0f} °C : {t * 1e3:7.2f} ms  grid {r.random.frequencies_hz.size:4d}  "
              f"f = {np.array2string(r.modal.frequencies_hz, precision=2)} Hz "
              f"(static stiffness {np.array2string(r.modal.static_stiffness_frequencies_hz, precision=2)}, "
              f"{r.modal.iterations} iterations), Lens {np.array2string(lens, precision=3)} g-rms")
    print(f"  three temperatures    : {total * 1e3:7.2f} ms")

    s = args.samples
    deviations = dict(samples=s, seed=1, stiffness_pct=10, position_m=0.002, orientation_rad=np.radians(2.0))
    with_loss = MonteCarloSettings(loss_factor_pct=10, **deviations)
    no_loss = MonteCarloSettings(loss_factor_pct=0, **deviations)
    print(f"\n2. batch of {s} deviated designs through MountModel (static + harmonic + random), per sample")
    rows = []
    for label, system, settings, iso in [
        ("constant isolators", constant, with_loss, False),
        ("frequency-dependent, general solve", typed.at_temperature(23.0), with_loss, False),
        ("frequency-dependent, common factor", typed.at_temperature(23.0), no_loss, False),
        ("constant isolators + isolator defl.", constant, with_loss, True),
        ("freq.-dep., general + isolator defl.", typed.at_temperature(23.0), with_loss, True),
    ]:
        cost, grid = batch_cost(system, settings, harmonic, random, iso, args.repeat)
        rows.append((label, cost, grid))
    base = {False: rows[0][1], True: rows[3][1]}
    for label, cost, grid in rows:
        ref = base["defl" in label]
        print(f"  {label:38s}: {cost * 1e6:8.0f} us/sample {1 / cost:8.0f} samples/s  grid {grid:4d}  "
              f"x{cost / ref:5.2f} of constant")

    runs = max(args.repeat // 2, 2)
    mc = best(lambda: run_montecarlo(constant, with_loss, harmonic, random, batch_size=s), runs) / s
    mci = best(lambda: run_montecarlo(constant, with_loss, harmonic, random, batch_size=s, isolators=True), runs) / s
    print(f"  run_montecarlo, constant (fast path): {mc * 1e6:8.0f} us/sample {1 / mc:8.0f} samples/s; "
          f"with isolator deflections {mci * 1e6:.0f} us/sample")
    print(f"  general solve / run_montecarlo constant: x{rows[1][1] / mc:.1f}; "
          f"with isolator deflections x{rows[4][1] / mci:.1f}")
    print(f"\n(BLAS threads: {os.environ.get('OMP_NUM_THREADS', 'default')}, "
          f"load average {os.getloadavg()[0]:.1f})")


if __name__ == "__main__":
    main()
