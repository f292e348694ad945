"""Monte Carlo throughput: vectorised run_montecarlo against a loop of core.analyze.

The OH-6A example (thesis §5.2: 4 isolators, points CG and Lens) with its harmonic
tones (Table 5.2) AND random excitation (the C-130B reconstruction of SPEC §3,
uncorrelated in x, y, z), 10 % / 2 mm / 2 deg deviations. The loop runs the nominal
``core.analyze`` once per sample (what a per-sample Python loop would cost at least);
both are timed in the same run, several times, and the best of each is reported
(the machine is shared: the best time is the least disturbed one).

    .venv/bin/python bench/bench_montecarlo.py [--samples N] [--loop N] [--repeat R] [--batch B] [--isolators]

``--isolators`` adds the dynamic isolator deflections (what the CLI and the GUI compute).
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from isolab.core import analyze
from isolab.core.montecarlo import MonteCarloSettings, run_montecarlo
from isolab.io import EXAMPLES_DIR, load_project


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=4000, help="Monte Carlo samples per timed run")
    ap.add_argument("--loop", type=int, default=60, help="core.analyze calls per timed loop")
    ap.add_argument("--repeat", type=int, default=7, help="timed runs of each; the best is reported")
    ap.add_argument("--batch", type=int, default=256, help="Monte Carlo batch size")
    ap.add_argument("--isolators", action="store_true", help="also the dynamic isolator deflections")
    args = ap.parse_args(argv)

    oh6a = load_project(EXAMPLES_DIR / "oh6a_instrument_panel.isoproj")
    c130 = load_project(EXAMPLES_DIR / "c130b_propeller.isoproj")
    system, harmonic, random, limits = oh6a.system(), oh6a.harmonic(), c130.random(), oh6a.limits()
    settings = MonteCarloSettings(samples=args.samples, seed=1, stiffness_pct=10, loss_factor_pct=10,
                                  position_m=0.002, orientation_rad=np.radians(2.0))

    analyze(system, harmonic, random)  # warm up
    run_montecarlo(system, MonteCarloSettings(samples=args.batch), harmonic, random, limits, batch_size=args.batch)
    loop_times, mc_times = [], []
    for _ in range(args.repeat):
        t = time.perf_counter()
        for _ in range(args.loop):
            analyze(system, harmonic, random)
        loop_times.append((time.perf_counter() - t) / args.loop)
        t = time.perf_counter()
        result = run_montecarlo(system, settings, harmonic, random, limits, batch_size=args.batch,
                                isolators=args.isolators)
        mc_times.append((time.perf_counter() - t) / args.samples)
    loop, mc = min(loop_times), min(mc_times)
    grid = result.psd_envelope.frequencies_hz.size
    print(f"OH-6A example, {len(system.isolators)} isolators, points {result.point_names}, "
          f"{len(harmonic.tones)} tones + C-130B PSD ({grid}-point grid)")
    print(f"loop of core.analyze : {loop * 1e3:8.3f} ms/sample  {1 / loop:10.0f} samples/s"
          f"   (all runs: {', '.join(f'{x * 1e3:.2f}' for x in loop_times)} ms)")
    print(f"run_montecarlo       : {mc * 1e3:8.3f} ms/sample  {1 / mc:10.0f} samples/s"
          f"   ({args.samples} samples, batch {args.batch}{', isolators' if args.isolators else ''}; all runs: "
          f"{', '.join(f'{x * 1e6:.0f}' for x in mc_times)} us)")
    print(f"speed-up             : {loop / mc:8.1f} x  (goal >= 50 x; BLAS threads: "
          f"{os.environ.get('OMP_NUM_THREADS', 'default')}, load average {os.getloadavg()[0]:.1f})")
    f1 = result.stats["frequencies_hz"]
    print(f"first natural frequency: nominal {f1.nominal[0]:.3f} Hz, samples {f1.minimum[0]:.3f} .. "
          f"{f1.maximum[0]:.3f} Hz")


if __name__ == "__main__":
    main()
