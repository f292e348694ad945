"""``isolab analyze`` and ``isolab validate``."""

from __future__ import annotations

import sys

import numpy as np

from ..core.analysis import AnalysisResult
from ..io.project import Project, load_project
from ..io.results_json import analysis_to_dict, to_json_text
from ._output import OUTPUT_RULE, Progress, check_outputs, output_errors, write_text

__all__ = ["register", "run_analysis", "summary_text", "SUMMARY_TABLES"]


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
    """The project's analysis with its limit checks (:meth:`isolab.io.Project.analyze`)."""
    return project.analyze(progress=progress)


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


#: the report tables the terminal summary shows, in order (all of them go to --csv and --report)
SUMMARY_TABLES = ("temperatures", "energy_distribution", "static_body", "static_isolators", "static_isolator_forces",
                  "harmonic_points", "harmonic_sum", "random_points", "random_isolators", "shock_points",
                  "shock_isolators", "shock_clearance", "limits")


def summary_text(project: Project, result: AnalysisResult) -> str:
    """A readable terminal summary of an analysis: the report's own tables as text."""
    from ..report.tables import analysis_tables
    from ..report.terminal import table_text

    system = result.system
    out = [project.name,
           f"  {len(system.isolators)} isolators, mass {system.body.mass_kg:g} kg, "
           f"gravity {np.round(system.gravity_ms2, 5).tolist()} m/s²"]
    if result.random is not None:
        out.append(f"  random response on {result.random.frequencies_hz.size} frequencies")
    if len(result.by_temperature) > 1:
        temps = ", ".join(f"{r.temperature_c:g}" for r in result.by_temperature)
        out.append(f"  operating temperatures {temps} °C: the tables below are at {result.temperature_c:g} °C, "
                   "the limits the worst over all of them")
    tables = analysis_tables(project, result)
    for key in SUMMARY_TABLES:
        table = tables.get(key)
        if table is None or (key == "limits" and not result.checks and not table.rows):
            continue
        out += ["", table_text(table, note=key in ("random_points", "limits"))]
    out.append("")
    return "\n".join(out)
