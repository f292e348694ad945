"""Isolator-type plots for the report: stiffness and loss factor against frequency per temperature."""

from __future__ import annotations

import numpy as np

from .figures import new_figure
from .isolator_type_tables import type_curve_frequencies

__all__ = ["isolator_type_figures"]


def isolator_type_figures(project, width_in: float = 6.8) -> list:
    """One figure per frequency- or temperature-dependent type (empty without types)."""
    out = []
    temps = project.temperatures_c or [None]
    f = type_curve_frequencies(project)
    for name, kind in project.isolator_types().items():
        if not kind.frequency_dependent and kind.static_factor is None:
            continue
        fig = new_figure(width_in, 2.4)
        a1, a2 = fig.subplots(1, 2)
        for temp in temps:
            ratio, eta = kind.stiffness_ratio_and_loss(f, temp)
            factor = float(kind.static_stiffness_factor(temp))
            label = f"{kind.reference_temperature_c if temp is None else temp:g} °C"
            a1.semilogx(f, np.broadcast_to(ratio * factor, f.shape), label=label)
            a2.semilogx(f, np.broadcast_to(eta, f.shape), label=label)
        a1.set_xlabel("frequency [Hz]")
        a1.set_ylabel(f"k_dyn / k_static at {kind.reference_temperature_c:g} °C [-]")
        a1.set_title(name, loc="left")
        a1.legend(loc="upper left")
        a2.set_xlabel("frequency [Hz]")
        a2.set_ylabel("loss factor η [-]")
        a2.set_title("damping", loc="left")
        out.append((fig, f"{name}: dynamic storage stiffness relative to the static stiffness at the reference "
                         f"temperature (left) and loss factor (right) at each operating temperature; the table's "
                         f"frequencies are shifted by the time-temperature superposition (SPEC §8)."))
    return out
