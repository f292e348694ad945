"""The optimization page's *Parts* tab: ``optimization.variables.part`` (SPEC §10, catalog part choice).

The optimizer picks each isolator's type from candidate parts: one part for all isolators
(``single``) or one per isolator (``individual``). The candidates are listed with their
static stiffness and rating, grouped by where they come from:

- the project's ``isolator_types`` — each one ticked on its own (the entry is its name);
- the bundled catalog of typical families and catalog files added here — ticking the
  catalog takes all of its parts (the entry is the file: ``bundled`` or a path, relative
  to the project file when the catalog lies beside it); ticking one part of a catalog
  copies it into the project's ``isolator_types`` (as the Isolator types page does) and
  names it, so that a project can choose among some parts of a catalog.

A part choice sets the stiffness of every isolator, so it excludes the axial-stiffness
variable and a free axial / radial ratio: switching the part choice on removes them in the
same undoable edit. Every change is one undoable document edit; a refused change says
why next to the list and never raises.
"""

from __future__ import annotations

import copy
import math
import os
from dataclasses import dataclass
from pathlib import Path

from PySide6.QtCore import QEvent, QSize, Qt, QTimer
from PySide6.QtGui import QBrush, QColor
from PySide6.QtWidgets import (
    QCheckBox,
    QComboBox,
    QFileDialog,
    QHBoxLayout,
    QHeaderView,
    QLabel,
    QPushButton,
    QTreeWidget,
    QTreeWidgetItem,
    QVBoxLayout,
    QWidget,
)

from ..core.errors import IsolabError
from ..io.catalog import BUNDLED_CATALOG, CATALOG_COLUMNS, Catalog, CatalogError, cached_catalog, catalog_rows
from .document import get_in
from .formatting import fmt_num
from .messages import plain_problem
from .tables import unique_name
from .widgets import ErrorLabel, NoteLabel

__all__ = ["PartEditor", "PART", "BUNDLED", "candidate_rows", "catalog_candidates"]

VAR = ("optimization", "variables")
PART = VAR + ("part",)
#: the entry of ``part.types`` that names isolab's bundled catalog
BUNDLED = "bundled"
CHOICES = (("single", "one part for all isolators"), ("individual", "a part per isolator"))
_ERROR = QColor("#c62828")
#: a window taller than this [px] shows more rows of candidates
TALL_WINDOW = 860
_GREY = QColor("#666666")

#: column -> heading (units filled in from the display units)
HEADERS = ("Candidate part", "Part number", "kp [{stiffness}]", "kq [{stiffness}]", "kr [{stiffness}]",
           "Axial load [{force}]", "Radial load [{force}]", "Travel ax / rad [{length}]", "Temperature [°C]")
TIPS = ("Tick a part (or a whole catalog) to make it a candidate.", "The part number one orders (if the type gives it)",
        "Static stiffness at the reference temperature, along the isolator's own p axis",
        "Static stiffness at the reference temperature, along q", "Static stiffness at the reference temperature, along r",
        "Rated static load along the rated axial axis (min – max)", "Largest rated radial load",
        "Largest static + dynamic deflection, axial / radial", "Rated operating temperatures")


@dataclass(frozen=True)
class Candidate:
    """One part the editor lists: its record and its row of stiffness and rating values."""

    name: str
    record: dict
    values: dict  # CATALOG_COLUMNS name -> value


def candidate_rows(records) -> list[Candidate]:
    """The parts of ``records`` (file records of isolator types) with the catalog table's values."""
    models = list(records)
    if not models:
        return []
    names = [n for n, _ in CATALOG_COLUMNS]
    rows = catalog_rows(Catalog("candidates", tuple(models)))
    return [Candidate(m.name, m.model_dump(mode="python", exclude_none=True), dict(zip(names, row)))
            for m, row in zip(models, rows)]


_ROWS: dict = {}  # id(catalog) -> (catalog, its candidates)


def catalog_candidates(path: Path):
    """A catalog file as (Catalog, its candidates, None) or (None, [], problem), read again when it changes."""
    try:
        catalog = cached_catalog(path)
    except (CatalogError, IsolabError, OSError) as exc:
        problems = getattr(exc, "problems", None) or [str(exc)]
        return None, [], "; ".join(problems[:3])
    hit = _ROWS.get(id(catalog))
    if hit is None or hit[0] is not catalog:
        if len(_ROWS) >= 32:
            _ROWS.clear()
        hit = _ROWS[id(catalog)] = (catalog, candidate_rows(catalog.types))
    return catalog, hit[1], None


def _range_text(lo, hi, sep=" – ") -> str:
    if lo is None and hi is None:
        return "—"
    return f"{fmt_num(lo, '.4g') if lo is not None else '—'}{sep}{fmt_num(hi, '.4g') if hi is not None else '—'}"


class _CandidateTree(QTreeWidget):
    """The candidates list. Its height hint follows the window's height: in a window up to
    :data:`TALL_WINDOW` pixels high it is small, so that the setup tabs keep their height and the
    page fits a 1280 x 720 window (the list scrolls); a taller window shows about 12 rows."""

    def __init__(self, parent=None):
        super().__init__(parent)
        self._watched = None

    def showEvent(self, event):
        super().showEvent(event)
        top = self.window()
        if top is not self and top is not self._watched:
            if self._watched is not None:
                self._watched.removeEventFilter(self)
            top.installEventFilter(self)
            self._watched = top
            self.updateGeometry()

    def eventFilter(self, obj, event):
        if obj is self._watched and event.type() == QEvent.Type.Resize:
            if (event.oldSize().height() > TALL_WINDOW) != (event.size().height() > TALL_WINDOW):
                self._hint_changed()
        return False

    def _hint_changed(self):
        """Tell the layouts up to the window: a hidden tab's updateGeometry drops its cached size
        hint but does not reach its parents' layouts."""
        w = self
        while w is not None and w is not self._watched:
            w.updateGeometry()
            if w.layout() is not None:
                w.layout().invalidate()
            w = w.parentWidget()

    def sizeHint(self) -> QSize:
        tall = self._watched is not None and self._watched.height() > TALL_WINDOW
        return QSize(super().sizeHint().width(), 240 if tall else 96)


class PartEditor(QWidget):
    """``optimization.variables.part``: on/off, single or individual, the candidate parts (see the module)."""

    def __init__(self, document, parent=None):
        super().__init__(parent)
        self.document = document
        self.extra_files: list[str] = []  # catalog entries added here (kept listed when unticked)
        lay = QVBoxLayout(self)
        lay.setContentsMargins(0, 0, 0, 0)
        top = QHBoxLayout()
        self.on = QCheckBox("Choose the parts from candidates")
        self.on.setToolTip("optimization.variables.part: the optimizer picks the isolator type (an integer "
                           "variable); the parts' ratings become constraints")
        self.on.toggled.connect(self.set_enabled)
        top.addWidget(self.on)
        self.choose = QComboBox()
        for key, label in CHOICES:
            self.choose.addItem(label, key)
        self.choose.setToolTip("single: all isolators get the same part; individual: each isolator its own")
        self.choose.activated.connect(lambda *_: self.set_choose(self.choose.currentData()))
        top.addWidget(self.choose)
        top.addStretch(1)
        self.add_file = QPushButton("Add catalog file…")
        self.add_file.setToolTip("Make all parts of another catalog file candidates (isolab-catalog/1 YAML)")
        self.add_file.clicked.connect(self._pick_file)
        top.addWidget(self.add_file)
        lay.addLayout(top)
        self.tree = _CandidateTree()
        self.tree.setColumnCount(len(HEADERS))
        self.tree.setRootIsDecorated(True)
        self.tree.setUniformRowHeights(True)
        self.tree.setMinimumHeight(72)
        header = self.tree.header()
        header.setStretchLastSection(False)
        header.setSectionResizeMode(QHeaderView.ResizeMode.Interactive)
        self.tree.itemChanged.connect(self._item_changed)
        lay.addWidget(self.tree, 1)
        self.summary = QLabel()
        self.summary.setWordWrap(True)
        self.summary.setToolTip("A part sets the isolator's stiffness and loss factor: with a part choice the axial "
                                "stiffness variable and a free axial / radial ratio are not used.")
        lay.addWidget(self.summary)
        self.note = NoteLabel()
        lay.addWidget(self.note)
        self.error = ErrorLabel()
        lay.addWidget(self.error)
        self._filling = False
        self._changing = False
        self._refresh_pending = False
        self._widths_set = False
        self._stale = False
        document.project_changed.connect(self._changed)
        document.units_changed.connect(self._changed)
        document.project_replaced.connect(self._replaced)
        self.refresh()

    def _replaced(self):
        """A new or opened project: forget the catalogs added here and the messages."""
        self.extra_files = []
        self.error.show_problems([])
        self.note.show_problems([])
        self._changed()

    def _changed(self):
        """The project changed: rebuild now while shown, else when next shown (a hidden tab costs an edit nothing)."""
        if self.isVisible():
            self.refresh()
        else:
            self._stale = True

    def showEvent(self, event):
        super().showEvent(event)
        if self._stale:
            self.refresh()

    # -- state of the document -----------------------------------------------------------------
    def part(self) -> dict | None:
        """``optimization.variables.part`` as a mapping (None while off)."""
        return get_in(self.document.snapshot(), PART, None)

    def entries(self) -> list[str]:
        part = self.part()
        return list(part.get("types", [])) if part else []

    def own_records(self) -> list:
        return list(self.document.model.isolator_types)

    def catalog_entries(self) -> list[str]:
        """Catalog entries listed: the bundled catalog, then the files of ``part.types`` and those added here."""
        own = {r.name for r in self.own_records()}
        out = [BUNDLED]
        for e in self.entries() + self.extra_files:
            if e not in own and e not in out:
                out.append(e)
        return out

    def catalog_of(self, entry: str):
        """(Catalog | None, candidates, problem | None) of a catalog entry of ``part.types``."""
        return catalog_candidates(self.document.project.catalog_path(entry))

    def entry_for(self, path) -> str:
        """The ``part.types`` entry of a catalog file: ``bundled``, a path relative to the project
        file's folder when the catalog lies there or below, else the absolute path."""
        path = Path(path).resolve()
        if path == BUNDLED_CATALOG.resolve():
            return BUNDLED
        project = self.document.path
        if project is not None:
            folder = Path(project).parent.resolve()
            if folder == path.parent or folder in path.parents:
                return Path(os.path.relpath(path, folder)).as_posix()
        return str(path)

    # -- edits -----------------------------------------------------------------------------------
    def _apply(self, data, text) -> list[str]:
        self.note.show_problems([])
        problems = [plain_problem(p, self.document.model) for p in self.document.apply(data, text)]
        self.error.show_problems(problems)
        if problems:
            self.refresh()
        return problems

    def set_enabled(self, on: bool, types=None) -> list[str]:
        """Switch the part choice on (candidates ``types``, by default the project's types, else the
        bundled catalog) or off.

        On also removes the axial-stiffness variable and a free axial / radial ratio (a part
        sets the stiffness), in the same undoable edit.
        """
        if on == (self.part() is not None):
            return []
        data = self.document.data()
        variables = data.setdefault("optimization", {}).setdefault("variables", {})
        if not on:
            variables.pop("part", None)
            return self._apply(data, "Switch the part choice off")
        own = [r.name for r in self.own_records()]
        variables["part"] = {"types": list(types or own or [BUNDLED]), "choose": "single"}
        dropped = []
        if variables.pop("axial_stiffness_n_per_m", None) is not None:
            dropped.append("the axial stiffness variable")
        if isinstance(variables.get("axial_to_radial"), list):
            variables.pop("axial_to_radial")
            dropped.append("the axial / radial range")
        text = "Choose the isolators' part from candidates" + (f" (without {' and '.join(dropped)})" if dropped else "")
        problems = self._apply(data, text)
        if not problems and dropped:
            self.note.show_problems([f"A part sets each isolator's stiffness: {' and '.join(dropped)} "
                                     "were switched off (Edit ▸ Undo brings them back)."])
        return problems

    def set_choose(self, choose: str) -> list[str]:
        part = self.part()
        if part is None:
            return ["switch the part choice on first"]
        if part.get("choose", "single") == choose:
            return []
        data = self.document.data()
        data["optimization"]["variables"]["part"]["choose"] = choose
        return self._apply(data, "One part for all isolators" if choose == "single" else "A part per isolator")

    def set_candidate(self, entry: str, on: bool) -> list[str]:
        """Add or remove one entry of ``part.types`` (a project type's name or a catalog file)."""
        part = self.part()
        if part is None:
            return self._refuse("switch the part choice on first")
        types = list(part.get("types", []))
        if on == (entry in types):
            return []
        if not on and len(types) == 1:
            return self._refuse("keep at least one candidate part (or switch the part choice off)")
        types = types + [entry] if on else [t for t in types if t != entry]
        data = self.document.data()
        data["optimization"]["variables"]["part"]["types"] = types
        what = "catalog " + entry if entry not in {r.name for r in self.own_records()} else entry
        return self._apply(data, f"{'Add' if on else 'Remove'} candidate {what}")

    def set_catalog_part(self, entry: str, name: str, on: bool) -> list[str]:
        """Tick one part of a catalog: it is copied into the project's isolator types (once) and named."""
        catalog, candidates, problem = self.catalog_of(entry)
        if catalog is None:
            return self._refuse(f"{entry}: {problem}")
        rec = next((c.record for c in candidates if c.name == name), None)
        if rec is None:
            return self._refuse(f"{entry}: the catalog has no part {name!r}")
        same = self._project_copy(rec)
        if not on:
            return [] if same is None else self.set_candidate(same, False)
        if same is not None:
            return self.set_candidate(same, True)
        part = self.part()
        if part is None:
            return self._refuse("switch the part choice on first")
        data = self.document.data()
        types = data.setdefault("isolator_types", [])
        rec = copy.deepcopy(rec)
        existing = [t.get("name") for t in types]
        if rec["name"] in existing:
            rec["name"] = unique_name(f"{rec['name']} 2", existing)
        types.append(rec)
        data["optimization"]["variables"]["part"]["types"] = list(part.get("types", [])) + [rec["name"]]
        return self._apply(data, f"Add candidate {rec['name']} (copied from the catalog into the isolator types)")

    def add_catalog_file(self, path) -> list[str]:
        """Make all parts of a catalog file candidates (one undoable edit, switching the part choice
        on if it is off); a bad file says why and changes nothing."""
        path = Path(path)
        catalog, _, problem = catalog_candidates(path)
        if catalog is None:
            problem = problem.replace("(file) ", "")
            return self._refuse(f"cannot add the catalog: {problem if str(path) in problem else f'{path}: {problem}'}")
        entry = self.entry_for(path)
        if entry not in self.extra_files:
            self.extra_files.append(entry)
        if self.part() is not None:
            return self.set_candidate(entry, True)
        return self.set_enabled(True, [entry])

    def _refuse(self, message: str) -> list[str]:
        self.error.show_problems([message[0].upper() + message[1:].rstrip(".") + "."])
        self.refresh()
        return [message]

    def _project_copy(self, rec, own=None) -> str | None:
        """The name of a project type with this record's content (a copy of the catalog part, maybe
        renamed "X 2"), or None. ``own``: the project's type records as mappings (else read)."""
        if own is None:
            own = [r.model_dump(mode="python", exclude_none=True) for r in self.own_records()]
        for mine in own:
            if {**mine, "name": rec["name"]} == rec and mine["name"].startswith(rec["name"]):
                return mine["name"]
        return None

    def _pick_file(self):
        name, _ = QFileDialog.getOpenFileName(self, "Isolator catalog", "", "Catalogs (*.yaml *.yml);;All files (*)")
        if name:
            self.add_catalog_file(name)

    # -- showing ---------------------------------------------------------------------------------
    def headers(self) -> list[str]:
        u = self.document.units
        return [h.format(stiffness=u.symbol("stiffness"), force=u.symbol("force"), length=u.symbol("length"))
                for h in HEADERS]

    def _cells(self, c: Candidate) -> list[str]:
        u, v = self.document.units, c.values
        k = [fmt_num(u.show("stiffness", v[a]), ".5g") for a in ("kp", "kq", "kr")]

        def force(x):
            return None if x is None else u.show("force", x)

        def length(x):
            return None if x is None else u.show("length", x)

        axis = v.get("axial axis") or ""
        load = _range_text(force(v["axial load min"]), force(v["axial load max"]))
        if load != "—" and axis:
            load += f" along {axis}"
        radial = "—" if v["radial load max"] is None else f"≤ {fmt_num(force(v['radial load max']), '.4g')}"
        travel = _range_text(length(v["max deflection axial"]), length(v["max deflection radial"]), " / ")
        temp = _range_text(v["temperature min"], v["temperature max"], " … ")
        return [c.name, c.record.get("part_number") or "—", *k, load, radial, travel, temp]

    def _row(self, parent, cells, checked, checkable, tip=""):
        item = QTreeWidgetItem(parent, cells)
        flags = Qt.ItemFlag.ItemIsEnabled | Qt.ItemFlag.ItemIsSelectable
        if checkable:
            flags |= Qt.ItemFlag.ItemIsUserCheckable
        item.setFlags(flags)
        item.setCheckState(0, Qt.CheckState.Checked if checked else Qt.CheckState.Unchecked)
        for col in range(2, len(cells)):
            item.setTextAlignment(col, Qt.AlignmentFlag.AlignRight | Qt.AlignmentFlag.AlignVCenter)
        if tip:
            item.setToolTip(0, tip)
        return item

    def refresh(self):
        if self._changing:  # called from the tree's own itemChanged: rebuild once it has returned
            if not self._refresh_pending:
                self._refresh_pending = True
                QTimer.singleShot(0, self._deferred_refresh)
            return
        self._stale = False
        part = self.part()
        on = part is not None
        entries = self.entries()
        self.on.blockSignals(True)
        self.on.setChecked(on)
        self.on.blockSignals(False)
        self.choose.setCurrentIndex(max(self.choose.findData((part or {}).get("choose", "single")), 0))
        self.choose.setEnabled(on)
        self.add_file.setEnabled(True)
        self.tree.setEnabled(on)
        self._filling = True
        expanded = {self.tree.topLevelItem(i).data(0, Qt.ItemDataRole.UserRole): self.tree.topLevelItem(i).isExpanded()
                    for i in range(self.tree.topLevelItemCount())}
        current = self.tree.currentItem()
        current_key = current.data(0, Qt.ItemDataRole.UserRole) if current is not None else None
        scrolled = self.tree.verticalScrollBar().value()
        self.tree.clear()
        self.tree.setHeaderLabels(self.headers())
        for col, tip in enumerate(TIPS):
            self.tree.headerItem().setToolTip(col, tip)
        own_names = [r.name for r in self.own_records()]
        own_dumps = [r.model_dump(mode="python", exclude_none=True) for r in self.own_records()]
        # the project's isolator types: one by one
        group = QTreeWidgetItem(self.tree, [f"Project's isolator types ({len(own_names)})"])
        group.setData(0, Qt.ItemDataRole.UserRole, ("project",))
        group.setFlags(Qt.ItemFlag.ItemIsEnabled)
        group.setFirstColumnSpanned(True)
        try:
            rows = candidate_rows(self.own_records())
        except IsolabError:
            rows = []
        if not rows:
            group.setText(0, "Project's isolator types: none (tick parts of a catalog below, or add types on the "
                             "Isolator types page)")
        for c in rows:
            item = self._row(group, self._cells(c), c.name in entries, True, f"entry {c.name!r} of part.types")
            item.setData(0, Qt.ItemDataRole.UserRole, ("own", c.name))
        group.setExpanded(expanded.get(("project",), True))
        # catalogs: whole (the file entry) or part by part (copied into the project)
        for entry in self.catalog_entries():
            catalog, candidates, problem = self.catalog_of(entry)
            whole = entry in entries
            if catalog is None:
                label = f"{entry} — not found: neither one of the project's isolator types nor a catalog file " \
                        f"({problem})"
            else:
                label = (f"Bundled catalog: {catalog.name}" if entry == BUNDLED else f"Catalog {entry}: {catalog.name}")
                label += f" — all {len(candidates)} parts"
            item = self._row(self.tree, [label], whole, True,
                             f"entry {entry!r} of part.types: tick to make all parts of the catalog candidates")
            item.setFirstColumnSpanned(True)
            item.setData(0, Qt.ItemDataRole.UserRole, ("catalog", entry))
            if catalog is None:
                item.setForeground(0, QBrush(_ERROR))
            for c in candidates:
                copied = self._project_copy(c.record, own_dumps)
                ticked = whole or (copied is not None and copied in entries)
                tip = ("part of the ticked catalog" if whole else
                       "tick to copy this part into the project's isolator types and make it a candidate")
                child = self._row(item, self._cells(c), ticked, not whole, tip)
                child.setData(0, Qt.ItemDataRole.UserRole, ("catalog part", entry, c.name))
                if whole:
                    for col in range(len(HEADERS)):
                        child.setForeground(col, QBrush(_GREY))
            item.setExpanded(expanded.get(("catalog", entry), True))
        # entries of part.types that are neither a type nor a catalog file are shown by the catalog rows
        if current_key:  # the keyboard's place and the view stay where they were
            again = self.item(*current_key)
            if again is not None:
                self.tree.setCurrentItem(again)
        self.tree.verticalScrollBar().setValue(scrolled)
        self._filling = False
        if not self._widths_set:
            self.tree.setColumnWidth(0, 250)
            for col in range(1, len(HEADERS)):
                self.tree.resizeColumnToContents(col)
            self._widths_set = True
        self.summary.setText(self._summary(part, entries))

    def _summary(self, part, entries) -> str:
        if part is None:
            return "Off: the isolators keep their stiffness or type. A part sets the stiffness (no axial stiffness variable)."
        try:
            n = len(self.document.project.part_types())
        except IsolabError as exc:
            return f"<span style='color:#c62828'>{exc}</span>"
        isolators = len(self.document.model.isolators)
        if part.get("choose", "single") == "single":
            combos = f"one for all {isolators} isolators"
        else:
            count = n ** isolators
            combos = (f"one per isolator ({n}^{isolators} = {count:,} combinations)" if count < 1e9 else
                      f"one per isolator ({n}^{isolators} ≈ 10^{math.log10(count):.0f} combinations)")
        return f"<b>{n} candidate part{'s' if n != 1 else ''}</b>, {combos}; their ratings are limits."

    def _deferred_refresh(self):
        self._refresh_pending = False
        self.refresh()

    def _item_changed(self, item, column):
        """A tick in the list: the edit now, the list rebuilt after the signal (the item is still in use)."""
        if self._filling or column != 0:
            return
        key = item.data(0, Qt.ItemDataRole.UserRole)
        on = item.checkState(0) == Qt.CheckState.Checked
        if not key:
            return
        self._changing = True
        try:
            if key[0] in ("own", "catalog"):
                self.set_candidate(key[1], on)
            elif key[0] == "catalog part":
                self.set_catalog_part(key[1], key[2], on)
        finally:
            self._changing = False

    # -- for tests and the page ------------------------------------------------------------------
    def item(self, *key) -> QTreeWidgetItem | None:
        """The tree row of ``("own", name)``, ``("catalog", entry)`` or ``("catalog part", entry, name)``."""
        def walk(item):
            if item.data(0, Qt.ItemDataRole.UserRole) == key:
                return item
            for i in range(item.childCount()):
                found = walk(item.child(i))
                if found is not None:
                    return found
            return None

        for i in range(self.tree.topLevelItemCount()):
            found = walk(self.tree.topLevelItem(i))
            if found is not None:
                return found
        return None

