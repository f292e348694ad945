"""Isolator catalogs (SPEC §8): a YAML list of isolator types, and vendor tables in CSV.

A catalog file holds the same records as a project's ``isolator_types:`` — either a
plain YAML list of them or a mapping ``{format: isolab-catalog/1, name, types: [...]}``.
Loading is all or nothing, like a project: every problem is reported by its key path
(``types[3].dynamic.table[1].frequency_hz: ...``). The GUI copies a type from a catalog
into the project, so that a project stays self-contained.

A vendor's dynamic data come as CSV, one row per part and frequency:

.. code-block:: text

    part,frequency [Hz],stiffness ratio [-],loss factor [-]
    NE-10 neoprene (typical),1,1.2,0.1
    NE-10 neoprene (typical),10,1.35,0.12

:func:`import_dynamic_tables` puts each part's rows into the dynamic table of the
catalog's type of that name (rows in any order of parts, frequencies increasing per part).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from pydantic import ValidationError

from ..core.errors import IsolabError, ModelError
from ..core.units import MM_PER_M
from .profile_csv import CsvError, _number, _read, _rows
from .project import _format_errors
from .records import isolator_type_from_record
from .safe_yaml import YamlError, read_yaml_text
from .schema import IsolatorTypeModel, shown

__all__ = ["CATALOG_FORMAT", "CatalogError", "Catalog", "load_catalog", "cached_catalog", "loads_catalog", "dumps_catalog",
           "import_dynamic_tables", "read_dynamic_tables_csv", "BUNDLED_CATALOG", "catalog_rows", "CATALOG_COLUMNS"]

CATALOG_FORMAT = "isolab-catalog/1"
#: the catalog of typical families shipped with isolab (labelled typical: no vendor's data)
BUNDLED_CATALOG = Path(__file__).resolve().parents[1] / "catalogs" / "typical_isolators.yaml"


class CatalogError(IsolabError, ValueError):
    """A catalog cannot be used; ``problems`` lists ``"key.path: what is wrong"``."""

    def __init__(self, problems, source=None):
        self.problems = list(problems)
        head = f"{source}: " if source else ""
        n = len(self.problems)
        super().__init__(f"{head}{n} problem{'s' if n != 1 else ''} in the catalog:\n"
                         + "\n".join(f"  - {p}" for p in self.problems))


@dataclass(frozen=True)
class Catalog:
    """A validated catalog: its name and its types (file records, in file order)."""

    name: str
    types: tuple
    path: Path | None = None

    def names(self) -> list[str]:
        return [t.name for t in self.types]

    def get(self, name: str) -> IsolatorTypeModel:
        for t in self.types:
            if t.name == name:
                return t
        raise KeyError(f"the catalog {self.name!r} has no type {name!r}; its types: {', '.join(self.names())}")

    def core_types(self) -> dict:
        """The types as core :class:`~isolab.core.isolator_types.IsolatorType`, by name."""
        return {t.name: isolator_type_from_record(t, f"types[{j}]") for j, t in enumerate(self.types)}


def parse_catalog(data, source=None) -> Catalog:
    """Validate decoded YAML (a list of types, or a mapping with ``types``) into a :class:`Catalog`."""
    name = Path(source).stem if source else "catalog"
    if isinstance(data, dict):
        unknown = [key for key in data if key not in ("format", "name", "types")]
        if unknown:
            raise CatalogError([f"{shown(unknown[0])}: unknown key; a catalog has format, name and types"], source)
        if data.get("format", CATALOG_FORMAT) != CATALOG_FORMAT:
            raise CatalogError([f"format: expected {CATALOG_FORMAT!r}, got {shown(data.get('format'))}"], source)
        if not isinstance(data.get("name", ""), (str, type(None))):
            raise CatalogError([f"name: expected a text, got {shown(data.get('name'))}"], source)
        name = str(data.get("name") or name)
        records = data.get("types")
        prefix = "types"
    else:
        records, prefix = data, ""
    if not isinstance(records, list) or not records:
        raise CatalogError([f"{prefix or '(top level)'}: expected a non-empty list of isolator types"], source)
    problems, types = [], []
    for i, rec in enumerate(records):
        where = f"{prefix}[{i}]"
        try:
            model = IsolatorTypeModel.model_validate(rec)
        except ValidationError as exc:
            problems += [p.replace("see the project file reference", "see the catalog reference")
                         for p in _format_errors(exc, where)]
            continue
        try:
            isolator_type_from_record(model, where)
        except ModelError as exc:
            problems.append(str(exc))
            continue
        types.append(model)
    names = [t.name for t in types]
    for i, n in enumerate(names):
        if names.index(n) != i:
            problems.append(f"{prefix}[{i}].name: the name {n!r} is used twice")
    if problems:
        raise CatalogError(problems, source)
    return Catalog(name, tuple(types), Path(source) if source else None)


def loads_catalog(text: str, source=None) -> Catalog:
    """Parse catalog YAML text (the same limited, safe loader as project files)."""
    from .project import ProjectError, load_yaml_text

    try:
        data = load_yaml_text(text, source)
    except ProjectError as exc:
        raise CatalogError(exc.problems, source) from None
    return parse_catalog(data, source)


def load_catalog(path) -> Catalog:
    """Read and validate a catalog file."""
    path = Path(path)
    try:
        text = read_yaml_text(path)
    except YamlError as exc:
        raise CatalogError([f"(file) {path}: {exc.problem}"], str(path)) from None
    except FileNotFoundError:
        raise CatalogError([f"(file) {path}: no such file"], str(path)) from None
    except (OSError, UnicodeError, ValueError) as exc:
        raise CatalogError([f"(file) {path}: cannot be read ({exc})"], str(path)) from None
    return loads_catalog(text, str(path))


#: catalogs read by :func:`cached_catalog`, by (file, modification time, size)
_READ: dict = {}
_READ_MAX = 32


def cached_catalog(path) -> Catalog:
    """:func:`load_catalog`, read again only when the file changes (its modification time or size).

    A part choice resolves its catalog files whenever its problem is built (in the GUI on
    every edit); reading and validating the bundled catalog takes some 40 ms. A file that
    cannot be read or is invalid raises as :func:`load_catalog` does (errors are not kept).
    """
    path = Path(path)
    try:
        st = path.stat()
    except OSError:
        return load_catalog(path)
    key = (str(path.resolve()), st.st_mtime_ns, st.st_size)
    catalog = _READ.get(key)
    if catalog is None:
        catalog = load_catalog(path)
        if len(_READ) >= _READ_MAX:
            _READ.clear()
        _READ[key] = catalog
    return catalog


def dumps_catalog(catalog: Catalog) -> str:
    """The catalog as YAML text (the project file's writer)."""
    from .project import dump_yaml

    data = {"format": CATALOG_FORMAT, "name": catalog.name,
            "types": [t.model_dump(mode="python", exclude_none=True) for t in catalog.types]}
    return f"# isolab isolator catalog — {catalog.name}\n" + dump_yaml(data)


#: the columns of :func:`catalog_rows` (name, unit)
CATALOG_COLUMNS = (("type", ""), ("kp", "N/m"), ("kq", "N/m"), ("kr", "N/m"), ("axial axis", ""),
                   ("axial load min", "N"), ("axial load max", "N"), ("radial load max", "N"),
                   ("max deflection axial", "mm"), ("max deflection radial", "mm"), ("temperature min", "degC"),
                   ("temperature max", "degC"), ("dynamic table", ""), ("note", ""))


def catalog_rows(catalog: Catalog) -> list[tuple]:
    """One row per type: static stiffness, rated loads, travel and temperatures (see :data:`CATALOG_COLUMNS`)."""
    rows = []
    for name, kind in catalog.core_types().items():
        r = kind.rating
        load = (None, None) if r is None or r.axial_load_n is None else r.axial_load_n
        defl = (None, None) if r is None or r.max_deflection_m is None else tuple(v * MM_PER_M for v in r.max_deflection_m)
        temp = (None, None) if r is None or r.temperature_c is None else r.temperature_c
        dyn = "no" if not kind.frequency_dependent else f"{len(kind.dynamic_table)} rows"
        axis = (r.axial_axis if r is not None and r.axial_axis else kind.axial_axis) or ""
        rows.append((name, *map(float, kind.stiffness_n_per_m), axis, *load,
                     None if r is None else r.radial_load_n, *defl, *temp, dyn, catalog.get(name).note))
    return rows


# --------------------------------------------------------------------------- vendor CSV

_CSV_COLUMNS = {"part": "part", "type": "part", "name": "part",
                "frequency": "frequency_hz", "frequency_hz": "frequency_hz",
                "stiffness_ratio": "stiffness_ratio", "ratio": "stiffness_ratio",
                "loss_factor": "loss_factor", "eta": "loss_factor"}
_EXPECTED = "'part,frequency [Hz],stiffness ratio [-],loss factor [-]'"


def _column_name(cell, source, row, index):
    raw = cell.strip()
    key = raw.lower().split("[")[0].split("(")[0].strip().replace(" ", "_")
    if key not in _CSV_COLUMNS:
        raise CsvError(f"{source}: row {row}, column {index + 1}: header {shown(raw)} not understood; "
                       f"expected a header row like {_EXPECTED}")
    return _CSV_COLUMNS[key]


def read_dynamic_tables_csv(text: str, source: str = "vendor table") -> dict:
    """``{part: [{frequency_hz, stiffness_ratio, loss_factor}, ...]}`` from a vendor CSV (rows named)."""
    rows, delimiter = _rows(text, source)
    if not rows:
        raise CsvError(f"{source}: the file is empty; expected a header row like {_EXPECTED}")
    n0, head = rows[0]
    while head and head[-1] == "":
        head = head[:-1]
    columns = [_column_name(c, source, n0, i) for i, c in enumerate(head)]
    if sorted(columns) != sorted(set(_CSV_COLUMNS.values())):
        raise CsvError(f"{source}: row {n0}: expected the columns {_EXPECTED}, got {shown(','.join(head))}")
    decimal_comma = delimiter != ","
    tables: dict = {}
    for n, cells in rows[1:]:
        while len(cells) > len(columns) and cells[-1] == "":
            cells = cells[:-1]
        if len(cells) != len(columns):
            raise CsvError(f"{source}: row {n}: expected {len(columns)} values, got {len(cells)}")
        rec = dict(zip(columns, cells))
        part = rec.pop("part").strip()
        if not part:
            raise CsvError(f"{source}: row {n}, column 'part': expected the part's name, got an empty cell")
        values = {k: _number(v, source, n, k, decimal_comma) for k, v in rec.items()}
        rows_of = tables.setdefault(part, [])
        if rows_of and values["frequency_hz"] <= rows_of[-1]["frequency_hz"]:
            raise CsvError(f"{source}: row {n}, column 'frequency_hz': frequencies of {shown(part)} must increase, "
                           f"got {values['frequency_hz']:g} Hz after {rows_of[-1]['frequency_hz']:g} Hz")
        rows_of.append(values)
    if not tables:
        raise CsvError(f"{source}: no data rows after the header")
    return tables


def import_dynamic_tables(catalog: Catalog, csv_text: str, source: str = "vendor table",
                          reference_temperature_c: float | None = None) -> Catalog:
    """The catalog with each CSV part's rows as the dynamic table of its type (all or nothing).

    Each part must be a type of the catalog (its static stiffness and rating come from
    there); a type with a constant ``loss_factor`` loses it (the table's loss factors
    replace it). The new tables are validated like any project's.
    """
    tables = read_dynamic_tables_csv(csv_text, source)
    unknown = [p for p in tables if p not in catalog.names()]
    if unknown:
        raise CatalogError([f"{source}: part {unknown[0]!r} is not in the catalog; its types: "
                            f"{', '.join(catalog.names())}"], source)
    types = []
    for t in catalog.types:
        if t.name in tables:
            data = t.model_dump(mode="python", exclude_none=True)
            data.pop("loss_factor", None)
            ref = reference_temperature_c
            if ref is None:
                ref = t.dynamic.reference_temperature_c if t.dynamic is not None else 23.0
            data["dynamic"] = {"reference_temperature_c": ref, "table": tables[t.name]}
            types.append(data)
        else:
            types.append(t.model_dump(mode="python", exclude_none=True))
    return parse_catalog({"format": CATALOG_FORMAT, "name": catalog.name, "types": types},
                         str(catalog.path) if catalog.path else None)


def read_vendor_csv(path) -> str:
    return _read(path)
