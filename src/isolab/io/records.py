"""Project-file records (mm, deg, N/m) to core objects (SI) and back: the one converter.

An isolator record is an :class:`~isolab.io.schema.IsolatorModel` or a mapping with
its keys (``name``, ``position_mm``, ``stiffness_n_per_m``, ``loss_factor``,
``orientation_deg``). Every place that turns a record into a core
:class:`~isolab.core.model.Isolator` — loading a project, the optimizer's designs,
applying a design — calls :func:`isolator_from_record`, by keyword.
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from ..core.model import Isolator
from ..core.units import M_PER_MM

__all__ = ["isolator_from_record", "isolator_record", "clean_number"]


def _get(record, key, default=None):
    if isinstance(record, Mapping):
        value = record.get(key, default)
    else:
        value = getattr(record, key, default)
    return default if value is None else value


def isolator_from_record(record: Any, where: str = "isolator") -> Isolator:
    """The core :class:`Isolator` of a project-file isolator record (mm, deg -> m, rad)."""
    return Isolator(
        name=_get(record, "name"),
        position_m=np.asarray(_get(record, "position_mm"), dtype=float) * M_PER_MM,
        stiffness_n_per_m=np.asarray(_get(record, "stiffness_n_per_m"), dtype=float),
        loss_factor=_get(record, "loss_factor"),  # required, as in the file: never assumed
        orientation_rad=np.radians(np.asarray(_get(record, "orientation_deg", [0.0, 0.0, 0.0]), dtype=float)),
        where=where,
    )


def clean_number(v) -> float:
    """A float without binary noise (file values in mm, N/m, deg to 1e-9)."""
    return float(np.round(float(v), 9)) + 0.0


def isolator_record(isolator: Isolator) -> dict:
    """The project-file record of a core :class:`Isolator` (inverse of :func:`isolator_from_record`)."""
    return {
        "name": isolator.name,
        "position_mm": [clean_number(v) for v in isolator.position_m / M_PER_MM],
        "stiffness_n_per_m": [clean_number(v) for v in isolator.stiffness_n_per_m],
        "loss_factor": float(isolator.loss_factor),
        "orientation_deg": [clean_number(v) for v in np.degrees(isolator.orientation_rad)],
    }
