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

from ..core.errors import ModelError
from ..core.isolator_types import IsolatorType, Rating
from ..core.model import Isolator
from ..core.units import M_PER_MM

__all__ = ["isolator_from_record", "isolator_record", "isolator_type_from_record", "clean_number"]


def _get(record, key, default=None):
    if isinstance(record, Mapping):
        value = record.get(key, default)
    else:
        value = getattr(record, key, default)
    return default if value is None else value


def isolator_from_record(record: Any, where: str = "isolator", types: Mapping | None = None) -> Isolator:
    """The core :class:`Isolator` of a project-file isolator record (mm, deg -> m, rad).

    A record naming a ``type`` takes its stiffness and loss factor from ``types``
    (name -> :class:`IsolatorType`); ``stiffness_n_per_m`` / ``loss_factor`` given as well
    replace the type's static stiffness and loss-factor scale.
    """
    position = np.asarray(_get(record, "position_mm"), dtype=float) * M_PER_MM
    orientation = np.radians(np.asarray(_get(record, "orientation_deg", [0.0, 0.0, 0.0]), dtype=float))
    type_name = _get(record, "type")
    if type_name is None:
        return Isolator(
            name=_get(record, "name"),
            position_m=position,
            stiffness_n_per_m=np.asarray(_get(record, "stiffness_n_per_m"), dtype=float),
            loss_factor=_get(record, "loss_factor"),  # required, as in the file: never assumed
            orientation_rad=orientation,
            where=where,
        )
    if types is None or type_name not in types:
        raise ModelError(f"{where}.type: unknown isolator type {type_name!r}")
    kind = types[type_name]
    iso = Isolator.of_type(_get(record, "name"), position, kind, orientation, where)
    stiffness, loss = _get(record, "stiffness_n_per_m"), _get(record, "loss_factor")
    if stiffness is None and loss is None:
        return iso
    return Isolator(iso.name, position, np.asarray(stiffness if stiffness is not None else iso.stiffness_n_per_m,
                                                   dtype=float),
                    iso.loss_factor if loss is None else loss, orientation, where, kind)


def isolator_type_from_record(record: Any, where: str = "isolator_type") -> IsolatorType:
    """The core :class:`IsolatorType` of an ``isolator_types`` / catalog record (mm -> m)."""
    dynamic = _get(record, "dynamic")
    shift = _get(record, "temperature_shift")
    rating = _get(record, "rating")
    wlf = None if shift is None else _get(shift, "wlf")
    core_rating = None
    if rating is not None:
        defl = _get(rating, "max_deflection_mm")
        core_rating = Rating(
            axial_axis=_get(rating, "axial_axis"),
            axial_load_n=_get(rating, "axial_load_n"),
            radial_load_n=_get(rating, "radial_load_n"),
            max_deflection_m=None if defl is None else tuple(float(v) * M_PER_MM for v in defl),
            temperature_c=_get(rating, "temperature_c"),
            where=f"{where}.rating",
        )
    table = None
    if dynamic is not None:
        table = tuple((float(_get(r, "frequency_hz")), float(_get(r, "stiffness_ratio")), float(_get(r, "loss_factor")))
                      for r in _get(dynamic, "table"))
    return IsolatorType(
        name=_get(record, "name"),
        stiffness_n_per_m=_get(record, "static_stiffness_n_per_m"),
        axial_n_per_m=_get(record, "axial_n_per_m"),
        axial_to_radial=_get(record, "axial_to_radial"),
        axial_axis=_get(record, "axial_axis"),
        loss_factor=_get(record, "loss_factor"),
        reference_temperature_c=23.0 if dynamic is None else _get(dynamic, "reference_temperature_c", 23.0),
        dynamic_table=table,
        wlf=None if wlf is None else (_get(wlf, "c1"), _get(wlf, "c2_k")),
        shift_table=None if shift is None else _get(shift, "table"),
        static_factor=_get(record, "static_factor"),
        rating=core_rating,
        where=where,
    )


def clean_number(v) -> float:
    """A float without binary noise (file values in mm, N/m, deg to 1e-9)."""
    return float(np.round(float(v), 9)) + 0.0


def isolator_record(isolator: Isolator) -> dict:
    """The project-file record of a core :class:`Isolator` (inverse of :func:`isolator_from_record`).

    An isolator of a type names it, and keeps stiffness and loss factor only where they
    differ from the type's.
    """
    record: dict = {"name": isolator.name, "position_mm": [clean_number(v) for v in isolator.position_m / M_PER_MM]}
    stiffness = [clean_number(v) for v in isolator.stiffness_n_per_m]
    kind = isolator.isolator_type
    if kind is None:
        record["stiffness_n_per_m"] = stiffness
        record["loss_factor"] = float(isolator.loss_factor)
    else:
        record["type"] = kind.name
        if stiffness != [clean_number(v) for v in kind.stiffness_n_per_m or ()]:
            record["stiffness_n_per_m"] = stiffness
        if clean_number(isolator.loss_factor) != clean_number(kind.nominal_loss_factor):
            record["loss_factor"] = float(isolator.loss_factor)
    record["orientation_deg"] = [clean_number(v) for v in np.degrees(isolator.orientation_rad)]
    return record
