"""Parametric vibration profiles (helicopter, propeller and jet aircraft; SPEC §3).

The generators are :mod:`isolab.core.profiles`; this page shows every parameter,
pre-filled with the typical built-in values (or those that produced the project's
current profile, kept in ``excitation.profile``), and *Generate* writes the tones
and/or PSD into the project as one undoable edit.
"""

from __future__ import annotations

from PySide6.QtWidgets import (
    QComboBox,
    QGroupBox,
    QHBoxLayout,
    QLabel,
    QLineEdit,
    QPushButton,
    QStackedWidget,
    QVBoxLayout,
    QWidget,
)

from ..core.errors import ModelError
from ..core.profiles import TYPICAL_NOTE, HelicopterProfile, JetProfile, PropellerProfile
from ..core.psd import AccelerationPsd
from ..io.profiles import model_from_generator, regenerate_project
from .document import ProjectDocument
from .widgets import ErrorLabel, fmt, form

__all__ = ["ProfileGenerator", "GENERATORS"]

#: name -> (label, class, [(parameter, label, unit, kind)]); kinds: float, int, optional, floats, pairs
GENERATORS = {
    "helicopter": ("Helicopter (rotor tones)", HelicopterProfile, [
        ("main_rotor_hz", "Main rotor speed P", "Hz", "float"),
        ("main_rotor_blades", "Main rotor blades n", "-", "int"),
        ("main_amplitudes_g", "Main rotor 1P, nP, 2nP, 3nP", "g", "floats"),
        ("tail_rotor_hz", "Tail rotor speed (empty: none)", "Hz", "optional"),
        ("tail_rotor_blades", "Tail rotor blades", "-", "int"),
        ("tail_amplitudes_g", "Tail rotor 1P, nP, 2nP, 3nP", "g", "floats"),
    ]),
    "propeller": ("Propeller aircraft (broadband + blade-passage peaks)", PropellerProfile, [
        ("blades", "Propeller blades", "-", "int"),
        ("shaft_rpm", "Propeller speed", "rpm", "float"),
        ("broadband_g2_per_hz", "Broadband level", "g²/Hz", "float"),
        ("range_hz", "Broadband range f_min, f_max", "Hz", "floats"),
        ("peak_levels_g2_per_hz", "Peak levels at f0, 2f0, 3f0, …", "g²/Hz", "floats"),
        ("peak_halfwidth_pct", "Peak half-width", "%", "float"),
    ]),
    "jet": ("Jet aircraft (broadband breakpoints)", JetProfile, [
        ("breakpoints", "Breakpoints “f level; f level; …”", "Hz, g²/Hz", "pairs"),
        ("scale", "Level scale", "-", "float"),
    ]),
}


def _text(value, kind) -> str:
    if value is None:
        return ""
    if kind == "pairs":
        pairs = value.as_pairs() if isinstance(value, AccelerationPsd) else value
        return "; ".join(f"{fmt(f)} {fmt(s)}" for f, s in pairs)
    if kind == "floats":
        return ", ".join(fmt(v) for v in value)
    if kind == "int":
        return str(int(value))
    return fmt(value)


def _parse(text, kind, where):
    text = text.strip()
    try:
        if kind == "optional":
            return None if not text else float(text)
        if kind == "float":
            return float(text)
        if kind == "int":
            v = float(text)
            if not v.is_integer():
                raise ValueError
            return int(v)
        if kind == "floats":
            return [float(t) for t in text.replace(";", ",").split(",") if t.strip()]
        if kind == "pairs":
            pairs = []
            for chunk in text.split(";"):
                if chunk.strip():
                    f, s = chunk.replace(",", " ").split()
                    pairs.append([float(f), float(s)])
            return pairs
    except ValueError:
        pass
    expected = {"float": "a number", "optional": "a number or nothing", "int": "a whole number",
                "floats": "numbers separated by commas", "pairs": "pairs “frequency level” separated by ;"}[kind]
    raise ModelError(f"{where}: expected {expected}, got {text!r}")


class ProfileGenerator(QWidget):
    """See the module docstring; :meth:`generate` is the Generate button."""

    def __init__(self, document: ProjectDocument, parent=None):
        super().__init__(parent)
        self.document = document
        lay = QVBoxLayout(self)
        row = QHBoxLayout()
        row.addWidget(QLabel("Generator:"))
        self.kind = QComboBox()
        for key, (label, _, _) in GENERATORS.items():
            self.kind.addItem(label, key)
        row.addWidget(self.kind, 1)
        lay.addLayout(row)
        self.pages = QStackedWidget()
        self.fields: dict[str, dict[str, QLineEdit]] = {}
        for key, (label, cls, params) in GENERATORS.items():
            box = QGroupBox(label)
            f = form(box)
            default = cls()
            self.fields[key] = {}
            for name, text, unit, kind in params:
                edit = QLineEdit(_text(getattr(default, name), kind))
                edit.setMinimumWidth(220)
                self.fields[key][name] = edit
                line = QHBoxLayout()
                line.addWidget(edit, 1)
                unit_label = QLabel(unit)
                unit_label.setMinimumWidth(60)
                line.addWidget(unit_label)
                f.addRow(text, line)
            self.pages.addWidget(box)
        self.kind.currentIndexChanged.connect(self.pages.setCurrentIndex)
        lay.addWidget(self.pages)
        note = QLabel(f"<i>Built-in values are {TYPICAL_NOTE}.</i>")
        note.setWordWrap(True)
        lay.addWidget(note)
        row = QHBoxLayout()
        self.button = QPushButton("Generate into the project")
        self.button.clicked.connect(self.generate)
        row.addWidget(self.button)
        row.addStretch(1)
        lay.addLayout(row)
        self.summary = QLabel()
        self.summary.setWordWrap(True)
        lay.addWidget(self.summary)
        self.error = ErrorLabel()
        lay.addWidget(self.error)
        lay.addStretch(1)
        document.project_changed.connect(self.refresh)
        self.refresh()

    def refresh(self):
        """Show the parameters that produced the project's profile, if it records them."""
        profile = self.document.model.excitation.profile
        if profile is None or profile.kind not in GENERATORS:
            return
        key = profile.kind
        self.kind.setCurrentIndex(list(GENERATORS).index(key))
        for name, _, _, kind in GENERATORS[key][2]:
            attr = "psd_g2_per_hz" if (key, name) == ("jet", "breakpoints") else name
            value = getattr(profile, attr, None)
            if value is not None or kind == "optional":
                self.fields[key][name].setText(_text(value, kind))

    def build(self):
        """The selected core generator with the typed parameters (raises ModelError naming the field)."""
        key = self.kind.currentData()
        _, cls, params = GENERATORS[key]
        values = {}
        for name, _, _, kind in params:
            values[name] = _parse(self.fields[key][name].text(), kind, f"profile.{name}")
        if key == "jet":
            values["breakpoints"] = AccelerationPsd.from_pairs(values["breakpoints"], "profile.breakpoints")
        if key == "helicopter" and values["tail_rotor_hz"] is None:
            values.pop("tail_amplitudes_g")
            values.pop("tail_rotor_blades")
        return key, cls(**values)

    def generate(self) -> list[str]:
        """Write the generated tones / PSD and the generator record into the project (undoable).

        Only the sections the generator produces are replaced (a propeller PSD keeps
        hand-made tones: sine on random), as :func:`isolab.io.profiles.regenerate_excitation` does.
        """
        try:
            key, gen = self.build()
            profile = gen.generate()
            model = regenerate_project(self.document.model, model_from_generator(gen))
        except (ModelError, TypeError, ValueError) as exc:
            self.error.show_problems([str(exc)])
            return [str(exc)]
        problems = self.document.apply(model, f"Generate {key} profile")
        self.error.show_problems(problems)
        if not problems:
            parts = []
            if profile.tones:
                parts.append(f"{len(profile.tones)} tones from {min(profile.frequencies_hz):g} to "
                             f"{max(profile.frequencies_hz):g} Hz")
            if profile.psd is not None:
                parts.append(f"a PSD of {len(profile.psd.frequencies_hz)} breakpoints, {profile.grms():.4g} g-rms")
            extra = f" (blade passage f0 = {gen.blade_passage_hz:g} Hz)" if key == "propeller" else ""
            self.summary.setText("Generated " + " and ".join(parts) + extra + ".")
        return problems
