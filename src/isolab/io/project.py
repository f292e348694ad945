"""Load, validate, migrate and save ``.isoproj`` project files; convert them to core objects.

Loading is all-or-nothing: a file either yields a fully validated :class:`Project`
or raises :class:`ProjectError` listing every problem by key path. Saving writes a
temporary file in the same folder and renames it over the target, so a failed save
never destroys the previous file.
"""

from __future__ import annotations

import json
import math
import os
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml
from pydantic import ValidationError

from ..core.analysis import analyze
from ..core.errors import IsolabError, ModelError
from ..core.limits import Limits
from ..core.excitation import HarmonicExcitation, RandomExcitation, Tone
from ..core.model import MountSystem, PointOfInterest, RigidBody
from ..core.psd import AccelerationPsd
from .atomic import check_output_path, write_text_atomically
from .records import isolator_from_record, isolator_type_from_record
from .safe_yaml import YamlError, load_yaml, read_yaml_text
from .schema import FORMAT, ProjectModel, ToneModel, shown
from ..core.pulses import ShockPulse, shock_cases
from ..core.shock import ShockExcitation, box_corners
from ..core.srs import srs_frequencies_hz
from ..core.units import M_PER_MM, S_PER_MS

__all__ = [
    "ProjectError",
    "Project",
    "load_project",
    "loads_project",
    "parse_project",
    "save_project",
    "dumps_project",
    "MIGRATIONS",
    "shock_pulse_from_record",
    "EXAMPLES_DIR",
    "example_paths",
]

def _examples_dir() -> Path:
    here = Path(__file__).resolve()
    for candidate in (here.parents[1] / "examples", here.parents[3] / "examples"):
        if candidate.is_dir() and any(candidate.glob("*.isoproj")):
            return candidate
    return here.parents[3] / "examples"


#: bundled example projects (the repository's examples/ folder)
EXAMPLES_DIR = _examples_dir()


def example_paths() -> list[Path]:
    """The bundled example projects, sorted by file name."""
    return sorted(EXAMPLES_DIR.glob("*.isoproj"))



def _tone(t: ToneModel) -> Tone:
    """A core :class:`Tone` of a file tone (given by acceleration or by displacement, mm -> m)."""
    if t.displacement_mm is not None:
        return Tone.from_displacement(t.frequency_hz, t.displacement_mm * M_PER_MM)
    assert t.acceleration_g is not None  # the schema requires exactly one of the two
    return Tone(t.frequency_hz, t.acceleration_g)


def shock_pulse_from_record(rec, where: str = "shock pulse") -> ShockPulse:
    """The core :class:`~isolab.core.pulses.ShockPulse` of an ``excitation.shock`` record (ms -> s)."""
    return ShockPulse(
        name=rec.name, kind=rec.pulse, peak_g=rec.peak_g,
        # None for a table, whose duration ShockPulse derives from its last row
        duration_s=None if rec.duration_ms is None else rec.duration_ms * S_PER_MS,  # type: ignore[arg-type]
        rise_s=None if rec.rise_ms is None else rec.rise_ms * S_PER_MS,
        fall_s=None if rec.fall_ms is None else rec.fall_ms * S_PER_MS,
        time_history=rec.time_history, where=where,
    )

class ProjectError(IsolabError, ValueError):
    """A project file cannot be used; ``problems`` lists ``"key.path: what is wrong"``."""

    def __init__(self, problems, source=None):
        self.problems = list(problems)
        self.source = source
        head = f"{source}: " if source else ""
        n = len(self.problems)
        super().__init__(
            f"{head}{n} problem{'s' if n != 1 else ''} in the project:\n"
            + "\n".join(f"  - {p}" for p in self.problems)
        )


def _migrate_0_to_1(data: dict) -> dict:
    """isolab-project/0 (pre-release) had ``stiffness`` instead of ``stiffness_n_per_m``."""
    data = dict(data)
    for iso in data.get("isolators", []) or []:
        if isinstance(iso, dict) and "stiffness" in iso and "stiffness_n_per_m" not in iso:
            iso["stiffness_n_per_m"] = iso.pop("stiffness")
    data["format"] = "isolab-project/1"
    return data


#: format -> function returning the data in the next format
MIGRATIONS = {"isolab-project/0": _migrate_0_to_1}


def _migrate(data: dict) -> dict:
    seen = set()
    while isinstance(data.get("format"), str) and data["format"] in MIGRATIONS and data["format"] not in seen:
        seen.add(data["format"])
        data = MIGRATIONS[data["format"]](data)
    return data


def _loc(loc) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        elif part in ("function-after[_one_amplitude()]",):
            continue
        else:
            part = str(part)
            if part.startswith(("function-", "union[", "list[", "json-or-python", "lax-or-strict")):
                continue
            if part in ("float", "int", "constrained-float", "str", "bool"):
                continue
            out += ("." if out else "") + _key_text(part)
    return out or "(top level)"


def _key_text(key: str) -> str:
    """A key as a message names it: plain keys as they are, any other (a typo with spaces,
    brackets, a comment sign) quoted and cut to 40 characters, so it never reads as a path."""
    if re.fullmatch(r"[\w\-]+", key):
        return key
    return json.dumps(key if len(key) <= 40 else key[:40] + "…", ensure_ascii=False)


#: pydantic's type errors in the words of the project file reference
_TYPE_MESSAGES = {"string_type": "expected a text", "bool_type": "expected true or false",
                  "list_type": "expected a list", "dict_type": "expected a mapping of keys",
                  "model_type": "expected a mapping of keys", "model_attributes_type": "expected a mapping of keys",
                  "int_type": "expected a whole number", "float_type": "expected a number"}


def _message(err) -> str:
    msg = err.get("msg", "invalid value")
    for prefix in ("Value error, ", "Assertion failed, "):
        if msg.startswith(prefix):
            msg = msg[len(prefix):]
    kind = err.get("type", "")
    if kind == "extra_forbidden":
        return "unknown key (check the spelling; see the project file reference)"
    if kind == "missing":
        if tuple(err.get("loc", ()))[-1:] == ("loss_factor",):
            return ("required key is missing: the isolator's hysteretic loss factor eta (elastomers about "
                    "0.05-0.3; 0 = undamped)")
        return "required key is missing"
    if kind == "string_too_short":
        return "expected a non-empty text"
    if kind == "too_short":
        ctx = err.get("ctx", {})
        n = ctx.get("min_length", 1)
        what = "characters" if isinstance(err.get("input"), str) else ("item" if n == 1 else "items")
        return f"expected at least {n} {what}, got {ctx.get('actual_length', 0)}"
    if kind in _TYPE_MESSAGES:
        return f"{_TYPE_MESSAGES[kind]}, got {shown(err.get('input'))}"
    if kind == "literal_error":
        expected = err.get("ctx", {}).get("expected", "")
        return f"expected {expected}, got {shown(err.get('input'))}"
    return msg


_ITEM = re.compile(r"(\[\d+\]): ")

#: the most problems listed for one file, and the longest line of one problem
MAX_PROBLEMS, MAX_PROBLEM_CHARS = 50, 400


def _format_errors(exc: ValidationError, prefix: str = "") -> list[str]:
    """``"key.path: what is wrong"`` for each error (at most MAX_PROBLEMS, each at most MAX_PROBLEM_CHARS);
    ``prefix``: the key path of the validated record inside its file."""
    problems: dict[str, None] = {}
    errors = exc.errors(include_url=False, include_context=True, include_input=True)
    for err in errors:
        where, message = _loc(err.get("loc", ())), _message(err)
        if prefix:
            where = prefix if where == "(top level)" else prefix + ("" if where.startswith("[") else ".") + where
        item = _ITEM.match(message)
        if item:  # "[1]: expected a number" from a list validator: the index belongs to the key path
            where, message = where + item.group(1), message[item.end():]
        line = f"{where}: {message}"
        if len(line) > MAX_PROBLEM_CHARS:
            line = line[: MAX_PROBLEM_CHARS - 3] + "..."
        problems[line] = None
        if len(problems) == MAX_PROBLEMS and len(errors) > MAX_PROBLEMS:
            return list(problems) + [f"(and {len(errors) - MAX_PROBLEMS} more problems)"]
    return _most_specific(list(problems))


def _most_specific(problems: list[str]) -> list[str]:
    """Leave out a problem of a whole value when another one names a part of it (a number-or-range
    field given [4000, true] fails as a number and at its item [1]: the item is the problem)."""
    paths = [p.split(": ", 1)[0] for p in problems]
    parents = {path[:i] for path in paths for i, ch in enumerate(path) if ch in ".[" and i}
    return [p for p, path in zip(problems, paths) if path not in parents]


#: text keys that may hold several lines (tabs and line breaks allowed)
_MULTILINE_KEYS = ("description", "note")


#: the control characters (Unicode categories Cc and Cs); a multi-line text may hold tabs and line breaks
_CONTROL = re.compile("[\x00-\x1f\x7f-\x9f\ud800-\udfff]")
_CONTROL_MULTILINE = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\x7f-\x9f\ud800-\udfff]")


def _bad_character(text: str, multiline: bool):
    """The first control character (Unicode category Cc/Cs) in ``text``, or None."""
    found = (_CONTROL_MULTILINE if multiline else _CONTROL).search(text)
    return None if found is None else (found.start(), found.group())


def _text_problems(data, where="") -> list[str]:
    """Every name or text of the project holding a control character (a NUL cannot be saved,
    shown or written to a report): ``"key.path: ..."``."""
    problems = []
    if isinstance(data, dict):
        for key, value in data.items():
            path = f"{where}.{key}" if where else str(key)
            if isinstance(key, str) and _bad_character(key, False):
                problems.append(f"{path}: the key has a control character")
            problems += _text_problems(value, path)
    elif isinstance(data, list):
        for i, value in enumerate(data):
            problems += _text_problems(value, f"{where}[{i}]")
    elif isinstance(data, str):
        bad = _bad_character(data, where.rsplit(".", 1)[-1] in _MULTILINE_KEYS)
        if bad is not None:
            i, ch = bad
            problems.append(f"{where}: expected text without control characters, got {shown(data)} "
                            f"(U+{ord(ch):04X} at position {i + 1})")
    return problems


def parse_project(data, source=None) -> "Project":
    """Validate a decoded YAML mapping and build a :class:`Project` (all or nothing)."""
    if not isinstance(data, dict):
        raise ProjectError(["(top level): expected a mapping of keys (format, name, body, ...)"], source)
    fmt = data.get("format")
    if fmt is None:
        raise ProjectError([f"format: required key is missing; expected {FORMAT!r}"], source)
    data = _migrate(data)
    if data.get("format") != FORMAT:
        raise ProjectError(
            [f"format: unknown format {shown(fmt)}; this isolab reads {FORMAT!r} (and migrates older ones)"], source
        )
    try:
        model = ProjectModel.model_validate(data)
    except ValidationError as exc:
        raise ProjectError(_format_errors(exc), source) from None
    problems = _text_problems(model.model_dump(mode="python"))
    if problems:
        raise ProjectError(problems, source)
    project = Project(model, Path(source) if source else None)
    try:
        system = project.system()
        for k, temp in enumerate(project.temperatures_c or ()):
            for iso in system.isolators:
                if iso.isolator_type is not None:
                    iso.isolator_type.check_temperature(temp, f"analysis.temperatures_c[{k}]")
        project.harmonic()
        project.random()
        project.shock()
        project.limits()
    except ModelError as exc:
        raise ProjectError([str(exc)], source) from None
    return project


def load_yaml_text(text: str, source=None):
    """Decoded YAML through the one bounded, safe reader (:func:`isolab.io.safe_yaml.load_yaml`: size,
    aliases, values, nesting and keys limited before anything is built); any problem is a ProjectError
    naming line and column."""
    try:
        return load_yaml(text)
    except YamlError as exc:
        raise ProjectError([exc.problem], source) from None


def loads_project(text: str, source=None) -> "Project":
    """Parse YAML text (safe loader only)."""
    return parse_project(load_yaml_text(text, source), source)


def load_project(path) -> "Project":
    """Read and validate a project file."""
    shown = os.fsdecode(path) if isinstance(path, (str, bytes, os.PathLike)) else str(path)
    if "\x00" in shown or shown == "":
        raise ProjectError([f"(file) {shown!r}: not a file name (empty or with a NUL character)"], repr(shown))
    path = Path(path)
    try:
        text = read_yaml_text(path)
    except YamlError as exc:
        raise ProjectError([f"(file) {path}: {exc.problem}"], str(path)) from None
    except FileNotFoundError:
        raise ProjectError([f"(file) {path}: no such file"], str(path)) from None
    except IsADirectoryError:
        raise ProjectError([f"(file) {path}: is a folder, expected a project file"], str(path)) from None
    except (OSError, UnicodeError, ValueError) as exc:
        raise ProjectError([f"(file) {path}: cannot be read ({exc})"], str(path)) from None
    return loads_project(text, str(path))


class _Dumper(yaml.SafeDumper):
    def ignore_aliases(self, data):  # never write anchors: every value in place, as a person writes it
        return True


def _represent_float(dumper, value):
    if math.isfinite(value) and value == int(value) and abs(value) < 1e15:
        text = repr(float(value))  # 10000.0
    else:
        text = repr(value)
    if "e" in text and "." not in text.split("e")[0]:
        # YAML 1.1 needs a dot in the mantissa to read it back as a float
        mant, exp = text.split("e")
        text = f"{mant}.0e{exp}"
    return dumper.represent_scalar("tag:yaml.org,2002:float", text)


_Dumper.add_representer(float, _represent_float)


def _flow_short_lists(dumper, value):
    flow = all(not isinstance(v, (list, dict)) for v in value) or all(
        isinstance(v, list) and all(not isinstance(x, (list, dict)) for x in v) and len(v) <= 3 for v in value
    )
    return dumper.represent_sequence("tag:yaml.org,2002:seq", value, flow_style=flow and len(value) <= 12 or None)


_Dumper.add_representer(list, _flow_short_lists)


def dump_yaml(data) -> str:
    """YAML text of plain data as isolab writes it (floats that read back, short lists in flow style)."""
    return yaml.dump(data, Dumper=_Dumper, sort_keys=False, allow_unicode=True, width=100)


def dumps_project(model: ProjectModel) -> str:
    """YAML text of a project (keys in schema order, defaults left out where unset)."""
    data = model.model_dump(mode="python", exclude_none=True)
    header = f"# isolab project — {model.name}\n"
    return header + dump_yaml(data)


def save_project(model, path, what: str = "project file") -> Path:
    """Write atomically (the rule of :mod:`isolab.io.atomic`): a temporary file in the same folder, then
    rename over ``path``; a symbolic link's target is written, missing folders are created."""
    if isinstance(model, Project):
        model = model.model
    path = check_output_path(path, what)
    text = dumps_project(model)
    # refuse to write what cannot be read back
    loads_project(text, str(path))
    write_text_atomically(path, text, what)
    return path


@dataclass(frozen=True)
class Project:
    """A validated project: the file model plus conversions to core objects."""

    model: ProjectModel
    path: Path | None = None

    @property
    def name(self) -> str:
        return self.model.name

    def system(self) -> MountSystem:
        m = self.model
        inertia = m.body.inertia_kgm2
        body = RigidBody(m.body.mass_kg, inertia.xx, inertia.yy, inertia.zz, inertia.xy, inertia.xz, inertia.yz)
        types = self.isolator_types()
        isolators = tuple(isolator_from_record(iso, f"isolators[{i}]", types) for i, iso in enumerate(m.isolators))
        points = tuple(
            PointOfInterest(p.name, np.array(p.position_mm) * M_PER_MM, where=f"points[{i}]")
            for i, p in enumerate(m.points)
        )
        corners = None
        if m.body.dimensions_mm is not None:
            centre = m.body.box_center_mm if m.body.box_center_mm is not None else [0.0, 0.0, 0.0]
            corners = box_corners(np.array(m.body.dimensions_mm) * M_PER_MM, np.array(centre) * M_PER_MM)
        return MountSystem(body, isolators, np.array(m.gravity_ms2), points, corners)

    def isolator_types(self) -> dict:
        """The project's ``isolator_types`` as core :class:`IsolatorType` objects, by name."""
        return {rec.name: isolator_type_from_record(rec, f"isolator_types[{j}]")
                for j, rec in enumerate(self.model.isolator_types)}

    def catalog_path(self, entry: str) -> Path:
        """The catalog file an entry of ``optimization.variables.part.types`` names: ``bundled`` is
        isolab's typical catalog, a relative path is relative to the project file's folder."""
        from .catalog import BUNDLED_CATALOG

        path = BUNDLED_CATALOG if entry == "bundled" else Path(entry)
        if not path.is_absolute() and self.path is not None:
            path = Path(self.path).parent / path
        return path

    def part_types(self) -> list:
        """The candidate parts of ``optimization.variables.part`` as (file record, core type) pairs.

        Each entry of ``part.types`` names one of the project's ``isolator_types`` or a catalog
        file (a path relative to the project file, or ``bundled``: isolab's typical
        catalog), which contributes all of its types. A part named twice counts once.
        """
        from .catalog import CatalogError, cached_catalog

        opt = self.model.optimization
        part = None if opt is None else opt.variables.part
        if part is None:
            return []
        where = "optimization.variables.part.types"
        own = {rec.name: rec for rec in self.model.isolator_types}
        records: dict = {}
        for i, entry in enumerate(part.types):
            if entry in own:
                records.setdefault(entry, own[entry])
                continue
            path = self.catalog_path(entry)
            if not path.is_file():
                known = ", ".join(repr(n) for n in own) if own else "none"
                raise ModelError(f"{where}[{i}]: {entry!r} is neither one of the project's isolator_types "
                                 f"({known}) nor a catalog file (or 'bundled')")
            try:
                catalog = cached_catalog(path)
            except CatalogError as exc:
                raise ModelError(f"{where}[{i}]: {exc}") from None
            for rec in catalog.types:
                records.setdefault(rec.name, rec)
        return [(rec, isolator_type_from_record(rec, f"{where}: {name}")) for name, rec in records.items()]

    @property
    def temperatures_c(self) -> list | None:
        """``analysis.temperatures_c`` (None: each isolator type at its reference temperature)."""
        temps = self.model.analysis.temperatures_c
        return None if temps is None else list(temps)

    def harmonic(self) -> HarmonicExcitation | None:
        h = self.model.excitation.harmonic
        if h is None:
            return None
        tones = tuple(_tone(t) for t in h.tones)
        return HarmonicExcitation(tones, tuple(h.axes))

    def random(self) -> RandomExcitation | None:
        r = self.model.excitation.random
        if r is None:
            return None
        psd = AccelerationPsd.from_pairs(r.psd_g2_per_hz, "excitation.random.psd_g2_per_hz")
        return RandomExcitation(psd, tuple(r.axes), r.correlation)

    def shock(self) -> ShockExcitation | None:
        """``excitation.shock`` as load cases (each pulse on each axis and polarity), with the spectra
        on ``analysis.frequency_range_hz`` (6 per octave) at Q = ``analysis.srs_q``."""
        pulses = self.model.excitation.shock
        if pulses is None:
            return None
        cases: list = []
        for i, rec in enumerate(pulses):
            pulse = shock_pulse_from_record(rec, f"excitation.shock[{i}]")
            cases += shock_cases(pulse, tuple(rec.axes), rec.polarity)
        names = [c.name for c in cases]
        for i, name in enumerate(names):
            if names.index(name) != i:
                raise ModelError(f"excitation.shock: two pulses give the load case {name!r}; give them different names")
        lo, hi = self.model.analysis.frequency_range_hz
        return ShockExcitation(tuple(cases), q=self.model.analysis.srs_q, srs_frequencies_hz=srs_frequencies_hz(lo, hi))

    def limits(self) -> Limits:
        """The project's limits (``optimization.limits``) in SI; with rated isolator types also the
        rating checks, which are on unless the file turns them off."""
        opt = self.model.optimization
        rated = self.system().arrays().ratings is not None or (opt is not None and opt.variables.part is not None)
        return Limits.from_file({} if opt is None else opt.limits.model_dump(), defaults=rated)

    def analyze(self, progress=None):
        """:func:`isolab.core.analyze` of the project with its excitation, limits and operating temperatures
        (``progress``: see there)."""
        return analyze(self.system(), self.harmonic(), self.random(), self.limits(), self.shock(),
                       temperatures_c=self.temperatures_c, progress=progress)

    def montecarlo_settings(self, samples=None, seed=None):
        """The ``montecarlo`` section as core settings in SI (mm -> m, deg -> rad).

        Without a section the schema's defaults apply; ``samples`` / ``seed`` override
        the file (e.g. from the command line). The samples run at ``montecarlo.temperature_c``,
        by default the first of ``analysis.temperatures_c``.
        """
        from ..core.montecarlo import MonteCarloSettings
        from .schema import MonteCarloModel

        mc = self.model.montecarlo or MonteCarloModel()
        temperature = mc.temperature_c
        if temperature is None and self.temperatures_c:
            temperature = self.temperatures_c[0]
        settings = MonteCarloSettings(
            samples=mc.samples if samples is None else samples,
            seed=mc.seed if seed is None else seed,
            stiffness_pct=mc.stiffness_pct,
            loss_factor_pct=mc.loss_factor_pct,
            position_m=mc.position_mm * M_PER_MM,
            orientation_rad=math.radians(mc.orientation_deg),
            point_m=mc.point_mm * M_PER_MM,
            distribution=mc.distribution,
            temperature_c=temperature,
        )
        if samples is not None or seed is not None:
            # an override obeys the file's rules too (e.g. the schema's cap on samples)
            try:
                MonteCarloModel.model_validate({**mc.model_dump(), "samples": settings.samples, "seed": settings.seed})
            except ValidationError as exc:
                raise ModelError("; ".join(f"montecarlo.{p}" for p in _format_errors(exc))) from None
        return settings

    def with_model(self, model: ProjectModel) -> "Project":
        """A new validated project with ``model`` (raises ProjectError)."""
        return parse_project(model.model_dump(mode="python", exclude_none=True), str(self.path) if self.path else None)
