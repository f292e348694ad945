"""Typical elastomer isolator data, in one place — labelled typical, never a vendor's data.

These numbers are round values of the kind found in textbooks on elastomer mounts
(dynamic-to-static stiffness ratios of about 1.2–1.8 rising with frequency, loss
factors of 0.1–0.2, a part several times stiffer at −40 °C than at room temperature)
chosen by the isolab developers for examples, tests and benchmarks. They describe no
real part; an engineer models a bought part with its vendor's curves.

The WLF constants ``(8.86, 101.6 K)`` are the classic "universal" values of Williams,
Landel and Ferry (1955) for a reference temperature about 50 K above the glass
transition; they are a textbook starting point, not data of any compound.
"""

from __future__ import annotations

from .isolator_types import IsolatorType, Rating

__all__ = [
    "NEOPRENE_DYNAMIC_TABLE",
    "NEOPRENE_SHIFT_TABLE",
    "NEOPRENE_STATIC_FACTOR",
    "UNIVERSAL_WLF",
    "REFERENCE_TEMPERATURE_C",
    "typical_neoprene",
]

#: room temperature where the typical tables hold [°C]
REFERENCE_TEMPERATURE_C = 23.0

#: typical neoprene-like mount: rows (frequency_hz, stiffness_ratio, loss_factor) at 23 °C
NEOPRENE_DYNAMIC_TABLE = (
    (1.0, 1.20, 0.10),
    (10.0, 1.35, 0.12),
    (100.0, 1.55, 0.15),
    (1000.0, 1.80, 0.18),
)

#: typical time–temperature shift of it: rows (temperature_c, log10 a_T)
NEOPRENE_SHIFT_TABLE = ((-40.0, 2.5), (23.0, 0.0), (71.0, -1.1))

#: typical static-stiffness factor of it: rows (temperature_c, k_s(T) / k_s(23 °C))
NEOPRENE_STATIC_FACTOR = ((-40.0, 2.0), (23.0, 1.0), (71.0, 0.9))

#: the "universal" WLF constants (c1 [-], c2 [K]) of Williams, Landel and Ferry
UNIVERSAL_WLF = (8.86, 101.6)


def typical_neoprene(stiffness_n_per_m, name="Neoprene (typical)", *, wlf=False, rating: Rating | None = None,
                     where="isolator_type") -> IsolatorType:
    """A typical neoprene-like isolator type of the given static stiffness.

    Parameters
    ----------
    stiffness_n_per_m : (3,) — static kp, kq, kr at 23 °C [N/m]
    name : str
    wlf : bool — use the universal WLF shift instead of the typical shift table
    rating : Rating, optional
    """
    return IsolatorType(
        name=name,
        stiffness_n_per_m=tuple(float(k) for k in stiffness_n_per_m),
        reference_temperature_c=REFERENCE_TEMPERATURE_C,
        dynamic_table=NEOPRENE_DYNAMIC_TABLE,
        wlf=UNIVERSAL_WLF if wlf else None,
        shift_table=None if wlf else NEOPRENE_SHIFT_TABLE,
        static_factor=NEOPRENE_STATIC_FACTOR,
        rating=rating,
        where=where,
    )
