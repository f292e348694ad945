"""The curves behind the report's plots: transmissibility and PSDs, as tables.

The same arrays feed the figures (:mod:`isolab.report.figures`) and the CSV files,
so a plotted curve can always be re-plotted from its CSV.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.analysis import AnalysisResult
from ..core.excitation import AXES
from ..core.grid import resolving_grid
from .tables import Column, Table
from ..core.units import MM_PER_M

__all__ = ["Transmissibility", "transmissibility", "frequency_range", "excited_axes", "curve_tables"]



@dataclass(frozen=True)
class Transmissibility:
    """|T_ij(f)| at the reported points.

    Attributes
    ----------
    frequencies_hz : (F,)
    magnitude : (F, P, 3, 3) — [frequency, point, output axis, input axis] [-]
    point_names : list of str
    """

    frequencies_hz: np.ndarray
    magnitude: np.ndarray
    point_names: list


def frequency_range(project) -> tuple:
    return tuple(project.model.analysis.frequency_range_hz)


def transmissibility(project, result: AnalysisResult, points=None) -> Transmissibility:
    """Over the project's ``analysis.frequency_range_hz``, on a grid that resolves the peaks;
    at the reported points, or at those with the indices ``points`` (in that order)."""
    if points is None:
        f, t = result.transmissibility(range_hz=frequency_range(project))
        return Transmissibility(f, np.abs(t), list(result.point_names))
    idx = list(points)
    lo, hi = frequency_range(project)
    f = resolving_grid(lo, hi, result.modal.frequencies_hz, float(np.min(result.model.arrays.loss_factor)))
    t = result.model.transmissibility(result.point_positions_m[idx], f)
    return Transmissibility(f, np.abs(t), [result.point_names[i] for i in idx])


def excited_axes(project) -> list:
    """Indices of the axes any excitation drives (all three when there is none)."""
    axes = set()
    exc = project.model.excitation
    for part in (exc.harmonic, exc.random):
        if part is not None:
            axes |= set(part.axes)
    return [i for i, a in enumerate(AXES) if a in axes] or [0, 1, 2]


def curve_tables(project, result: AnalysisResult, trans: Transmissibility | None = None) -> dict:
    """``{key: Table}`` of the plotted curves: transmissibility, response PSDs (rows as one float array,
    frequency first: these tables can be long and wide)."""
    trans = trans or transmissibility(project, result)
    out = {}
    cols = [Column("frequency", "Hz", ".6g")]
    data = [trans.frequencies_hz]
    for p, name in enumerate(trans.point_names):
        for i, a_out in enumerate(AXES):
            for j, a_in in enumerate(AXES):
                cols.append(Column(f"{name} |T_{a_out}{a_in}|", "-"))
                data.append(trans.magnitude[:, p, i, j])
    out["transmissibility"] = Table(
        "transmissibility", "Transmissibility magnitude",
        tuple(cols), np.column_stack(data),
        "|T_ij|: amplitude of the point's motion along i per unit base motion along j (displacement or acceleration).",
    )
    r = result.random
    if r is not None:
        cols = [Column("frequency", "Hz", ".6g"), Column("input", "g^2/Hz")]
        data = [r.frequencies_hz, r.input_psd_g2_per_hz]
        dcols = [Column("frequency", "Hz", ".6g")]
        ddata = [r.frequencies_hz]
        for p, name in enumerate(result.point_names):
            for i, a in enumerate(AXES):
                cols.append(Column(f"{name} {a}", "g^2/Hz"))
                data.append(r.acceleration_psd_g2_per_hz[:, p, i])
                dcols.append(Column(f"{name} {a}", "mm^2/Hz"))
                ddata.append(r.displacement_psd_m2_per_hz[:, p, i] * MM_PER_M**2)
        out["response_acceleration_psd"] = Table(
            "response_acceleration_psd", "Response acceleration PSD", tuple(cols), np.column_stack(data),
            "Input level per excited axis and the response PSD at each point and axis.")
        out["response_displacement_psd"] = Table(
            "response_displacement_psd", "Response displacement PSD", tuple(dcols), np.column_stack(ddata))
    return out
