"""The shock pulses of the vibration profile (``excitation.shock``, SPEC §9).

One row per pulse: shape, peak, duration, rise and fall (trapezoid), the base axes and
the polarity; each pulse on each axis and polarity is one load case. A tabulated pulse
(shape "tabulated time history") has its rows ``[t, a]`` in a second table and comes
from or goes to CSV (:mod:`isolab.io.shock_csv`). Typical presets (never quoted from
MIL-STD-810) add a pulse in one click. The plot shows the selected pulse as the core
evaluates it (:class:`isolab.core.pulses.ShockPulse`). Every edit goes through
:meth:`ProjectDocument.edit` (undo, validation with messages that name the field).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
from PySide6.QtCore import Qt
from PySide6.QtWidgets import (
    QComboBox,
    QFileDialog,
    QGroupBox,
    QHBoxLayout,
    QHeaderView,
    QLabel,
    QPushButton,
    QVBoxLayout,
    QWidget,
)

from ..core.errors import IsolabError
from ..core.pulses import SHOCK_PRESETS, ShockPulse
from ..core.units import MS_PER_S, S_PER_MS
from ..io.project import shock_pulse_from_record
from ..io.schema import ShockPulseModel
from ..io.shock_csv import pulse_time_history, read_time_history_csv, write_time_history_csv
from ..report.shock_tables import PULSE_LABELS
from .document import DELETE, ProjectDocument
from .formatting import fmt_num
from .messages import NONNEGATIVE, POSITIVE, plain_problem
from .tables import Column, RecordTable, key_column, parse_cell, rename_record, unique_name
from .widgets import ErrorLabel, NumberField, PlotView, form

__all__ = ["ShockEditor", "PULSE_COLUMNS", "preset_record", "convert_shape", "parse_axes"]

_KINDS = {label: kind for kind, label in PULSE_LABELS.items()}
#: the default rise and fall of a pulse turned into a trapezoid, as a fraction of its duration
_TRAPEZOID_EDGE = 0.1


def parse_axes(text) -> list | str:
    """``"x, z"`` / ``"x z"`` / ``"xz"`` -> ``["x", "z"]`` (anything else is left for the schema to name)."""
    if isinstance(text, (list, tuple)):
        return list(text)
    text = str(text).strip().lower()
    parts = [p for p in re.split(r"[,;\s]+", text) if p]
    if len(parts) == 1 and len(parts[0]) > 1 and set(parts[0]) <= set("xyz"):
        parts = list(parts[0])
    return parts or text


def preset_record(key: str, existing=()) -> dict:
    """A project record of a typical preset pulse (named after it, unique among ``existing``)."""
    p = SHOCK_PRESETS[key]
    name = p.title
    if name in existing:
        name = unique_name(f"{p.title} 2", existing)
    rec = {"name": name, "pulse": p.kind, "peak_g": p.peak_g, "duration_ms": p.duration_s * MS_PER_S,
           "axes": ["x", "y", "z"], "polarity": "both", "note": "typical (not quoted from MIL-STD-810)"}
    if p.rise_s is not None:
        rec["rise_ms"] = p.rise_s * MS_PER_S
        rec["fall_ms"] = p.fall_s * MS_PER_S
    return rec


def _pulse_of(rec: dict) -> ShockPulse | None:
    try:
        return shock_pulse_from_record(ShockPulseModel.model_validate(rec))
    except (IsolabError, ValueError):
        return None


def convert_shape(rec: dict, kind: str) -> dict:
    """The record with another shape: a table keeps the old shape exactly (its breakpoints; a
    half-sine sampled), a table turned analytic keeps its peak and duration, a trapezoid gets
    rise and fall of 10 % of the duration."""
    old = rec.get("pulse")
    if kind == old:
        return rec
    rec = dict(rec)
    if kind == "table":
        pulse = _pulse_of(rec)
        rows = (pulse_time_history(pulse).tolist() if pulse is not None
                else [[0.0, 0.0], [0.005, float(rec.get("peak_g") or 1.0)], [0.011, 0.0]])
        rec["time_history"] = [[float(t), float(a)] for t, a in rows]
        for key in ("duration_ms", "rise_ms", "fall_ms", "peak_g"):
            rec.pop(key, None)
    elif old == "table":
        rows = rec.pop("time_history", None) or []
        pulse = _pulse_of({**rec, "pulse": "table", "time_history": rows}) if rows else None
        rec.setdefault("peak_g", float(pulse.peak_g) if pulse is not None and pulse.peak_g > 0 else 20.0)
        rec["duration_ms"] = pulse.duration_s * MS_PER_S if pulse is not None else 11.0
    if kind == "trapezoid":
        d = rec.get("duration_ms")
        edge = round(_TRAPEZOID_EDGE * d, 9) if isinstance(d, (int, float)) else 1.0
        rec.setdefault("rise_ms", edge)
        rec.setdefault("fall_ms", edge)
    else:
        rec.pop("rise_ms", None)
        rec.pop("fall_ms", None)
    rec["pulse"] = kind
    return rec


def _shape_column() -> Column:
    def get(rec):
        return PULSE_LABELS.get(rec.get("pulse"), rec.get("pulse"))

    def put(rec, value):
        value = str(value).strip()
        return convert_shape(rec, _KINDS.get(value, value))

    return Column("Shape", get, put, tuple(PULSE_LABELS.values()), "the pulse's shape (a table: its own rows [t, a])",
                  width=170, label="shape", numeric=False)


def _axes_column() -> Column:
    def get(rec):
        return ", ".join(rec.get("axes", ["x", "y", "z"]))

    def put(rec, value):
        rec = dict(rec)
        rec["axes"] = parse_axes(value)
        return rec

    return Column("Axes", get, put, (), "base axes the pulse is applied along, e.g. 'x, y, z' (one load case each)",
                  width=70, label="axes", numeric=False)


PULSE_COLUMNS = [
    key_column("Name", "name", text=True, width=150, label="name"),
    _shape_column(),
    key_column("Peak [g]", "peak_g", tooltip="peak base acceleration (a table: scales its rows to this peak)",
               width=70, label="peak", unit="g", check=POSITIVE),
    key_column("Duration [ms]", "duration_ms", tooltip="pulse duration (a table lasts until its last row)",
               width=90, label="duration", unit="ms", check=POSITIVE),
    key_column("Rise [ms]", "rise_ms", tooltip="trapezoid only: rise time", width=70, label="rise time", unit="ms",
               check=NONNEGATIVE),
    key_column("Fall [ms]", "fall_ms", tooltip="trapezoid only: fall time", width=70, label="fall time", unit="ms",
               check=NONNEGATIVE),
    _axes_column(),
    key_column("Polarity", "polarity", choices=("both", "positive", "negative"),
               tooltip="both: the pulse and its mirror image, two load cases per axis", width=80, label="polarity"),
    key_column("Note", "note", text=True, width=160, label="note"),
]


def _ms_pair_column() -> Column:
    def get(rec):
        return rec[0] * MS_PER_S if isinstance(rec[0], (int, float)) else rec[0]

    def put(rec, value):
        rec = list(rec)
        v = parse_cell(value)
        rec[0] = v * S_PER_MS if isinstance(v, float) else v
        return rec

    return Column("t [ms]", get, put, (), "time from the start of the pulse", label="t", unit="ms", check=NONNEGATIVE)


def _g_pair_column() -> Column:
    def get(rec):
        return rec[1]

    def put(rec, value):
        rec = list(rec)
        rec[1] = parse_cell(value)
        return rec

    return Column("a [g]", get, put, (), "base acceleration (linear between rows, zero outside)", label="a", unit="g")


HISTORY_COLUMNS = [_ms_pair_column(), _g_pair_column()]


def _new_pulse(records):
    if not records:
        return preset_record("functional_20g_11ms_sawtooth")
    return rename_record(records[-1], records)


def _new_row(records):
    if not records:
        return [0.0, 0.0]
    t, a = records[-1]
    step = (records[-1][0] - records[-2][0]) if len(records) > 1 else 0.001
    return [t + step, 0.0]


class ShockEditor(QWidget):
    """The shock pulses tab of the vibration profile (see the module docstring)."""

    def __init__(self, document: ProjectDocument, parent=None):
        super().__init__(parent)
        self.document = document
        outer = QVBoxLayout(self)
        self.box = QGroupBox("Shock pulses (each pulse on each listed axis and polarity is one load case)")
        self.box.setCheckable(True)
        self.box.toggled.connect(self._toggle)
        outer.addWidget(self.box)
        lay = QVBoxLayout(self.box)
        lay.addLayout(self._build_top())
        self.pulses = RecordTable(document, ("excitation", "shock"), PULSE_COLUMNS, new_record=_new_pulse,
                                  edit_text="Edit shock pulse", min_rows=1, rename=rename_record)
        header = self.pulses.view.horizontalHeader()
        for i, col in enumerate(PULSE_COLUMNS):  # numbers and shapes whole; the note takes what is left
            header.setSectionResizeMode(i, QHeaderView.ResizeMode.Stretch if col.label == "note"
                                        else QHeaderView.ResizeMode.ResizeToContents)
        self.pulses.model.fallback = self._derived
        self.pulses.view.setMinimumHeight(130)
        lay.addWidget(self.pulses, 2)
        row = QHBoxLayout()
        self.plot = PlotView("Shock pulse", "time [ms]", "base acceleration [g]")
        row.addWidget(self.plot, 3)
        self.history_box = QGroupBox("Time history of the tabulated pulse")
        hl = QVBoxLayout(self.history_box)
        self.history = RecordTable(document, ("excitation", "shock", 0, "time_history"), HISTORY_COLUMNS,
                                   new_record=_new_row, edit_text="Edit time history", min_rows=2, compact=True)
        self.history.view.setMinimumHeight(150)
        hl.addWidget(self.history)
        self.history_box.setMinimumWidth(270)
        self.history_box.setMaximumWidth(330)
        row.addWidget(self.history_box, 1)
        lay.addLayout(row, 3)
        buttons = QHBoxLayout()
        self.import_button = QPushButton("Import time history CSV…")
        self.import_button.setToolTip("A tabulated pulse from a CSV file ('time [s],acceleration [g]'): it replaces "
                                      "the time history of the selected tabulated pulse, or becomes a new pulse")
        self.import_button.clicked.connect(self._import_dialog)
        self.export_button = QPushButton("Export selected pulse CSV…")
        self.export_button.setToolTip("The selected pulse as a time history (a half-sine sampled at 201 points)")
        self.export_button.clicked.connect(self._export_dialog)
        buttons.addWidget(self.import_button)
        buttons.addWidget(self.export_button)
        buttons.addStretch(1)
        lay.addLayout(buttons)
        self.error = ErrorLabel()
        lay.addWidget(self.error)
        self.pulses.view.selectionModel().currentRowChanged.connect(lambda *_: self.show_selected())
        document.project_changed.connect(self.refresh)
        self.refresh()

    def _build_top(self) -> QHBoxLayout:
        row = QHBoxLayout()
        row.addWidget(QLabel("Typical pulse:"))
        self.preset = QComboBox()
        for key, p in SHOCK_PRESETS.items():
            self.preset.addItem(p.title, key)
        self.preset.setToolTip("Typical values in the style of MIL-STD-810 functional and crash-hazard shocks; "
                               "not quoted from the standard")
        row.addWidget(self.preset)
        self.add_preset_button = QPushButton("Add")
        self.add_preset_button.clicked.connect(lambda: self.add_preset(self.preset.currentData()))
        row.addWidget(self.add_preset_button)
        row.addSpacing(16)
        self.cases = QLabel()
        self.cases.setToolTip("each pulse on each of its axes in each polarity")
        row.addWidget(self.cases)
        row.addSpacing(16)
        f = form()
        self.srs_q = NumberField(self.document, ("analysis", "srs_q"), label="SRS quality factor Q",
                                 check=POSITIVE, text="Edit SRS Q", default=10.0,
                                 tooltip="Q of the shock response spectra (damping ratio 1/(2Q)); 10 is usual")
        self.srs_q.line.setMaximumWidth(70)
        f.addRow("SRS Q", self.srs_q)
        row.addLayout(f)
        row.addStretch(1)
        return row

    # -- state ---------------------------------------------------------------------------
    def records(self) -> list:
        return self.pulses.model.records()

    def current_row(self) -> int:
        row = self.pulses.current_row()
        n = self.pulses.model.rowCount()
        return row if 0 <= row < n else (0 if n else -1)

    def selected_pulse(self) -> ShockPulse | None:
        """The selected pulse as the analysis sees it (None without shock)."""
        pulses = self.document.model.excitation.shock
        row = self.current_row()
        if pulses is None or not 0 <= row < len(pulses):
            return None
        return shock_pulse_from_record(pulses[row], f"excitation.shock[{row}]")

    def _derived(self, row, col):
        """Grey values a tabulated pulse derives from its rows (peak, duration); '—' where a shape has none."""
        pulses = self.document.model.excitation.shock
        if pulses is None or not 0 <= row < len(pulses):
            return None
        rec = pulses[row]
        if col.label in ("rise time", "fall time") and rec.pulse != "trapezoid":
            return "—", "only a trapezoid has rise and fall times"
        if rec.pulse == "table" and col.label in ("peak", "duration"):
            pulse = shock_pulse_from_record(rec)
            if col.label == "peak":
                return float(pulse.peak_g), "the largest |a| of the time history (type a value to scale it)"
            return pulse.duration_s * MS_PER_S, "from the time history (its last row)"
        return None

    def refresh(self):
        shock = self.document.model.excitation.shock
        self.box.blockSignals(True)
        self.box.setChecked(shock is not None)
        self.box.blockSignals(False)
        n = sum(len(p.axes) * (2 if p.polarity == "both" else 1) for p in shock or [])
        self.cases.setText(f"{n} load case{'s' if n != 1 else ''}" if shock else "")
        if self.isVisible():
            self.show_selected()
        else:
            self._stale = True

    def showEvent(self, event):
        super().showEvent(event)
        if getattr(self, "_stale", True):
            self.show_selected()

    def show_selected(self):
        """Plot the selected pulse; show its time history when it is tabulated."""
        self._stale = False
        pulse = self.selected_pulse()
        row = self.current_row()
        is_table = pulse is not None and pulse.kind == "table"
        self.history_box.setVisible(is_table)
        if is_table:
            self.history.model.set_path(("excitation", "shock", row, "time_history"))
            self.history_box.setTitle(f"Time history of {pulse.name}")
        self.export_button.setEnabled(pulse is not None)
        self.plot.begin()
        if pulse is not None:
            d = pulse.duration_s
            bp = pulse.breakpoints_s()
            t = np.union1d(np.linspace(-0.1 * d, 1.3 * d, 700), np.concatenate([bp, bp - 1e-9 * d]))
            a = pulse.acceleration_g(t)
            rec = self.document.model.excitation.shock[row]
            dv = f"Δv {fmt_num(pulse.velocity_change_m_per_s, '.3g')} m/s"
            self.plot.add_curve("positive", t * MS_PER_S, a, color="#1f5fbf", width=2,
                                label=f"{pulse.name}" + (" (+)" if rec.polarity == "both" else "") + f", {dv}")
            if rec.polarity == "both":
                self.plot.add_curve("negative", t * MS_PER_S, -a, color="#1f5fbf", width=1,
                                    style=Qt.PenStyle.DashLine, label="mirror (−)")
            if rec.polarity == "negative":
                self.plot.curves["positive"].setData(t * MS_PER_S, -a)
            if is_table:
                rows = pulse.time_history
                sign = -1.0 if rec.polarity == "negative" else 1.0
                self.plot.add_curve("rows", rows[:, 0] * MS_PER_S, sign * rows[:, 1], color="#1f5fbf", width=0,
                                    symbol="o", size=6, legend=False)
            if is_table:
                shape = f"tabulated, {len(pulse.time_history)} rows, peak {fmt_num(pulse.peak_g)} g"
            else:
                shape = f"{fmt_num(pulse.peak_g)} g {fmt_num(d * MS_PER_S)} ms {PULSE_LABELS[pulse.kind]}"
            self.plot.set_labels(title=f"{pulse.name}: {shape}, on {', '.join(rec.axes)}")
        else:
            self.plot.set_labels(title="Shock pulse (none: tick the box to add one)")
        self.plot.end()
        if pulse is not None:
            self.plot.plot.setXRange(-0.1 * pulse.duration_s * MS_PER_S, 1.3 * pulse.duration_s * MS_PER_S, padding=0)
            self.plot.plot.enableAutoRange(axis="y")
        else:
            self.plot.autorange()

    # -- edits ---------------------------------------------------------------------------
    def _toggle(self, on):
        shock = self.document.model.excitation.shock
        if on and shock is None:
            problems = self.document.edit(("excitation", "shock"), [preset_record("functional_20g_11ms_sawtooth")],
                                          "Add shock pulses")
        elif not on and shock is not None:
            problems = self.document.edit(("excitation", "shock"), DELETE, "Remove shock pulses")
        else:
            return
        self.show_problems(problems)

    def show_problems(self, problems):
        self.error.show_problems([plain_problem(p, self.document.model) for p in problems])
        return problems

    def add_preset(self, key: str) -> list[str]:
        """Add the typical pulse ``key`` of :data:`~isolab.core.pulses.SHOCK_PRESETS` (one undoable edit)."""
        records = self.records() if self.document.model.excitation.shock is not None else []
        records.append(preset_record(key, [r.get("name") for r in records]))
        problems = self.show_problems(self.document.edit(("excitation", "shock"), records,
                                                         f"Add {SHOCK_PRESETS[key].title}"))
        if not problems:
            self.pulses.select_row(len(records) - 1)
        return problems

    def import_csv(self, path) -> list[str]:
        """A time history from CSV: it replaces the selected tabulated pulse's rows, or becomes a new pulse."""
        try:
            rows = read_time_history_csv(path)
        except (IsolabError, ValueError) as exc:
            self.error.show_problems([str(exc)])
            return [str(exc)]
        records = self.records() if self.document.model.excitation.shock is not None else []
        row = self.current_row()
        if 0 <= row < len(records) and records[row].get("pulse") == "table":
            records[row]["time_history"] = rows
            records[row].pop("peak_g", None)  # the file's own values
            text, select = f"Import time history into {records[row]['name']}", row
        else:
            existing = [r.get("name") for r in records]
            name = Path(path).stem or "pulse"
            if name in existing:
                name = unique_name(f"{name} 2", existing)
            records.append({"name": name, "pulse": "table", "time_history": rows, "axes": ["x", "y", "z"],
                            "polarity": "both", "note": f"from {Path(path).name}"})
            text, select = f"Import shock pulse {name}", len(records) - 1
        problems = self.show_problems(self.document.edit(("excitation", "shock"), records, text))
        if not problems:
            self.pulses.select_row(select)
        return problems

    def export_csv(self, path) -> list[str]:
        pulse = self.selected_pulse()
        if pulse is None:
            return self.show_problems(["no shock pulse to export"])
        try:
            write_time_history_csv(pulse, path)
        except (OSError, IsolabError, ValueError) as exc:
            return self.show_problems([f"Could not write {path}: {exc}"])
        self.error.show_problems([])
        return []

    def _import_dialog(self):
        name, _ = QFileDialog.getOpenFileName(self, "Import shock time history", "", "CSV files (*.csv);;All files (*)")
        if name:
            self.import_csv(name)

    def _export_dialog(self):
        pulse = self.selected_pulse()
        stem = re.sub(r"[^\w\-]+", "_", pulse.name).strip("_") if pulse is not None else "pulse"
        name, _ = QFileDialog.getSaveFileName(self, "Export shock pulse", f"{stem}.csv", "CSV files (*.csv)")
        if name:
            self.export_csv(name)
