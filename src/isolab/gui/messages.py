"""Input problems in the window's language, not the file's.

The schema reports ``isolators[0].stiffness_n_per_m: expected 3 positive numbers, got
[10000.0, -5000.0, 10000.0]``; the engineer typed into the *kq* cell of isolator
*I1* and should read ``I1 kq must be > 0 N/m, got -5000``. Two parts:

- :class:`Check` — the bounds of one number, tested where it is typed (a table cell or
  a field) so that the message names the cell: :meth:`Check.problem`;
- :func:`plain_problem` — a schema message rewritten with the names the window shows
  (the fallback for what a widget cannot check by itself: duplicate names,
  cross-field rules).
"""

from __future__ import annotations

import ast
import math
import re
from dataclasses import dataclass

from ..core.limits import LIMIT_SPECS

__all__ = ["Check", "ANY", "POSITIVE", "NONNEGATIVE", "LOSS_FACTOR", "WHOLE_POSITIVE", "plain_problem",
           "key_label", "unit_of_key", "parse_number"]


def parse_number(text: str):
    """The typed text as a float (None when it is not a number)."""
    try:
        v = float(str(text).strip().replace("−", "-"))
    except ValueError:
        return None
    return v


@dataclass(frozen=True)
class Check:
    """Bounds of a typed number: ``lo``/``hi`` (None: open), strict or not, whole number."""

    lo: float | None = None
    hi: float | None = None
    lo_strict: bool = False
    hi_strict: bool = False
    whole: bool = False

    def problem(self, value, label: str, unit: str = "") -> str | None:
        """None when ``value`` is acceptable, else ``"<label> must be > 0 <unit>, got <value>"``."""
        u = f" {unit}" if unit and unit not in ("-", "") else ""
        if value is None or not isinstance(value, (int, float)) or isinstance(value, bool):
            return f"{label}: {value!r} is not a number" if value not in (None, "") else f"{label}: a number is needed"
        if not math.isfinite(value):
            return f"{label} must be a finite number, got {value}"
        got = f"{value:.10g}"
        if self.whole and not float(value).is_integer():
            return f"{label} must be a whole number, got {got}"
        if self.lo is not None and (value <= self.lo if self.lo_strict else value < self.lo):
            return f"{label} must be {'>' if self.lo_strict else '≥'} {self.lo:g}{u}, got {got}"
        if self.hi is not None and (value >= self.hi if self.hi_strict else value > self.hi):
            return f"{label} must be {'<' if self.hi_strict else '≤'} {self.hi:g}{u}, got {got}"
        return None


ANY = Check()
POSITIVE = Check(lo=0.0, lo_strict=True)
NONNEGATIVE = Check(lo=0.0)
LOSS_FACTOR = Check(lo=0.0, hi=2.0)
WHOLE_POSITIVE = Check(lo=1.0, whole=True)

#: key-name suffix -> unit (the file's convention: keys carry their unit)
_SUFFIX_UNITS = (
    ("_g2_per_hz", "g²/Hz"), ("_n_per_m", "N/m"), ("_mm_rms", "mm-rms"), ("_grms", "g-rms"), ("_kgm2", "kg·m²"),
    ("_ms2", "m/s²"), ("_mm", "mm"), ("_ms", "ms"), ("_kg", "kg"), ("_hz", "Hz"), ("_deg", "deg"), ("_pct", "%"),
    ("_g", "g"), ("_s", "s"),
)

#: key -> the name the window shows
_KEY_LABELS = {
    "name": "name", "description": "description", "mass_kg": "Mass", "position_mm": "position",
    "stiffness_n_per_m": "stiffness", "loss_factor": "η (loss factor)", "orientation_deg": "orientation",
    "dimensions_mm": "Box size", "box_center_mm": "Box centre", "gravity_ms2": "Gravity",
    "frequency_hz": "frequency", "acceleration_g": "amplitude", "displacement_mm": "amplitude", "label": "label",
    "psd_g2_per_hz": "PSD breakpoints", "frequency_range_hz": "Frequency range", "axes": "excited axes",
    "samples": "Samples", "seed": "Seed", "stiffness_pct": "Stiffness tolerance", "loss_factor_pct":
    "Loss factor tolerance", "point_mm": "Point position tolerance", "distribution": "Distribution",
    "population": "Population", "generations": "Generations", "stall_generations": "Stall generations",
    "time_limit_s": "Time limit", "mutation": "Mutation", "crossover": "Crossover", "workers": "Worker threads",
    "restarts": "Restarts", "polish_starts": "Polish starts", "relaxation": "Relaxation", "weights": "Objective weights",
    "axial_stiffness_n_per_m": "Axial stiffness", "axial_to_radial": "Axial / radial", "grid_mm": "Grid step",
    "regions": "regions", "candidates_mm": "candidate points",
    "document_number": "Document number", "revision": "Revision", "author": "Author", "checker": "Checker",
    "date": "Date",
}
_INERTIA = {"xx": "Ixx", "yy": "Iyy", "zz": "Izz", "xy": "Ixy", "xz": "Ixz", "yz": "Iyz"}
#: components of the vectors a table shows one per column
_COMPONENTS = {"stiffness_n_per_m": ("kp", "kq", "kr"), "position_mm": ("x", "y", "z"),
               "orientation_deg": ("rx", "ry", "rz"), "gravity_ms2": ("gx", "gy", "gz"),
               "dimensions_mm": ("x", "y", "z"), "box_center_mm": ("x", "y", "z")}


def unit_of_key(key: str) -> str:
    for suffix, unit in _SUFFIX_UNITS:
        if key.endswith(suffix):
            return unit
    return ""


def _parse_path(path: str) -> list:
    parts = []
    for token in re.findall(r"[^.\[\]]+|\[\d+\]", path):
        parts.append(int(token[1:-1]) if token.startswith("[") else token)
    return parts


def _record_name(model, key, index) -> str:
    try:
        return getattr(model, key)[index].name
    except (AttributeError, IndexError, TypeError):
        return f"{key[:-1]} {index + 1}"


#: keys of a shock pulse and of an isolator type -> the name the window shows
_SHOCK_LABELS = {"name": "name", "pulse": "shape", "peak_g": "peak", "duration_ms": "duration", "rise_ms": "rise time",
                 "fall_ms": "fall time", "time_history": "time history", "axes": "axes", "polarity": "polarity",
                 "note": "note"}
_TYPE_LABELS = {"name": "name", "part_number": "part number", "static_stiffness_n_per_m": "static stiffness",
                "axial_n_per_m": "axial stiffness", "axial_to_radial": "axial / radial", "axial_axis": "axial axis",
                "loss_factor": "η (loss factor)", "reference_temperature_c": "reference temperature",
                "frequency_hz": "frequency", "stiffness_ratio": "stiffness ratio", "temperature_shift":
                "temperature shift", "static_factor": "static factor", "c1": "WLF c1", "c2_k": "WLF c2",
                "axial_load_n": "rated axial load", "radial_load_n": "rated radial load",
                "max_deflection_mm": "rated deflection", "temperature_c": "rated temperatures"}


def _shock_label(parts, model) -> str:
    i = parts[parts.index("shock") + 1] if len(parts) > parts.index("shock") + 1 else None
    if not isinstance(i, int):
        return "Shock pulses"
    try:
        name = f"Shock pulse {model.excitation.shock[i].name}"
    except (AttributeError, IndexError, TypeError):
        name = f"Shock pulse {i + 1}"
    rest = parts[parts.index("shock") + 2:]
    keys = [p for p in rest if not isinstance(p, int)]
    if not keys:
        return name
    label = f"{name} {_SHOCK_LABELS.get(keys[0], keys[0])}"
    rows = [p for p in rest if isinstance(p, int)]
    return f"{label} row {rows[0] + 1}" if keys[0] == "time_history" and rows else label


def _type_label(parts, model) -> str:
    if len(parts) < 2 or not isinstance(parts[1], int):
        return "Isolator types"
    name = f"Type {_record_name(model, 'isolator_types', parts[1])}" if model is not None else f"Type {parts[1] + 1}"
    keys = [p for p in parts[2:] if not isinstance(p, int)]
    rows = [p for p in parts[2:] if isinstance(p, int)]
    if not keys:
        return name
    where = {"table": "dynamic table", "temperature_shift": "temperature shift", "static_factor": "static factor"}
    section = next((where[k] for k in keys if k in where), None)
    last = keys[-1]
    label = _TYPE_LABELS.get(last, last.replace("_", " "))
    if section and rows:
        return f"{name} {section} row {rows[0] + 1}" + ("" if last in where else f" {label}")
    return f"{name} {label}"


def key_label(path, model=None) -> str:
    """The window's name of a key path (``isolators[0].loss_factor`` -> ``I1 η (loss factor)``)."""
    parts = _parse_path(path) if isinstance(path, str) else list(path)
    if not parts:
        return "the project"
    head = parts[0]
    if head in ("isolators", "points") and len(parts) >= 2 and isinstance(parts[1], int):
        name = _record_name(model, head, parts[1]) if model is not None else f"{head[:-1]} {parts[1] + 1}"
        rest = [p for p in parts[2:] if not isinstance(p, int)]
        return f"{name} {_KEY_LABELS.get(rest[0], rest[0])}" if rest else name
    if head == "body" and len(parts) >= 3 and parts[1] == "inertia_kgm2":
        return _INERTIA.get(parts[2], parts[2])
    if head == "isolator_types":
        return _type_label(parts, model)
    if head == "excitation" and "shock" in parts:
        return _shock_label(parts, model)
    if head == "excitation":
        if "tones" in parts:
            i = parts[parts.index("tones") + 1] if len(parts) > parts.index("tones") + 1 else None
            tail = [p for p in parts[parts.index("tones") + 2:] if not isinstance(p, int)]
            tone = f"Tone {i + 1}" if isinstance(i, int) else "Tones"
            return f"{tone} {_KEY_LABELS.get(tail[0], tail[0])}" if tail else tone
        if "psd_g2_per_hz" in parts:
            return "PSD breakpoints"
        if "profile" in parts:
            return "Profile " + " ".join(str(p) for p in parts[parts.index("profile") + 1:])
    if head == "optimization" and len(parts) >= 3:
        section, key = parts[1], parts[2]
        if section == "limits" and key in LIMIT_SPECS:
            return f"{LIMIT_SPECS[key].form_label} limit"
        return _KEY_LABELS.get(key, key.replace("_", " "))
    if head == "montecarlo" and len(parts) >= 2:
        return f"Monte Carlo {_KEY_LABELS.get(parts[1], parts[1]).lower()}"
    if head == "report" and len(parts) >= 2:
        return _KEY_LABELS.get(parts[1], parts[1])
    if head == "name":
        return "Project name"
    last = [p for p in parts if not isinstance(p, int)][-1]
    return _KEY_LABELS.get(last, str(last).replace("_", " "))


_PYDANTIC = (
    (re.compile(r"^Input should be greater than or equal to (\S+)$"), "must be ≥ {0}"),
    (re.compile(r"^Input should be greater than (\S+)$"), "must be > {0}"),
    (re.compile(r"^Input should be less than or equal to (\S+)$"), "must be ≤ {0}"),
    (re.compile(r"^Input should be less than (\S+)$"), "must be < {0}"),
    (re.compile(r"^Input should be a valid integer.*$"), "must be a whole number"),
    (re.compile(r"^Input should be a valid number.*$"), "must be a number"),
    (re.compile(r"^Input should be a finite number.*$"), "must be a finite number"),
)


def _vector_problem(label_base, key, message, unit):
    """``expected 3 positive numbers, got [a, b, c]`` -> one sentence per bad component."""
    m = re.match(r"expected 3 (positive |non-negative )?numbers, got (\[.*\])$", message)
    if not m or key not in _COMPONENTS:
        return None
    try:
        values = ast.literal_eval(m.group(2))
    except (ValueError, SyntaxError):
        return None
    check = POSITIVE if m.group(1) == "positive " else NONNEGATIVE if m.group(1) else ANY
    out = []
    for comp, v in zip(_COMPONENTS[key], values):
        problem = check.problem(v if isinstance(v, (int, float)) else parse_number(v) if isinstance(v, str) else v,
                                f"{label_base} {comp}", unit)
        if problem:
            out.append(problem)
    return "; ".join(out) or None


def plain_problem(problem: str, model=None) -> str:
    """A schema problem (``key.path: message``) with the window's names and wording."""
    if ": " not in problem:
        return problem
    path, message = problem.split(": ", 1)
    if path == "(top level)" and re.match(r"^[\w.\[\]]+: ", message):  # a whole-project check naming its key
        return plain_problem(message, model)
    if path.startswith("("):  # (top level), (YAML syntax), (file)
        return problem
    parts = _parse_path(path)
    keys = [p for p in parts if not isinstance(p, int)]
    key = keys[-1] if keys else ""
    unit = unit_of_key(key)
    if key in _INERTIA:
        unit = "kg·m²"
    label = key_label(parts, model)
    if parts and parts[0] in ("isolators", "points") and key in _COMPONENTS:
        base = label[: -len(_KEY_LABELS.get(key, key))].strip()
        vec = _vector_problem(base, key, message, unit)
        if vec:
            return vec
    for pattern, text in _PYDANTIC:
        m = pattern.match(message)
        if m:
            u = f" {unit}" if unit and m.groups() else ""
            return f"{label} {text.format(*m.groups())}{u}"
    return f"{label}: {message}"
