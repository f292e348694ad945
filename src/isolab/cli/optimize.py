"""``isolab optimize PROJECT [--seed S] [--time-limit S] [--json OUT] [--save OUT.isoproj] [--report OUT.pdf]``."""

from __future__ import annotations

import sys

from ..core.errors import ModelError
from ..core.executor import check_scheduler_address
from ..io.project import load_project, save_project
from ..io.results_json import to_json_text
from ._output import OUTPUT_RULE, Progress, check_outputs, output_errors, write_text

__all__ = ["register", "summary_text"]


def register(sub) -> None:
    p = sub.add_parser(
        "optimize",
        help="optimise isolator stiffness, orientation and location (the project's optimization section)",
        epilog=f"Output files: {OUTPUT_RULE}.",
    )
    p.add_argument("project", help="the .isoproj project file (with an optimization: section)")
    p.add_argument("--seed", type=int, metavar="S", help="random seed (overrides optimization.settings.seed)")
    p.add_argument("--time-limit", type=float, metavar="S", dest="time_limit",
                   help="time limit in seconds (overrides optimization.settings.time_limit_s)")
    p.add_argument("--json", metavar="OUT", help="write the result as JSON to OUT ('-' = stdout)")
    p.add_argument("--save", metavar="OUT.isoproj", help="save the project with the optimised isolators")
    p.add_argument("--report", metavar="OUT.pdf",
                   help="write a PDF report of the project with the optimization section (before/after)")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                   help="evaluate the populations on the Dask cluster of this scheduler (overrides "
                        "optimization.settings.scheduler; none: in this process); same seed, same result")
    p.add_argument("--quiet", action="store_true", help="no summary on the terminal")
    p.set_defaults(func=_cmd_optimize)


def _cmd_optimize(args) -> int:
    from ..optim import OptimizationProblem, SolverSettings, optimize

    if args.seed is not None and args.seed < 0:
        raise ModelError(f"--seed: expected a non-negative integer, got {args.seed}")
    if args.time_limit is not None and not args.time_limit > 0:
        raise ModelError(f"--time-limit: expected a positive number of seconds, got {args.time_limit:g}")
    if args.scheduler is not None:
        args.scheduler = check_scheduler_address(args.scheduler, "--scheduler")
    check_outputs((args.json, "--json", "stdout"), (args.save, "--save", "file"), (args.report, "--report", "file"))
    project = load_project(args.project)
    problem = OptimizationProblem.from_project(project)
    settings = SolverSettings.from_model(project.model.optimization.settings, seed=args.seed,
                                         time_limit_s=args.time_limit, scheduler=args.scheduler)
    progress = Progress("optimize")
    try:
        result = optimize(problem, settings, progress=progress,
                          scheduler_key="--scheduler" if args.scheduler is not None else "optimization.settings.scheduler")
    finally:
        progress.done()
    if args.json is not None:
        # inf there means "no value": the score of an unstable design in the history
        write_text(args.json, to_json_text(result.to_dict(), non_finite="null"), "--json")
    if args.save is not None:
        with output_errors():
            save_project(result.apply_to(project.model), args.save, what="--save")
    if args.report is not None:
        from ..report.pdf_report import write_pdf_report
        from .analyze import run_analysis

        with output_errors():
            write_pdf_report(project, run_analysis(project), args.report, optimization=result)
    if not args.quiet:
        stream = sys.stderr if args.json == "-" else sys.stdout
        stream.write(summary_text(project, result))
    return 0


def summary_text(project, result) -> str:
    """A readable terminal summary of an optimization: the report's optimization tables as text."""
    from ..report.optimization_tables import optimization_tables
    from ..report.terminal import table_text

    out = [project.name, f"  {result.problem.scenario}; {len(result.problem.variables)} design variables",
           f"  {result.message}"]
    tables = {t.key: t for t in optimization_tables(project, project.analyze(), result)}
    for key in ("optimization_summary", "optimization_limits", "optimization_design"):
        if key in tables:
            out += ["", table_text(tables[key])]
    out.append("")
    return "\n".join(out)
