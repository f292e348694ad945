"""``isolab montecarlo``: tolerance analysis of a project (SPEC §4, §6.2)."""

from __future__ import annotations

import math
import sys

import numpy as np

from ..core.errors import IsolabError
from ..core.executor import check_scheduler_address, executor_for
from ..core.montecarlo import MonteCarloResult, run_montecarlo
from ..io.montecarlo_json import montecarlo_to_dict
from ..io.project import Project, load_project
from ..io.json_stream import write_json
from ._output import OUTPUT_RULE, Progress, check_outputs, output_errors

__all__ = ["register", "run", "summary_text"]


def register(sub) -> None:
    p = sub.add_parser(
        "montecarlo",
        help="Monte Carlo tolerance analysis (scatter of frequencies, sag, responses; limit probabilities)",
        description="Deviate isolator stiffness, loss factor, position and angles (and point positions) "
        "as the project's montecarlo section says, and report the scatter of the results. Memory stays bounded: "
        "the statistics are streamed; percentiles are exact while the run fits the memory budget, else over a "
        "uniform random reservoir of samples (the JSON's 'percentiles' says which).",
        epilog=f"Output files: {OUTPUT_RULE}.",
    )
    p.add_argument("project", help="the .isoproj project file")
    p.add_argument("--samples", type=int, metavar="N",
                   help="number of samples, at most 10000000 (default: the project's)")
    p.add_argument("--seed", type=int, metavar="S", help="random seed (default: the project's)")
    p.add_argument("--json", metavar="OUT", help="write the statistics as JSON to OUT ('-' = stdout)")
    p.add_argument("--samples-json", action="store_true",
                   help="include every sample's values and deviated design in the JSON (refused when they would "
                        "not fit the memory budget)")
    p.add_argument("--report", metavar="OUT.pdf", help="write a PDF report with the Monte Carlo results")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                   help="evaluate the samples on the Dask cluster of this scheduler (default: the project's "
                        "montecarlo.scheduler; none: in this process); same seed, same result")
    p.add_argument("--quiet", action="store_true", help="no summary on the terminal")
    p.set_defaults(func=_cmd_montecarlo)


def run(project: Project, samples=None, seed=None, *, progress=None, cancel=None,
        keep_samples=False, scheduler=None) -> MonteCarloResult:
    """Monte Carlo of a project with its excitation and limits (dynamic isolator deflections included).

    ``scheduler`` (the ``--scheduler`` address) or else the project's ``montecarlo.scheduler``
    runs the samples on a Dask cluster; an unusable address raises ClusterError (exit 2).
    """
    settings = project.montecarlo_settings(samples=samples, seed=seed)
    address, where = scheduler, "--scheduler"
    if address is None and project.model.montecarlo is not None:
        address, where = project.model.montecarlo.scheduler, "montecarlo.scheduler"
    system, harmonic, random, limits = project.system(), project.harmonic(), project.random(), project.limits()
    with executor_for(address, where=where) as executor:
        return run_montecarlo(system, settings, harmonic, random, limits, progress=progress, cancel=cancel,
                              keep_samples=keep_samples, isolators=True, executor=executor)


def _cmd_montecarlo(args) -> int:
    check_outputs((args.json, "--json", "stdout"), (args.report, "--report", "file"))
    project = load_project(args.project)
    project.montecarlo_settings(samples=args.samples, seed=args.seed)  # bad values: ModelError, exit 2
    if args.scheduler is not None:
        args.scheduler = check_scheduler_address(args.scheduler, "--scheduler")
    progress = Progress("Monte Carlo")
    try:
        result = run(project, args.samples, args.seed, progress=progress if progress.enabled else None,
                     keep_samples=args.samples_json, scheduler=args.scheduler)
    finally:
        progress.done()
    if args.json is not None:  # streamed: the PSD envelopes of many points are large
        with output_errors():
            # NaN there means "no value": statistics of a quantity without a valid sample, invalid samples
            write_json(args.json, montecarlo_to_dict(result, project.name, per_sample=args.samples_json, arrays=True),
                       "--json", non_finite="null")
    if args.report is not None:
        try:
            from ..report.pdf_report import write_pdf_report
        except ImportError as exc:
            raise IsolabError(f"--report: PDF reports are not available in this build ({exc})") from None
        with output_errors():
            write_pdf_report(project, result.nominal, args.report, montecarlo=result)
    if not args.quiet:
        stream = sys.stderr if args.json == "-" else sys.stdout
        stream.write(summary_text(project, result))
    return 0


# --------------------------------------------------------------------------- summary


def _num(x, spec=".4g"):
    if x is None or not math.isfinite(float(x)):
        return "-"
    text = format(float(x), spec)
    return text[1:] if text.startswith("-") and float(text) == 0 else text


def _row(cells, widths):
    return "  ".join(str(c).rjust(w) for c, w in zip(cells, widths)).rstrip()


_STAT_HEAD = ("nominal", "min", "p5", "median", "p95", "max")


def _stat_cells(stats, index, scale=1.0, spec=".4g"):
    return [_num(getattr(stats, a)[index] * scale, spec) for a in ("nominal", "minimum", "p5", "median", "p95", "maximum")]


def summary_text(project: Project, result: MonteCarloResult) -> str:
    """A readable terminal summary of a Monte Carlo run."""
    st = result.settings
    out = [f"Monte Carlo: {project.name}"]
    state = "" if result.complete else f" (cancelled: {result.samples} of {result.requested})"
    out.append(
        f"  {result.samples} samples{state}, seed {st.seed}, {st.distribution}"
        f"{' (bound = 3 sigma)' if st.distribution == 'normal' else ''}: stiffness ±{st.stiffness_pct:g} %, "
        f"loss factor ±{st.loss_factor_pct:g} %, position ±{st.position_m * 1e3:g} mm, "
        f"angles ±{math.degrees(st.orientation_rad):g} deg, points ±{st.point_m * 1e3:g} mm"
    )
    out.append(f"  {result.invalid_count} unstable or unphysical samples; {result.elapsed_s:.2f} s")
    if result.percentile_method != "exact":
        out.append(f"  percentiles (p5, median, p95) over a uniform random reservoir of {result.percentile_samples} "
                   "samples; min, max and the limit probabilities over all")
    out.append("")
    f = result.stats["frequencies_hz"]
    below, above = f.deviation_pct
    w = (4,) + (9,) * 6 + (7, 7)
    out.append("Natural frequencies [Hz]; deviation of min / max from nominal [%]")
    out.append(_row(("mode",) + _STAT_HEAD + ("-dev", "+dev"), w))
    for i in range(6):
        out.append(_row([i + 1] + _stat_cells(f, i, spec=".4f") + [_num(below[i], ".1f"), _num(above[i], ".1f")], w))
    out.append("")
    s = result.stats["static_deflection_m"]
    w = (10, 4) + (9,) * 6
    out.append("Static isolator deflection [mm] (axes that deflect)")
    out.append(_row(("isolator", "axis") + _STAT_HEAD, w))
    scale = np.nanmax(np.abs(np.concatenate([s.nominal.ravel(), s.minimum.ravel(), s.maximum.ravel()])))
    for i, name in enumerate(result.isolator_names):
        for a, axis in enumerate("xyz"):
            if max(abs(s.nominal[i, a]), abs(s.minimum[i, a]), abs(s.maximum[i, a])) < 0.01 * scale:
                continue
            out.append(_row([name, axis] + _stat_cells(s, (i, a), 1e3), w))
    if "random_acceleration_grms" in result.stats:
        out.append("")
        w = (10, 4) + (9,) * 6
        for key, title, k in (("random_acceleration_grms", "Random RMS acceleration [g-rms]", 1.0),
                              ("random_displacement_rms_m", "Random RMS displacement [mm-rms]", 1e3)):
            r = result.stats[key]
            out.append(title)
            out.append(_row(("point", "axis") + _STAT_HEAD, w))
            for p, name in enumerate(result.point_names):
                for a, axis in enumerate("xyz"):
                    out.append(_row([name, axis] + _stat_cells(r, (p, a), k), w))
        env = result.psd_envelope
        if env is not None:
            out.append(f"  response PSD envelopes on {env.frequencies_hz.size} frequencies "
                       f"(median over {env.median_samples} samples)")
    if "harmonic_acceleration_g" in result.stats:
        out.append("")
        h = result.stats["harmonic_acceleration_g"]
        d = result.stats["harmonic_displacement_m"]
        out.append("Harmonic amplitudes, largest axis: nominal and largest over the samples")
        w = (10, 9, 11, 11, 12, 12)
        out.append(_row(("point", "f [Hz]", "nom [g]", "max [g]", "nom [mm]", "max [mm]"), w))
        for p, name in enumerate(result.point_names):
            for t, freq in enumerate(result.tone_frequencies_hz):
                out.append(_row((name, f"{freq:g}", _num(h.nominal[t, p].max()), _num(np.nanmax(h.maximum[t, p])),
                                 _num(d.nominal[t, p].max() * 1e3), _num(np.nanmax(d.maximum[t, p]) * 1e3)), w))
    if result.limit_checks:
        out.append("")
        out.append("Limits: probability that a sample exceeds each")
        w = (36, 10, 10, 10, 8, 16)
        out.append(_row(("limit", "limit", "nominal", "worst", "unit", "P(exceed)"), w))
        nominal = {c.name: c for c in result.nominal_checks}
        for chk in result.limit_checks:
            st = result.limit_stats[chk.name]
            worst = float(st.maximum if chk.sense == "max" else st.minimum)
            nom = nominal.get(chk.name)
            p = result.exceed_probability[chk.name]
            se = result.exceed_standard_error(chk.name)
            bound = ("<= " if chk.sense == "max" else ">= ") + _num(chk.display_limit)
            out.append(_row((chk.label[:36], bound, _num(nom.display_value) if nom is not None else "-",
                             _num(worst * chk.scale), chk.unit, f"{p * 100:.1f} % ± {se * 100:.1f}"), w))
    out.append("")
    return "\n".join(out)
