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

Each figure is the best of several interleaved rounds (the machine is shared).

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
from isolab.core.psd import quadrature_weights
from isolab.core.units import STANDARD_GRAVITY
from isolab.core.typical_isolators import typical_neoprene
from isolab.io import EXAMPLES_DIR, load_project

TEMPERATURES_C = (-40.0, 23.0, 71.0)
MC_DEFL = "freq.-dep., general + MC's deflections"


def interleaved(runners, repeat):
    """Best time of each runner over ``repeat`` rounds that run every runner once.

    Interleaving makes a change of the machine's load hit every runner alike (the
    machine is shared); the best time is the least disturbed one.
    """
    for run in runners.values():
        run()
    times = {key: [] for key in runners}
    for _ in range(repeat):
        for key, run in runners.items():
            t = time.perf_counter()
            run()
            times[key].append(time.perf_counter() - t)
    return {key: min(v) for key, v in times.items()}


def batch_runner(system, settings, harmonic, random, isolators, grids):
    """One batch of deviated designs through MountModel; records the grid size in ``grids``.

    ``isolators``: False, True (every isolator quantity), or "deflection" (only the
    dynamic deflections along global axes, what Monte Carlo collects, through the
    direct path's Monte Carlo entry points).
    """
    arrays, points = sample_designs(system, settings)

    def run():
        model = MountModel.build(arrays)
        model.static()
        grid = random_grid(random, model.modal.frequencies_hz[model.modal.stable], model.loss_factor_min)
        grids.append(grid.size)
        if isolators == "deflection":
            model.direct.harmonic(points, harmonic, deflection_only=True)
            w = quadrature_weights(grid, random.psd(grid), extra_power=-4.0) * (STANDARD_GRAVITY / (2 * np.pi) ** 2) ** 2
            model.direct.random_power(points, random, grid, isolators=True, weights=w, deflection_only=True)
            return
        model.harmonic(points, harmonic, isolators=isolators)
        model.random(points, random, grid, isolators=isolators)

    return run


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
    systems = {"constant": constant, **{temp: typed.at_temperature(temp) for temp in TEMPERATURES_C}}
    times = interleaved({key: (lambda sy=sy: analyze(sy, harmonic, random)) for key, sy in systems.items()},
                        args.repeat)
    for key, system in systems.items():
        r = analyze(system, harmonic, random)
        label = "constant isolators" if key == "constant" else f"neoprene at {key:5.0f} °C"
        extra = ""
        if key != "constant":
            extra = (f" (static stiffness {np.array2string(r.modal.static_stiffness_frequencies_hz, precision=2)}, "
                     f"{r.modal.iterations} iterations), Lens {np.array2string(r.random.acceleration_grms[1], precision=3)}"
                     " g-rms")
        print(f"  {label:22s}: {times[key] * 1e3:7.2f} ms  grid {r.random.frequencies_hz.size:4d}  "
              f"f = {np.array2string(r.modal.frequencies_hz, precision=2)} Hz{extra}")
    print(f"  three temperatures    : {sum(times[t] for t in TEMPERATURES_C) * 1e3:7.2f} ms")

    s = args.samples
    deviations = dict(samples=s, seed=1, stiffness_pct=10, position_m=0.002, orientation_rad=np.radians(2.0))
    with_loss = MonteCarloSettings(loss_factor_pct=10, **deviations)
    no_loss = MonteCarloSettings(loss_factor_pct=0, **deviations)
    warm = typed.at_temperature(23.0)
    cases = {
        "constant isolators": (constant, with_loss, False),
        "frequency-dependent, general solve": (warm, with_loss, False),
        "frequency-dependent, common factor": (warm, no_loss, False),
        "constant isolators + isolator defl.": (constant, with_loss, True),
        "freq.-dep., general + isolator defl.": (warm, with_loss, True),
        MC_DEFL: (warm, with_loss, "deflection"),
    }
    grids = {key: [] for key in cases}
    runners = {key: batch_runner(case[0], case[1], harmonic, random, case[2], grids[key])
               for key, case in cases.items()}
    runners["run_montecarlo constant"] = lambda: run_montecarlo(constant, with_loss, harmonic, random, batch_size=s)
    runners["run_montecarlo constant + isolator defl."] = lambda: run_montecarlo(
        constant, with_loss, harmonic, random, batch_size=s, isolators=True)
    times = {key: t / s for key, t in interleaved(runners, args.repeat).items()}
    print(f"\n2. batch of {s} deviated designs through MountModel (static + harmonic + random), per sample")
    for key in cases:
        ref = times["constant isolators + isolator defl." if cases[key][2] is True else "constant isolators"]
        print(f"  {key:38s}: {times[key] * 1e6:8.0f} us/sample {1 / times[key]:8.0f} samples/s  "
              f"grid {grids[key][-1]:4d}  x{times[key] / ref:5.2f} of constant")
    mc, mci = times["run_montecarlo constant"], times["run_montecarlo constant + isolator defl."]
    print(f"  run_montecarlo, constant (its fast path): {mc * 1e6:8.0f} us/sample {1 / mc:8.0f} samples/s; "
          f"with isolator deflections {mci * 1e6:.0f} us/sample")
    print(f"  frequency-dependent general solve / run_montecarlo constant: "
          f"x{times['frequency-dependent, general solve'] / mc:.1f}; with Monte Carlo's isolator deflections "
          f"x{times[MC_DEFL] / mci:.1f}")
    print(f"\n(BLAS threads: {os.environ.get('OMP_NUM_THREADS', 'default')}, "
          f"load average {os.getloadavg()[0]:.1f})")


if __name__ == "__main__":
    main()
