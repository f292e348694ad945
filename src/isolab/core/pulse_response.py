"""Exact response of first-order (complex) modes to a shock pulse.

Every linear response to a pulse ``a(t)`` — a mode of the mount system, an SDOF
oscillator of the shock response spectrum, a cascade of both — is a sum of

.. math::

    G(\\sigma, t) = \\int_0^t e^{\\sigma (t - \\tau)}\\, a(\\tau)\\, d\\tau,
    \\qquad \\dot G = \\sigma G + a,

over complex poles σ (a damped oscillator ``y'' + 2ζω y' + ω² y = f`` is
``y = 2 Re(c G)`` with ``σ = -ζω + iω√(1-ζ²)``, ``c = 1/(2iω√(1-ζ²))``).

On a segment where ``a = a0 + a1 u + A sin(Ω (t_k + u))`` the increment is exact:

.. math::

    G(t_k + u) = e^{\\sigma u} G(t_k) + a_0 u \\varphi_1(\\sigma u) + a_1 u^2 \\varphi_2(\\sigma u)
      + \\frac{A}{2i} u e^{\\sigma u} \\left[e^{i\\Omega t_k} \\varphi_1((i\\Omega - \\sigma) u)
      - e^{-i\\Omega t_k} \\varphi_1((-i\\Omega - \\sigma) u)\\right]

with ``φ1(x) = (e^x − 1)/x`` and ``φ2(x) = (e^x − 1 − x)/x²`` (evaluated by their
series near 0). For piecewise-linear input this is the first-order-hold
(ramp-invariant) recursion; the sine term makes the half-sine exact too, so no
input is approximated. The recursion over the K segments
``G_{k+1} = e^{σ h_k} G_k + I_k`` is solved without a loop per step as a scaled
cumulative sum, ``G_k = e^{σ t_k} Σ_{j<k} e^{-σ t_{j+1}} I_j``, in blocks short
enough that ``e^{|Re σ| Δt}`` stays below ``e^{200}`` (a Python loop over blocks,
usually one). After the pulse ``G(t) = e^{σ (t - T)} G(T)``: any time is one
exponential. Everything broadcasts over leading batch axes of the poles.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .pulses import PulseSegments

__all__ = ["phi1", "phi2", "PulseResponse", "LinearSignals", "refine_extrema"]

#: |x| below which φ1, φ2 are summed from their series (error < 1e-18)
_SERIES_RADIUS = 0.5
_SERIES_TERMS = 22
#: largest |Re σ| Δt inside one block of the scaled cumulative sum
_BLOCK_EXPONENT = 200.0
#: Taylor coefficients 1/(m+n)! of φ_n
_SERIES = {n: [1.0 / math.factorial(m + n) for m in range(_SERIES_TERMS)] for n in (1, 2)}


def _phi(x, n: int) -> np.ndarray:
    x = np.asarray(x, dtype=complex)
    out = np.empty(x.shape, dtype=complex)
    mag = np.abs(x)
    small = mag < _SERIES_RADIUS
    if np.any(small):
        xs = x[small]
        # enough terms for r^m/(m+n)! < 1e-18 at the largest |x| present
        r = float(mag[small].max())
        terms = next((m for m in range(1, _SERIES_TERMS) if r**m * _SERIES[n][m] < 1e-18), _SERIES_TERMS)
        series = np.full(xs.shape, _SERIES[n][terms - 1], dtype=complex)
        for c in _SERIES[n][terms - 2::-1]:
            series = series * xs + c
        out[small] = series
    if not np.all(small):
        xl = x[~small]
        with np.errstate(over="ignore", invalid="ignore"):
            out[~small] = np.expm1(xl) / xl if n == 1 else (np.expm1(xl) - xl) / (xl * xl)
    return out


def phi1(x) -> np.ndarray:
    """(e^x − 1)/x for complex x, accurate near 0."""
    return _phi(x, 1)


def phi2(x) -> np.ndarray:
    """(e^x − 1 − x)/x² for complex x, accurate near 0."""
    return _phi(x, 2)


class PulseResponse:
    """G(σ, t) of a pulse for any poles and times (see the module docstring).

    Parameters
    ----------
    segments : PulseSegments — the exact piecewise form of the pulse
    """

    def __init__(self, segments: PulseSegments):
        self.segments = segments
        nodes = segments.nodes_s
        self.nodes_s = nodes
        self.duration_s = float(nodes[-1])
        # segment K is the free tail after the pulse: no input
        self._t = nodes
        self._a0 = np.append(segments.start_g, 0.0)
        self._a1 = np.append(segments.slope_g_per_s, 0.0)
        self._amp = np.append(segments.sine_g, 0.0)
        self._omega = segments.sine_rad_per_s
        self._has_sine = segments.has_sine

    @property
    def segment_count(self) -> int:
        return len(self.nodes_s) - 1

    # ------------------------------------------------------------------ pieces

    def input_g(self, k, tau, order: int = 0) -> np.ndarray:
        """a (order 0), a' (1) or a'' (2) on segment k at local time tau [g, g/s, g/s²]."""
        k = np.asarray(k)
        tau = np.asarray(tau, dtype=float)
        t = self._t[k] + tau
        if order == 0:
            a = self._a0[k] + self._a1[k] * tau
        elif order == 1:
            a = self._a1[k] + 0.0 * tau
        else:
            a = 0.0 * tau + 0.0 * self._a0[k]
        if self._has_sine:
            w = self._omega
            trig = (np.sin, np.cos, lambda x: -np.sin(x))[order](w * t)
            a = a + self._amp[k] * w**order * trig
        return a

    def increment(self, sigma, k, tau) -> np.ndarray:
        """∫_0^τ e^{σ(τ-u)} a(t_k + u) du on segment k (broadcast of sigma, k, tau).

        Zero on the tail segment k = K (no input), which is skipped.
        """
        sigma, k, tau = np.broadcast_arrays(np.asarray(sigma, dtype=complex), np.asarray(k),
                                            np.asarray(tau, dtype=float))
        out = np.zeros(sigma.shape, dtype=complex)
        active = k < self.segment_count
        if not np.any(active):
            return out
        s, kk, ta = sigma[active], k[active], tau[active]
        x = s * ta
        inc = self._a0[kk] * ta * phi1(x) + self._a1[kk] * ta**2 * phi2(x)
        if self._has_sine:
            w = self._omega
            tk = self._t[kk]
            plus = np.exp(1j * w * tk) * phi1((1j * w - s) * ta)
            minus = np.exp(-1j * w * tk) * phi1((-1j * w - s) * ta)
            inc = inc + self._amp[kk] * ta * np.exp(x) * (plus - minus) / 2j
        out[active] = inc
        return out

    # ------------------------------------------------------------------ states

    def node_states(self, sigma) -> np.ndarray:
        """G(σ, t_k) at every node, (..., K+1, R) for poles (..., R)."""
        sigma = np.asarray(sigma, dtype=complex)
        nodes = self.nodes_s
        kk = np.arange(self.segment_count)
        h = np.diff(nodes)
        inc = self.increment(sigma[..., None, :], kk[:, None], h[:, None])  # (..., K, R)
        states = np.zeros(sigma.shape[:-1] + (len(nodes), sigma.shape[-1]), dtype=complex)
        rate = float(np.max(-sigma.real, initial=0.0))
        start = 0
        g = np.zeros(sigma.shape, dtype=complex)
        while start < len(nodes) - 1:
            if rate > 0:
                limit = nodes[start] + _BLOCK_EXPONENT / rate
                stop = int(np.searchsorted(nodes, limit, side="right")) - 1
                stop = min(max(stop, start + 1), len(nodes) - 1)
            else:
                stop = len(nodes) - 1
            rel = nodes[start + 1 : stop + 1] - nodes[start]  # (n,)
            s = sigma[..., None, :]
            scaled = inc[..., start:stop, :] * np.exp(-s * rel[:, None])
            states[..., start + 1 : stop + 1, :] = np.exp(s * rel[:, None]) * (
                g[..., None, :] + np.cumsum(scaled, axis=-2)
            )
            g = states[..., stop, :]
            start = stop
        return states

    def tail(self, sigma, end_state, t) -> np.ndarray:
        """G(σ, t) for times t >= T after the pulse: ``e^{σ(t-T)} G(T)``, (..., Q, R).

        ``t`` is (Q,); ``end_state`` (..., R) is G(σ, T).
        """
        sigma = np.asarray(sigma, dtype=complex)
        dt = np.asarray(t, dtype=float) - self.duration_s
        return end_state[..., None, :] * np.exp(sigma[..., None, :] * dt[:, None])

    def at(self, sigma, states, t, order: int = 0):
        """G(σ, t) (and its time derivatives up to ``order``) at any times t >= 0.

        Parameters
        ----------
        sigma : (B..., R) complex poles [1/s]
        states : (B..., K+1, R) — :meth:`node_states` of these poles
        t : times [s] broadcastable to (B..., Q) (or (Q,))

        Returns
        -------
        tuple of (B..., Q, R) arrays: G, and G', G'' up to ``order``
        """
        sigma = np.asarray(sigma, dtype=complex)
        t = np.asarray(t, dtype=float)
        k, tau = self.locate(t)
        if t.ndim == 1:
            g_k = states[..., k, :]
        else:
            batch = np.broadcast_shapes(states.shape[:-2], t.shape[:-1])
            full = np.broadcast_to(states, batch + states.shape[-2:])
            idx = np.broadcast_to(k[..., None], batch + (t.shape[-1], states.shape[-1]))
            g_k = np.take_along_axis(full, idx, axis=-2)
        return self.propagate(sigma[..., None, :], g_k, k[..., None], tau[..., None], order)

    def propagate(self, sigma, g_k, k, tau, order: int = 0):
        """G at ``t_k + tau`` from ``G(t_k) = g_k`` on segment k (all arguments broadcast).

        Returns G and its time derivatives up to ``order`` (``G' = σG + a``, ``G'' = σG' + a'``).
        """
        g = np.exp(sigma * tau) * g_k + self.increment(sigma, k, tau)
        out = [g]
        if order >= 1:
            g1 = sigma * g + self.input_g(k, tau, 0)
            out.append(g1)
            if order >= 2:
                out.append(sigma * g1 + self.input_g(k, tau, 1))
        return tuple(out)

    def locate(self, t):
        """Segment index k (K for the tail) and local time tau of times t [s]."""
        t = np.asarray(t, dtype=float)
        k = np.clip(np.searchsorted(self.nodes_s, t, side="right") - 1, 0, self.segment_count)
        return k, t - self.nodes_s[k]


@dataclass(frozen=True)
class LinearSignals:
    """Real signals ``o_s(t) = Re Σ_r γ_sr G(σ_r, t) + δ_s a(t)`` of one pulse.

    Attributes
    ----------
    response : PulseResponse
    poles : (B..., R) complex [1/s]
    states : (B..., K+1, R) — node states of the poles
    gamma : (B..., S, R) complex coefficients
    delta : (B..., S) real feed-through of the input
    """

    response: PulseResponse
    poles: np.ndarray
    states: np.ndarray
    gamma: np.ndarray
    delta: np.ndarray

    def evaluate(self, t):
        """o, o', o'' at times t (B..., S) [s], one time per signal; each (B..., S)."""
        g, g1, g2 = self.response.at(self.poles, self.states, t, order=2)
        gam = self.gamma
        k, tau = self.response.locate(t)
        a = [self.response.input_g(k, tau, m) for m in range(3)]
        return tuple(np.sum((gam * x).real, axis=-1) + self.delta * am for x, am in zip((g, g1, g2), a))


def refine_extrema(signals: LinearSignals, t_lo, t_mid, t_hi, value_mid, sign, iterations: int = 10):
    """Sharpen sampled extrema: maximise ``sign·o(t)`` for t in [t_lo, t_hi] around t_mid.

    A safeguarded Newton iteration on ``o'(t) = 0`` (bisection when a Newton step
    leaves the bracket or the curvature has the wrong sign) from the best sample
    ``t_mid``; the sample is kept unless the refined point is better, so a maximum
    at a kink (a jump of the input) stays exact at its node.

    Parameters
    ----------
    signals : LinearSignals — with S signals
    t_lo, t_mid, t_hi, value_mid : (B..., S) — bracket, best sample time [s] and its value
    sign : +1 (maximum) or -1 (minimum), scalar or (B..., S)

    Returns
    -------
    (t, value) : (B..., S) — time [s] and value of the extremum
    """
    sign = np.asarray(sign, dtype=float)
    best_t = np.array(t_mid, dtype=float)
    best_v = np.array(value_mid, dtype=float)
    _, d_mid, _ = signals.evaluate(best_t)
    up = sign * d_mid > 0
    lo = np.where(up, t_mid, t_lo)
    hi = np.where(up, t_hi, t_mid)
    # converged when no time moves by more than this (the value is then exact to ~1e-18)
    still = 1e-9 * (np.asarray(t_hi) - np.asarray(t_lo))
    t = best_t
    last = False
    for i in range(iterations + 1):
        v, d1, d2 = signals.evaluate(t)
        better = sign * v > sign * best_v
        best_t = np.where(better, t, best_t)
        best_v = np.where(better, v, best_v)
        if last or i == iterations:
            break
        d1, d2 = sign * d1, sign * d2
        lo = np.where(d1 > 0, t, lo)
        hi = np.where(d1 > 0, hi, t)
        with np.errstate(divide="ignore", invalid="ignore"):
            newton = t - d1 / d2
        ok = (d2 < 0) & (newton >= lo) & (newton <= hi)
        t_new = np.where(ok, newton, 0.5 * (lo + hi))
        last = bool(np.all(np.abs(t_new - t) <= still))
        t = t_new
    return best_t, best_v
