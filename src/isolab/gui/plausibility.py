"""Warnings for values that are valid but implausible (a typo in a unit, a lost digit).

The schema accepts any positive stiffness; ``kp = 1e-9 N/m`` is nevertheless almost
certainly a mistake (an elastomeric isolator is 10² … 10⁸ N/m). These checks never
refuse a value: the analysis runs, and the window shows the warning in the status
bar, on the summary page and next to the field.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.units import M_PER_MM, MM_PER_M, STANDARD_GRAVITY

__all__ = ["InputWarning", "model_warnings", "result_warnings", "STIFFNESS_RANGE_N_PER_M"]

#: (low, high) of isolator spring rates that occur in practice [N/m]
STIFFNESS_RANGE_N_PER_M = (1e2, 1e8)
MASS_RANGE_KG = (1e-3, 1e5)
#: farther than this from the CG is implausible for a mounted unit [mm]
POSITION_MAX_MM = 1e4
#: a static isolator deflection beyond this is implausible for an elastomer mount [mm]
SAG_MAX_MM = 50.0


@dataclass(frozen=True)
class InputWarning:
    """One warning: the key path it concerns (file keys) and the sentence."""

    path: str
    text: str


def model_warnings(model, system=None) -> list[InputWarning]:
    """Implausible inputs of a valid project model (``system``: its :class:`MountSystem`, whose
    isolators carry the effective stiffness and loss factor of isolators given by type)."""
    out = []
    lo, hi = STIFFNESS_RANGE_N_PER_M
    effective = system.isolators if system is not None else [None] * len(model.isolators)
    for n, (iso, eff) in enumerate(zip(model.isolators, effective)):
        k_vec = iso.stiffness_n_per_m if iso.stiffness_n_per_m is not None else (
            None if eff is None else [float(k) for k in eff.stiffness_n_per_m])
        eta = iso.loss_factor if iso.loss_factor is not None else (None if eff is None else float(eff.loss_factor))
        source = f" (type {iso.type})" if iso.type and iso.stiffness_n_per_m is None else ""
        for comp, k in zip(("kp", "kq", "kr"), k_vec or ()):
            if not lo <= k <= hi:
                out.append(InputWarning(f"isolators[{n}].stiffness_n_per_m",
                                        f"{iso.name} {comp} = {k:.3g} N/m{source} is implausible for an isolator "
                                        f"(typically {lo:.0e} to {hi:.0e} N/m): check the value and its unit"))
        if eta is not None and eta > 1.0:
            out.append(InputWarning(f"isolators[{n}].loss_factor",
                                    f"{iso.name} loss factor η = {eta:g} is unusually high "
                                    "(elastomers: about 0.05 to 1)"))
        if max(abs(c) for c in iso.position_mm) > POSITION_MAX_MM:
            out.append(InputWarning(f"isolators[{n}].position_mm",
                                f"{iso.name} is more than {POSITION_MAX_MM * M_PER_MM:g} m from the CG: "
                                "positions are in mm"))
    m = model.body.mass_kg
    if not MASS_RANGE_KG[0] <= m <= MASS_RANGE_KG[1]:
        out.append(InputWarning("body.mass_kg", f"a mass of {m:.3g} kg is implausible for isolated equipment"))
    i = model.body.inertia_kgm2
    tensor = np.array([[i.xx, -i.xy, -i.xz], [-i.xy, i.yy, -i.yz], [-i.xz, -i.yz, i.zz]])
    principal = np.linalg.eigvalsh(tensor)
    if principal[0] <= 0 or 2 * principal.max() > principal.sum() * (1 + 1e-9):
        out.append(InputWarning("body.inertia_kgm2", "the inertia tensor is not that of a real body (principal "
                            "moments must be positive and each at most the sum of the other two)"))
    g = float(np.linalg.norm(model.gravity_ms2))
    if g > 0 and not 0.1 * STANDARD_GRAVITY <= g <= 3 * STANDARD_GRAVITY:
        out.append(InputWarning("gravity_ms2", f"gravity of {g:.4g} m/s² ({g / STANDARD_GRAVITY:.3g} g): "
                            "the vector is in m/s²"))
    return out


def result_warnings(model, analysis) -> list[InputWarning]:
    """Implausible results of a valid analysis (they usually point to an input mistake)."""
    out = []
    if analysis is None:
        return out
    sag = np.abs(analysis.static.isolator_deflection_m) * MM_PER_M
    if sag.size and float(sag.max()) > SAG_MAX_MM:
        i = int(np.argmax(sag.max(axis=1)))
        out.append(InputWarning("isolators", f"{model.isolators[i].name} sags {float(sag.max()):.3g} mm under gravity: "
                            "far beyond what an elastomer mount takes (check stiffness and mass)"))
    return out
