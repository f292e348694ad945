"""Monte Carlo results (core.montecarlo.MonteCarloResult) as report tables and curves.

Written against the result's documented attributes but read defensively
(``getattr`` with defaults), so that a partial (cancelled) run or a run without
``keep_samples`` still reports what it has.
"""

from __future__ import annotations

import math

import numpy as np

from ..core.excitation import AXES
from ..core.montecarlo import QUANTITY_DISPLAY
from .tables import Column, Table

__all__ = ["QUANTITY_DISPLAY", "entry_labels", "display_stats", "montecarlo_tables", "montecarlo_curves"]


_STAT_FIELDS = ("nominal", "minimum", "p5", "median", "p95", "maximum", "mean", "std")


def entry_labels(mc, key, shape) -> list:
    """A label per entry (C order) of a quantity's array, e.g. ``I1 y``, ``8.1 Hz, Lens z``."""
    points = list(getattr(mc, "point_names", None) or [f"point {i + 1}" for i in range(shape[-2] if len(shape) > 1 else 0)])
    isolators = list(getattr(mc, "isolator_names", None) or [])
    tones = getattr(mc, "tone_frequencies_hz", None)
    if key == "frequencies_hz":
        return [f"mode {i + 1}" for i in range(shape[0])]
    if key == "static_rotation_rad":
        return [f"about {a}" for a in AXES[: shape[0]]]
    if key == "isolation_performance_pct":
        return points[: shape[0]]
    if len(shape) in (2, 3):  # (item, axis) or (tone, item, axis); the items are isolators or points
        m = shape[-2]
        if "isolator" in key or key == "static_deflection_m":
            items = isolators if len(isolators) == m else [f"isolator {i + 1}" for i in range(m)]
        else:
            items = points[:m]
        if len(shape) == 2:
            return [f"{p} {a}" for p in items for a in AXES]
        tl = [f"{f:g} Hz" for f in tones] if tones is not None and len(tones) == shape[0] else \
            [f"tone {i + 1}" for i in range(shape[0])]
        return [f"{t}, {p} {a}" for t in tl for p in items for a in AXES]
    return [str(i + 1) for i in range(int(np.prod(shape)))]


def display_stats(mc, key):
    """(labels, {field: flat array in display units}) of one quantity's statistics, or None."""
    stats = (getattr(mc, "stats", None) or {}).get(key)
    if stats is None or key not in QUANTITY_DISPLAY:
        return None
    scale = QUANTITY_DISPLAY[key][2]
    nominal = np.asarray(getattr(stats, "nominal"), dtype=float)
    out = {}
    for name in _STAT_FIELDS:
        value = getattr(stats, name, None)
        out[name] = (np.full(nominal.size, np.nan) if value is None
                     else np.asarray(value, dtype=float).reshape(-1) * scale)
    return entry_labels(mc, key, nominal.shape), out


def _stats_table(mc, key, table_key=None) -> Table | None:
    got = display_stats(mc, key)
    if got is None:
        return None
    labels, s = got
    title, unit, _ = QUANTITY_DISPLAY[key]
    nominal = s["nominal"]
    big = np.nanmax(np.abs(nominal)) if nominal.size and np.any(np.isfinite(nominal)) else 0.0
    rows = []
    for i, label in enumerate(labels):
        below = above = None
        if abs(nominal[i]) > 1e-6 * big and np.isfinite(nominal[i]):
            below = (nominal[i] - s["minimum"][i]) / abs(nominal[i]) * 100.0
            above = (s["maximum"][i] - nominal[i]) / abs(nominal[i]) * 100.0
        rows.append((label, *(float(s[f][i]) for f in _STAT_FIELDS), below, above))
    stats = (getattr(mc, "stats", None) or {}).get(key)
    count = getattr(stats, "count", None)
    fmt = ".4f" if unit == "Hz" else ".4g"
    cols = (Column("item", "", "s"),) + tuple(
        Column(n, unit, fmt) for n in ("nominal", "min", "5 %", "median", "95 %", "max", "mean", "std")
    ) + (Column("min below nominal", "%", ".2f"), Column("max above nominal", "%", ".2f"))
    note = "" if count is None else f"Over {count} valid samples." + (
        "" if getattr(mc, "percentile_method", "exact") == "exact" else f" {percentile_note(mc)[0].upper()}{percentile_note(mc)[1:]}.")
    return Table(table_key or f"montecarlo_{key}", f"Monte Carlo: {title}", cols, rows, note)


def percentile_note(mc) -> str:
    """How the 5 %, median and 95 % columns were computed, in words."""
    n = getattr(mc, "percentile_samples", None)
    if getattr(mc, "percentile_method", "exact") == "exact":
        return "percentiles exact"
    return (f"min, max, mean and std over all, the 5 %, median and 95 % over a uniform random reservoir of {n} "
            "samples (the run is larger than its memory budget keeps)")


def settings_table(mc) -> Table:
    s = getattr(mc, "settings", None)
    rows = []
    samples = getattr(mc, "samples", None)
    requested = getattr(mc, "requested", samples)
    rows.append(("samples completed", samples, ""))
    rows.append(("samples requested", requested, ""))
    if s is not None:
        rows += [
            ("seed", getattr(s, "seed", None), ""),
            ("distribution", getattr(s, "distribution", ""), "uniform within the bounds, or normal with bound = 3 sigma"),
            ("stiffness deviation", getattr(s, "stiffness_pct", None), "+-% of each spring"),
            ("loss factor deviation", getattr(s, "loss_factor_pct", None), "+-% of each loss factor"),
            ("isolator position deviation", _scaled(getattr(s, "position_m", None), 1e3), "+-mm per coordinate"),
            ("isolator angle deviation", _scaled(getattr(s, "orientation_rad", None), 180 / math.pi), "+-deg per angle"),
            ("point position deviation", _scaled(getattr(s, "point_m", None), 1e3), "+-mm per coordinate"),
        ]
    method = getattr(mc, "percentile_method", None)
    if method is not None:
        rows.append(("percentiles", method, f"over {getattr(mc, 'percentile_samples', '?')} valid samples"
                     + ("" if method == "exact" else " (a uniform random reservoir; min/max/mean/std over all)")))
    invalid = getattr(mc, "invalid_count", None)
    if invalid is not None:
        rows.append(("invalid samples (unstable or non-physical)", invalid, "counted as violating every limit"))
    if getattr(mc, "complete", True) is False:
        rows.append(("run", "cancelled", "statistics of the completed samples"))
    elapsed = getattr(mc, "elapsed_s", None)
    if elapsed is not None:
        rows.append(("elapsed", round(float(elapsed), 3), "s"))
    return Table("montecarlo_settings", "Monte Carlo: settings",
                 (Column("setting", "", "s"), Column("value", "", ".6g"), Column("note", "", "s")), rows)


def _scaled(v, k):
    return None if v is None else float(v) * k


def limits_probability_table(mc) -> Table | None:
    checks = list(getattr(mc, "limit_checks", None) or [])
    if not checks:
        return None
    prob = getattr(mc, "exceed_probability", None) or {}
    nominal = {c.name: c for c in (getattr(mc, "nominal_checks", None) or [])}
    rows, hl = [], set()
    limit_stats = getattr(mc, "limit_stats", None) or {}
    for c in checks:
        st = limit_stats.get(c.name)
        if st is not None and st.count:
            lo, med, hi = (float(getattr(st, f)) * c.scale for f in ("minimum", "median", "maximum"))
        else:
            lo = med = hi = None
        p = prob.get(c.name)
        try:
            se = mc.exceed_standard_error(c.name) * 100.0
        except Exception:  # noqa: BLE001 - optional helper
            se = None
        nom = nominal.get(c.name)
        if p:
            hl.add((len(rows), 8))
        rows.append((
            c.label, "max" if c.sense == "max" else "min", c.display_limit, c.unit,
            float(nom.display_value) if nom is not None else None, lo, med, hi,
            None if p is None else float(p) * 100.0, se,
        ))
    return Table(
        "montecarlo_limits", "Monte Carlo: probability of violating each limit",
        (Column("limit", "", "s"), Column("sense", "", "s"), Column("limit value", "", ".4g"), Column("unit", "", "s"),
         Column("nominal", "", ".4g"), Column("sample min", "", ".4g"), Column("sample median", "", ".4g"),
         Column("sample max", "", ".4g"), Column("P(violated)", "%", ".1f"), Column("std. error", "%", ".1f")),
        rows, "Worst value over points, axes, tones and isolators in each sample; invalid samples count as violating"
        + ("." if getattr(mc, "percentile_method", "exact") == "exact" else f"; {percentile_note(mc)}."),
        frozenset(hl),
    )


def montecarlo_tables(mc) -> list[Table]:
    """Settings, statistics of every quantity, limit probabilities."""
    if mc is None:
        return []
    out = [settings_table(mc)]
    for key in QUANTITY_DISPLAY:
        t = _stats_table(mc, key)
        if t is not None:
            out.append(t)
    lim = limits_probability_table(mc)
    if lim is not None:
        out.append(lim)
    return out


def montecarlo_curves(mc) -> dict:
    """Per-sample values and the PSD envelopes, for the CSV files."""
    if mc is None:
        return {}
    out = {}
    per_sample = getattr(mc, "per_sample", None) or {}
    valid = getattr(mc, "retained_valid", None)
    index = getattr(mc, "sample_index", None)
    for key, values in per_sample.items():
        if key not in QUANTITY_DISPLAY:
            continue
        title, unit, scale = QUANTITY_DISPLAY[key]
        v = np.asarray(values, dtype=float)
        labels = entry_labels(mc, key, v.shape[1:])
        flat = v.reshape(v.shape[0], -1) * scale
        cols = (Column("sample", "", "d"), Column("valid", "", "d")) + tuple(Column(lab, unit) for lab in labels)
        number = np.arange(flat.shape[0]) if index is None or len(index) != flat.shape[0] else np.asarray(index)
        rows = [(int(number[i]) + 1, int(bool(valid[i])) if valid is not None and i < len(valid) else 1,
                 *map(float, flat[i])) for i in range(flat.shape[0])]
        out[f"montecarlo_samples_{key}"] = Table(f"montecarlo_samples_{key}", f"Monte Carlo samples: {title}",
                                                 cols, rows)
    env = getattr(mc, "psd_envelope", None)
    if env is not None:
        f = np.asarray(env.frequencies_hz, dtype=float)
        points = list(getattr(mc, "point_names", []))
        for kind, unit, scale, fields in (
            ("acceleration", "g^2/Hz", 1.0, ("nominal_acceleration_g2_per_hz", "acceleration_min_g2_per_hz",
                                              "acceleration_median_g2_per_hz", "acceleration_max_g2_per_hz")),
            ("displacement", "mm^2/Hz", 1e6, ("nominal_displacement_m2_per_hz", "displacement_min_m2_per_hz",
                                               "displacement_median_m2_per_hz", "displacement_max_m2_per_hz")),
        ):
            arrays = [getattr(env, name, None) for name in fields]
            if any(a is None for a in arrays):
                continue
            cols = [Column("frequency", "Hz", ".6g")]
            data = [f]
            for p, name in enumerate(points):
                for i, a in enumerate(AXES):
                    for label, arr in zip(("nominal", "min", "median", "max"), arrays):
                        cols.append(Column(f"{name} {a} {label}", unit))
                        data.append(np.asarray(arr)[:, p, i] * scale)
            key = f"montecarlo_{kind}_psd_envelope"
            out[key] = Table(key, f"Monte Carlo {kind} PSD envelope", tuple(cols),
                             [tuple(float(x) for x in row) for row in np.column_stack(data)])
    return out
