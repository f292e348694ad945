"""Input panels, in the order of the engineer's work: rigid body, isolators, gravity,
points of interest, vibration profile, limits and objective.

Every field is bound to one key of the project file (units in the label, as in the
file) and writes through :class:`~isolab.gui.document.ProjectDocument`.
"""

from __future__ import annotations

import math

import numpy as np
from PySide6.QtCore import Qt
from PySide6.QtWidgets import (
    QCheckBox,
    QComboBox,
    QFileDialog,
    QGroupBox,
    QHBoxLayout,
    QHeaderView,
    QLabel,
    QLineEdit,
    QPushButton,
    QTableWidget,
    QTableWidgetItem,
    QTabWidget,
    QVBoxLayout,
    QWidget,
)

from ..core.errors import IsolabError
from ..core.excitation import acceleration_g_from_displacement, displacement_m_from_acceleration
from ..core.psd import AccelerationPsd
from ..io.profile_csv import read_psd_csv, read_tones_csv, write_psd_csv, write_tones_csv
from .document import DELETE, ProjectDocument
from .profile_generator import ProfileGenerator
from .tables import RecordTable, key_column, pair_column, rename_record, unique_name, vector_column
from .widgets import (
    BoundField,
    ChoiceField,
    CopyTable,
    ErrorLabel,
    NumberField,
    PlotView,
    TextField,
    VectorField,
    fmt,
    fmt_num,
    form,
)

__all__ = [
    "Panel", "BodyPanel", "IsolatorsPanel", "GravityPanel", "PointsPanel", "VibrationPanel", "LimitsPanel",
    "AxesField", "fill_limit_table",
]

MM = 1e-3


class Panel(QWidget):
    """A page of the workbench: a heading, a short explanation and its content."""

    title = ""
    intro = ""

    def __init__(self, document: ProjectDocument, parent=None):
        super().__init__(parent)
        self.document = document
        self.layout_ = QVBoxLayout(self)
        self.layout_.setContentsMargins(12, 10, 12, 10)
        head = QLabel(f"<h2 style='margin:0'>{self.title}</h2>")
        self.layout_.addWidget(head)
        if self.intro:
            intro = QLabel(self.intro)
            intro.setWordWrap(True)
            intro.setStyleSheet("color: #444;")
            self.layout_.addWidget(intro)

    def add(self, widget, stretch=0):
        self.layout_.addWidget(widget, stretch)
        return widget


class AxesField(BoundField):
    """Check boxes for the excited axes (x, y, z)."""

    def build(self):
        self.boxes = []
        for a in "xyz":
            box = QCheckBox(a)
            box.toggled.connect(lambda *_: self.commit())
            self.boxes.append(box)
            self.row.addWidget(box)
        self.row.addStretch(1)

    def text_value(self):
        axes = [a for a, b in zip("xyz", self.boxes) if b.isChecked()]
        return axes

    def show_value(self, value):
        value = value or []
        for a, b in zip("xyz", self.boxes):
            b.blockSignals(True)
            b.setChecked(a in value)
            b.blockSignals(False)


# ---------------------------------------------------------------------------------------
class BodyPanel(Panel):
    title = "Rigid body"
    intro = ("Mass properties about the centre of mass (CG), which is the origin of the global frame. "
             "Products of inertia are the positive integrals ∫xy dm, ∫xz dm, ∫yz dm. "
             "The outline box is used only for the layout view.")

    def __init__(self, document, parent=None):
        super().__init__(document, parent)
        box = QGroupBox("Project")
        f = form(box)
        self.name = TextField(document, ("name",), text="Rename project")
        self.description = TextField(document, ("description",), text="Edit description")
        f.addRow("Name", self.name)
        f.addRow("Description", self.description)
        self.add(box)
        box = QGroupBox("Mass properties")
        f = form(box)
        self.mass = NumberField(document, ("body", "mass_kg"), "kg", text="Edit mass")
        f.addRow("Mass", self.mass)
        self.inertia = {}
        for key, label in (("xx", "Ixx"), ("yy", "Iyy"), ("zz", "Izz"), ("xy", "Ixy"), ("xz", "Ixz"), ("yz", "Iyz")):
            field = NumberField(document, ("body", "inertia_kgm2", key), "kg·m²", text=f"Edit {label}")
            self.inertia[key] = field
            f.addRow(label, field)
        self.add(box)
        box = QGroupBox("Outline (layout view only)")
        f = form(box)
        self.dimensions = VectorField(document, ("body", "dimensions_mm"), "mm", optional=True,
                                      text="Edit outline dimensions")
        self.box_center = VectorField(document, ("body", "box_center_mm"), "mm", optional=True,
                                      text="Edit outline centre")
        f.addRow("Box size", self.dimensions)
        f.addRow("Box centre", self.box_center)
        self.add(box)
        self.layout_.addStretch(1)


class GravityPanel(Panel):
    title = "Gravity"
    intro = ("Gravitational acceleration vector in global axes; it loads the isolators statically "
             "(static deflection). Standard gravity is 9.80665 m/s².")

    def __init__(self, document, parent=None):
        super().__init__(document, parent)
        box = QGroupBox("Gravity vector")
        f = form(box)
        self.gravity = VectorField(document, ("gravity_ms2",), "m/s²", text="Edit gravity")
        f.addRow("g", self.gravity)
        self.magnitude = QLabel()
        f.addRow("Magnitude", self.magnitude)
        row = QHBoxLayout()
        for label, vec in (("−Y standard", [0.0, -9.80665, 0.0]), ("−Z standard", [0.0, 0.0, -9.80665]),
                           ("−X standard", [-9.80665, 0.0, 0.0]), ("none", [0.0, 0.0, 0.0])):
            b = QPushButton(label)
            b.clicked.connect(lambda _=False, v=vec: self.document.edit(("gravity_ms2",), v, "Set gravity"))
            row.addWidget(b)
        row.addStretch(1)
        f.addRow("Preset", row)
        self.add(box)
        self.layout_.addStretch(1)
        document.project_changed.connect(self.refresh)
        self.refresh()

    def refresh(self):
        g = np.array(self.document.model.gravity_ms2)
        n = float(np.linalg.norm(g))
        self.magnitude.setText(f"{n:.5g} m/s²  ({n / 9.80665:.4g} g)")


# ---------------------------------------------------------------------------------------
ISOLATOR_COLUMNS = [
    key_column("Name", "name", text=True, width=70),
    vector_column("x [mm]", "position_mm", 0, tooltip="position from the CG"),
    vector_column("y [mm]", "position_mm", 1, tooltip="position from the CG"),
    vector_column("z [mm]", "position_mm", 2, tooltip="position from the CG"),
    vector_column("kp [N/m]", "stiffness_n_per_m", 0, tooltip="stiffness along the isolator's own p axis", width=78),
    vector_column("kq [N/m]", "stiffness_n_per_m", 1, tooltip="stiffness along the isolator's own q axis", width=78),
    vector_column("kr [N/m]", "stiffness_n_per_m", 2, tooltip="stiffness along the isolator's own r axis", width=78),
    key_column("η [-]", "loss_factor", tooltip="loss factor (hysteretic damping)", width=60),
    vector_column("rx [deg]", "orientation_deg", 0, tooltip="orientation: R = Rx(rx) Ry(ry) Rz(rz)"),
    vector_column("ry [deg]", "orientation_deg", 1, tooltip="orientation: R = Rx(rx) Ry(ry) Rz(rz)"),
    vector_column("rz [deg]", "orientation_deg", 2, tooltip="orientation: R = Rx(rx) Ry(ry) Rz(rz)"),
]


def _new_isolator(records):
    last = records[-1] if records else {"position_mm": [0.0, 0.0, 0.0], "stiffness_n_per_m": [10000.0] * 3,
                                        "loss_factor": 0.2}
    rec = {k: (list(v) if isinstance(v, list) else v) for k, v in last.items()}
    rec["name"] = unique_name("I1", [r.get("name") for r in records])
    return rec


class IsolatorsPanel(Panel):
    title = "Isolators"
    intro = ("One row per isolator: position from the CG, the three spring rates along its own p, q, r axes, "
             "the loss factor and the orientation (R = Rx Ry Rz, global stiffness Rᵀ diag(k) R). "
             "Double-click a cell to edit; Delete removes the selected row.")

    def __init__(self, document, parent=None):
        super().__init__(document, parent)
        self.table = RecordTable(document, ("isolators",), ISOLATOR_COLUMNS, new_record=_new_isolator,
                                 edit_text="Edit isolator", min_rows=1, rename=rename_record)
        self.add(self.table, 1)
        box = QGroupBox("Catalogue isolator: axial stiffness and axial-to-radial ratio")
        grid = QHBoxLayout(box)
        grid.addWidget(QLabel("axial axis"))
        self.axial_axis = QComboBox()
        self.axial_axis.addItems(["p", "q", "r"])
        self.axial_axis.setCurrentText("q")
        grid.addWidget(self.axial_axis)
        grid.addWidget(QLabel("k axial"))
        self.k_axial = QLineEdit("10000")
        self.k_axial.setMaximumWidth(100)
        grid.addWidget(self.k_axial)
        grid.addWidget(QLabel("N/m   axial / radial"))
        self.ratio = QLineEdit("1")
        self.ratio.setMaximumWidth(60)
        grid.addWidget(self.ratio)
        grid.addWidget(QLabel("-"))
        self.apply_selected = QPushButton("Apply to selected")
        self.apply_all = QPushButton("Apply to all")
        self.apply_selected.clicked.connect(lambda: self.apply_catalogue(False))
        self.apply_all.clicked.connect(lambda: self.apply_catalogue(True))
        grid.addWidget(self.apply_selected)
        grid.addWidget(self.apply_all)
        grid.addStretch(1)
        self.add(box)
        self.catalogue_error = self.add(ErrorLabel())

    def apply_catalogue(self, all_rows: bool) -> list[str]:
        """Set kp, kq, kr from k_axial and the ratio (radial = axial / ratio)."""
        problems = []
        try:
            ka = float(self.k_axial.text())
            if not (math.isfinite(ka) and ka > 0):
                raise ValueError
        except ValueError:
            problems.append(f"k axial: expected a positive number [N/m], got {self.k_axial.text()!r}")
        try:
            ratio = float(self.ratio.text())
            if not (math.isfinite(ratio) and ratio > 0):
                raise ValueError
        except ValueError:
            problems.append(f"axial / radial: expected a positive number, got {self.ratio.text()!r}")
        if not problems:
            records = self.table.model.records()
            rows = range(len(records)) if all_rows else [self.table.current_row()]
            if not all_rows and rows[0] < 0:
                problems.append("select an isolator row first (or use Apply to all)")
            else:
                axis = "pqr".index(self.axial_axis.currentText())
                for r in rows:
                    k = [ka / ratio] * 3
                    k[axis] = ka
                    records[r]["stiffness_n_per_m"] = k
                problems = self.table.model.set_records(records, "Set catalogue stiffness")
        self.catalogue_error.show_problems(problems)
        return problems


POINT_COLUMNS = [
    key_column("Name", "name", text=True, width=110),
    vector_column("x [mm]", "position_mm", 0),
    vector_column("y [mm]", "position_mm", 1),
    vector_column("z [mm]", "position_mm", 2),
]


def _new_point(records):
    return {"name": unique_name("P1", [r.get("name") for r in records]),
            "position_mm": list(records[-1]["position_mm"]) if records else [0.0, 0.0, 0.0]}


class PointsPanel(Panel):
    title = "Points of interest"
    intro = ("Points whose response matters (optics, connectors), from the CG in mm. The CG is always reported "
             "as well; a point at the origin takes its place and name.")

    def __init__(self, document, parent=None):
        super().__init__(document, parent)
        self.table = RecordTable(document, ("points",), POINT_COLUMNS, new_record=_new_point,
                                 edit_text="Edit point", rename=rename_record)
        self.add(self.table, 1)


# ---------------------------------------------------------------------------------------
def _tone_amplitude_column():
    def get(rec):
        return rec.get("acceleration_g", rec.get("displacement_mm"))

    def put(rec, value):
        rec = dict(rec)
        key = "acceleration_g" if "acceleration_g" in rec else "displacement_mm"
        try:
            rec[key] = float(str(value).strip())
        except ValueError:
            rec[key] = str(value)
        return rec

    from .tables import Column

    return Column("Amplitude", get, put, (), "amplitude in the unit of the next column")


def _tone_unit_column():
    def get(rec):
        return "g" if "acceleration_g" in rec else "mm"

    def put(rec, value):
        rec = dict(rec)
        value = str(value).strip()
        f = rec.get("frequency_hz")
        if value == get(rec):
            return rec
        if value == "mm" and "acceleration_g" in rec:
            a = rec.pop("acceleration_g")
            rec["displacement_mm"] = float(displacement_m_from_acceleration(a, f)) / MM if isinstance(a, float) and isinstance(f, float) else a
        elif value == "g" and "displacement_mm" in rec:
            d = rec.pop("displacement_mm")
            rec["acceleration_g"] = float(acceleration_g_from_displacement(d * MM, f)) if isinstance(d, float) and isinstance(f, float) else d
        else:
            rec["unit"] = value  # rejected by the schema with the key named
        return rec

    from .tables import Column

    return Column("Unit", get, put, ("g", "mm"), "g: acceleration amplitude; mm: displacement amplitude "
                                                 "(switching converts the value at the tone's frequency)")


TONE_COLUMNS = [
    key_column("Frequency [Hz]", "frequency_hz", width=110),
    _tone_amplitude_column(),
    _tone_unit_column(),
    key_column("Label", "label", text=True, width=140),
]
PSD_COLUMNS = [pair_column("Frequency [Hz]", 0), pair_column("PSD [g²/Hz]", 1)]


def _new_tone(records):
    f = records[-1]["frequency_hz"] * 2 if records else 50.0
    return {"frequency_hz": f, "acceleration_g": 1.0}


def _new_breakpoint(records):
    if not records:
        return [20.0, 0.01]
    return [records[-1][0] * 2, records[-1][1]]


class VibrationPanel(Panel):
    title = "Vibration profile"
    intro = ("Base motion of the platform: sine tones (all excited axes in phase, same amplitude) and/or a "
             "random acceleration PSD (breakpoints, log-log between them, zero outside), or both. CSV files "
             "carry a header with units: 'frequency [Hz],psd [g^2/Hz]' and 'frequency [Hz],acceleration [g],label'.")

    def __init__(self, document, parent=None):
        super().__init__(document, parent)
        self.tabs = QTabWidget()
        # harmonic
        self.harmonic_box = QGroupBox("Harmonic excitation (sine tones)")
        self.harmonic_box.setCheckable(True)
        self.harmonic_box.toggled.connect(self._toggle_harmonic)
        lay = QVBoxLayout(self.harmonic_box)
        f = form()
        self.harmonic_axes = AxesField(document, ("excitation", "harmonic", "axes"), text="Edit harmonic axes")
        f.addRow("Excited axes", self.harmonic_axes)
        lay.addLayout(f)
        self.tones = RecordTable(document, ("excitation", "harmonic", "tones"), TONE_COLUMNS, new_record=_new_tone,
                                 edit_text="Edit tone", min_rows=1, stretch_last=True)
        self.tones.view.setMinimumHeight(220)
        lay.addWidget(self.tones, 1)
        lay.addLayout(self._csv_buttons("tones", self._import_tones, self._export_tones))
        page = QWidget()
        QVBoxLayout(page).addWidget(self.harmonic_box)
        self.tabs.addTab(page, "Sine tones")
        # random
        self.random_box = QGroupBox("Random excitation (acceleration PSD)")
        self.random_box.setCheckable(True)
        self.random_box.toggled.connect(self._toggle_random)
        lay = QVBoxLayout(self.random_box)
        f = form()
        self.random_axes = AxesField(document, ("excitation", "random", "axes"), text="Edit random axes")
        f.addRow("Excited axes", self.random_axes)
        self.correlation = ChoiceField(document, ("excitation", "random", "correlation"),
                                       [("uncorrelated", "uncorrelated (S·I)"), ("coherent", "coherent (in phase)")],
                                       text="Edit correlation")
        f.addRow("Axes are", self.correlation)
        self.grms = QLabel()
        f.addRow("Overall", self.grms)
        lay.addLayout(f)
        row = QHBoxLayout()
        self.psd = RecordTable(document, ("excitation", "random", "psd_g2_per_hz"), PSD_COLUMNS,
                               new_record=_new_breakpoint, edit_text="Edit PSD breakpoint", min_rows=2,
                               compact=True)
        self.psd.view.setMinimumHeight(220)
        self.psd.setMinimumWidth(250)
        self.psd.setMaximumWidth(360)
        row.addWidget(self.psd, 2)
        self.psd_plot = PlotView("Input PSD", "frequency [Hz]", "PSD [g²/Hz]", log_x=True, log_y=True)
        row.addWidget(self.psd_plot, 3)
        lay.addLayout(row, 1)
        lay.addLayout(self._csv_buttons("PSD", self._import_psd, self._export_psd))
        page = QWidget()
        QVBoxLayout(page).addWidget(self.random_box)
        self.tabs.addTab(page, "Random PSD")
        self.generator = ProfileGenerator(document)
        self.tabs.addTab(self.generator, "Profile generator")
        self.add(self.tabs, 1)
        self.file_error = self.add(ErrorLabel())
        document.project_changed.connect(self.refresh)
        document.path_changed.connect(self._pick_tab)
        self.refresh()
        self._pick_tab()

    def _pick_tab(self):
        """On opening a project, show the excitation it has (tones first)."""
        exc = self.document.model.excitation
        self.tabs.setCurrentIndex(1 if exc.harmonic is None and exc.random is not None else 0)

    @staticmethod
    def _csv_buttons(what, import_fn, export_fn):
        row = QHBoxLayout()
        for label, fn in ((f"Import {what} CSV…", import_fn), (f"Export {what} CSV…", export_fn)):
            b = QPushButton(label)
            b.clicked.connect(fn)
            row.addWidget(b)
        row.addStretch(1)
        return row

    def refresh(self):
        exc = self.document.model.excitation
        for box, present in ((self.harmonic_box, exc.harmonic is not None), (self.random_box, exc.random is not None)):
            box.blockSignals(True)
            box.setChecked(present)
            box.blockSignals(False)
        self.psd_plot.clear()
        if exc.random is not None:
            psd = AccelerationPsd.from_pairs(exc.random.psd_g2_per_hz)
            self.grms.setText(f"{psd.grms():.4g} g-rms per excited axis, "
                              f"{psd.f_min:g} – {psd.f_max:g} Hz")
            f = np.geomspace(psd.f_min, psd.f_max, 400)
            f = np.union1d(f, psd.frequencies_hz)
            self.psd_plot.add_curve("input PSD", f, psd(f), color="#333")
            self.psd_plot.add_curve("breakpoints", psd.frequencies_hz, psd.levels_g2_per_hz, color="#333",
                                    width=0, symbol="o", legend=False)
            self.psd_plot.autorange()
        else:
            self.grms.setText("—")

    def _toggle_harmonic(self, on):
        exc = self.document.model.excitation
        if on and exc.harmonic is None:
            value = {"axes": ["x", "y", "z"], "tones": [{"frequency_hz": 50.0, "acceleration_g": 1.0}]}
        elif not on and exc.harmonic is not None:
            value = DELETE
        else:
            return
        self.document.edit(("excitation", "harmonic"), value, "Add harmonic excitation" if on else
                           "Remove harmonic excitation")

    def _toggle_random(self, on):
        exc = self.document.model.excitation
        if on and exc.random is None:
            value = {"axes": ["x", "y", "z"], "correlation": "uncorrelated",
                     "psd_g2_per_hz": [[20.0, 0.01], [2000.0, 0.01]]}
        elif not on and exc.random is not None:
            value = DELETE
        else:
            return
        self.document.edit(("excitation", "random"), value, "Add random excitation" if on else
                           "Remove random excitation")

    # -- CSV (isolab.io.profile_csv) ---------------------------------------------------------
    def import_psd(self, path) -> list[str]:
        """Replace the PSD breakpoints by a CSV table (one undoable edit)."""
        try:
            psd = read_psd_csv(path)
        except (IsolabError, ValueError) as exc:
            problems = [str(exc)]
        else:
            data = self.document.data()
            rnd = data.setdefault("excitation", {}).get("random") or {"axes": ["x", "y", "z"]}
            rnd["psd_g2_per_hz"] = psd.as_pairs()
            problems = self.document.edit(("excitation", "random"), rnd, "Import PSD")
        self.file_error.show_problems(problems)
        return problems

    def export_psd(self, path) -> None:
        r = self.document.model.excitation.random
        if r is None:
            self.file_error.show_problems(["no random excitation to export"])
            return
        write_psd_csv(r.psd_g2_per_hz, path)

    def import_tones(self, path) -> list[str]:
        """Replace the tones by a CSV tone list (one undoable edit)."""
        try:
            tones = read_tones_csv(path)
        except (IsolabError, ValueError) as exc:
            problems = [str(exc)]
        else:
            data = self.document.data()
            h = data.setdefault("excitation", {}).get("harmonic") or {"axes": ["x", "y", "z"]}
            h["tones"] = [t.model_dump(mode="python", exclude_none=True) for t in tones]
            problems = self.document.edit(("excitation", "harmonic"), h, "Import tones")
        self.file_error.show_problems(problems)
        return problems

    def export_tones(self, path) -> None:
        h = self.document.model.excitation.harmonic
        if h is None:
            self.file_error.show_problems(["no harmonic excitation to export"])
            return
        write_tones_csv(h.tones, path)

    def _import_psd(self):
        name, _ = QFileDialog.getOpenFileName(self, "Import PSD", "", "CSV files (*.csv);;All files (*)")
        if name:
            self.import_psd(name)

    def _export_psd(self):
        name, _ = QFileDialog.getSaveFileName(self, "Export PSD", "psd.csv", "CSV files (*.csv)")
        if name:
            self.export_psd(name)

    def _import_tones(self):
        name, _ = QFileDialog.getOpenFileName(self, "Import tones", "", "CSV files (*.csv);;All files (*)")
        if name:
            self.import_tones(name)

    def _export_tones(self):
        name, _ = QFileDialog.getSaveFileName(self, "Export tones", "tones.csv", "CSV files (*.csv)")
        if name:
            self.export_tones(name)


# ---------------------------------------------------------------------------------------
LIMIT_FIELDS = (
    ("random_acceleration_grms", "Random acceleration", "g-rms", "each point and axis"),
    ("random_displacement_mm_rms", "Random displacement", "mm-rms", "each point and axis"),
    ("harmonic_acceleration_g", "Harmonic acceleration", "g", "each point, axis and tone"),
    ("harmonic_displacement_mm", "Harmonic displacement", "mm", "each point, axis and tone"),
    ("static_deflection_mm", "Static deflection", "mm", "each isolator and global axis"),
    ("static_rotation_deg", "Static rotation", "deg", "body rotation about each axis"),
    ("alignment_min_hz", "Alignment: f₁ at least", "Hz", "first natural frequency"),
    ("stability_min_hz", "Stability: f₁ at least", "Hz", "first natural frequency"),
)


class WeightsTable(QWidget):
    """Objective weight per reported point (CG and the points of interest)."""

    def __init__(self, document, parent=None):
        super().__init__(parent)
        self.document = document
        lay = QVBoxLayout(self)
        lay.setContentsMargins(0, 0, 0, 0)
        self.table = QTableWidget(0, 2)
        self.table.setHorizontalHeaderLabels(["Point", "Weight [-]"])
        self.table.verticalHeader().setVisible(False)
        self.table.horizontalHeader().setSectionResizeMode(QHeaderView.ResizeMode.Stretch)
        self.table.setMaximumHeight(140)
        self.table.itemChanged.connect(self._changed)
        lay.addWidget(self.table)
        self.error = ErrorLabel()
        lay.addWidget(self.error)
        document.project_changed.connect(self.refresh)
        self.refresh()

    def point_names(self):
        model = self.document.model
        at_origin = [p.name for p in model.points if all(abs(c) < 1e-12 for c in p.position_mm)]
        names = [at_origin[0] if at_origin else "CG"]
        names += [p.name for p in model.points if not (at_origin and p.name == at_origin[0])]
        return names

    def refresh(self):
        opt = self.document.model.optimization
        weights = dict(opt.objective.weights) if opt is not None else {}
        names = self.point_names()
        self.table.blockSignals(True)
        self.table.setRowCount(len(names))
        for r, name in enumerate(names):
            item = QTableWidgetItem(name)
            item.setFlags(Qt.ItemFlag.ItemIsEnabled)
            self.table.setItem(r, 0, item)
            w = weights.get(name, 1.0 if not weights else 0.0)
            self.table.setItem(r, 1, QTableWidgetItem(fmt(w)))
        self.table.blockSignals(False)
        self.error.show_problems([])

    def _changed(self, item):
        if item.column() != 1:
            return
        weights = {}
        for r in range(self.table.rowCount()):
            text = self.table.item(r, 1).text().strip()
            try:
                weights[self.table.item(r, 0).text()] = float(text)
            except ValueError:
                weights[self.table.item(r, 0).text()] = text
        problems = self.document.edit(("optimization", "objective", "weights"), weights, "Edit objective weights")
        self.error.show_problems(problems)


class LimitsPanel(Panel):
    title = "Limits and objective"
    intro = ("Design limits (thesis §2.6.4) checked on every analysis, by Monte Carlo and by the optimizer; "
             "leave a field empty for no limit. The objective is the weighted mean over points of the x + y + z "
             "response (random: RMS; harmonic: sum over tones).")

    def __init__(self, document, parent=None):
        super().__init__(document, parent)
        top = QHBoxLayout()
        box = QGroupBox("Limits")
        f = form(box)
        self.fields = {}
        for key, label, unit, tip in LIMIT_FIELDS:
            field = NumberField(document, ("optimization", "limits", key), unit, optional=True, tooltip=tip,
                                text=f"Edit limit {label.lower()}")
            self.fields[key] = field
            f.addRow(label, field)
        top.addWidget(box, 3)
        right = QVBoxLayout()
        box = QGroupBox("Objective")
        f = form(box)
        self.quantity = ChoiceField(document, ("optimization", "objective", "quantity"),
                                    [("acceleration", "acceleration"), ("displacement", "displacement")],
                                    text="Edit objective quantity")
        self.excitation = ChoiceField(document, ("optimization", "objective", "excitation"),
                                      [("random", "random (RMS)"), ("harmonic", "harmonic (sum over tones)")],
                                      text="Edit objective excitation")
        f.addRow("Minimise", self.quantity)
        f.addRow("Response to", self.excitation)
        self.weights = WeightsTable(document)
        f.addRow("Weights", self.weights)
        right.addWidget(box)
        self.envelope_box = QGroupBox("Response PSD envelope limit")
        self.envelope_box.setCheckable(True)
        self.envelope_box.toggled.connect(self._toggle_envelope)
        lay = QVBoxLayout(self.envelope_box)
        self.envelope = RecordTable(document, ("optimization", "limits", "psd_envelope_g2_per_hz"), PSD_COLUMNS,
                                    new_record=_new_breakpoint, edit_text="Edit envelope", min_rows=2,
                                    compact=True)
        self.envelope.view.setMinimumHeight(110)
        lay.addWidget(self.envelope)
        right.addWidget(self.envelope_box)
        top.addLayout(right, 2)
        self.layout_.addLayout(top)
        box = QGroupBox("Current design against the limits")
        lay = QVBoxLayout(box)
        self.checks = CopyTable()
        self.checks.setMinimumHeight(160)
        lay.addWidget(self.checks)
        self.add(box, 1)
        document.project_changed.connect(self.refresh)
        document.results_ready.connect(self.refresh_checks)
        self.refresh()
        self.refresh_checks()

    def refresh(self):
        opt = self.document.model.optimization
        has = opt is not None and opt.limits.psd_envelope_g2_per_hz is not None
        self.envelope_box.blockSignals(True)
        self.envelope_box.setChecked(has)
        self.envelope_box.blockSignals(False)

    def _toggle_envelope(self, on):
        opt = self.document.model.optimization
        has = opt is not None and opt.limits.psd_envelope_g2_per_hz is not None
        if on and not has:
            r = self.document.model.excitation.random
            pairs = [[p[0], p[1]] for p in r.psd_g2_per_hz] if r else [[20.0, 0.01], [2000.0, 0.01]]
            self.document.edit(("optimization", "limits", "psd_envelope_g2_per_hz"), pairs, "Add PSD envelope")
        elif not on and has:
            self.document.edit(("optimization", "limits", "psd_envelope_g2_per_hz"), DELETE, "Remove PSD envelope")

    def refresh_checks(self):
        fill_limit_table(self.checks, self.document.results)


def fill_limit_table(table: CopyTable, results) -> None:
    """Limit, worst value, limit value, margin, where and status of each set limit."""
    headers = ["Limit", "Worst value", "Limit value", "Unit", "Margin [%]", "Where", "Status"]
    if results is None or not results.ok:
        table.fill(headers, [["(no analysis: " + (results.error if results else "not run") + ")", "", "", "", "", "",
                              ""]])
        return
    if not results.limits:
        table.fill(headers, [["(no limits set)", "", "", "", "", "", ""]])
        return
    rows, colors = [], {}
    for i, c in enumerate(results.limits):
        ok = bool(c.ok)
        rows.append([c.label, fmt_num(c.display_value), fmt_num(c.display_limit), c.unit,
                     fmt_num(100 * float(c.margin), ".3g"), c.where, "ok" if ok else "VIOLATED"])
        colors[(i, 6)] = "#2e7d32" if ok else "#c62828"
    table.fill(headers, rows, colors=colors)
