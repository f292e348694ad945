"""Design limits (thesis §2.6.4, SPEC §5) and their evaluation on (batched) results.

Each limit becomes a :class:`LimitCheck`: the worst value over points, axes, tones
and isolators, the limit, and the margin. Analysis reports, Monte Carlo (probability
of exceeding) and the optimizer (penalties and SLSQP constraints) all use this one
evaluation.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .harmonic import HarmonicResult
from .modal import ModalResult
from .psd import AccelerationPsd
from .random_response import RandomResult
from .static import StaticResult

__all__ = ["Limits", "LimitCheck", "evaluate_limits", "psd_envelope_excess", "LIMIT_NAMES"]

#: file key, label, display unit, SI -> display scale, sense ("max": value <= limit)
_TABLE = {
    "random_acceleration_grms": ("random acceleration", "g-rms", 1.0, "max"),
    "random_displacement_mm_rms": ("random displacement", "mm-rms", 1e3, "max"),
    "harmonic_acceleration_g": ("harmonic acceleration (each tone)", "g", 1.0, "max"),
    "harmonic_displacement_mm": ("harmonic displacement (each tone)", "mm", 1e3, "max"),
    "static_deflection_mm": ("static isolator deflection", "mm", 1e3, "max"),
    "static_rotation_deg": ("static body rotation", "deg", 180 / np.pi, "max"),
    "psd_envelope_g2_per_hz": ("response PSD / envelope", "-", 1.0, "max"),
    "alignment_min_hz": ("alignment: first natural frequency", "Hz", 1.0, "min"),
    "stability_min_hz": ("stability: first natural frequency", "Hz", 1.0, "min"),
}
LIMIT_NAMES = tuple(_TABLE)


@dataclass(frozen=True)
class Limits:
    """Limits in SI; None = not set.

    Attributes
    ----------
    random_acceleration_grms : g-rms, each point and axis
    random_displacement_m_rms : m-rms
    harmonic_acceleration_g : g, each point, axis and tone
    harmonic_displacement_m : m
    static_deflection_m : m, each isolator and global axis
    static_rotation_rad : rad, each axis
    alignment_min_hz, stability_min_hz : Hz, first natural frequency at least this
    psd_envelope : AccelerationPsd — response acceleration PSD at most this [g²/Hz]
    """

    random_acceleration_grms: float | None = None
    random_displacement_m_rms: float | None = None
    harmonic_acceleration_g: float | None = None
    harmonic_displacement_m: float | None = None
    static_deflection_m: float | None = None
    static_rotation_rad: float | None = None
    alignment_min_hz: float | None = None
    stability_min_hz: float | None = None
    psd_envelope: AccelerationPsd | None = None

    def is_empty(self) -> bool:
        return all(getattr(self, k) is None for k in self.__dataclass_fields__)


@dataclass(frozen=True)
class LimitCheck:
    """One limit against the worst value (leading batch axes on ``value``).

    ``value`` and ``limit`` are in SI (``scale`` converts them to ``unit``);
    ``margin`` is the fraction of the limit still free (negative = violated).
    ``entries`` (..., E) holds every individual value the limit applies to (each
    point, axis, tone, isolator; ``value`` is their maximum) so that a gradient
    optimizer can constrain each one smoothly. Limits on a single value (the first
    natural frequency) and the PSD envelope (one ratio per grid frequency, which
    moves with the grid) keep just ``value[..., None]``.
    """

    name: str
    label: str
    unit: str
    scale: float
    sense: str
    limit: float
    value: np.ndarray
    where: str = ""
    entries: np.ndarray | None = field(default=None, compare=False, repr=False)

    @property
    def margin(self) -> np.ndarray:
        lim = self.limit if self.limit != 0 else 1.0
        if self.sense == "max":
            return (self.limit - self.value) / abs(lim)
        return (self.value - self.limit) / abs(lim)

    @property
    def ok(self) -> np.ndarray:
        return self.margin >= -1e-9

    @property
    def entry_margins(self) -> np.ndarray:
        """(..., E) margin of every entry (negative = that entry violates the limit)."""
        entries = self.value[..., None] if self.entries is None else self.entries
        lim = self.limit if self.limit != 0 else 1.0
        if self.sense == "max":
            return (self.limit - entries) / abs(lim)
        return (entries - self.limit) / abs(lim)

    @property
    def display_value(self):
        return self.value * self.scale

    @property
    def display_limit(self) -> float:
        return self.limit * self.scale


def _argmax_where(values, labels):
    """Text naming the entry of the worst (unbatched) value."""
    if values.size == 0:
        return ""
    idx = np.unravel_index(int(np.nanargmax(values)), values.shape)
    return ", ".join(lab[i] for lab, i in zip(labels, idx) if lab is not None)


def psd_envelope_excess(envelope: AccelerationPsd, random: RandomResult, integrate: bool = False) -> np.ndarray:
    """Thesis Eq. 73: sum over the grid of the response PSD above the envelope [g²/Hz], (...).

    With ``integrate=True`` the excess is integrated over frequency instead
    (trapezoid rule on the grid, [g²]), which does not depend on the grid density.
    """
    f = random.frequencies_hz
    inside = (f >= envelope.f_min) & (f <= envelope.f_max)
    env = envelope(f[inside])
    resp = random.acceleration_psd_g2_per_hz[..., inside, :, :]
    excess = np.maximum(resp - env[:, None, None], 0.0).sum(axis=(-2, -1))
    if not integrate:
        return excess.sum(axis=-1)
    fi = f[inside]
    if fi.size < 2:
        return np.zeros(excess.shape[:-1])
    return (0.5 * (excess[..., 1:] + excess[..., :-1]) * np.diff(fi)).sum(axis=-1)


def evaluate_limits(
    limits: Limits,
    modal: ModalResult,
    static: StaticResult | None = None,
    harmonic: HarmonicResult | None = None,
    random: RandomResult | None = None,
    point_names=None,
    isolator_names=None,
) -> list[LimitCheck]:
    """Every set limit that the given results can check, in the order of :data:`LIMIT_NAMES`.

    A limit on a response that was not computed (e.g. a harmonic limit without
    harmonic excitation) is skipped. Names, when given, label the worst entry for
    unbatched results.
    """
    checks = []
    batched = modal.frequencies_hz.ndim > 1
    axes = ("x", "y", "z")

    def add(name, limit, value, where="", entries=None):
        label, unit, scale, sense = _TABLE[name]
        value = np.asarray(value, dtype=float)
        entries = value[..., None] if entries is None else entries
        checks.append(LimitCheck(name, label, unit, scale, sense, float(limit), value,
                                 "" if batched else where, entries))

    def worst(arr, n_axes, labels):
        flat = np.abs(arr).reshape(arr.shape[: arr.ndim - n_axes] + (-1,))
        value = flat.max(axis=-1)
        where = "" if batched else _argmax_where(np.abs(arr), labels)
        return value, where, flat

    pts = list(point_names) if point_names is not None else None
    isos = list(isolator_names) if isolator_names is not None else None
    if random is not None:
        if limits.random_acceleration_grms is not None:
            v, w, e = worst(random.acceleration_grms, 2, (pts, axes))
            add("random_acceleration_grms", limits.random_acceleration_grms, v, w, e)
        if limits.random_displacement_m_rms is not None:
            v, w, e = worst(random.displacement_rms_m, 2, (pts, axes))
            add("random_displacement_mm_rms", limits.random_displacement_m_rms, v, w, e)
    if harmonic is not None:
        tones = [f"{f:g} Hz" for f in harmonic.frequencies_hz]
        if limits.harmonic_acceleration_g is not None:
            v, w, e = worst(harmonic.acceleration_g, 3, (tones, pts, axes))
            add("harmonic_acceleration_g", limits.harmonic_acceleration_g, v, w, e)
        if limits.harmonic_displacement_m is not None:
            v, w, e = worst(harmonic.displacement_m, 3, (tones, pts, axes))
            add("harmonic_displacement_mm", limits.harmonic_displacement_m, v, w, e)
    if static is not None:
        if limits.static_deflection_m is not None:
            v, w, e = worst(static.isolator_deflection_m, 2, (isos, axes))
            add("static_deflection_mm", limits.static_deflection_m, v, w, e)
        if limits.static_rotation_rad is not None:
            v, w, e = worst(static.rotation_rad, 1, (("about x", "about y", "about z"),))
            add("static_rotation_deg", limits.static_rotation_rad, v, w, e)
    if random is not None and limits.psd_envelope is not None:
        f = random.frequencies_hz
        inside = (f >= limits.psd_envelope.f_min) & (f <= limits.psd_envelope.f_max)
        env = limits.psd_envelope(f[inside])
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = random.acceleration_psd_g2_per_hz[..., inside, :, :] / env[:, None, None]
        ratio = np.where(np.isfinite(ratio), ratio, np.where(env[:, None, None] > 0, 0.0, np.inf))
        freqs = [f"{x:.4g} Hz" for x in f[inside]]
        v, w, e = worst(ratio, 3, (freqs, pts, axes))
        add("psd_envelope_g2_per_hz", 1.0, v, w)
    first = modal.frequencies_hz[..., 0]
    if limits.alignment_min_hz is not None:
        add("alignment_min_hz", limits.alignment_min_hz, first, "mode 1")
    if limits.stability_min_hz is not None:
        add("stability_min_hz", limits.stability_min_hz, first, "mode 1")
    return checks
