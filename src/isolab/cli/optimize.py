"""``isolab optimize PROJECT [--seed S] [--time-limit S] [--json OUT] [--save OUT.isoproj] [--report OUT.pdf]``."""

from __future__ import annotations

import sys

from ..core.errors import ModelError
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
    p.add_argument("--quiet", action="store_true", help="no summary on the terminal")
    p.set_defaults(func=_cmd_optimize)


def _cmd_optimize(args) -> int:
    from ..optim import OptimizationProblem, SolverSettings, optimize

    if args.seed is not None and args.seed < 0:
        raise ModelError(f"--seed: expected a non-negative integer, got {args.seed}")
    if args.time_limit is not None and not args.time_limit > 0:
        raise ModelError(f"--time-limit: expected a positive number of seconds, got {args.time_limit:g}")
    check_outputs((args.json, "--json", "stdout"), (args.save, "--save", "file"), (args.report, "--report", "file"))
    project = load_project(args.project)
    problem = OptimizationProblem.from_project(project)
    settings = SolverSettings.from_model(project.model.optimization.settings, seed=args.seed,
                                         time_limit_s=args.time_limit)
    progress = Progress("optimize")
    try:
        result = optimize(problem, settings, progress=progress)
    finally:
        progress.done()
    if args.json is not None:
        write_text(args.json, to_json_text(result.to_dict()), "--json")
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
    """A readable terminal summary of an optimization."""
    out = [project.name, f"  {result.problem.scenario}; {len(result.problem.variables)} design variables"]
    out.append(f"  {result.message}")
    out.append(f"  objective {result.objective:.6g} {result.objective_unit}; {result.evaluations} designs "
               f"evaluated in {result.elapsed_s:.1f} s ({result.nit} generations)")
    out.append("")
    out.append("Limits")
    for s in result.limits:
        state = "VIOLATED" if s["violated"] else ("active" if s["active"] else "ok")
        rel = "<=" if s["sense"] == "max" else ">="
        out.append(f"  {s['label']:<38} {s['value']:>10.5g} {rel} {s['limit']:<8.5g} {s['unit']:<7} "
                   f"{state:<8} {s['where']}".rstrip())
    out.append("")
    out.append("Design")
    out.append(f"  {'isolator':<10} {'x [mm]':>9} {'y [mm]':>9} {'z [mm]':>9} {'kp [N/m]':>10} {'kq [N/m]':>10} "
               f"{'kr [N/m]':>10} {'rx':>7} {'ry':>7} {'rz':>7}")
    for d in result.design:
        p, k, a = d["position_mm"], d["stiffness_n_per_m"], d["orientation_deg"]
        out.append(f"  {d['name']:<10} {p[0]:>9.2f} {p[1]:>9.2f} {p[2]:>9.2f} {k[0]:>10.1f} {k[1]:>10.1f} "
                   f"{k[2]:>10.1f} {a[0]:>7.2f} {a[1]:>7.2f} {a[2]:>7.2f}")
    out.append("")
    return "\n".join(out)
