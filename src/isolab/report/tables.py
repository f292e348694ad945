"""The report's tables as plain data, shared by the PDF and the CSV files.

Each :class:`Table` holds raw numbers in display units (mm, deg, g, Hz, N, %);
the PDF formats them with each column's format, the CSV writes them at full
precision. Headers carry the unit, ``frequency [Hz]``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..core.analysis import AnalysisResult
from ..core.limits import LIMITS, LimitCheck
from ..core.modal import DOF_NAMES
from ..core.psd import loglog_segment_integral
from ..core.units import MM_PER_M
from ._text import ZERO_BELOW, format_number

__all__ = [
    "Column", "Table", "limit_checks", "design_tables", "modal_tables", "static_tables",
    "harmonic_tables", "random_tables", "limits_table", "analysis_tables", "beyond", "summarised",
]

XYZ = ("x", "y", "z")
PQR = ("p", "q", "r")


@dataclass(frozen=True)
class Column:
    """A table column: name, ASCII unit ('' for none), display format ('s' = text).

    ``fmt`` is a format spec, ``"s"`` (text), ``"d"`` (whole numbers) or ``"margin"``
    (a signed percentage: one decimal below 1000 %, three significant digits above).
    ``zero``: |values| below it print as 0 (numerical noise); by default a threshold
    that suits the unit.
    """

    name: str
    unit: str = ""
    fmt: str = ".5g"
    zero: float | None = None

    @property
    def header(self) -> str:
        return f"{self.name} [{self.unit}]" if self.unit else self.name

    def text(self, value) -> str:
        """A cell as printed (PDF, GUI, terminal): the column's format, numerical noise as 0."""
        if self.fmt == "s" or not isinstance(value, (int, float)) or isinstance(value, bool):
            return "" if value is None else str(value)
        if self.fmt == "d" and isinstance(value, int):
            return str(value)
        zero = self.zero if self.zero is not None else ZERO_BELOW.get(self.unit, 0.0)
        fmt = self.fmt
        if fmt == "margin":
            fmt = "+.1f" if abs(float(value)) < 1000 else "+.3g"
        return format_number(value, fmt, zero)

    @property
    def numeric(self) -> bool:
        return self.fmt != "s"


@dataclass(frozen=True)
class Table:
    """One table of the report.

    Attributes
    ----------
    key : str — file stem of its CSV (``modal`` -> ``modal.csv``)
    title : str
    columns : tuple of Column
    rows : list of tuples — numbers in the columns' units, or text (or a 2-D float array
        for the long all-numeric curve tables)
    note : str — a sentence printed under the table
    highlight : frozenset of (row, column) — cells beyond a limit
    """

    key: str
    title: str
    columns: tuple
    rows: list
    note: str = ""
    highlight: frozenset = field(default_factory=frozenset)

    @property
    def headers(self) -> list:
        return [c.header for c in self.columns]

    def text_rows(self) -> list[list[str]]:
        """Every row as printed (see :meth:`Column.text`)."""
        return [[c.text(v) for c, v in zip(self.columns, row)] for row in self.rows]

    def column(self, name) -> list:
        """The values of the column with this header (or name)."""
        for i, c in enumerate(self.columns):
            if name in (c.header, c.name):
                return [row[i] for row in self.rows]
        raise KeyError(f"{self.key}: no column {name!r} (columns: {', '.join(self.headers)})")


def summarised(table: Table, max_rows: int) -> Table:
    """``table`` itself when it has at most ``max_rows`` rows; else the first rows and the rows
    with a cell beyond a limit (up to ``max_rows`` in all, in table order), with a note that
    the full table is in its CSV file (``<key>.csv``)."""
    n = len(table.rows)
    if n <= max_rows:
        return table
    beyond = sorted({i for i, _ in table.highlight})
    flagged = beyond[: max_rows // 2]
    first = [i for i in range(max_rows) if i not in set(flagged)][: max_rows - len(flagged)]
    keep = sorted(set(first) | set(flagged))
    index = {old: new for new, old in enumerate(keep)}
    what = "the first rows" + (" and those beyond a limit" if flagged else "")
    more = f" ({len(beyond)} rows beyond a limit in all)" if len(beyond) > len(flagged) else ""
    note = (f"{table.note} " if table.note else "") + (
        f"Shown: {len(keep)} of {n} rows ({what}){more}; every row is in {table.key}.csv of the CSV report.")
    return Table(table.key, table.title, table.columns, [table.rows[i] for i in keep], note,
                 frozenset((index[i], j) for i, j in table.highlight if i in index))


def _cols(*specs) -> tuple:
    return tuple(Column(*s) if isinstance(s, tuple) else Column(s, "", "s") for s in specs)


def _axis_cols(prefix, unit, fmt=".5g", axes=XYZ):
    return tuple(Column(f"{prefix}{a}", unit, fmt) for a in axes)


def _floats(values, scale=1.0):
    return tuple(float(v) * scale for v in np.asarray(values).reshape(-1))


# --------------------------------------------------------------------------- limits

def _set_limits(project) -> dict:
    """{LimitSpec: value as in the file} of the limits the project sets, in registry order."""
    opt = project.model.optimization
    if opt is None:
        return {}
    return {spec: getattr(opt.limits, spec.key) for spec in LIMITS if getattr(opt.limits, spec.key) is not None}


def limit_checks(project, result: AnalysisResult) -> list[LimitCheck]:
    """The limit checks of ``result``; a result analysed without limits is checked against the project's."""
    if result.checks:
        return list(result.checks)
    return result.check(project.limits())


def limits_table(project, checks) -> Table:
    """Pass/fail of every limit with its margin; set limits that cannot be checked say why."""
    rows = []
    highlight = set()
    checked = {c.name for c in checks}
    for c in checks:
        ok = bool(np.all(c.ok))
        if not ok:
            highlight.add((len(rows), 7))
        sense = "max" if c.sense == "max" else "min"
        rows.append((c.label, sense, c.display_limit, float(c.display_value), c.unit, c.where,
                     float(c.margin) * 100.0, "PASS" if ok else "FAIL"))
    for spec in _set_limits(project):
        if spec.key not in checked:
            rows.append((spec.label, "", None, None, spec.unit, "", None,
                         f"not checked: no {spec.needs or 'matching'} excitation"))
    n_fail = sum(1 for r in rows if r[7] == "FAIL")
    if not rows:
        note = "The project sets no limits (optimization.limits)."
    elif n_fail:
        note = f"{n_fail} of {len(checks)} checked limits violated."
    else:
        note = f"All {len(checks)} checked limits are met."
    note += (" Margin = share of the limit still free (negative = violated); the response PSD"
             " envelope is checked as the ratio response / envelope <= 1.") if rows else ""
    return Table(
        "limits", "Limits: pass/fail summary",
        _cols("limit", ("sense", "", "s"), ("limit value", "", ".4g"), ("worst value", "", ".4g"),
              ("unit", "", "s"), "where", ("margin", "%", "margin"), "status"),
        rows, note, frozenset(highlight),
    )


# --------------------------------------------------------------------------- design

def design_tables(project, result: AnalysisResult) -> list[Table]:
    """The design as entered: body, isolators (and their types), points, excitation, limits."""
    from .isolator_type_tables import isolator_type_tables

    m = project.model
    body = m.body
    inertia = body.inertia_kgm2
    rows = [("mass", body.mass_kg, "kg")]
    rows += [(f"I{k}", getattr(inertia, k), "kg m^2") for k in ("xx", "yy", "zz", "xy", "xz", "yz")]
    if body.dimensions_mm is not None:
        rows += [(f"box size {a}", v, "mm") for a, v in zip(XYZ, body.dimensions_mm)]
        centre = body.box_center_mm if body.box_center_mm is not None else [0.0, 0.0, 0.0]
        rows += [(f"box centre {a}", v, "mm") for a, v in zip(XYZ, centre)]
    rows += [(f"gravity {a}", v, "m/s^2") for a, v in zip(XYZ, m.gravity_ms2)]
    out = [Table("body", "Rigid body and gravity", _cols("quantity", ("value", "", ".8g"), ("unit", "", "s")), rows,
                 "Inertia about the CG; products are the positive integrals of xy dm etc. "
                 "(entered with a minus sign in the inertia tensor).")]

    isolators = project.system().isolators
    typed = any(iso.isolator_type is not None for iso in isolators)
    note = ("Position from the CG; kp, kq, kr along the isolator's own axes p, q, r; "
            "orientation R = Rx(rx) Ry(ry) Rz(rz), global stiffness Kg = R^T diag(k) R.")
    if typed:
        note += (" For an isolator of a type: the static stiffness at the type's reference temperature and the "
                 "loss-factor scale (the largest loss factor of its table).")
    out.append(Table(
        "isolators", "Isolators",
        _cols("isolator") + (_cols("type") if typed else ()) + _axis_cols("", "mm", ".6g")
        + _axis_cols("k", "N/m", ".6g", PQR) + (Column("loss factor eta", "-", ".4g"),) + _axis_cols("r", "deg", ".4g"),
        [(rec.name, *((rec.type or "",) if typed else ()), *rec.position_mm, *_floats(iso.stiffness_n_per_m),
          float(iso.loss_factor), *rec.orientation_deg)
         for rec, iso in zip(m.isolators, isolators)],
        note,
    ))
    out += isolator_type_tables(project)
    out.append(Table(
        "points", "Reported points (CG first)",
        _cols("point") + _axis_cols("", "mm", ".6g"),
        [(name, *_floats(pos, MM_PER_M)) for name, pos in zip(result.point_names, result.point_positions_m)],
        "Positions from the CG in global axes.",
    ))

    h = m.excitation.harmonic
    exc = project.harmonic()
    if h is not None and exc is not None:
        rows = []
        for i, (tm, tone) in enumerate(zip(h.tones, exc.tones)):
            rows.append((i + 1, tm.label or "", tone.frequency_hz, tone.acceleration_g, tone.displacement_m * MM_PER_M,
                         "acceleration" if tm.acceleration_g is not None else "displacement"))
        out.append(Table(
            "tones", "Harmonic excitation: tones",
            _cols(("tone", "", "d"), "label", ("frequency", "Hz", ".5g"), ("acceleration amplitude", "g", ".4g"),
                  ("displacement amplitude", "mm", ".4g"), "given as"),
            rows,
            f"Axes {', '.join(h.axes)}, all in phase with the same amplitude.",
        ))
    r = m.excitation.random
    rexc = project.random()
    if r is not None and rexc is not None:
        psd = rexc.psd
        f, s = psd.frequencies_hz, psd.levels_g2_per_hz
        seg = loglog_segment_integral(f[:-1], s[:-1], f[1:], s[1:])
        cumulative = np.sqrt(np.concatenate([[0.0], np.cumsum(seg)]))
        rows = []
        for i in range(f.size):
            slope = None
            if i + 1 < f.size and s[i] > 0 and s[i + 1] > 0:
                slope = 10 * np.log10(s[i + 1] / s[i]) / np.log2(f[i + 1] / f[i])
            rows.append((float(f[i]), float(s[i]), slope, float(cumulative[i])))
        out.append(Table(
            "input_psd", "Random excitation: acceleration PSD breakpoints",
            _cols(("frequency", "Hz", ".6g"), ("level", "g^2/Hz", ".5g"), ("slope to next", "dB/oct", "+.2f"),
                  ("cumulative", "g-rms", ".5g")),
            rows,
            f"Overall {psd.grms():.4f} g-rms per excited axis (exact for the log-log segments); "
            f"axes {', '.join(r.axes)}, {r.correlation}; zero outside {psd.f_min:g}-{psd.f_max:g} Hz.",
        ))
    settings = _set_limits(project)
    if settings:
        rows = []
        for spec, value in settings.items():
            if spec.value_kind == "psd":
                value = "; ".join(f"{a:g} Hz: {b:g}" for a, b in value)
            rows.append((spec.label, value, spec.unit, spec.applies_to))
        out.append(Table("limit_settings", "Limits", _cols("limit", ("value", "", ".6g"), ("unit", "", "s"),
                                                            "applies to"), rows))
    return out


# --------------------------------------------------------------------------- results

def modal_tables(result: AnalysisResult) -> list[Table]:
    modal = result.modal
    freq = modal.frequencies_hz
    ke = modal.kinetic_energy_fraction * 100.0
    static_f = getattr(modal, "static_stiffness_frequencies_hz", None)  # frequency-dependent isolators only
    modal_rows = [(i + 1, float(f), float(f) * 2 * np.pi) for i, f in enumerate(freq)]
    modal_cols = _cols(("mode", "", "d"), ("frequency", "Hz", ".4f"), ("angular frequency", "rad/s", ".4f"))
    modal_note = ""
    extra = []
    if static_f is not None:
        modal_note = ("Frequency-dependent isolators: each mode's frequency is self-consistent (the isolators' "
                      "dynamic stiffness at that frequency).")
        extra.append(Table(
            "modal_frequency_dependence", "Natural frequencies: dynamic and static stiffness",
            _cols(("mode", "", "d"), ("self-consistent frequency", "Hz", ".4f"),
                  ("frequency with static stiffness", "Hz", ".4f"), ("modal loss factor", "-", ".4g")),
            [(i + 1, float(f), float(fs), float(eta)) for i, (f, fs, eta) in
             enumerate(zip(freq, static_f, modal.loss_factor))],
            "Each mode with the isolators' storage stiffness at its own frequency, beside the modes of the static "
            "stiffness at the same temperature; the modal loss factor is the mode's at its own frequency."))
    energy_rows = []
    for i, f in enumerate(freq):
        k = int(np.argmax(ke[i]))
        energy_rows.append((i + 1, float(f), *_floats(ke[i]), f"{DOF_NAMES[k]} ({ke[i, k]:.1f} %)"))
    return [
        Table("modal", "Natural frequencies", modal_cols, modal_rows, modal_note),
        *extra,
        Table("energy_distribution", "Natural frequencies and modal kinetic energy distribution",
              _cols(("mode", "", "d"), ("frequency", "Hz", ".4f"))
              + tuple(Column(d, "%", ".1f") for d in DOF_NAMES) + _cols("dominant"),
              energy_rows,
              "Share of each mode's kinetic energy in each degree of freedom of the CG "
              "(rows sum to 100 %); a well decoupled mount has one dominant dof per mode."),
    ]


def beyond(values, limit, first_col, scale=1.0) -> set:
    """(row, col) of |values| (rows x cols) above ``limit`` (None = no limit)."""
    if limit is None:
        return set()
    v = np.abs(np.asarray(values, dtype=float)) * scale
    return {(int(i), int(j) + first_col) for i, j in zip(*np.nonzero(v > limit * (1 + 1e-12)))}


def static_tables(project, result: AnalysisResult) -> list[Table]:
    st = result.static
    names = [iso.name for iso in result.system.isolators]
    limits = project.limits()
    lim_mm = None if limits.static_deflection_m is None else limits.static_deflection_m * MM_PER_M
    lim_deg = None if limits.static_rotation_rad is None else np.degrees(limits.static_rotation_rad)
    rot_deg = np.degrees(st.rotation_rad)
    body_rows = [("CG translation", "mm", *_floats(st.cg_translation_m, MM_PER_M)), ("body rotation", "deg", *_floats(rot_deg))]
    body_hl = {(1, c) for _, c in beyond(rot_deg[None, :], lim_deg, 2)}
    defl = st.isolator_deflection_m * MM_PER_M
    note = "Deflection = displacement of the isolator's body end (base fixed), global axes and the isolator's own p, q, r."
    if lim_mm is not None:
        note += f" Cells beyond the {lim_mm:g} mm limit are marked."
    return [
        Table("static_body", "Static deflection under gravity: body",
              _cols("quantity", ("unit", "", "s")) + tuple(Column(a, "", ".5g", 1e-9) for a in XYZ), body_rows,
              "Small rotations about the global X, Y, Z axes.", frozenset(body_hl)),
        Table("static_isolators", "Static deflection under gravity: isolators",
              _cols("isolator") + _axis_cols("d", "mm") + _axis_cols("d", "mm", ".5g", PQR),
              [(n, *_floats(defl[i]), *_floats(st.isolator_deflection_local_m[i], MM_PER_M)) for i, n in enumerate(names)],
              note, frozenset(beyond(defl, lim_mm, 1))),
        Table("static_isolator_forces", "Static isolator forces",
              _cols("isolator") + _axis_cols("F", "N") + _axis_cols("F", "N", ".5g", PQR),
              [(n, *_floats(st.isolator_force_n[i]), *_floats(st.isolator_force_local_n[i])) for i, n in enumerate(names)],
              "Force of each isolator on the body; together they carry the weight."),
    ]


def harmonic_tables(project, result: AnalysisResult) -> list[Table]:
    h = result.harmonic
    if h is None:
        return []
    limits = project.limits()
    lim_g = limits.harmonic_acceleration_g
    lim_mm = None if limits.harmonic_displacement_m is None else limits.harmonic_displacement_m * MM_PER_M
    rows, hl = [], set()
    for p, name in enumerate(result.point_names):
        for t, f in enumerate(h.frequencies_hz):
            a = h.acceleration_g[t, p]
            d = h.displacement_m[t, p] * MM_PER_M
            hl |= {(len(rows), c) for _, c in beyond(a[None, :], lim_g, 3)}
            hl |= {(len(rows), c) for _, c in beyond(d[None, :], lim_mm, 6)}
            rows.append((name, float(f), float(h.input_acceleration_g[t]), *_floats(a), *_floats(d)))
    cols = _cols("point", ("frequency", "Hz", ".5g"), ("input", "g", ".4g")) + _axis_cols("a", "g", ".4g") \
        + _axis_cols("d", "mm", ".4g")
    sum_rows = [(name, *_floats(h.acceleration_sum_g[p]), *_floats(h.displacement_sum_m[p], MM_PER_M))
                for p, name in enumerate(result.point_names)]
    iso_rows = []
    for i, iso in enumerate(result.system.isolators):
        for t, f in enumerate(h.frequencies_hz):
            iso_rows.append((iso.name, float(f), *_floats(h.isolator_deflection_m[t, i], MM_PER_M),
                             *_floats(h.isolator_deflection_local_m[t, i], MM_PER_M), *_floats(h.isolator_force_n[t, i])))
    note = "Amplitudes per tone at each point and axis."
    if lim_g is not None or lim_mm is not None:
        note += " The harmonic limits apply to every single tone; cells beyond them are marked."
    return [
        Table("harmonic_points", "Harmonic response amplitudes per tone", cols, rows, note, frozenset(hl)),
        Table("harmonic_sum", "Harmonic response: sum over tones",
              _cols("point") + _axis_cols("a", "g", ".4g") + _axis_cols("d", "mm", ".4g"), sum_rows,
              "Sum of the tone amplitudes: an upper bound of the combined peak (the harmonic objective)."),
        Table("harmonic_isolators", "Dynamic isolator deflection and force, harmonic amplitudes",
              _cols("isolator", ("frequency", "Hz", ".5g")) + _axis_cols("d", "mm", ".4g")
              + _axis_cols("d", "mm", ".4g", PQR) + _axis_cols("F", "N", ".4g"),
              iso_rows, "Relative displacement across each isolator (body end minus base), global and own axes."),
    ]


def random_tables(project, result: AnalysisResult) -> list[Table]:
    r = result.random
    if r is None:
        return []
    limits = project.limits()
    lim_g = limits.random_acceleration_grms
    lim_mm = None if limits.random_displacement_m_rms is None else limits.random_displacement_m_rms * MM_PER_M
    perf = r.isolation_performance_pct
    acc = r.acceleration_grms
    disp = r.displacement_rms_m * MM_PER_M
    n_axes = int(np.sum(r.excited_axes))
    rows = [(name, *_floats(acc[p]), *_floats(disp[p]), float(perf[p])) for p, name in enumerate(result.point_names)]
    hl = beyond(acc, lim_g, 1) | beyond(disp, lim_mm, 4)
    iso_rows = [(iso.name, *_floats(r.isolator_deflection_rms_m[i], MM_PER_M), *_floats(r.isolator_deflection_rms_m[i], 3 * MM_PER_M),
                 *_floats(r.isolator_force_rms_n[i])) for i, iso in enumerate(result.system.isolators)]
    return [
        Table("random_points", "Random response RMS and isolation performance",
              _cols("point") + _axis_cols("a", "g-rms", ".4g") + _axis_cols("d", "mm-rms", ".4g")
              + (Column("isolation performance", "%", ".2f"),),
              rows,
              f"Input {r.input_grms:.4f} g-rms on each of {n_axes} excited axis(es). Isolation performance "
              "(thesis Eq. 74) = (a_in sqrt(n) - |a_out|) / (a_in sqrt(n)) x 100 %, n excited axes.",
              frozenset(hl)),
        Table("random_isolators", "Dynamic isolator deflection and force, random",
              _cols("isolator") + _axis_cols("d", "mm-rms", ".4g") + _axis_cols("3-sigma d", "mm", ".4g")
              + _axis_cols("F", "N-rms", ".4g"),
              iso_rows, "Relative displacement across each isolator in global axes: the sway space to keep free "
                        "is about the 3-sigma value."),
    ]


def analysis_tables(project, result: AnalysisResult, checks=None) -> dict:
    """Every table of an analysis report, ``{key: Table}`` in report order."""
    from .shock_tables import shock_tables

    if checks is None:
        checks = limit_checks(project, result)
    from .isolator_type_tables import temperature_table

    tables = design_tables(project, result)
    by_temperature = temperature_table(result)
    if by_temperature is not None:
        tables.append(by_temperature)
    tables += modal_tables(result)
    tables += static_tables(project, result)
    tables += harmonic_tables(project, result)
    tables += random_tables(project, result)
    tables += shock_tables(project, result)
    tables.append(limits_table(project, checks))
    return {t.key: t for t in tables}
