"""Isolator types (SPEC §8) and operating temperatures as report tables and curves.

The types table states each catalogue part the project uses (static stiffness,
dynamic table range, temperature model, rating); the curves give its stiffness ratio
and loss factor against frequency at every operating temperature; the temperatures
table summarises each analysis temperature.
"""

from __future__ import annotations

import numpy as np

from ..core.analysis import AnalysisResult
from ..core.units import MM_PER_M
from .tables import Column, Table

__all__ = ["isolator_type_tables", "isolator_type_curves", "temperature_table", "type_curve_frequencies",
           "catalog_table"]


def type_curve_frequencies(project) -> np.ndarray:
    """The frequencies of the type curves: the analysis range, 10 per decade and its ends [Hz]."""
    lo, hi = project.model.analysis.frequency_range_hz
    n = max(2, int(np.ceil(10 * np.log10(hi / lo))) + 1)
    return np.geomspace(lo, hi, n)


def _temperatures(project) -> list:
    return project.temperatures_c or [None]


def _temperature_model(kind) -> str:
    if kind.wlf is not None:
        return f"WLF c1 = {kind.wlf[0]:g}, c2 = {kind.wlf[1]:g} K"
    if kind.shift_table is not None:
        return "shift table " + ", ".join(f"{t:g} °C: {s:+g}" for t, s in kind.shift_table)
    return "none"


def _rating_text(r) -> str:
    if r is None:
        return "not rated"
    parts = []
    if r.axial_load_n is not None:
        parts.append(f"axial {r.axial_load_n[0]:g}-{r.axial_load_n[1]:g} N along {r.axial_axis}")
    if r.radial_load_n is not None:
        parts.append(f"radial <= {r.radial_load_n:g} N")
    if r.max_deflection_m is not None:
        a, b = (v * MM_PER_M for v in r.max_deflection_m)
        parts.append(f"deflection <= {a:g} mm axial, {b:g} mm radial")
    if r.temperature_c is not None:
        parts.append(f"{r.temperature_c[0]:g} to {r.temperature_c[1]:g} °C")
    return "; ".join(parts) if parts else "not rated"


def isolator_type_tables(project) -> list[Table]:
    """The project's isolator types (none without ``isolator_types``)."""
    types = project.isolator_types()
    if not types:
        return []
    used = {}
    for iso in project.model.isolators:
        if iso.type is not None:
            used.setdefault(iso.type, []).append(iso.name)
    part_numbers = {t.name: t.part_number or "" for t in project.model.isolator_types}
    rows = []
    for name, kind in types.items():
        k = kind.stiffness_n_per_m
        if kind.frequency_dependent:
            tab = np.array(kind.dynamic_table)
            dyn = (f"{tab[0, 0]:g}-{tab[-1, 0]:g} Hz: ratio {tab[:, 1].min():g}-{tab[:, 1].max():g}, "
                   f"eta {tab[:, 2].min():g}-{tab[:, 2].max():g}")
        else:
            dyn = f"constant, eta {kind.nominal_loss_factor:g}"
        factor = "none" if kind.static_factor is None else ", ".join(f"{t:g} °C: x{f:g}" for t, f in kind.static_factor)
        rows.append((name, part_numbers.get(name, ""), ", ".join(used.get(name, [])) or "(unused)", *map(float, k),
                     float(kind.reference_temperature_c), dyn, _temperature_model(kind), factor,
                     _rating_text(kind.rating)))
    return [Table(
        "isolator_types", "Isolator types",
        (Column("type", "", "s"), Column("part number", "", "s"), Column("used by", "", "s"), Column("kp static", "N/m", ".6g"),
         Column("kq static", "N/m", ".6g"), Column("kr static", "N/m", ".6g"), Column("T ref", "degC", ".4g"),
         Column("dynamic", "", "s"), Column("temperature shift", "", "s"), Column("static factor", "", "s"),
         Column("rating", "", "s")),
        rows, "Static stiffness at the reference temperature; the dynamic storage stiffness is the static one times "
              "the ratio, interpolated linearly in log f at the reduced frequency f a_T (time-temperature "
              "superposition, SPEC §8).")]


def isolator_type_curves(project) -> dict:
    """Stiffness ratio and loss factor of each type against frequency at each operating temperature."""
    types = project.isolator_types()
    if not types:
        return {}
    f = type_curve_frequencies(project)
    cols = [Column("frequency", "Hz", ".6g")]
    series = []
    for name, kind in types.items():
        for temp in _temperatures(project):
            label = f"{name} at {kind.reference_temperature_c if temp is None else temp:g} degC"
            ratio, eta = kind.stiffness_ratio_and_loss(f, temp)
            factor = float(kind.static_stiffness_factor(temp))
            cols += [Column(f"stiffness ratio {label}", "-", ".6g"), Column(f"loss factor {label}", "-", ".6g"),
                     Column(f"dynamic / static at 23 degC {label}", "-", ".6g")]
            series += [np.broadcast_to(ratio, f.shape), np.broadcast_to(eta, f.shape),
                       np.broadcast_to(ratio * factor, f.shape)]
    rows = [tuple([float(fk)] + [float(s[k]) for s in series]) for k, fk in enumerate(f)]
    return {"isolator_type_curves": Table(
        "isolator_type_curves", "Isolator types: stiffness ratio and loss factor against frequency", tuple(cols), rows,
        "Ratio = dynamic storage stiffness / static stiffness at the same temperature; the last column of each "
        "set relates it to the static stiffness at the reference temperature.")}


def temperature_table(result: AnalysisResult) -> Table | None:
    """One row per operating temperature: modes, sag and the largest responses (None for one temperature)."""
    results = result.by_temperature
    if len(results) < 2:
        return None
    dynamic = hasattr(results[0].modal, "static_stiffness_frequencies_hz")
    rows = []
    for r in results:
        row = [float(r.temperature_c), *map(float, r.modal.frequencies_hz)]
        if dynamic:
            row.append(float(r.modal.static_stiffness_frequencies_hz[0]))
        row.append(float(np.abs(r.static.isolator_deflection_m).max() * MM_PER_M))
        if r.harmonic is not None:
            row.append(float(r.harmonic.acceleration_sum_g.max()))
        if r.random is not None:
            row.append(float(r.random.acceleration_grms.max()))
        if r.shock is not None:
            row.append(float(r.shock.clearance_m.max() * MM_PER_M))
        rows.append(tuple(row))
    r0 = results[0]
    cols = [Column("temperature", "degC", ".4g")] + [Column(f"f{k + 1}", "Hz", ".4f") for k in range(6)]
    if dynamic:
        cols.append(Column("f1 static stiffness", "Hz", ".4f"))
    cols.append(Column("largest static deflection", "mm", ".4g"))
    if r0.harmonic is not None:
        cols.append(Column("largest harmonic sum", "g", ".4g"))
    if r0.random is not None:
        cols.append(Column("largest random", "g-rms", ".4g"))
    if r0.shock is not None:
        cols.append(Column("largest shock clearance", "mm", ".4g"))
    note = "Each analysis at its operating temperature; the limits must hold at all of them."
    if dynamic:
        note += (" Natural frequencies are self-consistent (each mode's stiffness at its own frequency); "
                 "f1 static stiffness is the first mode of the static stiffness at that temperature.")
    return Table("temperatures", "Results at each operating temperature", tuple(cols), rows, note)


def catalog_table(catalog) -> Table:
    """A catalog's parts: static stiffness, rated loads, travel and temperature range."""
    from ..io.catalog import CATALOG_COLUMNS, catalog_rows

    fmt = {"N/m": ".6g", "N": ".4g", "mm": ".3g", "degC": ".4g"}
    cols = tuple(Column(name, unit, fmt.get(unit, "s")) for name, unit in CATALOG_COLUMNS)
    return Table("catalog", f"Catalog: {catalog.name}", cols, catalog_rows(catalog),
                 "Static stiffness at the reference temperature along p, q, r; rated static load along the axial "
                 "axis, largest radial load, largest static + dynamic deflection, operating temperatures.")
