"""Monte Carlo peak memory: peak RSS of one run per size, each in a fresh subprocess.

The OH-6A example (``examples/oh6a_instrument_panel.isoproj``: 4 isolators, points CG
and Lens, 8 harmonic tones) run as ``isolab montecarlo`` runs it (its limits, dynamic
isolator deflections on), optionally with the C-130B random excitation; and a
1000-point variant of it (``--case points``). Each size runs in its own Python process
so that its peak resident set (``resource.getrusage(RUSAGE_SELF).ru_maxrss``) is its own;
the import of numpy/scipy/isolab alone is reported as ``baseline``.

    .venv/bin/python bench/bench_montecarlo_memory.py [--samples 1e5 1e6 1e7] [--case oh6a|random|points]
    .venv/bin/python bench/bench_montecarlo_memory.py --accuracy 1e5 --reservoir 10000 30000

``--accuracy`` compares the reservoir's percentiles with the exact ones of the same run
(every entry of every quantity): the error in rank (the fraction of samples below the
reservoir's value minus the percentile) and in value relative to the spread p95 - p5.

Give ``PYTHONPATH=src`` to measure a work tree rather than the installed isolab.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time

_CHILD = r"""
import json, resource, sys, time
import numpy as np
from isolab.io import EXAMPLES_DIR, load_project
from isolab.core.montecarlo import run_montecarlo
samples, case = int(float(sys.argv[1])), sys.argv[2]
base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
project = load_project(EXAMPLES_DIR / "oh6a_instrument_panel.isoproj")
system, harmonic, random = project.system(), project.harmonic(), None
if case in ("random", "points"):
    random = load_project(EXAMPLES_DIR / "c130b_propeller.isoproj").random()
if case == "points":
    from isolab.core import PointOfInterest
    rng = np.random.default_rng(0)
    pts = tuple(PointOfInterest(f"P{i}", rng.uniform(-0.1, 0.1, 3)) for i in range(1000))
    system = type(system)(system.body, system.isolators, system.gravity_ms2, pts)
settings = project.montecarlo_settings(samples=samples)
t = time.perf_counter()
mc = run_montecarlo(system, settings, harmonic, random, project.limits(), isolators=True)
elapsed = time.perf_counter() - t
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(json.dumps({"samples": samples, "case": case, "elapsed_s": elapsed, "baseline_mb": base / 1024,
                  "peak_mb": peak / 1024, "percentiles": getattr(mc, "percentile_method", "exact"),
                  "percentile_samples": getattr(mc, "percentile_samples", mc.samples),
                  "f1_p50": float(mc.stats["frequencies_hz"].median[0]),
                  "f1_max": float(mc.stats["frequencies_hz"].maximum[0])}))
"""


def accuracy(samples: int, reservoirs) -> None:
    import numpy as np

    from isolab.core.montecarlo import run_montecarlo
    from isolab.core.montecarlo.budget import row_width
    from isolab.io import EXAMPLES_DIR, load_project

    project = load_project(EXAMPLES_DIR / "oh6a_instrument_panel.isoproj")
    args = (project.system(), project.montecarlo_settings(samples=samples), project.harmonic(), None,
            project.limits())
    exact = run_montecarlo(*args, isolators=True, keep_samples=True, memory_budget_bytes=2**33)
    width = row_width({k: v.minimum.shape for k, v in exact.stats.items()}, len(exact.limit_stats))
    for size in reservoirs:
        res = run_montecarlo(*args, isolators=True, memory_budget_bytes=2 * 8 * width * int(size))
        rank_err, value_err = [], []
        for key, st in exact.stats.items():
            values = exact.per_sample[key].reshape(samples, -1)
            spread = (st.p95 - st.p5).reshape(-1)
            for q, name in ((0.05, "p5"), (0.5, "median"), (0.95, "p95")):
                got = getattr(res.stats[key], name).reshape(-1)
                rank_err.append(np.abs((values <= got).mean(axis=0) - q) / np.sqrt(q * (1 - q) / res.percentile_samples))
                ok = spread > 0
                value_err.append(np.abs(got - getattr(st, name).reshape(-1))[ok] / spread[ok])
        r, v = np.concatenate(rank_err), np.concatenate(value_err)
        print(f"{samples} samples, reservoir {res.percentile_samples} ({res.percentile_method}): rank error "
              f"median {np.median(r):.2f}, 95 % {np.percentile(r, 95):.2f}, max {r.max():.2f} standard errors "
              f"sqrt(p(1-p)/R); value error / (p95 - p5): median {np.median(v) * 100:.3f} %, "
              f"max {v.max() * 100:.2f} % over {r.size} percentiles", flush=True)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--accuracy", metavar="N", help="compare reservoir and exact percentiles at N samples")
    ap.add_argument("--reservoir", nargs="+", default=["10000", "30000"], help="reservoir sizes for --accuracy")
    ap.add_argument("--samples", nargs="+", default=["1e5", "1e6", "1e7"], help="sizes to run, one process each")
    ap.add_argument("--case", default="oh6a", choices=("oh6a", "random", "points"),
                    help="oh6a: the example as is (harmonic); random: with the C-130B PSD; points: 1000 points + PSD")
    args = ap.parse_args(argv)
    if args.accuracy:
        accuracy(int(float(args.accuracy)), [int(float(r)) for r in args.reservoir])
        return
    for n in args.samples:
        t = time.perf_counter()
        out = subprocess.run([sys.executable, "-c", _CHILD, n, args.case], capture_output=True, text=True)
        if out.returncode != 0:
            print(f"{n}: failed after {time.perf_counter() - t:.0f} s:\n{out.stderr[-2000:]}")
            continue
        r = json.loads(out.stdout.strip().splitlines()[-1])
        print(f"{args.case:>6} {r['samples']:>9d} samples: peak RSS {r['peak_mb']:7.0f} MB (imports {r['baseline_mb']:.0f} MB), "
              f"{r['elapsed_s']:8.1f} s ({r['elapsed_s'] / r['samples'] * 1e6:.0f} us/sample); percentiles "
              f"{r['percentiles']} over {r['percentile_samples']}; f1 median {r['f1_p50']:.4f} Hz, max {r['f1_max']:.4f} Hz",
              flush=True)


if __name__ == "__main__":
    main()
