"""Analysis results as the JSON layout of SPEC §6.3 (mm, degrees, g; global axes)."""

from __future__ import annotations

import json
import math

import numpy as np

from .. import __version__
from ..core.analysis import AnalysisResult
from ..core.dynamic_modal import DynamicModalResult
from ..core.errors import IsolabError
from ..core.units import MM_PER_M

__all__ = ["analysis_to_dict", "to_json_text", "shock_to_dict", "NonFiniteJsonError"]


class NonFiniteJsonError(IsolabError, ValueError):
    """A document to be written as JSON holds NaN or an infinity (the message names its key path)."""



def _list(a, scale=1.0):
    return (np.asarray(a, dtype=float) * scale).tolist()


def analysis_to_dict(result: AnalysisResult) -> dict:
    """The ``isolab analyze --json`` document; extra keys beyond SPEC §6.3 are additive.

    With several operating temperatures (SPEC §8) the top-level sections hold the first
    and ``by_temperature`` holds every one of them, each with its own sections.
    """
    out: dict = {"isolab_version": __version__}
    out.update(_sections(result))
    if result.temperature_c is not None:
        out["temperature_c"] = float(result.temperature_c)
    if len(result.by_temperature) > 1:
        out["by_temperature"] = [{"temperature_c": float(r.temperature_c), **_sections(r)} for r in result.by_temperature]
    if result.checks:
        out["limits"] = [_limit(c) for c in result.checks]
    return out


def _limit(check) -> dict:
    return {"name": check.name, "label": check.label, "unit": check.unit, "sense": check.sense,
            "limit": float(check.display_limit), "value": float(check.display_value), "where": check.where,
            "margin": float(check.margin), "ok": bool(check.ok)}


def _sections(result: AnalysisResult) -> dict:
    """modal, static, harmonic, random and shock of one analysis (one temperature)."""
    system = result.system
    modal = result.modal
    static = result.static
    out = {
        "modal": {
            "frequencies_hz": _list(modal.frequencies_hz),
            "kinetic_energy_fraction": _list(modal.kinetic_energy_fraction),
        },
        "static": {
            "cg_translation_mm": _list(static.cg_translation_m, MM_PER_M),
            "rotation_deg": _list(np.degrees(static.rotation_rad)),
            "isolators": [
                {
                    "name": iso.name,
                    "deflection_mm": _list(static.isolator_deflection_m[i], MM_PER_M),
                    "force_n": _list(static.isolator_force_n[i]),
                    "deflection_local_mm": _list(static.isolator_deflection_local_m[i], MM_PER_M),
                    "force_local_n": _list(static.isolator_force_local_n[i]),
                }
                for i, iso in enumerate(system.isolators)
            ],
        },
    }
    if isinstance(modal, DynamicModalResult):  # frequency-dependent isolators
        out["modal"]["static_stiffness_frequencies_hz"] = _list(modal.static_stiffness_frequencies_hz)
        out["modal"]["loss_factor"] = _list(modal.loss_factor)
    h = result.harmonic
    if h is not None:
        out["harmonic"] = {
            "tones_hz": _list(h.frequencies_hz),
            "input_acceleration_g": _list(h.input_acceleration_g),
            "points": [
                {
                    "name": name,
                    "acceleration_g": _list(h.acceleration_g[:, p, :]),
                    "displacement_mm": _list(h.displacement_m[:, p, :], MM_PER_M),
                    "acceleration_sum_g": _list(h.acceleration_sum_g[p]),
                    "displacement_sum_mm": _list(h.displacement_sum_m[p], MM_PER_M),
                }
                for p, name in enumerate(result.point_names)
            ],
            "isolators": [
                {
                    "name": iso.name,
                    "deflection_mm": _list(h.isolator_deflection_m[:, i, :], MM_PER_M),
                    "force_n": _list(h.isolator_force_n[:, i, :]),
                }
                for i, iso in enumerate(system.isolators)
            ],
        }
    r = result.random
    if r is not None:
        perf = r.isolation_performance_pct
        out["random"] = {
            "input_grms": float(r.input_grms),
            "points": [
                {
                    "name": name,
                    "acceleration_grms": _list(r.acceleration_grms[p]),
                    "displacement_mm_rms": _list(r.displacement_rms_m[p], MM_PER_M),
                    "isolation_performance_pct": float(perf[p]),
                }
                for p, name in enumerate(result.point_names)
            ],
            "isolators": [
                {
                    "name": iso.name,
                    "deflection_mm_rms": _list(r.isolator_deflection_rms_m[i], MM_PER_M),
                    "deflection_mm_3sigma": _list(r.isolator_deflection_rms_m[i], 3 * MM_PER_M),
                    "force_n_rms": _list(r.isolator_force_rms_n[i]),
                }
                for i, iso in enumerate(system.isolators)
            ],
        }
    s = result.shock
    if s is not None:
        out["shock"] = shock_to_dict(s, result.point_names, [iso.name for iso in system.isolators])
    return out


def shock_to_dict(s, point_names, isolator_names) -> dict:
    """The ``shock`` section: per load case the peaks at points, isolators and the clearance (mm, g, s)."""
    cases: list[dict] = []
    for c, case in enumerate(s.cases):
        cases.append({
            "name": case.name,
            "pulse": case.pulse.name,
            "axis": case.axis_name,
            "polarity": "+" if case.polarity > 0 else "-",
            "input_peak_g": float(s.input_peak_g[c]),
            "points": [{"name": name, "peak_acceleration_g": _list(s.acceleration_g[c, p]),
                        "peak_time_s": _list(s.acceleration.peak_time_s[c, p])}
                       for p, name in enumerate(point_names)],
            "isolators": [{"name": name, "peak_deflection_mm": _list(s.isolator_deflection_m[c, i], MM_PER_M),
                           "peak_time_s": _list(s.isolator_deflection.peak_time_s[c, i])}
                          for i, name in enumerate(isolator_names)],
            "clearance_mm": _list(s.clearance_m[c], MM_PER_M),
            "window_s": float(s.window_s[c]),
        })
    out: dict = {"cases": cases}
    if s.spectrum is not None:
        out["srs"] = {"q": float(s.spectrum.q), "frequencies_hz": _list(s.spectrum.frequencies_hz),
                      "input_g": _list(s.spectrum.input_g)}
    return out


def _clean(obj, non_finite: str, path: str = ""):
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float):
        if math.isfinite(obj):
            return obj
        if non_finite == "null":
            return None
        raise NonFiniteJsonError(f"{path or '(top level)'}: {obj} is not a finite number; JSON refuses it")
    if isinstance(obj, dict):
        return {k: _clean(v, non_finite, f"{path}.{k}" if path else str(k)) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v, non_finite, f"{path}[{i}]") for i, v in enumerate(obj)]
    return obj


def to_json_text(doc: dict, non_finite: str = "error") -> str:
    """Strict JSON: a non-finite number raises :class:`NonFiniteJsonError` naming its key path, never
    ``NaN`` or ``Infinity`` in the text; ``non_finite="null"`` writes it as null instead (for documents
    where a non-finite number means "no value", e.g. the score of an unstable design)."""
    if non_finite not in ("error", "null"):
        raise ValueError(f"non_finite: expected 'error' or 'null', got {non_finite!r}")
    return json.dumps(_clean(doc, non_finite), indent=2, allow_nan=False) + "\n"
