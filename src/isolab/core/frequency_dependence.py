"""Frequency-dependent isolators as arrays: one table row per isolator, batched.

:class:`FrequencyDependence` is what :class:`~isolab.core.model.MountArrays` carries
when any isolator's stiffness depends on frequency. Each isolator ``i`` has nodes
``x_ij = log10 f_ij`` (its type's table frequencies divided by the temperature shift
``a_T``), the stiffness ratio ``ρ_ij`` and the loss-factor shape ``s_ij`` at them, and
the complex factor multiplying its static stiffness is

.. math::

    c_i(f) = \\rho_i(f)\\,\\bigl(1 + i\\,\\eta_i\\,s_i(f)\\bigr)

with ``η_i`` = ``MountArrays.loss_factor[..., i]`` (the isolator's loss-factor scale,
:attr:`~isolab.core.isolator_types.IsolatorType.nominal_loss_factor`) and ``ρ_i``,
``s_i`` interpolated linearly in ``log f`` and held constant beyond the end nodes.
A constant isolator is one node with ``ρ = s = 1``, so ``c_i = 1 + iη_i`` as in the
thesis model.

Monte Carlo deviates ``MountArrays.stiffness_n_per_m`` (the static stiffness of each
spring) and ``MountArrays.loss_factor`` (the loss-factor scale of each isolator) and
leaves the tables alone: the tables may stay unbatched ``(n, N)`` while the rest of
the arrays carry batch axes; everything broadcasts.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ModelError
from .isolator_types import IsolatorType

__all__ = ["FrequencyDependence", "interpolate_log"]


def interpolate_log(nodes, values, log10_f) -> np.ndarray:
    """Piecewise-linear interpolation in log f, held constant beyond the end nodes.

    Parameters
    ----------
    nodes : (..., N) — node positions, non-decreasing along the last axis [log10 Hz];
        repeated nodes (padding) must repeat their value
    values : (..., N) — values at the nodes
    log10_f : (..., M) — where to evaluate [log10 Hz]; broadcast against ``nodes[..., :1]``

    Returns
    -------
    (..., M) values. Written as the first value plus one clipped ramp per segment,
    ``v_0 + Σ_j (v_{j+1} − v_j) clip((x − x_j)/(x_{j+1} − x_j), 0, 1)``, which is one
    array expression for any number of isolators with tables of different lengths.
    """
    x = np.asarray(nodes, dtype=float)
    v = np.asarray(values, dtype=float)
    q = np.asarray(log10_f, dtype=float)
    out = np.broadcast_to(v[..., :1], np.broadcast_shapes(v[..., :1].shape, q.shape)).copy()
    if x.shape[-1] == 1:
        return out
    width = np.diff(x, axis=-1)  # (..., N-1)
    step = np.diff(v, axis=-1)
    safe = np.where(width > 0, width, 1.0)
    t = (q[..., :, None] - x[..., None, :-1]) / safe[..., None, :]  # (..., M, N-1)
    t = np.where(width[..., None, :] > 0, np.clip(t, 0.0, 1.0), 0.0)
    out += np.einsum("...mj,...j->...m", t, step)
    return out


@dataclass(frozen=True)
class FrequencyDependence:
    """Per-isolator frequency tables at the analysis temperature (leading batch axes allowed).

    Attributes
    ----------
    log10_frequency_hz : (..., n, N) — node frequencies [log10 Hz], non-decreasing per isolator
    stiffness_ratio : (..., n, N) — storage stiffness / static stiffness at the nodes [-]
    loss_shape : (..., n, N) — loss factor at the nodes / the isolator's loss-factor scale [-]
    """

    log10_frequency_hz: np.ndarray
    stiffness_ratio: np.ndarray
    loss_shape: np.ndarray

    def __post_init__(self):
        arrays = []
        for key in ("log10_frequency_hz", "stiffness_ratio", "loss_shape"):
            a = np.asarray(getattr(self, key), dtype=float)
            if a.ndim < 2:
                raise ModelError(f"frequency_dependence.{key}: expected an (n, N) array, got shape {a.shape}")
            if not np.all(np.isfinite(a)):
                raise ModelError(f"frequency_dependence.{key}: expected finite numbers")
            arrays.append(a)
            object.__setattr__(self, key, a)
        try:
            np.broadcast_shapes(*(a.shape for a in arrays))
        except ValueError:
            raise ModelError(
                f"frequency_dependence: the tables' shapes {[a.shape for a in arrays]} do not match"
            ) from None
        x = arrays[0]
        if np.any(np.diff(x, axis=-1) < 0):
            raise ModelError("frequency_dependence.log10_frequency_hz: expected non-decreasing nodes per isolator")
        if np.any(arrays[1] <= 0):
            raise ModelError("frequency_dependence.stiffness_ratio: expected positive ratios")
        if np.any(arrays[2] < 0):
            raise ModelError("frequency_dependence.loss_shape: expected non-negative values")

    # ------------------------------------------------------------------ construction

    @classmethod
    def constant(cls, n: int) -> "FrequencyDependence":
        """``n`` constant isolators (ratio 1, loss shape 1): the thesis model in this form."""
        return cls(np.zeros((n, 1)), np.ones((n, 1)), np.ones((n, 1)))

    @classmethod
    def of_types(cls, types, temperature_c=None) -> "FrequencyDependence":
        """The tables of isolators of the given types at one temperature [°C].

        Parameters
        ----------
        types : sequence of IsolatorType or None — one per isolator; None is a constant
            isolator (ratio 1, loss shape 1)
        temperature_c : float or None — None evaluates each type at its own reference
            temperature
        """
        rows = []
        for i, t in enumerate(types):
            if t is None:
                rows.append((np.zeros(1), np.ones(1), np.ones(1)))
                continue
            if not isinstance(t, IsolatorType):
                raise ModelError(f"isolators[{i}].type: expected an IsolatorType")
            nodes, ratio, eta = t.table_at(temperature_c)
            scale = t.nominal_loss_factor
            shape = eta / scale if scale > 0 else np.ones_like(eta)
            rows.append((nodes, ratio, shape))
        if not rows:
            raise ModelError("isolators: expected at least one isolator, got none")
        width = max(r[0].size for r in rows)

        def pad(a):  # repeat the last node: a zero-width segment that changes nothing
            return np.concatenate([a, np.full(width - a.size, a[-1])])

        return cls(*(np.array([pad(r[k]) for r in rows]) for k in range(3)))

    @classmethod
    def stack(cls, dependences) -> "FrequencyDependence":
        """Stack the (unbatched) tables of several designs along a new leading batch axis.

        For a population whose designs use different types (a catalog part choice):
        shorter tables are padded by repeating their last node, which changes nothing.
        """
        deps = list(dependences)
        if not deps:
            raise ModelError("frequency_dependence: expected at least one design to stack")
        width = max(d.log10_frequency_hz.shape[-1] for d in deps)
        n = deps[0].n_isolators

        def pad(a):
            a = np.broadcast_to(a, a.shape[:-2] + (n, a.shape[-1]))
            if a.ndim != 2:
                raise ModelError("frequency_dependence: expected unbatched (n, N) tables to stack")
            return np.concatenate([a, np.repeat(a[:, -1:], width - a.shape[-1], axis=-1)], axis=-1)

        if any(d.n_isolators != n for d in deps):
            raise ModelError("frequency_dependence: the designs to stack have different numbers of isolators")
        return cls(*(np.stack([pad(getattr(d, key)) for d in deps])
                     for key in ("log10_frequency_hz", "stiffness_ratio", "loss_shape")))

    # ------------------------------------------------------------------ evaluation

    @property
    def n_isolators(self) -> int:
        return int(np.broadcast_shapes(self.log10_frequency_hz.shape, self.stiffness_ratio.shape,
                                       self.loss_shape.shape)[-2])

    def ratio_and_loss_shape(self, frequencies_hz):
        """Stiffness ratio and loss shape of every isolator, each (..., n, F), at frequencies (F,) [Hz].

        ``frequencies_hz`` may also be (..., n, F): each isolator at its own frequencies
        (the self-consistent modal iteration evaluates every isolator at every mode's
        frequency this way).
        """
        f = np.asarray(frequencies_hz, dtype=float)
        with np.errstate(divide="ignore", invalid="ignore"):
            x = np.log10(f)
        return (interpolate_log(self.log10_frequency_hz, self.stiffness_ratio, x),
                interpolate_log(self.log10_frequency_hz, self.loss_shape, x))

    def complex_factors(self, loss_factor, frequencies_hz) -> np.ndarray:
        """``c_i(f) = ρ_i(f) (1 + i η_i s_i(f))`` (..., n, F) for loss-factor scales (..., n) [-] and (F,) [Hz]."""
        ratio, shape = self.ratio_and_loss_shape(frequencies_hz)
        eta = np.asarray(loss_factor, dtype=float)[..., None]
        return ratio + 1j * (ratio * shape * eta)

    def ratio_bounds(self):
        """(min, max) stiffness ratio of each isolator over all frequencies, each (..., n)."""
        return self.stiffness_ratio.min(axis=-1), self.stiffness_ratio.max(axis=-1)

    def min_loss_factor(self, loss_factor, frequencies_hz=None) -> float:
        """The smallest loss factor of any isolator [-] at the given frequencies [Hz] (..., m)
        (e.g. the natural frequencies, batched like the arrays), or at any frequency."""
        eta = np.asarray(loss_factor, dtype=float)
        if frequencies_hz is None:
            return float(np.min(eta * self.loss_shape.min(axis=-1)))
        f = np.asarray(frequencies_hz, dtype=float)
        f = np.where(np.isfinite(f) & (f > 0), f, 10.0 ** self.log10_frequency_hz[..., :1].min())
        _, shape = self.ratio_and_loss_shape(f[..., None, :])  # (..., n, m)
        return float(np.min(eta[..., None] * shape))

    @property
    def common_ratio(self) -> bool:
        """True when every isolator has the same stiffness-ratio curve (same nodes and values).

        Then the storage stiffness is ``ρ(f) K_s`` and the static mode shapes stay exact
        at every frequency (one scalar self-consistency equation per mode).
        """
        x, r = np.broadcast_arrays(self.log10_frequency_hz, self.stiffness_ratio)
        if x.shape[-2] <= 1:
            return True
        same_nodes = np.all(x == x[..., :1, :])
        same_ratio = np.all(r == r[..., :1, :])
        # a constant ratio is common whatever the nodes are
        flat = np.all(r == r[..., :1, :1])
        return bool(flat or (same_nodes and same_ratio))

    @property
    def identical_isolators(self) -> bool:
        """True when every isolator has the same table (nodes, ratio and loss shape)."""
        x, r, s = np.broadcast_arrays(self.log10_frequency_hz, self.stiffness_ratio, self.loss_shape)
        return bool(all(np.all(a == a[..., :1, :]) for a in (x, r, s)))

    def stiffness_ratio_at(self, frequencies_hz) -> np.ndarray:
        """Stiffness ratio of every isolator, (..., n, F), at frequencies (F,) or (..., n, F) [Hz]."""
        with np.errstate(divide="ignore", invalid="ignore"):
            x = np.log10(np.asarray(frequencies_hz, dtype=float))
        return interpolate_log(self.log10_frequency_hz, self.stiffness_ratio, x)

    @property
    def constant_ratio(self) -> bool:
        """True when every isolator's stiffness ratio is the same constant (storage = ratio · static)."""
        r = self.stiffness_ratio
        return bool(np.all(r == r.reshape(-1)[0]))
