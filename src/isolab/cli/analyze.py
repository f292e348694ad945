"""``isolab analyze`` and ``isolab validate``."""

from __future__ import annotations

import sys

import numpy as np

from ..core.analysis import AnalysisResult, analyze
from ..io.project import Project, load_project
from ..io.results_json import analysis_to_dict, to_json_text
from ._output import OUTPUT_RULE, Progress, check_outputs, output_errors, write_text

__all__ = ["register", "run_analysis", "summary_text"]


def register(sub) -> None:
    p = sub.add_parser("analyze", help="modal, static, harmonic and random analysis of a project",
                       epilog=f"Output files: {OUTPUT_RULE}.")
    p.add_argument("project", help="the .isoproj project file")
    p.add_argument("--json", metavar="OUT", help="write the results as JSON to OUT ('-' = stdout)")
    p.add_argument("--csv", metavar="DIR", help="write one CSV file per table and plot into DIR (created if missing)")
    p.add_argument("--report", metavar="OUT.pdf", help="write a PDF report")
    p.add_argument("--quiet", action="store_true", help="no summary on the terminal")
    p.set_defaults(func=_cmd_analyze)

    v = sub.add_parser("validate", help="check a project file and explain every problem")
    v.add_argument("project", help="the .isoproj project file")
    v.set_defaults(func=_cmd_validate)


def run_analysis(project: Project, progress=None) -> AnalysisResult:
    return analyze(project.system(), project.harmonic(), project.random(), progress=progress)


def _cmd_validate(args) -> int:
    project = load_project(args.project)
    system = project.system()
    run_analysis(project)  # an unstable layout is a problem of the project too
    print(
        f"{args.project}: valid isolab project '{project.name}' "
        f"({len(system.isolators)} isolators, {len(system.points)} points)"
    )
    return 0


def _cmd_analyze(args) -> int:
    check_outputs((args.json, "--json", "stdout"), (args.csv, "--csv", "folder"), (args.report, "--report", "file"))
    project = load_project(args.project)
    progress = Progress("analyze")
    try:
        result = run_analysis(project, progress if progress.enabled else None)
    finally:
        progress.done()
    to_stdout = args.json == "-"
    if args.json is not None:
        write_text(args.json, to_json_text(analysis_to_dict(result)), "--json")
    if args.csv is not None:
        from ..report.csv_report import write_csv_report

        with output_errors():
            write_csv_report(project, result, args.csv)
    if args.report is not None:
        from ..report.pdf_report import write_pdf_report

        with output_errors():
            write_pdf_report(project, result, args.report)
    if not args.quiet:
        stream = sys.stderr if to_stdout else sys.stdout
        stream.write(summary_text(project, result))
    return 0


def _row(cells, widths):
    return "  ".join(str(c).rjust(w) for c, w in zip(cells, widths)).rstrip()


def summary_text(project: Project, result: AnalysisResult) -> str:
    """A readable terminal summary of an analysis."""
    out = []
    system = result.system
    out.append(f"{project.name}")
    out.append(f"  {len(system.isolators)} isolators, mass {system.body.mass_kg:g} kg, "
               f"gravity {np.round(system.gravity_ms2, 5).tolist()} m/s²")
    out.append("")
    out.append("Natural frequencies and kinetic energy distribution [%]")
    w = (4, 10, 6, 6, 6, 6, 6, 6)
    out.append(_row(("mode", "f [Hz]", "x", "y", "z", "rx", "ry", "rz"), w))
    for i, f in enumerate(result.modal.frequencies_hz):
        ke = result.modal.kinetic_energy_fraction[i] * 100
        out.append(_row((i + 1, _num(f, ".4f"), *(_num(e, ".1f") for e in ke)), w))
    out.append("")
    st = result.static
    out.append("Static deflection under gravity")
    out.append(f"  CG translation [mm]: {_fmt3(st.cg_translation_m * 1e3)}")
    out.append(f"  rotation [deg]:      {_fmt3(np.degrees(st.rotation_rad))}")
    w = (10, 10, 10, 10, 10, 10, 10)
    out.append(_row(("isolator", "dx [mm]", "dy [mm]", "dz [mm]", "Fx [N]", "Fy [N]", "Fz [N]"), w))
    for i, iso in enumerate(system.isolators):
        d = st.isolator_deflection_m[i] * 1e3
        f = st.isolator_force_n[i]
        out.append(_row((iso.name, *(_num(v) for v in d), *(_num(v) for v in f)), w))
    h = result.harmonic
    if h is not None:
        out.append("")
        out.append("Harmonic response amplitudes (all excited axes in phase)")
        w = (10, 10, 10, 9, 9, 9, 10, 10, 10)
        out.append(_row(("point", "f [Hz]", "in [g]", "ax [g]", "ay [g]", "az [g]", "dx [mm]", "dy [mm]", "dz [mm]"), w))
        for p, name in enumerate(result.point_names):
            for t, f in enumerate(h.frequencies_hz):
                a = h.acceleration_g[t, p]
                d = h.displacement_m[t, p] * 1e3
                out.append(_row((name, f"{f:g}", f"{h.input_acceleration_g[t]:g}", *(_num(v) for v in a),
                                 *(_num(v) for v in d)), w))
            a = h.acceleration_sum_g[p]
            d = h.displacement_sum_m[p] * 1e3
            out.append(_row((name, "sum", "", *(_num(v) for v in a), *(_num(v) for v in d)), w))
    r = result.random
    if r is not None:
        out.append("")
        out.append(f"Random response (input {r.input_grms:.4f} g-rms per excited axis, "
                   f"{r.frequencies_hz.size} frequencies)")
        w = (10, 10, 10, 10, 11, 11, 11, 8)
        out.append(_row(("point", "ax [grms]", "ay [grms]", "az [grms]", "dx [mm rms]", "dy [mm rms]",
                         "dz [mm rms]", "perf [%]"), w))
        perf = r.isolation_performance_pct
        for p, name in enumerate(result.point_names):
            a = r.acceleration_grms[p]
            d = r.displacement_rms_m[p] * 1e3
            out.append(_row((name, *(_num(v) for v in a), *(_num(v) for v in d), _num(perf[p], ".1f")), w))
        out.append("  isolator dynamic deflection, 3 sigma [mm]: " + ", ".join(
            f"{iso.name} {_fmt3(r.isolator_deflection_rms_m[i] * 3e3)}" for i, iso in enumerate(system.isolators)))
    out.append("")
    return "\n".join(out)


def _num(x, spec=".4g"):
    """A number for the terminal: significant digits, no '-0'."""
    text = format(float(x), spec)
    return text[1:] if text.startswith("-") and float(text) == 0 else text


def _fmt3(v):
    return "[" + ", ".join(_num(x) for x in v) + "]"
