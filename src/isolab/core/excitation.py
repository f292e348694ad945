"""Base excitation: harmonic tones and random acceleration PSDs, and their axes."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ModelError
from .units import STANDARD_GRAVITY
from .psd import AccelerationPsd

__all__ = [
    "AXES",
    "axes_mask",
    "Tone",
    "HarmonicExcitation",
    "RandomExcitation",
    "acceleration_g_from_displacement",
    "displacement_m_from_acceleration",
]

AXES = ("x", "y", "z")


def axes_mask(axes, where="axes") -> np.ndarray:
    """(3,) float mask from a list like ``["x", "z"]``."""
    if isinstance(axes, str):
        axes = [axes]
    mask = np.zeros(3)
    try:
        items = list(axes)
    except TypeError:
        raise ModelError(f"{where}: expected a list of axes from x, y, z") from None
    if not items:
        raise ModelError(f"{where}: expected at least one of x, y, z")
    for i, a in enumerate(items):
        key = str(a).strip().lower()
        if key not in AXES:
            raise ModelError(f"{where}[{i}]: expected one of x, y, z, got {a!r}")
        if mask[AXES.index(key)]:
            raise ModelError(f"{where}[{i}]: axis {key} is listed twice")
        mask[AXES.index(key)] = 1.0
    return mask


def acceleration_g_from_displacement(displacement_m, frequency_hz):
    """Acceleration amplitude [g] of a sine of displacement amplitude [m] at [Hz]."""
    return np.asarray(displacement_m) * (2 * np.pi * np.asarray(frequency_hz)) ** 2 / STANDARD_GRAVITY


def displacement_m_from_acceleration(acceleration_g, frequency_hz):
    """Displacement amplitude [m] of a sine of acceleration amplitude [g] at [Hz]."""
    return np.asarray(acceleration_g) * STANDARD_GRAVITY / (2 * np.pi * np.asarray(frequency_hz)) ** 2


@dataclass(frozen=True)
class Tone:
    """One sine tone of base motion.

    Parameters
    ----------
    frequency_hz : float [Hz]
    acceleration_g : float — acceleration amplitude [g]
    given_as : "acceleration" or "displacement" — how the user gave it (kept for files)
    """

    frequency_hz: float
    acceleration_g: float
    given_as: str = "acceleration"

    @classmethod
    def from_displacement(cls, frequency_hz, displacement_m) -> "Tone":
        return cls(frequency_hz, float(acceleration_g_from_displacement(displacement_m, frequency_hz)), "displacement")

    @property
    def displacement_m(self) -> float:
        return float(displacement_m_from_acceleration(self.acceleration_g, self.frequency_hz))


@dataclass(frozen=True)
class HarmonicExcitation:
    """A list of tones; all excited axes move in phase with the same amplitude.

    To excite one axis at a time, give that axis alone in ``axes``.
    """

    tones: tuple
    axes: tuple = AXES

    def __post_init__(self):
        tones = tuple(self.tones)
        if not tones:
            raise ModelError("excitation.harmonic.tones: expected at least one tone")
        for i, t in enumerate(tones):
            w = f"excitation.harmonic.tones[{i}]"
            if not (np.isfinite(t.frequency_hz) and t.frequency_hz > 0):
                raise ModelError(f"{w}.frequency_hz: expected a positive number, got {t.frequency_hz!r}")
            if not (np.isfinite(t.acceleration_g) and t.acceleration_g >= 0):
                raise ModelError(f"{w}: expected a non-negative amplitude, got {t.acceleration_g!r}")
        object.__setattr__(self, "tones", tones)
        axes_mask(self.axes, "excitation.harmonic.axes")

    @property
    def mask(self) -> np.ndarray:
        return axes_mask(self.axes)

    @property
    def frequencies_hz(self) -> np.ndarray:
        return np.array([t.frequency_hz for t in self.tones])

    @property
    def amplitudes_g(self) -> np.ndarray:
        return np.array([t.acceleration_g for t in self.tones])


@dataclass(frozen=True)
class RandomExcitation:
    """A base-acceleration PSD applied on the given axes.

    ``correlation="uncorrelated"`` gives the input spectral matrix ``S·I`` over the
    excited axes; ``"coherent"`` makes them fully correlated and in phase.
    """

    psd: AccelerationPsd
    axes: tuple = AXES
    correlation: str = "uncorrelated"

    def __post_init__(self):
        if not isinstance(self.psd, AccelerationPsd):
            raise ModelError("excitation.random.psd_g2_per_hz: expected a PSD table")
        axes_mask(self.axes, "excitation.random.axes")
        if self.correlation not in ("uncorrelated", "coherent"):
            raise ModelError(
                f"excitation.random.correlation: expected 'uncorrelated' or 'coherent', got {self.correlation!r}"
            )

    @property
    def mask(self) -> np.ndarray:
        return axes_mask(self.axes)
