"""Acceleration PSD breakpoint tables, log-log interpolation and exact overall grms.

Between two breakpoints (f1, S1), (f2, S2) the level is a power law
``S = S1 (f/f1)^b`` with ``b = ln(S2/S1) / ln(f2/f1)``, and its integral is exact:

.. math::

    \\int_{f_1}^{f_2} S\\,df = \\frac{S_1 f_1}{b+1}\\left[(f_2/f_1)^{b+1} - 1\\right]
    \\quad (b \\ne -1), \\qquad S_1 f_1 \\ln(f_2/f_1) \\quad (b = -1)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ModelError

__all__ = ["AccelerationPsd", "loglog_segment_integral", "loglog_integrate", "quadrature_weights"]


def loglog_segment_integral(f1, y1, f2, y2):
    """Exact integral of the power law through (f1, y1), (f2, y2); arrays broadcast.

    Segments where an end is zero are integrated as straight lines (trapezoid).
    """
    f1, y1, f2, y2 = (np.asarray(a, dtype=float) for a in (f1, y1, f2, y2))
    with np.errstate(all="ignore"):
        positive = (y1 > 0) & (y2 > 0) & (f1 > 0) & (f2 > f1)
        ratio = np.where(positive, f2 / np.where(f1 > 0, f1, 1.0), 1.0)
        lr = np.log(ratio)
        b = np.where(positive, np.log(np.where(positive, y2 / np.where(y1 > 0, y1, 1.0), 1.0)) / np.where(lr != 0, lr, 1.0), 0.0)
        bp1 = b + 1.0
        near = np.abs(bp1 * lr) < 1e-6
        # (r^(b+1) - 1)/(b+1) -> ln r (1 + (b+1) ln r / 2) when (b+1) ln r -> 0
        general = np.expm1(bp1 * lr) / np.where(near, 1.0, bp1)
        series = lr * (1 + 0.5 * bp1 * lr)
        power = y1 * f1 * np.where(near, series, general)
        trapezoid = 0.5 * (y1 + y2) * (f2 - f1)
    return np.where(positive, power, trapezoid)


def loglog_integrate(frequencies_hz, values, axis=-1):
    """Integral of sampled ``values`` over frequency, exact for power-law segments.

    Parameters
    ----------
    frequencies_hz : (F,) increasing [Hz]
    values : array with F samples along ``axis`` (e.g. a PSD [unit²/Hz])
    """
    f = np.asarray(frequencies_hz, dtype=float)
    y = np.moveaxis(np.asarray(values, dtype=float), axis, -1)
    seg = loglog_segment_integral(f[:-1], y[..., :-1], f[1:], y[..., 1:])
    return seg.sum(axis=-1)


def _power_moment(ratio, c):
    """(r^(c+1) - 1) / (c+1), stable as c -> -1."""
    lr = np.log(ratio)
    x = (c + 1.0) * lr
    near = np.abs(x) < 1e-8
    return np.where(near, lr * (1 + 0.5 * x), np.expm1(x) / np.where(near, 1.0, c + 1.0))


def quadrature_weights(frequencies_hz, levels, extra_power=0.0):
    """Weights W with  ∫ S(f) f^γ h(f) df = Σ_k W_k h(f_k)  for h linear between grid points.

    ``S`` is the power law through the grid values ``levels`` on each segment (exact
    for a log-log PSD whose breakpoints are grid points; linear where a level is 0),
    ``γ = extra_power`` (e.g. -4 for displacement). A response PSD is then
    ``|T|² S`` with ``|T|²`` smooth on the grid, and its mean square is ``W @ |T|²``:
    one dot product per response instead of a logarithm per sample.
    """
    f = np.asarray(frequencies_hz, dtype=float)
    s = np.asarray(levels, dtype=float)
    fa, fb, sa, sb = f[:-1], f[1:], s[:-1], s[1:]
    gamma = float(extra_power)
    w = np.zeros(f.shape)
    with np.errstate(all="ignore"):
        r = fb / fa
        positive = (sa > 0) & (sb > 0)
        beta = np.where(positive, np.log(np.where(positive, sb / np.where(sa > 0, sa, 1), 1.0)) / np.log(r), 0.0)
        c = beta + gamma
        scale = sa * fa**gamma
        m0 = fa * _power_moment(r, c)  # ∫ (f/fa)^c df
        m1 = fa**2 * _power_moment(r, c + 1.0)  # ∫ f (f/fa)^c df
        width = fb - fa
        wa = scale * (fb * m0 - m1) / width
        wb = scale * (m1 - fa * m0) / width
        # a zero level: S linear on the segment (Simpson is exact for the product)
        lin_a = width / 6 * (2 * sa * fa**gamma + sb * fb**gamma)
        lin_b = width / 6 * (sa * fa**gamma + 2 * sb * fb**gamma)
    wa = np.where(positive, wa, lin_a)
    wb = np.where(positive, wb, lin_b)
    np.add.at(w, np.arange(f.size - 1), wa)
    np.add.at(w, np.arange(1, f.size), wb)
    return w


@dataclass(frozen=True)
class AccelerationPsd:
    """A base-acceleration PSD given by breakpoints, log-log between them, zero outside.

    Parameters
    ----------
    frequencies_hz : (N,) strictly increasing, positive [Hz]
    levels_g2_per_hz : (N,) non-negative levels [g²/Hz]
    """

    frequencies_hz: np.ndarray
    levels_g2_per_hz: np.ndarray
    where: str = "psd_g2_per_hz"

    def __post_init__(self):
        w = self.where
        try:
            f = np.asarray(self.frequencies_hz, dtype=float).reshape(-1)
            s = np.asarray(self.levels_g2_per_hz, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise ModelError(f"{w}: expected [frequency_hz, level_g2_per_hz] pairs of numbers") from None
        if f.size != s.size:
            raise ModelError(f"{w}: {f.size} frequencies but {s.size} levels")
        if f.size < 2:
            raise ModelError(f"{w}: expected at least 2 breakpoints, got {f.size}")
        if not (np.all(np.isfinite(f)) and np.all(np.isfinite(s))):
            raise ModelError(f"{w}: expected finite numbers")
        if np.any(f <= 0):
            i = int(np.argmax(f <= 0))
            raise ModelError(f"{w}[{i}]: frequency must be positive, got {f[i]:g} Hz")
        if np.any(np.diff(f) <= 0):
            i = int(np.argmax(np.diff(f) <= 0)) + 1
            raise ModelError(
                f"{w}[{i}]: frequencies must increase, got {f[i]:g} Hz after {f[i - 1]:g} Hz"
            )
        if np.any(s < 0):
            i = int(np.argmax(s < 0))
            raise ModelError(f"{w}[{i}]: level must be non-negative, got {s[i]:g} g²/Hz")
        f.setflags(write=False)
        s.setflags(write=False)
        object.__setattr__(self, "frequencies_hz", f)
        object.__setattr__(self, "levels_g2_per_hz", s)

    @classmethod
    def from_pairs(cls, pairs, where="psd_g2_per_hz") -> "AccelerationPsd":
        """From ``[[f, S], ...]`` [Hz, g²/Hz]."""
        arr = np.asarray(pairs, dtype=float)
        if arr.ndim != 2 or arr.shape[1] != 2:
            raise ModelError(f"{where}: expected a list of [frequency_hz, level_g2_per_hz] pairs")
        return cls(arr[:, 0], arr[:, 1], where)

    @property
    def f_min(self) -> float:
        return float(self.frequencies_hz[0])

    @property
    def f_max(self) -> float:
        return float(self.frequencies_hz[-1])

    def __call__(self, frequencies_hz) -> np.ndarray:
        """Level at ``frequencies_hz`` [g²/Hz]: log-log interpolation, zero outside."""
        f = np.asarray(frequencies_hz, dtype=float)
        bf, bs = self.frequencies_hz, self.levels_g2_per_hz
        out = np.zeros(f.shape)
        inside = (f >= bf[0]) & (f <= bf[-1])
        fi = f[inside]
        j = np.clip(np.searchsorted(bf, fi, side="right") - 1, 0, bf.size - 2)
        f1, f2, s1, s2 = bf[j], bf[j + 1], bs[j], bs[j + 1]
        with np.errstate(all="ignore"):
            both = (s1 > 0) & (s2 > 0)
            t = np.log(fi / f1) / np.log(f2 / f1)
            loglog = s1 * np.exp(t * np.log(np.where(both, s2 / np.where(s1 > 0, s1, 1), 1.0)))
            lin = s1 + (s2 - s1) * (fi - f1) / (f2 - f1)
        out[inside] = np.where(both, loglog, lin)
        return out

    def mean_square_g2(self) -> float:
        """Exact integral of the PSD over its range [g²]."""
        f, s = self.frequencies_hz, self.levels_g2_per_hz
        return float(loglog_segment_integral(f[:-1], s[:-1], f[1:], s[1:]).sum())

    def grms(self) -> float:
        """Overall RMS acceleration [g-rms]."""
        return float(np.sqrt(self.mean_square_g2()))

    def as_pairs(self) -> list:
        return [[float(a), float(b)] for a, b in zip(self.frequencies_hz, self.levels_g2_per_hz)]
