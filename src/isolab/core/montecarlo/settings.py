"""Monte Carlo settings: how many samples and how far each parameter deviates (SI)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ModelError

__all__ = ["MonteCarloSettings"]

_DISTRIBUTIONS = ("uniform", "normal")


def _nonnegative(value, where):
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ModelError(f"{where}: expected a non-negative number, got {value!r}") from None
    if not (math.isfinite(x) and x >= 0):
        raise ModelError(f"{where}: expected a non-negative number, got {value!r}")
    return x


@dataclass(frozen=True)
class MonteCarloSettings:
    """How many samples and how far each parameter deviates (SI).

    Parameters
    ----------
    samples : int — number of samples (>= 1)
    seed : int — seed of the random deviates (>= 0)
    stiffness_pct : float — bound of each spring's stiffness deviation [%]
    loss_factor_pct : float — bound of each loss factor's deviation [%]
    position_m : float — bound of each isolator coordinate's deviation [m]
    orientation_rad : float — bound of each isolator angle's deviation [rad]
    point_m : float — bound of each point-of-interest coordinate's deviation [m]
    distribution : "uniform" (within ±bound) or "normal" (bound = 3σ)
    temperature_c : float or None — operating temperature of the samples [°C] (isolator
        types, SPEC §8); None: the system's own
    """

    samples: int = 250
    seed: int = 1
    stiffness_pct: float = 10.0
    loss_factor_pct: float = 10.0
    position_m: float = 0.002
    orientation_rad: float = math.radians(2.0)
    point_m: float = 0.0
    distribution: str = "uniform"
    temperature_c: float | None = None

    def __post_init__(self):
        for key in ("samples", "seed"):
            v = getattr(self, key)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
                raise ModelError(f"montecarlo.{key}: expected a whole number, got {v!r}")
            object.__setattr__(self, key, int(v))
        if self.samples < 1:
            raise ModelError(f"montecarlo.samples: expected at least 1, got {self.samples}")
        if self.seed < 0:
            raise ModelError(f"montecarlo.seed: expected a non-negative whole number, got {self.seed}")
        for key in ("stiffness_pct", "loss_factor_pct"):
            v = _nonnegative(getattr(self, key), f"montecarlo.{key}")
            if v >= 100:
                raise ModelError(f"montecarlo.{key}: expected less than 100 %, got {v:g}")
            object.__setattr__(self, key, v)
        for key in ("position_m", "orientation_rad", "point_m"):
            object.__setattr__(self, key, _nonnegative(getattr(self, key), f"montecarlo.{key}"))
        if self.distribution not in _DISTRIBUTIONS:
            raise ModelError(f"montecarlo.distribution: expected 'uniform' or 'normal', got {self.distribution!r}")

    @property
    def zero(self) -> bool:
        """True when no parameter deviates (every sample is the nominal design)."""
        return not any((self.stiffness_pct, self.loss_factor_pct, self.position_m, self.orientation_rad, self.point_m))
