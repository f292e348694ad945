"""Shock results (SPEC §9) as report tables and curves: pulses, peaks, sway space, spectra.

One row per load case (a pulse on one axis with one polarity) and point or isolator.
The curves are the shock response spectra and the time histories behind the figures.
"""

from __future__ import annotations

import numpy as np

from ..core.analysis import AnalysisResult
from ..core.units import MM_PER_M, MS_PER_S
from .tables import Column, Table, beyond

__all__ = ["shock_tables", "shock_curves", "PULSE_LABELS"]

XYZ = ("x", "y", "z")
PQR = ("p", "q", "r")

#: pulse kinds of the project file as people name them
PULSE_LABELS = {
    "half_sine": "half-sine",
    "terminal_peak_sawtooth": "terminal-peak sawtooth",
    "initial_peak_sawtooth": "initial-peak sawtooth",
    "trapezoid": "trapezoid",
    "table": "tabulated time history",
}


def _pulse_table(project, result) -> Table:
    shock = result.shock
    records = {rec.name: rec for rec in project.model.excitation.shock}
    rows = []
    for pulse in project.shock().pulses:
        rec = records[pulse.name]
        n_cases = sum(1 for c in shock.cases if c.pulse.name == pulse.name)
        rows.append((pulse.name, PULSE_LABELS[pulse.kind], float(pulse.peak_g), pulse.duration_s * MS_PER_S,
                     None if pulse.rise_s is None else pulse.rise_s * MS_PER_S,
                     None if pulse.fall_s is None else pulse.fall_s * MS_PER_S,
                     float(pulse.velocity_change_m_per_s), ", ".join(rec.axes), rec.polarity, n_cases, rec.note))
    return Table(
        "shock_pulses", "Shock pulses",
        (Column("pulse", "", "s"), Column("shape", "", "s"), Column("peak", "g", ".4g"), Column("duration", "ms", ".4g"),
         Column("rise", "ms", ".3g"), Column("fall", "ms", ".3g"), Column("velocity change", "m/s", ".4g"),
         Column("axes", "", "s"), Column("polarity", "", "s"), Column("cases", "", "d"), Column("note", "", "s")),
        rows, "Each pulse is applied along each listed base axis in each polarity: one load case each.")


def shock_tables(project, result: AnalysisResult) -> list[Table]:
    """Pulses, peak accelerations at the points, isolator sway, clearance of the body; none without shock."""
    s = result.shock
    if s is None:
        return []
    limits = project.limits()
    lim_g = limits.shock_acceleration_g
    lim_defl = None if limits.shock_isolator_deflection_m is None else limits.shock_isolator_deflection_m * MM_PER_M
    lim_clear = None if limits.shock_clearance_m is None else limits.shock_clearance_m * MM_PER_M
    acc_rows, acc_hl, iso_rows, iso_hl, clear_rows, clear_hl = [], set(), [], set(), [], set()
    t_acc = s.acceleration.peak_time_s * MS_PER_S
    for c, case in enumerate(s.cases):
        for p, name in enumerate(result.point_names):
            a = s.acceleration_g[c, p]
            acc_hl |= {(len(acc_rows), col) for _, col in beyond(a[None, :], lim_g, 2)}
            acc_rows.append((case.name, name, *map(float, a), float(t_acc[c, p, int(np.argmax(a))])))
        for i, iso in enumerate(result.system.isolators):
            d = s.isolator_deflection_m[c, i] * MM_PER_M
            iso_hl |= {(len(iso_rows), col) for _, col in beyond(d[None, :], lim_defl, 2)}
            iso_rows.append((case.name, iso.name, *map(float, d)))
        clear = s.clearance_m[c] * MM_PER_M
        clear_hl |= {(len(clear_rows), col) for _, col in beyond(clear[None, :], lim_clear, 1)}
        clear_rows.append((case.name, *map(float, clear), float(s.window_s[c] * MS_PER_S)))
    outline = ("the 8 corners of the body box" if result.system.corners_m is not None
               else "the isolator attachment points (no body.dimensions_mm)")
    return [
        _pulse_table(project, result),
        Table("shock_points", "Shock: peak absolute acceleration",
              (Column("case", "", "s"), Column("point", "", "s")) + tuple(Column(f"a{a}", "g", ".4g") for a in XYZ)
              + (Column("time of the largest", "ms", ".4g"),),
              acc_rows, "Largest |acceleration| over time per global axis; time of the largest of the three.",
              frozenset(acc_hl)),
        Table("shock_isolators", "Shock: peak isolator deflection (sway space per isolator)",
              (Column("case", "", "s"), Column("isolator", "", "s")) + tuple(Column(f"d{a}", "mm", ".4g") for a in PQR),
              iso_rows, "Largest |relative displacement| across each isolator along its own p, q, r axes.",
              frozenset(iso_hl)),
        Table("shock_clearance", "Shock: clearance the body needs",
              (Column("case", "", "s"),) + tuple(Column(f"clearance {a}", "mm", ".4g") for a in XYZ)
              + (Column("analysed until", "ms", ".4g"),),
              clear_rows, f"Largest excursion relative to the base of {outline}, per global axis.",
              frozenset(clear_hl)),
    ]


def shock_curves(result: AnalysisResult) -> dict:
    """The spectra and time histories behind the shock figures, ``{key: Table}`` (empty without shock)."""
    s = result.shock
    if s is None:
        return {}
    out = {}
    if s.spectrum is not None:
        sp = s.spectrum
        cols = [Column("frequency", "Hz", ".6g")] + [Column(f"input {c.name}", "g", ".6g") for c in s.cases]
        rows = [tuple([float(f)] + [float(v) for v in sp.input_g[:, k]]) for k, f in enumerate(sp.frequencies_hz)]
        out["shock_srs_input"] = Table("shock_srs_input", f"Shock response spectra of the input pulses (Q = {sp.q:g})",
                                       tuple(cols), rows)
        cols = [Column("frequency", "Hz", ".6g")]
        series = []
        for c, case in enumerate(s.cases):
            for p, name in enumerate(result.point_names):
                for a, ax in enumerate(XYZ):
                    cols.append(Column(f"{case.name} {name} {ax}", "g", ".6g"))
                    series.append(sp.acceleration_g[c, p, a])
        rows = [tuple([float(f)] + [float(v[k]) for v in series]) for k, f in enumerate(sp.frequencies_hz)]
        out["shock_srs_points"] = Table("shock_srs_points", f"Shock response spectra at the points (Q = {sp.q:g})",
                                        tuple(cols), rows)
    if s.history is not None:
        h = s.history
        for c, case in enumerate(s.cases):
            cols = [Column("time", "s", ".6g"), Column("input", "g", ".6g")]
            series = [h.input_g[c]]
            for p, name in enumerate(result.point_names):
                for a, ax in enumerate(XYZ):
                    cols.append(Column(f"a{ax} {name}", "g", ".6g"))
                    series.append(h.acceleration_g[c, p, a])
            for i, iso in enumerate(result.system.isolators):
                for a, ax in enumerate(PQR):
                    cols.append(Column(f"d{ax} {iso.name}", "mm", ".6g"))
                    series.append(h.isolator_deflection_m[c, i, a] * MM_PER_M)
            rows = [tuple([float(t)] + [float(v[k]) for v in series]) for k, t in enumerate(h.time_s[c])]
            key = f"shock_history_{c + 1}"
            out[key] = Table(key, f"Shock time histories: {case.name}", tuple(cols), rows)
    return out
