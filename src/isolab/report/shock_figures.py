"""Shock plots for the report: the pulses, the response of the worst case, the spectra.

Each function returns ``[(Figure, caption), ...]`` like :mod:`isolab.report.figures`.
"""

from __future__ import annotations

import numpy as np

from ..core.analysis import AnalysisResult
from ..core.units import MM_PER_M, MS_PER_S
from .figures import AXIS_COLORS, new_figure

__all__ = ["shock_figures"]

XYZ = ("x", "y", "z")
PQR = ("p", "q", "r")
_PQR_COLORS = {"p": AXIS_COLORS["x"], "q": AXIS_COLORS["y"], "r": AXIS_COLORS["z"]}


def _pulses(result, width_in):
    s = result.shock
    fig = new_figure(width_in, 2.0)
    ax = fig.subplots()
    for pulse in _distinct_pulses(s):
        t = np.linspace(0.0, pulse.duration_s * 1.25, 600)
        t = np.union1d(t, pulse.breakpoints_s())
        ax.plot(t * MS_PER_S, pulse.acceleration_g(t), label=f"{pulse.name} ({pulse.peak_g:g} g, "
                                                               f"{pulse.duration_s * MS_PER_S:g} ms)")
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("base acceleration [g]")
    ax.set_title("shock pulses (positive polarity)", loc="left")
    ax.legend(loc="upper right")
    return fig, "The shock pulses; each is applied on each listed axis in each polarity."


def _distinct_pulses(s):
    out = []
    for c in s.cases:
        if not any(c.pulse is p for p in out):
            out.append(c.pulse)
    return out


def _worst_case(s) -> int:
    """The load case with the largest clearance (the sway space it needs)."""
    return int(np.argmax(s.clearance_m.max(axis=-1)))


def _histories(result, width_in):
    s = result.shock
    h = s.history
    c = _worst_case(s)
    fig = new_figure(width_in, 2.6)
    a1, a2 = fig.subplots(1, 2)
    t = h.time_s[c] * MS_PER_S
    a1.plot(t, h.input_g[c], color="0.55", lw=0.8, label="input")
    p = int(np.argmax(s.acceleration_g[c].max(axis=-1)))
    for a, ax_name in enumerate(XYZ):
        a1.plot(t, h.acceleration_g[c, p, a], color=AXIS_COLORS[ax_name], label=f"a{ax_name}")
    a1.set_xlabel("time [ms]")
    a1.set_ylabel("absolute acceleration [g]")
    a1.set_title(f"{result.point_names[p]}", loc="left")
    a1.legend(loc="upper right", ncol=2)
    i = int(np.argmax(s.isolator_deflection_m[c].max(axis=-1)))
    for a, ax_name in enumerate(PQR):
        a2.plot(t, h.isolator_deflection_m[c, i, a] * MM_PER_M, color=_PQR_COLORS[ax_name], label=f"d{ax_name}")
    a2.set_xlabel("time [ms]")
    a2.set_ylabel("deflection [mm]")
    a2.set_title(f"isolator {result.system.isolators[i].name}", loc="left")
    a2.legend(loc="upper right", ncol=3)
    return fig, (f"Response to the load case that needs the most sway space, {s.cases[c].name}: the absolute "
                 f"acceleration of the point with the largest peak and the deflection of the isolator that moves most, "
                 f"along its own axes.")


def _spectra(result, width_in):
    s = result.shock
    sp = s.spectrum
    c = _worst_case(s)
    fig = new_figure(width_in, 2.6)
    ax = fig.subplots()
    f = sp.frequencies_hz
    ax.loglog(f, sp.input_g[c], color="0.3", lw=1.4, label=f"input ({s.cases[c].name})")
    for p, name in enumerate(result.point_names):
        axis = s.cases[c].axis
        ax.loglog(f, sp.acceleration_g[c, p, axis], lw=0.9, ls="-" if p == 0 else "--",
                  color=AXIS_COLORS[XYZ[axis]] if p == 0 else None, label=f"{name} {XYZ[axis]}")
    for fr in result.modal.frequencies_hz:
        ax.axvline(fr, color="0.75", lw=0.5, ls=":")
    ax.set_xlabel("natural frequency of the oscillator [Hz]")
    ax.set_ylabel("maximax SRS [g]")
    ax.set_title(f"shock response spectra, Q = {sp.q:g}", loc="left")
    ax.legend(loc="lower right")
    return fig, (f"Maximax absolute-acceleration shock response spectra (Q = {sp.q:g}) of the input of "
                 f"{s.cases[c].name} and of the response at each point along the pulse's axis; dotted: the "
                 f"mount's natural frequencies. Above them the isolators cut the spectrum the equipment sees.")


def shock_figures(result: AnalysisResult, width_in: float = 6.7) -> list:
    """The report's shock figures (empty without shock)."""
    s = result.shock
    if s is None:
        return []
    out = [_pulses(result, width_in)]
    if s.history is not None:
        out.append(_histories(result, width_in))
    if s.spectrum is not None:
        out.append(_spectra(result, width_in))
    return out
