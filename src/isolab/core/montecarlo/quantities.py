"""The Monte Carlo result quantities: keys, descriptions, SI units and display units."""

from __future__ import annotations

import numpy as np

__all__ = ["QUANTITIES", "ISOLATOR_QUANTITIES", "QUANTITY_DISPLAY", "quantity_shapes"]

#: the per-sample quantities: key -> (description, SI unit)
QUANTITIES = {
    "frequencies_hz": ("natural frequencies (6)", "Hz"),
    "static_deflection_m": ("static isolator deflection (isolator, global axis)", "m"),
    "static_rotation_rad": ("static body rotation (about x, y, z)", "rad"),
    "random_acceleration_grms": ("random RMS acceleration (point, axis)", "g-rms"),
    "random_displacement_rms_m": ("random RMS displacement (point, axis)", "m-rms"),
    "isolation_performance_pct": ("isolation performance, thesis Eq. 74 (point)", "%"),
    "random_isolator_deflection_rms_m": ("random RMS dynamic isolator deflection, relative motion "
                                         "(isolator, global axis)", "m-rms"),
    "random_isolator_deflection_3sigma_m": ("random dynamic isolator deflection, 3 x RMS (isolator, global axis)",
                                            "m"),
    "harmonic_acceleration_g": ("harmonic acceleration amplitude (tone, point, axis)", "g"),
    "harmonic_displacement_m": ("harmonic displacement amplitude (tone, point, axis)", "m"),
    "harmonic_acceleration_sum_g": ("harmonic acceleration, sum over tones (point, axis)", "g"),
    "harmonic_displacement_sum_m": ("harmonic displacement, sum over tones (point, axis)", "m"),
    "harmonic_isolator_deflection_m": ("harmonic dynamic isolator deflection amplitude, relative motion "
                                       "(tone, isolator, global axis)", "m"),
    "harmonic_isolator_deflection_sum_m": ("harmonic dynamic isolator deflection, sum over tones "
                                           "(isolator, global axis)", "m"),
}

#: the isolator quantities (dynamic deflections): computed with ``run_montecarlo(..., isolators=True)``
ISOLATOR_QUANTITIES = ("random_isolator_deflection_rms_m", "random_isolator_deflection_3sigma_m",
                       "harmonic_isolator_deflection_m", "harmonic_isolator_deflection_sum_m")

#: the same quantities for people: (title, display unit, SI -> display scale); used by
#: the JSON writer, the reports and the GUI so that they label and scale alike
QUANTITY_DISPLAY = {
    "frequencies_hz": ("natural frequency", "Hz", 1.0),
    "static_deflection_m": ("static isolator deflection", "mm", 1e3),
    "static_rotation_rad": ("static body rotation", "deg", 180.0 / np.pi),
    "random_acceleration_grms": ("random RMS acceleration", "g-rms", 1.0),
    "random_displacement_rms_m": ("random RMS displacement", "mm-rms", 1e3),
    "isolation_performance_pct": ("isolation performance (Eq. 74)", "%", 1.0),
    "random_isolator_deflection_rms_m": ("random RMS isolator deflection", "mm-rms", 1e3),
    "random_isolator_deflection_3sigma_m": ("random isolator deflection, 3-sigma", "mm", 1e3),
    "harmonic_acceleration_g": ("harmonic acceleration amplitude per tone", "g", 1.0),
    "harmonic_displacement_m": ("harmonic displacement amplitude per tone", "mm", 1e3),
    "harmonic_acceleration_sum_g": ("harmonic acceleration, sum over tones", "g", 1.0),
    "harmonic_displacement_sum_m": ("harmonic displacement, sum over tones", "mm", 1e3),
    "harmonic_isolator_deflection_m": ("harmonic isolator deflection amplitude per tone", "mm", 1e3),
    "harmonic_isolator_deflection_sum_m": ("harmonic isolator deflection, sum over tones", "mm", 1e3),
}


def quantity_shapes(isolators: int, points: int, tones: int, random: bool, isolator_quantities: bool) -> dict:
    """key -> per-sample shape of every quantity a run computes (in :data:`QUANTITIES` order).

    Parameters
    ----------
    isolators, points : n and P (the reported points, CG included)
    tones : T, harmonic tones (0 without harmonic excitation)
    random : with random excitation
    isolator_quantities : with the dynamic isolator deflections (:data:`ISOLATOR_QUANTITIES`)
    """
    n, p = isolators, points
    shapes = {"frequencies_hz": (6,), "static_deflection_m": (n, 3), "static_rotation_rad": (3,)}
    if random:
        shapes.update(random_acceleration_grms=(p, 3), random_displacement_rms_m=(p, 3), isolation_performance_pct=(p,))
        if isolator_quantities:
            shapes.update(random_isolator_deflection_rms_m=(n, 3), random_isolator_deflection_3sigma_m=(n, 3))
    if tones:
        shapes.update(harmonic_acceleration_g=(tones, p, 3), harmonic_displacement_m=(tones, p, 3),
                      harmonic_acceleration_sum_g=(p, 3), harmonic_displacement_sum_m=(p, 3))
        if isolator_quantities:
            shapes.update(harmonic_isolator_deflection_m=(tones, n, 3), harmonic_isolator_deflection_sum_m=(n, 3))
    return {key: shapes[key] for key in QUANTITIES if key in shapes}
