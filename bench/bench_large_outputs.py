"""Large projects through ``isolab analyze --json --csv --report``: peak RSS and time, one process each.

Cases (built from the OH-6A example with the C-130B random PSD):

- ``points``: 1000 points of interest (1001 reported with the CG);
- ``tones``: 10 000 harmonic tones from 5 to 2000 Hz;
- ``psd``: the PSD resampled to 100 000 breakpoints, with 1000 points (refused: the
  response PSDs would need 4.8 GB) and with 50 points (computed in frequency chunks);
- ``mc-points``: ``isolab montecarlo`` of the 1000-point project, 1000 samples.

    .venv/bin/python bench/bench_large_outputs.py [--case points tones psd psd50 mc-points]

Give ``PYTHONPATH=src`` to measure a work tree rather than the installed isolab.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

_CHILD = r"""
import json, resource, sys, time
from pathlib import Path
import numpy as np
import yaml
from isolab.cli import main
from isolab.io import EXAMPLES_DIR
case, folder = sys.argv[1], Path(sys.argv[2])
data = yaml.safe_load((EXAMPLES_DIR / "oh6a_instrument_panel.isoproj").read_text())
c130 = yaml.safe_load((EXAMPLES_DIR / "c130b_propeller.isoproj").read_text())
data["excitation"]["random"] = c130["excitation"]["random"]
rng = np.random.default_rng(0)

def points(n):
    return [{"name": f"P{i}", "position_mm": rng.uniform(-100, 100, 3).round(3).tolist()} for i in range(n)]

if case in ("points", "mc-points"):
    data["points"] = points(1000)
elif case == "tones":
    f = np.geomspace(5.0, 2000.0, 10000)
    data["excitation"]["harmonic"]["tones"] = [{"frequency_hz": float(x), "acceleration_g": 0.1} for x in f]
elif case in ("psd", "psd50"):
    from isolab.core import AccelerationPsd
    pairs = c130["excitation"]["random"]["psd_g2_per_hz"]
    psd = AccelerationPsd.from_pairs(pairs, "psd")
    f = np.geomspace(psd.f_min, psd.f_max, 100000)
    data["excitation"]["random"]["psd_g2_per_hz"] = np.column_stack([f, psd(f)]).tolist()
    data["points"] = points(1000 if case == "psd" else 50)
path = folder / "big.isoproj"
path.write_text(yaml.safe_dump(data, sort_keys=False))
t = time.perf_counter()
if case == "mc-points":
    code = main(["montecarlo", str(path), "--samples", "1000", "--quiet", "--json", str(folder / "mc.json"),
                 "--report", str(folder / "mc.pdf")])
else:
    code = main(["analyze", str(path), "--quiet", "--json", str(folder / "r.json"), "--csv", str(folder / "csv"),
                 "--report", str(folder / "r.pdf")])
elapsed = time.perf_counter() - t
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
sizes = {p.name: p.stat().st_size for p in folder.iterdir() if p.is_file()}
csv = sum(p.stat().st_size for p in (folder / "csv").iterdir()) if (folder / "csv").is_dir() else 0
print(json.dumps({"case": case, "exit": code, "elapsed_s": elapsed, "peak_mb": peak / 1024,
                  "pdf_mb": (sizes.get("r.pdf") or sizes.get("mc.pdf") or 0) / 2**20, "csv_mb": csv / 2**20}))
"""


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", nargs="+", default=["points", "tones", "psd", "psd50", "mc-points"])
    args = ap.parse_args(argv)
    for case in args.case:
        with tempfile.TemporaryDirectory() as folder:
            t = time.perf_counter()
            out = subprocess.run([sys.executable, "-c", _CHILD, case, folder], capture_output=True, text=True)
            if out.returncode != 0 or not out.stdout.strip():
                print(f"{case}: failed after {time.perf_counter() - t:.0f} s:\n{out.stderr[-3000:]}", flush=True)
                continue
            r = json.loads(out.stdout.strip().splitlines()[-1])
            note = out.stderr.strip().splitlines()[-1][:160] if r["exit"] else ""
            print(f"{case:>9}: exit {r['exit']}, {r['elapsed_s']:7.1f} s, peak RSS {r['peak_mb']:6.0f} MB, "
                  f"PDF {r['pdf_mb']:.1f} MB, CSV {r['csv_mb']:.0f} MB {note}", flush=True)


if __name__ == "__main__":
    main()
