"""Property-based: hostile CSV files (PSD, tones, shock time histories, vendor tables) and catalogs.

Any text gives a result holding only finite numbers, or the reader's own error (CsvError,
CatalogError, ModelError) with a message naming the row / key path; never another exception.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from isolab.core.errors import ModelError
from isolab.io.catalog import BUNDLED_CATALOG, CatalogError, loads_catalog, read_dynamic_tables_csv
from isolab.io.profile_csv import CsvError, psd_from_csv, tones_from_csv
from isolab.io.shock_csv import pulse_from_csv, time_history_from_csv

from .hostile import KEY_PATH, raw_yaml, wrong_values

PSD = "frequency [Hz],psd [g^2/Hz]\n10,0.04\n100,0.04\n2000,0.001\n"
TONES = "frequency [Hz],acceleration [g],label\n8.1,0.27,main rotor\n32.4,1.75,4P\n"
SHOCK = "time [s],acceleration [g]\n0,0\n0.0055,20\n0.011,0\n"
VENDOR = ("part,frequency [Hz],stiffness ratio [-],loss factor [-]\n"
          "NR-10 natural rubber (typical),1,1.05,0.04\nNR-10 natural rubber (typical),100,1.25,0.06\n")

hostile_cells = st.one_of(
    st.sampled_from(["nan", "inf", "-inf", "1e400", "-1e400", "1e308", "1e-320", "0", "-0", "", " ", "1,5", "0x10",
                     "\x00", "\"", "\"a,b\"", "1e15", "9" * 400, "1_000", "١٢", "1.5.5", "+-1", "—"]),
    st.text(max_size=8),
    st.floats().map(repr),
)


@st.composite
def mutated_csv(draw, base: str) -> str:
    lines = base.splitlines()
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["cell", "cell", "line", "delete", "chars", "long"]))
        i = draw(st.integers(0, len(lines) - 1)) if lines else 0
        if kind == "cell" and lines:
            cells = lines[i].split(",")
            cells[draw(st.integers(0, len(cells) - 1))] = draw(hostile_cells)
            lines[i] = ",".join(cells)
        elif kind == "line":
            lines.insert(i, draw(st.text(max_size=30)))
        elif kind == "delete" and lines:
            del lines[i]
        elif kind == "chars" and lines:
            at = draw(st.integers(0, len(lines[i])))
            lines[i] = lines[i][:at] + draw(st.text(min_size=1, max_size=5)) + lines[i][at:]
        elif kind == "long":
            lines.insert(i, draw(st.sampled_from(["x" * 200_000, ",".join(["1"] * 10_000), "1," * 3 + "\x00"])))
    return "\n".join(lines) + draw(st.sampled_from(["", "\n", "\r\n", ";"]))


def _finite(value) -> bool:
    if isinstance(value, float):
        return math.isfinite(value)
    if isinstance(value, np.ndarray):
        return bool(np.all(np.isfinite(value))) if value.dtype.kind in "fc" else True
    if isinstance(value, dict):
        return all(_finite(v) for v in value.values())
    if isinstance(value, (list, tuple)):
        return all(_finite(v) for v in value)
    if hasattr(value, "model_dump"):
        return _finite(value.model_dump())
    if hasattr(value, "__dict__"):
        return all(_finite(v) for v in vars(value).values())
    return True


def _check(read, text):
    try:
        result = read(text)
    except (CsvError, ModelError, CatalogError) as exc:
        message = str(exc)
        assert "Traceback" not in message and len(message) < 5000, message[:500]
        assert ("row" in message or "the file" in message or "column" in message or "header" in message
                or "expected" in message), message
        return None
    assert _finite(result), result
    return result


SETTINGS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                          HealthCheck.data_too_large])


@SETTINGS
@given(text=mutated_csv(PSD))
def test_psd_csv(text):
    _check(psd_from_csv, text)


@SETTINGS
@given(text=mutated_csv(TONES))
def test_tones_csv(text):
    _check(tones_from_csv, text)


@SETTINGS
@given(text=mutated_csv(SHOCK))
def test_shock_time_history_csv(text):
    _check(time_history_from_csv, text)
    _check(lambda t: pulse_from_csv(t, "measured"), text)


@SETTINGS
@given(text=mutated_csv(VENDOR))
def test_vendor_dynamic_tables_csv(text):
    _check(read_dynamic_tables_csv, text)


CATALOG = BUNDLED_CATALOG.read_text(encoding="utf-8")


@st.composite
def mutated_catalog(draw) -> str:
    lines = CATALOG.splitlines()
    numeric = [i for i, line in enumerate(lines) if any(ch.isdigit() for ch in line) and ":" in line]
    for _ in range(draw(st.integers(1, 3))):
        i = draw(st.sampled_from(numeric))
        key, _, _ = lines[i].partition(":")
        value = draw(st.one_of(raw_yaml, wrong_values.map(lambda v: "null" if v is None else repr(v))))
        lines[i] = f"{key}: {value}"
    return "\n".join(lines) + "\n"


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(text=mutated_catalog())
def test_catalog_files(text):
    try:
        catalog = loads_catalog(text, "catalog.yaml")
    except CatalogError as exc:
        assert exc.problems and len(exc.problems) <= 51
        for problem in exc.problems:
            assert KEY_PATH.match(problem) or problem.startswith("(and"), problem
        return
    assert _finite([t.model_dump() for t in catalog.types])
