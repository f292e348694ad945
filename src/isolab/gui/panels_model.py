"""Input panels, in the order of the engineer's work: rigid body, isolators, gravity,
points of interest, vibration profile, limits and objective.

Every field is bound to one key of the project file (units in the label, as in the
file) and writes through :class:`~isolab.gui.document.ProjectDocument`.
"""

from __future__ import annotations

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
from ..core.limits import LIMITS
from ..core.excitation import acceleration_g_from_displacement, displacement_m_from_acceleration
from ..core.psd import AccelerationPsd
from ..core.units import M_PER_MM, STANDARD_GRAVITY
from ..io.project import Project
from ..io.profile_csv import read_psd_csv, read_tones_csv, write_psd_csv, write_tones_csv
from ..report._text import pretty
from ..report.tables import limits_table
from .document import DELETE, ProjectDocument
from .formatting import fmt
from .messages import ANY, LOSS_FACTOR, NONNEGATIVE, POSITIVE, plain_problem
from .messages import parse_number as parse_float
from .profile_generator import ProfileGenerator
from .shock_editor import ShockEditor
from .tables import Column, RecordTable, key_column, pair_column, rename_record, unique_name, vector_column
from .widgets import (
    BoundField,
    ChoiceField,
    CopyTable,
    ErrorLabel,
    NumberField,
    PlotView,
    TextField,
    VectorField,
    form,
)

__all__ = [
    "Panel", "BodyPanel", "IsolatorsPanel", "GravityPanel", "PointsPanel", "VibrationPanel", "LimitsPanel",
    "AxesField", "fill_limit_table",
]



class Panel(QWidget):
    """A page of the workbench: a heading, a short explanation and its content."""

    title = ""
    intro = ""

    def __init__(self, document: ProjectDocument, parent=None):
        super().__init__(parent)
        self.document = document
        self._pending: dict = {}
        self.layout_ = QVBoxLayout(self)
        self.layout_.setContentsMargins(12, 10, 12, 10)
        head = QLabel(f"<h2 style='margin:0'>{self.title}</h2>")
        self.layout_.addWidget(head)
        if self.intro:
            intro = QLabel(self.intro)
            intro.setWordWrap(True)
            intro.setStyleSheet("color: #444;")
            self.layout_.addWidget(intro)

    def when_visible(self, signal, slot) -> None:
        """Connect ``signal`` to ``slot``: it runs at once while the page is shown, else when the
        page is next shown (a hidden page costs an edit nothing)."""
        def run(*_):
            if self.isVisible():
                slot()
            else:
                self._pending[slot] = None
        signal.connect(run)

    def showEvent(self, event):
        super().showEvent(event)
        pending, self._pending = list(self._pending), {}
        for slot in pending:
            slot()

    def heightForWidth(self, width: int) -> int:
        # the page's scroll area asks for the height at a width: answer the *minimum* (the
        # default is the preferred height, which would make every page with wrapped text
        # scroll long before its tables and plots reach their minimum sizes)
        return self.layout_.totalMinimumHeightForWidth(width)

    def add(self, widget, stretch=0):
        self.layout_.addWidget(widget, stretch)
        return widget

    def group(self, title: str, stretch=0):
        """A titled group box added to the page, and its form layout."""
        box = QGroupBox(title)
        self.add(box, stretch)
        return box, form(box)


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
             "The outline box is used only for the layout views.")

    def __init__(self, document, parent=None):
        super().__init__(document, parent)
        self._build_project()
        self._build_mass()
        self._build_outline()
        self.layout_.addStretch(1)

    def _build_project(self):
        box, f = self.group("Project and report")
        d = self.document
        self.name = TextField(d, ("name",), text="Rename project", label="Project name")
        self.description = TextField(d, ("description",), text="Edit description", label="Description")
        f.addRow("Name", self.name)
        f.addRow("Description", self.description)
        row = QHBoxLayout()
        self.report_fields = {}
        for key, label in (("document_number", "Document no."), ("revision", "Revision"), ("author", "Author"),
                           ("checker", "Checker"), ("date", "Date")):
            field = TextField(d, ("report", key), text=f"Edit report {label.lower()}", label=label)
            field.line.setPlaceholderText(label)
            field.setToolTip(f"{label} in the report's document-control block (saved in the project)")
            self.report_fields[key] = field
            row.addWidget(field, 2 if key in ("author", "checker", "document_number") else 1)
        f.addRow("Document control", row)

    def _build_mass(self):
        box, f = self.group("Mass properties")
        d = self.document
        self.mass = NumberField(d, ("body", "mass_kg"), kind="mass", check=POSITIVE, label="Mass", text="Edit mass")
        f.addRow("Mass", self.mass)
        self.inertia = {}
        for key, label in (("xx", "Ixx"), ("yy", "Iyy"), ("zz", "Izz"), ("xy", "Ixy"), ("xz", "Ixz"), ("yz", "Iyz")):
            field = NumberField(d, ("body", "inertia_kgm2", key), kind="inertia", label=label,
                                check=POSITIVE if key in ("xx", "yy", "zz") else ANY,
                                text=f"Edit {label}")
            self.inertia[key] = field
            f.addRow(label, field)

    def _build_outline(self):
        box, f = self.group("Outline (layout views only)")
        d = self.document
        self.dimensions = VectorField(d, ("body", "dimensions_mm"), kind="length", optional=True, label="Box size",
                                      check=POSITIVE, text="Edit outline dimensions")
        self.box_center = VectorField(d, ("body", "box_center_mm"), kind="length", optional=True,
                                      label="Box centre", text="Edit outline centre")
        f.addRow("Box size", self.dimensions)
        f.addRow("Box centre", self.box_center)


class GravityPanel(Panel):
    title = "Gravity"
    intro = ("Gravitational acceleration vector in global axes; it loads the isolators statically "
             f"(static deflection). Standard gravity is {STANDARD_GRAVITY:g} m/s².")

    PRESETS = (("−Y standard", (0.0, -1.0, 0.0)), ("−Z standard", (0.0, 0.0, -1.0)), ("−X standard", (-1.0, 0.0, 0.0)),
               ("none", (0.0, 0.0, 0.0)))

    def __init__(self, document, parent=None):
        super().__init__(document, parent)
        box, f = self.group("Gravity vector")
        self.gravity = VectorField(document, ("gravity_ms2",), "m/s²", label="Gravity", labels=("gx", "gy", "gz"),
                                   text="Edit gravity")
        f.addRow("g", self.gravity)
        self.magnitude = QLabel()
        f.addRow("Magnitude", self.magnitude)
        row = QHBoxLayout()
        for label, direction in self.PRESETS:
            b = QPushButton(label)
            vec = [STANDARD_GRAVITY * c for c in direction]
            b.clicked.connect(lambda _=False, v=vec: self.document.edit(("gravity_ms2",), v, "Set gravity"))
            row.addWidget(b)
        row.addStretch(1)
        f.addRow("Preset", row)
        self.layout_.addStretch(1)
        document.project_changed.connect(self.refresh)
        self.refresh()

    def refresh(self):
        g = np.array(self.document.model.gravity_ms2)
        n = float(np.linalg.norm(g))
        self.magnitude.setText(f"{n:.5g} m/s²  ({n / STANDARD_GRAVITY:.4g} g)")


# ---------------------------------------------------------------------------------------
_ROT_TIP = "orientation: R = Rx(rx) Ry(ry) Rz(rz)"
ISOLATOR_COLUMNS = [
    key_column("Name", "name", text=True, width=70, label="name"),
    *[vector_column(f"{a} [mm]", "position_mm", k, tooltip="position from the CG", label=a, unit="mm", kind="length")
      for k, a in enumerate("xyz")],
    *[vector_column(f"k{a} [N/m]", "stiffness_n_per_m", k, tooltip=f"stiffness along the isolator's own {a} axis",
                    width=84, label=f"k{a}", unit="N/m", kind="stiffness", check=POSITIVE, default=None)
      for k, a in enumerate("pqr")],
    key_column("η [-]", "loss_factor", tooltip="loss factor (hysteretic damping), 0 to 2", width=60, label="η",
               check=LOSS_FACTOR),
    *[vector_column(f"r{a} [deg]", "orientation_deg", k, tooltip=_ROT_TIP, label=f"r{a}", unit="deg")
      for k, a in enumerate("xyz")],
]


def _new_isolator(records):
    last = records[-1] if records else {"position_mm": [0.0, 0.0, 0.0], "stiffness_n_per_m": [10000.0] * 3,
                                        "loss_factor": 0.2}
    rec = {k: (list(v) if isinstance(v, list) else v) for k, v in last.items()}
    rec["name"] = unique_name("I1", [r.get("name") for r in records])
    return rec


#: the Type cell of an isolator with its own springs
OWN_SPRINGS = "(own springs)"


class IsolatorsPanel(Panel):
    title = "Isolators"
    intro = ("One row per isolator: position from the CG, the three spring rates along its own p, q, r axes, "
             "the loss factor and the orientation (R = Rx Ry Rz, global stiffness Rᵀ diag(k) R). An isolator of "
             "a type shows the type's values in grey; typing one overrides it. Double-click a cell to edit; "
             "Delete removes the selected row; Escape forgets rejected values.")

    def __init__(self, document, parent=None):
        super().__init__(document, parent)
        self._effective = (None, [])
        self.type_column = self._type_column()
        self.table = RecordTable(document, ("isolators",), ISOLATOR_COLUMNS, new_record=_new_isolator,
                                 edit_text="Edit isolator", min_rows=1, rename=rename_record)
        self.table.model.fallback = self._type_value
        self.add(self.table, 1)
        self._build_catalogue()
        self.catalogue_error = self.add(ErrorLabel())
        document.units_changed.connect(self._units_changed)
        document.project_changed.connect(self._show_type_column)
        self._units_changed()
        self._show_type_column()

    # -- isolators of a type (isolator_types) ---------------------------------------------
    def effective(self) -> list:
        """(stiffness (3,) [N/m], loss factor, type name or None) of every isolator, as analysed."""
        model = self.document.model
        if self._effective[0] is not model:
            isolators = self.document.project.system().isolators
            self._effective = (model, [(list(map(float, iso.stiffness_n_per_m)), float(iso.loss_factor), rec.type)
                                       for iso, rec in zip(isolators, model.isolators)])
        return self._effective[1]

    def _type_value(self, row, col):
        """The value an isolator of a type inherits for a cell it leaves empty (and why)."""
        eff = self.effective()
        if not 0 <= row < len(eff) or eff[row][2] is None:
            return None
        k, eta, name = eff[row]
        if col.vector_key == "stiffness_n_per_m":
            return k[("kp", "kq", "kr").index(col.label)], f"from the type {name} (type a value to override it)"
        if col.label == "η":
            return eta, f"from the type {name}: its nominal loss factor (type a value to override it)"
        return None

    def _type_column(self) -> Column:
        def get(rec):
            return rec.get("type") or OWN_SPRINGS

        def put(rec, value):
            rec = dict(rec)
            value = str(value).strip()
            if value in (OWN_SPRINGS, ""):
                if rec.get("type"):  # the springs it had from the type become its own
                    row = [r.name for r in self.document.model.isolators].index(rec["name"])
                    k, eta, _ = self.effective()[row]
                    rec.setdefault("stiffness_n_per_m", k)
                    rec.setdefault("loss_factor", eta)
                rec.pop("type", None)
            else:  # the type's springs and damping apply
                rec["type"] = value
                rec.pop("stiffness_n_per_m", None)
                rec.pop("loss_factor", None)
            return rec

        return Column("Type", get, put, (), "an isolator type of the project (isolator_types), or the isolator's "
                      "own springs", width=150, label="type", numeric=False,
                      choices_of=lambda: [OWN_SPRINGS] + [t.name for t in self.document.model.isolator_types])

    def _show_type_column(self):
        columns = list(ISOLATOR_COLUMNS)
        if self.document.model.isolator_types:
            columns.insert(1, self.type_column)
        self.table.model.set_columns(columns)

    def _build_catalogue(self):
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
        self.k_unit = QLabel()
        grid.addWidget(self.k_unit)
        grid.addWidget(QLabel("axial / radial"))
        self.ratio = QLineEdit("1")
        self.ratio.setMaximumWidth(60)
        grid.addWidget(self.ratio)
        self.apply_selected = QPushButton("Apply to selected")
        self.apply_all = QPushButton("Apply to all")
        self.apply_selected.clicked.connect(lambda: self.apply_catalogue(False))
        self.apply_all.clicked.connect(lambda: self.apply_catalogue(True))
        grid.addWidget(self.apply_selected)
        grid.addWidget(self.apply_all)
        grid.addStretch(1)
        self.add(box)

    def _units_changed(self):
        units = self.document.units
        old = getattr(self, "_k_units", None)
        if old is not None and old.key != units.key:
            ka = parse_float(self.k_axial.text())
            if ka is not None:
                self.k_axial.setText(fmt(units.show("stiffness", old.store("stiffness", ka))))
        self._k_units = units
        self.k_unit.setText(units.symbol("stiffness"))

    def apply_catalogue(self, all_rows: bool) -> list[str]:
        """Set kp, kq, kr from k_axial and the ratio (radial = axial / ratio)."""
        units = self.document.units
        problems = []
        ka = parse_float(self.k_axial.text())
        problem = POSITIVE.problem(ka if ka is not None else self.k_axial.text(), "k axial",
                                   units.symbol("stiffness"))
        if problem:
            problems.append(problem)
        ratio = parse_float(self.ratio.text())
        problem = POSITIVE.problem(ratio if ratio is not None else self.ratio.text(), "axial / radial")
        if problem:
            problems.append(problem)
        if not problems:
            ka = units.store("stiffness", ka)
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
    key_column("Name", "name", text=True, width=110, label="name"),
    *[vector_column(f"{a} [mm]", "position_mm", k, label=a, unit="mm", kind="length") for k, a in enumerate("xyz")],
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

    return Column("Amplitude", get, put, (), "amplitude in the unit of the next column", label="amplitude",
                  check=NONNEGATIVE)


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
            rec["displacement_mm"] = float(displacement_m_from_acceleration(a, f)) / M_PER_MM if isinstance(a, float) and isinstance(f, float) else a
        elif value == "g" and "displacement_mm" in rec:
            d = rec.pop("displacement_mm")
            rec["acceleration_g"] = float(acceleration_g_from_displacement(d * M_PER_MM, f)) if isinstance(d, float) and isinstance(f, float) else d
        else:
            rec["unit"] = value  # rejected by the schema with the key named
        return rec

    return Column("Unit", get, put, ("g", "mm"), "g: acceleration amplitude; mm: displacement amplitude "
                                                 "(switching converts the value at the tone's frequency)",
                  label="unit", numeric=False)


TONE_COLUMNS = [
    key_column("Frequency [Hz]", "frequency_hz", width=110, label="frequency", unit="Hz", check=POSITIVE),
    _tone_amplitude_column(),
    _tone_unit_column(),
    key_column("Label", "label", text=True, width=140, label="label"),
]
PSD_COLUMNS = [pair_column("Frequency [Hz]", 0, label="frequency", unit="Hz", check=POSITIVE),
               pair_column("PSD [g²/Hz]", 1, label="level", unit="g²/Hz", check=NONNEGATIVE)]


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
             "random acceleration PSD (breakpoints, log-log between them, zero outside), or both, and shock pulses "
             "(time histories, each axis and polarity its own load case). CSV files "
             "carry a header with units: 'frequency [Hz],psd [g^2/Hz]' and 'frequency [Hz],acceleration [g],label'.")

    def __init__(self, document, parent=None):
        super().__init__(document, parent)
        self.tabs = QTabWidget()
        self.tabs.addTab(self._build_harmonic(), "Sine tones")
        self.tabs.addTab(self._build_random(), "Random PSD")
        self.generator = ProfileGenerator(document)
        self.tabs.addTab(self.generator, "Profile generator")
        self.shock = ShockEditor(document)
        self.tabs.addTab(self.shock, "Shock pulses")
        self.add(self.tabs, 1)
        self.file_error = self.add(ErrorLabel())
        document.project_changed.connect(self._refresh_boxes)
        self.when_visible(document.project_changed, self.refresh)
        document.path_changed.connect(self._pick_tab)
        self.refresh()
        self._pick_tab()

    def _build_harmonic(self) -> QWidget:
        self.harmonic_box = QGroupBox("Harmonic excitation (sine tones)")
        self.harmonic_box.setCheckable(True)
        self.harmonic_box.toggled.connect(self._toggle_harmonic)
        lay = QVBoxLayout(self.harmonic_box)
        f = form()
        self.harmonic_axes = AxesField(self.document, ("excitation", "harmonic", "axes"), text="Edit harmonic axes")
        f.addRow("Excited axes", self.harmonic_axes)
        lay.addLayout(f)
        self.tones = RecordTable(self.document, ("excitation", "harmonic", "tones"), TONE_COLUMNS, new_record=_new_tone,
                                 edit_text="Edit tone", min_rows=1, stretch_last=True)
        self.tones.view.setMinimumHeight(200)
        lay.addWidget(self.tones, 1)
        lay.addLayout(self._csv_buttons("tones", self._import_tones, self._export_tones))
        page = QWidget()
        QVBoxLayout(page).addWidget(self.harmonic_box)
        return page

    def _build_random(self) -> QWidget:
        self.random_box = QGroupBox("Random excitation (acceleration PSD)")
        self.random_box.setCheckable(True)
        self.random_box.toggled.connect(self._toggle_random)
        lay = QVBoxLayout(self.random_box)
        f = form()
        self.random_axes = AxesField(self.document, ("excitation", "random", "axes"), text="Edit random axes")
        f.addRow("Excited axes", self.random_axes)
        self.correlation = ChoiceField(self.document, ("excitation", "random", "correlation"),
                                       [("uncorrelated", "uncorrelated (S·I)"), ("coherent", "coherent (in phase)")],
                                       text="Edit correlation")
        f.addRow("Axes are", self.correlation)
        self.grms = QLabel()
        f.addRow("Overall", self.grms)
        lay.addLayout(f)
        row = QHBoxLayout()
        self.psd = RecordTable(self.document, ("excitation", "random", "psd_g2_per_hz"), PSD_COLUMNS,
                               new_record=_new_breakpoint, edit_text="Edit PSD breakpoint", min_rows=2,
                               compact=True)
        self.psd.view.setMinimumHeight(200)
        self.psd.setMinimumWidth(250)
        self.psd.setMaximumWidth(360)
        row.addWidget(self.psd, 2)
        self.psd_plot = PlotView("Input PSD", "frequency [Hz]", "PSD [g²/Hz]", log_x=True, log_y=True)
        row.addWidget(self.psd_plot, 3)
        lay.addLayout(row, 1)
        lay.addLayout(self._csv_buttons("PSD", self._import_psd, self._export_psd))
        page = QWidget()
        QVBoxLayout(page).addWidget(self.random_box)
        return page

    def _pick_tab(self):
        """On opening a project, show the excitation it has (tones first)."""
        exc = self.document.model.excitation
        if exc.harmonic is None and exc.random is None and exc.shock is not None:
            self.tabs.setCurrentWidget(self.shock)
            return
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

    def _refresh_boxes(self):
        exc = self.document.model.excitation
        for box, present in ((self.harmonic_box, exc.harmonic is not None), (self.random_box, exc.random is not None)):
            box.blockSignals(True)
            box.setChecked(present)
            box.blockSignals(False)

    def refresh(self):
        self._refresh_boxes()
        exc = self.document.model.excitation
        self.psd_plot.begin()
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
        self.psd_plot.end()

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
#: file units shown in the window's length unit
_LENGTH_UNITS = {"mm": "length", "mm-rms": "length"}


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
        weights, problems = {}, []
        for r in range(self.table.rowCount()):
            name, text = self.table.item(r, 0).text(), self.table.item(r, 1).text().strip()
            value = parse_float(text)
            problem = NONNEGATIVE.problem(value if value is not None else text, f"Weight of {name}")
            if problem:
                problems.append(problem)
            weights[name] = value
        if not problems:
            problems = [plain_problem(p, self.document.model) for p in
                        self.document.edit(("optimization", "objective", "weights"), weights, "Edit objective weights")]
        self.error.show_problems(problems)


class LimitsPanel(Panel):
    title = "Limits and objective"
    intro = ("Design limits (thesis §2.6.4) checked on every analysis, by Monte Carlo and by the optimizer; "
             "leave a field empty for no limit. The objective is the weighted mean over points of the x + y + z "
             "response (random: RMS; harmonic: sum over tones).")

    def __init__(self, document, parent=None):
        super().__init__(document, parent)
        top = QHBoxLayout()
        top.addWidget(self._build_limits(), 3)
        right = QVBoxLayout()
        right.addWidget(self._build_objective())
        right.addWidget(self._build_envelope())
        top.addLayout(right, 2)
        self.layout_.addLayout(top)
        box = QGroupBox("Current design against the limits")
        lay = QVBoxLayout(box)
        self.checks = CopyTable()
        self.checks.setMinimumHeight(150)
        lay.addWidget(self.checks)
        self.add(box, 1)
        document.project_changed.connect(self.refresh)
        self.when_visible(document.results_ready, self.refresh_checks)
        self.when_visible(document.units_changed, self.refresh_checks)
        self.refresh()
        self.refresh_checks()

    def _build_limits(self) -> QGroupBox:
        box = QGroupBox("Limits")
        f = form(box)
        self.fields = {}
        for spec in LIMITS:  # the limit registry: a new limit appears here by itself
            if spec.value_kind != "number":
                continue  # the PSD envelope has its own table
            kind = _LENGTH_UNITS.get(spec.unit)
            field = NumberField(self.document, ("optimization", "limits", spec.key), pretty(spec.unit), kind=kind,
                                optional=True, tooltip=spec.applies_to, label=f"{spec.form_label} limit",
                                check=NONNEGATIVE if spec.allow_zero else POSITIVE,
                                text=f"Edit limit {spec.label}")
            self.fields[spec.key] = field
            f.addRow(spec.form_label, field)
        return box

    def _build_objective(self) -> QGroupBox:
        box = QGroupBox("Objective")
        f = form(box)
        self.quantity = ChoiceField(self.document, ("optimization", "objective", "quantity"),
                                    [("acceleration", "acceleration"), ("displacement", "displacement")],
                                    text="Edit objective quantity")
        self.excitation = ChoiceField(self.document, ("optimization", "objective", "excitation"),
                                      [("random", "random (RMS)"), ("harmonic", "harmonic (sum over tones)")],
                                      text="Edit objective excitation")
        f.addRow("Minimise", self.quantity)
        f.addRow("Response to", self.excitation)
        self.weights = WeightsTable(self.document)
        f.addRow("Weights", self.weights)
        return box

    def _build_envelope(self) -> QGroupBox:
        self.envelope_box = QGroupBox("Response PSD envelope limit")
        self.envelope_box.setCheckable(True)
        self.envelope_box.toggled.connect(self._toggle_envelope)
        lay = QVBoxLayout(self.envelope_box)
        self.envelope = RecordTable(self.document, ("optimization", "limits", "psd_envelope_g2_per_hz"), PSD_COLUMNS,
                                    new_record=_new_breakpoint, edit_text="Edit envelope", min_rows=2,
                                    compact=True)
        self.envelope.view.setMinimumHeight(100)
        lay.addWidget(self.envelope)
        return self.envelope_box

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
        fill_limit_table(self.checks, self.document.results, self.document.units)


def fill_limit_table(table: CopyTable, results, units=None) -> None:
    """The report's limits table (limit, sense, limit value, worst value, unit, where, margin, status)."""
    if results is None or not results.ok:
        table.fill(["Limit"], [["(no analysis: " + (results.error if results else "not run") + ")"]])
        return
    table.show_table(limits_table(Project(results.model, None), results.limits), units)
    if table.rowCount() == 0:
        table.fill(["limit"], [["(no limits set: enter them on the Limits and objective page)"]])
