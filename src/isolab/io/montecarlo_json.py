"""Monte Carlo results as JSON (``isolab montecarlo --json``): mm, degrees, g; global axes.

Layout::

    {"isolab_version", "project", "samples", "requested", "complete", "valid_samples",
     "elapsed_s", "settings": {as in the project file},
     "percentiles": {"method": "exact" | "reservoir", "samples", "note"},
     "points": [CG first], "isolators": [...], "tones_hz": [...] | null,
     "statistics": {quantity: {"unit", "shape", "nominal", "min", "p5", "p50", "p95",
                               "max", "mean", "std"}},
     "psd_envelope": {"frequencies_hz", "median_samples",
                      "acceleration_g2_per_hz": {"min", "median", "max", "nominal"},
                      "displacement_mm2_per_hz": {...}} | absent,
     "limits": [{"name", "label", "unit", "limit", "nominal", "nominal_ok", "worst",
                 "p95", "probability_exceeded", "standard_error"}],
     "per_sample": {"valid", quantity: [...], "designs": {...}}    (only when asked)}

Statistics arrays have the quantity's shape: ``[6]`` frequencies,
``[isolator][axis]`` static and dynamic isolator deflections (relative motion across
each isolator, global axes; RMS and 3-sigma under random excitation),
``[point][axis]`` RMS values, ``[tone][point][axis]`` harmonic amplitudes,
``[tone][isolator][axis]`` harmonic isolator deflections; the PSD envelopes are
``[frequency][point][axis]``.

``min``, ``max``, ``mean``, ``std`` and the limits' ``probability_exceeded`` and
``worst`` are over every valid sample (streamed); ``p5``, ``p50``, ``p95`` are exact
(``percentiles.method`` = ``"exact"``) or those of a uniform random reservoir of
``percentiles.samples`` valid samples (``"reservoir"``, when the run is larger than
its memory budget keeps). ``per_sample`` lists the kept samples; with
``"reservoir"`` it also gives their ``sample_index``.
"""

from __future__ import annotations

import math

import numpy as np

from .. import __version__
from ..core.montecarlo import QUANTITY_DISPLAY, MonteCarloResult

__all__ = ["montecarlo_to_dict", "FILE_QUANTITIES", "percentiles_info"]

_FILE_KEYS = {
    "frequencies_hz": "frequencies_hz",
    "static_deflection_m": "static_deflection_mm",
    "static_rotation_rad": "static_rotation_deg",
    "random_acceleration_grms": "random_acceleration_grms",
    "random_displacement_rms_m": "random_displacement_mm_rms",
    "isolation_performance_pct": "isolation_performance_pct",
    "random_isolator_deflection_rms_m": "random_isolator_deflection_mm_rms",
    "random_isolator_deflection_3sigma_m": "random_isolator_deflection_mm_3sigma",
    "harmonic_acceleration_g": "harmonic_acceleration_g",
    "harmonic_displacement_m": "harmonic_displacement_mm",
    "harmonic_acceleration_sum_g": "harmonic_acceleration_sum_g",
    "harmonic_displacement_sum_m": "harmonic_displacement_sum_mm",
    "harmonic_isolator_deflection_m": "harmonic_isolator_deflection_mm",
    "harmonic_isolator_deflection_sum_m": "harmonic_isolator_deflection_sum_mm",
}
#: core key -> (file key, unit, SI -> file scale)
FILE_QUANTITIES = {key: (_FILE_KEYS[key], unit, scale) for key, (_, unit, scale) in QUANTITY_DISPLAY.items()}


def _as_list(a, scale=1.0):
    return (np.asarray(a, dtype=float) * scale).tolist()


def _array(a, scale=1.0):
    return np.asarray(a, dtype=float) * scale


def percentiles_info(result: MonteCarloResult) -> dict:
    """How the percentiles were computed: ``{"method", "samples", "note"}``."""
    n = int(result.percentile_samples)
    if result.percentile_method == "exact":
        note = f"p5, p50 and p95 exact over all {n} valid samples"
    else:
        note = (f"p5, p50 and p95 over a uniform random reservoir of {n} of the {result.valid_count} valid samples "
                f"(rank error about sqrt(p(1-p)/{n})); min, max, mean, std and the limit probabilities over all")
    return {"method": result.percentile_method, "samples": n, "note": note}


def montecarlo_to_dict(result: MonteCarloResult, project_name: str = "", per_sample: bool = False,
                       arrays: bool = False) -> dict:
    """The JSON document of a Monte Carlo run (see the module docstring).

    With ``arrays=True`` the numeric arrays stay numpy arrays (for
    :func:`isolab.io.json_stream.write_json`, which writes them without Python lists).
    """
    _list = _array if arrays else _as_list
    st = result.settings
    out: dict = {
        "isolab_version": __version__,
        "project": project_name,
        "samples": result.samples,
        "requested": result.requested,
        "complete": result.complete,
        "valid_samples": int(np.count_nonzero(result.valid)),
        "elapsed_s": float(result.elapsed_s),
        "settings": {
            "samples": st.samples,
            "seed": st.seed,
            "stiffness_pct": st.stiffness_pct,
            "loss_factor_pct": st.loss_factor_pct,
            "position_mm": st.position_m * 1e3,
            "orientation_deg": math.degrees(st.orientation_rad),
            "point_mm": st.point_m * 1e3,
            "distribution": st.distribution,
        },
        "points": list(result.point_names),
        "isolators": list(result.isolator_names),
        "tones_hz": None if result.tone_frequencies_hz is None else _list(result.tone_frequencies_hz),
        "percentiles": percentiles_info(result),
        "statistics": {},
    }
    for key, stats in result.stats.items():
        name, unit, k = FILE_QUANTITIES[key]
        out["statistics"][name] = {
            "unit": unit,
            "shape": list(np.shape(stats.nominal)),
            "nominal": _list(stats.nominal, k),
            "min": _list(stats.minimum, k),
            "p5": _list(stats.p5, k),
            "p50": _list(stats.median, k),
            "p95": _list(stats.p95, k),
            "max": _list(stats.maximum, k),
            "mean": _list(stats.mean, k),
            "std": _list(stats.std, k),
        }
    env = result.psd_envelope
    if env is not None:
        mm2 = 1e6
        out["psd_envelope"] = {
            "frequencies_hz": _list(env.frequencies_hz),
            "median_samples": env.median_samples,
            "acceleration_g2_per_hz": {
                "min": _list(env.acceleration_min_g2_per_hz),
                "median": _list(env.acceleration_median_g2_per_hz),
                "max": _list(env.acceleration_max_g2_per_hz),
                "nominal": _list(env.nominal_acceleration_g2_per_hz),
            },
            "displacement_mm2_per_hz": {
                "min": _list(env.displacement_min_m2_per_hz, mm2),
                "median": _list(env.displacement_median_m2_per_hz, mm2),
                "max": _list(env.displacement_max_m2_per_hz, mm2),
                "nominal": _list(env.nominal_displacement_m2_per_hz, mm2),
            },
        }
    nominal = {c.name: c for c in result.nominal_checks}
    out["limits"] = []
    for chk in result.limit_checks:
        st = result.limit_stats[chk.name]
        worst = st.maximum if chk.sense == "max" else st.minimum
        p95 = st.p95 if chk.sense == "max" else st.p5
        nom = nominal.get(chk.name)
        out["limits"].append({
            "name": chk.name,
            "label": chk.label,
            "unit": chk.unit,
            "sense": chk.sense,
            "limit": chk.display_limit,
            "nominal": None if nom is None else float(nom.display_value),
            "nominal_ok": None if nom is None else bool(nom.ok),
            "worst": float(worst * chk.scale),
            "p95" if chk.sense == "max" else "p5": float(p95 * chk.scale),
            "probability_exceeded": result.exceed_probability[chk.name],
            "standard_error": result.exceed_standard_error(chk.name) if result.samples else None,
        })
    if per_sample:
        ps = {"valid": result.retained_valid.astype(bool).tolist()}
        if result.percentile_method != "exact":
            ps["sample_index"] = np.asarray(result.sample_index).tolist()
        for key, arr in result.per_sample.items():
            name, _, k = FILE_QUANTITIES[key]
            ps[name] = _list(arr, k)
        ps["limits"] = {chk.name: _list(chk.value, chk.scale) for chk in result.limit_checks}
        if result.designs is not None:
            d = result.designs
            ps["designs"] = {
                "stiffness_n_per_m": _list(d["stiffness_n_per_m"]),
                "loss_factor": _list(d["loss_factor"]),
                "position_mm": _list(d["positions_m"], 1e3),
                "orientation_deg": _list(d["orientation_rad"], 180.0 / math.pi),
                "points_mm": _list(d["points_m"], 1e3),
            }
        out["per_sample"] = ps
    return out
