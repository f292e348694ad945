"""The PDF report: design, results, limits and plots, for a design review.

Text, numbers and tables are real PDF text (selectable, searchable); every plot is
a vector figure (:mod:`isolab.report.pdf_vector`). The file is written atomically:
a failed report leaves any previous file untouched.

Contents: title block with the document control (number, revision, author, checker,
date: the project's ``report`` section) and summary (the pass/fail of every limit and a
one-line conclusion); 1 design (body, isolators, points, layout views, excitation,
limits, the model's assumptions); 2 results (modes and kinetic energy,
transmissibility, static deflection, harmonic and random response, isolation
performance, dynamic isolator deflection, shock); 3 Monte Carlo and 4 optimization when
those results are given.
"""

from __future__ import annotations

from datetime import datetime
from pathlib import Path

import matplotlib
import numpy as np

from .. import __version__
from ..core.analysis import AnalysisResult
from ..io.atomic import check_output_path, write_files_atomically
from ..core.units import MM_PER_M
from .curves import excited_axes, transmissibility
from .figures import STYLE, psd_figures, transmissibility_figures
from .isolator_type_figures import isolator_type_figures
from .layout import layout_figure
from .montecarlo_figures import montecarlo_figures
from .montecarlo_tables import montecarlo_tables
from .optimization_figures import optimization_figures
from .optimization_tables import objective_before, optimization_tables, optimized_project
from .pdf_page import build_document
from .pdf_story import Story
from .pdf_style import register_fonts
from .shock_figures import shock_figures
from .tables import analysis_tables, limit_checks

__all__ = ["write_pdf_report", "build_pdf_report", "PDF_FIGURE_POINTS", "document_control", "conclusion",
           "assumptions"]

#: per-point plots are drawn for at most this many reported points (CG first); the CSV
#: report holds every curve
PDF_FIGURE_POINTS = 6


def write_pdf_report(project, result: AnalysisResult, path, *, montecarlo=None, optimization=None) -> Path:
    """Write the PDF report of ``result`` (and optional Monte Carlo / optimization results) to ``path``.

    Parameters
    ----------
    project : isolab.io.Project — the analysed project
    result : AnalysisResult — its nominal analysis
    path : str or Path — the PDF file; missing folders are created (:mod:`isolab.io.atomic`)
    montecarlo : MonteCarloResult, optional — adds the Monte Carlo section
    optimization : OptimizationResult, optional — adds the optimization section

    Raises
    ------
    OutputPathError
        when ``path`` cannot be a file (empty, a NUL character, a folder, under a file),
        checked before the report is built;
    OSError
        when the file cannot be written; any previous file at ``path`` is left as it was.
    """
    path = check_output_path(path, "PDF report")
    data = build_pdf_report(project, result, montecarlo=montecarlo, optimization=optimization)
    write_files_atomically({path: data}, "PDF report")
    return path


def build_pdf_report(project, result: AnalysisResult, *, montecarlo=None, optimization=None) -> bytes:
    """The report as PDF bytes (see :func:`write_pdf_report`)."""
    register_fonts()
    checks = limit_checks(project, result)
    tables = analysis_tables(project, result, checks)
    story = Story()
    with matplotlib.rc_context(STYLE):
        _title_and_summary(story, project, result, tables, montecarlo, optimization)
        _design(story, project, result, tables)
        _results(story, project, result, tables, checks)
        number = 3
        if montecarlo is not None:
            _montecarlo(story, montecarlo, number)
            number += 1
        if optimization is not None:
            _optimization(story, project, result, optimization, number)
        now = _now()
        pdf = build_document(
            story.flowables, title=f"isolab report — {project.name}", subject="Vibration isolation analysis report",
            header=project.name, footer=f"{Path(project.path).name if project.path else '(unsaved project)'} — {now}",
        )
        return story.sheet.merge(pdf)  # renders the figures: inside the figure style


def _now() -> str:
    return datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z").strip()


# --------------------------------------------------------------------------- sections

def _title_and_summary(story, project, result, tables, mc, opt):
    story.text(project.name, "title")
    story.text("Vibration isolation analysis report", "subtitle")
    analyses = ["modal", "static"]
    if result.harmonic is not None:
        analyses.append(f"harmonic ({len(result.harmonic.frequencies_hz)} tones)")
    if result.random is not None:
        analyses.append(f"random ({result.random.input_grms:.4f} g-rms)")
    if mc is not None:
        analyses.append("Monte Carlo")
    if opt is not None:
        analyses.append("optimization")
    system = result.system
    story.info(document_control(project) + [
        ("Project file", str(project.path) if project.path else "(not saved)"),
        ("Description", project.model.description or "—"),
        ("Written", _now()),
        ("isolab version", __version__),
        ("Model", f"{system.body.mass_kg:g} kg rigid body on {len(system.isolators)} isolators; "
                  f"{len(result.point_names)} reported points ({', '.join(result.point_names)})"),
        ("Analyses", ", ".join(analyses)),
    ])
    story.heading("Summary")
    checks = limit_checks(project, result)
    ok = all(bool(np.all(c.ok)) for c in checks)
    story.text(conclusion(checks), "check_ok" if ok else "check_fail")
    story.bullets(_key_results(result))
    story.table(tables["limits"])
    story.bullets(_extra_summary(result, mc, opt))


def _design(story, project, result, tables):
    story.heading("1 Design")
    story.heading("1.1 Body, isolators and points", 2)
    for key in ("body", "isolators", "isolator_types", "points"):
        story.table(tables.get(key))
    story.figures(isolator_type_figures(project))
    story.figures(layout_figure(project, result))
    story.heading("1.2 Excitation", 2)
    if "tones" not in tables and "input_psd" not in tables:
        story.text("The project defines no excitation; only modal and static results follow.")
    story.table(tables.get("tones"))
    story.table(tables.get("input_psd"))
    story.heading("1.3 Limits", 2)
    if "limit_settings" in tables:
        story.table(tables["limit_settings"])
    else:
        story.text("The project sets no limits (optimization.limits).")
    story.heading("1.4 Assumptions of the model", 2)
    story.bullets(assumptions(project))


def _results(story, project, result, tables, checks):
    story.heading("2 Results")
    if "temperatures" in tables:
        story.text(f"The analysis runs at every operating temperature; the detailed results below are at "
                   f"{result.temperature_c:g} °C, the first of them, and every limit is checked at all of them "
                   f"(the worst case is named with its temperature).")
        story.table(tables["temperatures"])
    story.heading("2.1 Natural frequencies and modes", 2)
    story.table(tables["energy_distribution"])
    story.table(tables.get("modal_frequency_dependence"))
    story.checks(checks, ("alignment_min_hz", "stability_min_hz"))
    tones = result.harmonic.frequencies_hz if result.harmonic is not None else ()
    _points_note(story, result)
    story.figures(transmissibility_figures(transmissibility(project, result, points=_shown(result)),
                                           result.modal.frequencies_hz, excited_axes(project), tones))
    story.heading("2.2 Static deflection under gravity", 2)
    for key in ("static_body", "static_isolators", "static_isolator_forces"):
        story.table(tables[key])
    story.checks(checks, ("static_deflection_mm", "static_rotation_deg", "rating_axial_load", "rating_radial_load",
                          "rating_deflection", "rating_temperature"))
    section = 3
    if result.harmonic is not None:
        story.heading(f"2.{section} Harmonic response", 2)
        story.table(tables["harmonic_points"])
        story.checks(checks, ("harmonic_acceleration_g", "harmonic_displacement_mm"))
        story.table(tables["harmonic_sum"])
        story.table(tables["harmonic_isolators"])
        section += 1
    if result.random is not None:
        story.heading(f"2.{section} Random response", 2)
        story.table(tables["random_points"])
        story.checks(checks, ("random_acceleration_grms", "random_displacement_mm_rms", "psd_envelope_g2_per_hz"))
        story.figures(psd_figures(result, envelope=project.limits().psd_envelope, points=_shown(result)))
        story.table(tables["random_isolators"])
        section += 1
    if result.shock is not None:
        story.heading(f"2.{section} Shock", 2)
        story.text("Modal superposition in coordinates relative to the base, exact for the pulse shapes; each mode "
                   "damped with the viscous equivalent of its modal loss factor (zeta = eta / 2) at its own "
                   "frequency. Peaks are the largest magnitudes over the pulse and a free tail long enough that "
                   "no later peak is possible.")
        story.table(tables["shock_pulses"])
        story.figures(shock_figures(result))
        story.table(tables["shock_points"])
        story.checks(checks, ("shock_acceleration_g",))
        story.table(tables["shock_isolators"])
        story.checks(checks, ("shock_isolator_deflection_mm",))
        story.table(tables["shock_clearance"])
        story.checks(checks, ("shock_clearance_mm",))


def _shown(result) -> range:
    """The reported points whose curves the PDF draws."""
    return range(min(len(result.point_names), PDF_FIGURE_POINTS))


def _points_note(story, result):
    n = len(result.point_names)
    if n > PDF_FIGURE_POINTS:
        story.text(f"The plots show the first {PDF_FIGURE_POINTS} of the {n} reported points "
                   f"({', '.join(result.point_names[:PDF_FIGURE_POINTS])}); the CSV report holds the curves of "
                   "every point.")


def _montecarlo(story, mc, number):
    story.heading(f"{number} Monte Carlo tolerance analysis")
    for t in montecarlo_tables(mc):
        per_tone = t.key.startswith("montecarlo_harmonic_") and not t.key.endswith(("_sum_g", "_sum_m"))
        if not per_tone:  # the per-tone statistics are in the CSV files
            story.table(t)
    story.figures(montecarlo_figures(mc, max_points=PDF_FIGURE_POINTS))


def _optimization(story, project, result, opt, number):
    story.heading(f"{number} Optimization")
    for t in optimization_tables(project, result, opt):
        story.table(t)
    story.figures(optimization_figures(project, result, opt))
    after = getattr(opt, "analysis", None)
    if after is not None and _layout_changed(project, opt):
        optimum = optimized_project(project, opt)
        if optimum is not None:
            story.figures((fig, "Optimized design. " + caption) for fig, caption in layout_figure(optimum, after))


# --------------------------------------------------------------------------- document control

#: the project's ``report`` entries and their labels in the title block
_CONTROL = (("document_number", "Document number"), ("revision", "Revision"), ("author", "Author"),
            ("checker", "Checked by"), ("date", "Date"))


def document_control(project) -> list:
    """(label, text) rows of the document-control block; the date defaults to today."""
    rep = project.model.report
    rows = []
    for key, label in _CONTROL:
        value = getattr(rep, key) if rep is not None else None
        if key == "date" and not value:
            value = datetime.now().astimezone().strftime("%Y-%m-%d")
        rows.append((label, value or "—"))
    return rows


def conclusion(checks) -> str:
    """One line: every limit met, or which ones fail."""
    if not checks:
        return "Conclusion: the project sets no limits; the results below are for information."
    failed = [c.label for c in checks if not bool(np.all(c.ok))]
    if not failed:
        return f"Conclusion: the design meets all {len(checks)} limits checked."
    return f"Conclusion: the design violates {len(failed)} of {len(checks)} limits: {', '.join(failed)}."


def assumptions(project) -> list:
    """The model's assumptions, as the analyses of this project use them."""
    m = project.model
    g = np.asarray(m.gravity_ms2, dtype=float)
    lines = [
        "The equipment is one rigid body with 6 degrees of freedom (translations of the centre of mass and small "
        "rotations about the global axes); a point P moves by u = x + θ × P (linear, small rotations).",
        "Each isolator is massless: three orthogonal linear springs along its own axes p, q, r, no rotational "
        "stiffness, oriented by R = Rx(rx) Ry(ry) Rz(rz) (global stiffness Rᵀ diag(k) R).",
        "Damping is hysteretic (structural): each isolator's stiffness is (1 + iη) k, with k and η independent "
        "of frequency, amplitude and temperature.",
        "The base is rigid: it translates identically under every isolator and does not rotate.",
        f"Static deflection: the weight under gravity [{', '.join(f'{v:g}' for v in g)}] m/s², linear.",
        "Natural frequencies and modes: K φ = ω² M φ with the storage stiffness K.",
    ]
    h = m.excitation.harmonic
    if h is not None:
        lines.append(f"Harmonic: steady-state response to each tone, axes {', '.join(h.axes)} in phase with the same "
                     "amplitude; the sum over tones bounds the combined peak from above.")
    r = m.excitation.random
    if r is not None:
        corr = "uncorrelated" if r.correlation == "uncorrelated" else "fully coherent (in phase)"
        lines.append(f"Random: stationary base acceleration with the PSD interpolated log-log between its "
                     f"breakpoints and zero outside them; axes {', '.join(r.axes)} {corr}; RMS values integrate "
                     "the response PSD on a grid that resolves every resonance.")
    return lines


# --------------------------------------------------------------------------- summary lines

def _key_results(result: AnalysisResult) -> list:
    lines = ["Natural frequencies: " + ", ".join(f"{x:.4f}" for x in result.modal.frequencies_hz) + " Hz"]
    st = result.static
    defl = np.abs(st.isolator_deflection_m) * MM_PER_M
    i, a = np.unravel_index(int(np.argmax(defl)), defl.shape)
    names = [iso.name for iso in result.system.isolators]
    lines.append(f"Largest static isolator deflection: {defl[i, a]:.5g} mm ({names[i]}, {'xyz'[a]}); "
                 f"largest body rotation {np.max(np.abs(np.degrees(st.rotation_rad))):.4g} deg")
    h = result.harmonic
    if h is not None:
        acc = h.acceleration_g
        t, p, a = np.unravel_index(int(np.argmax(acc)), acc.shape)
        lines.append(f"Harmonic ({len(h.frequencies_hz)} tones): largest single-tone amplitude {acc[t, p, a]:.4g} g "
                     f"({result.point_names[p]}, {'xyz'[a]}, {h.frequencies_hz[t]:g} Hz)")
    r = result.random
    if r is not None:
        acc = r.acceleration_grms
        p, a = np.unravel_index(int(np.argmax(acc)), acc.shape)
        lines.append(f"Random (input {r.input_grms:.4f} g-rms per axis): largest response {acc[p, a]:.4g} g-rms "
                     f"({result.point_names[p]}, {'xyz'[a]}); isolation performance "
                     + ", ".join(f"{n} {v:.1f} %" for n, v in zip(result.point_names, r.isolation_performance_pct)))
    return lines


def _extra_summary(result, mc, opt) -> list:
    lines = []
    if mc is not None:
        prob = getattr(mc, "exceed_probability", None) or {}
        labels = {c.name: c.label for c in getattr(mc, "limit_checks", None) or []}
        text = f"Monte Carlo ({getattr(mc, 'samples', '?')} samples)"
        risky = [(labels.get(k, k), v) for k, v in prob.items() if v]
        if prob:
            text += ": probability of violating " + (", ".join(f"{n} {v * 100:.1f} %" for n, v in risky)
                                                     if risky else "any limit 0 %")
        lines.append(text)
    if opt is not None:
        before = objective_before(opt, result)
        after = getattr(opt, "objective", None)
        text = f"Optimization: {getattr(opt, 'message', '')}"
        if before is not None and after is not None:
            text += f" (objective {before:.4g} -> {float(after):.4g} {getattr(opt, 'objective_unit', '')})"
        lines.append(text)
    return lines


def _layout_changed(project, opt) -> bool:
    """True when the optimum moved or turned an isolator (then its layout is drawn)."""
    for iso, d in zip(project.model.isolators, getattr(opt, "design", None) or []):
        if not (np.allclose(iso.position_mm, d.get("position_mm", iso.position_mm))
                and np.allclose(iso.orientation_deg, d.get("orientation_deg", iso.orientation_deg))):
            return True
    return False
