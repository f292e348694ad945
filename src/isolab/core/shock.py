"""Shock response of the mount system by modal superposition (SPEC §9).

The base translates by ``u_b(t)`` (acceleration ``a(t) e_j``, one axis j per load
case); in relative coordinates ``z = q - S u_b`` (``S = [I3; 0]``: the body following
a rigid base translation, which strains no isolator)

.. math::

    M \\ddot z + C \\dot z + K z = -M S \\ddot u_b, \\qquad
    z = \\Phi y, \\qquad
    \\ddot y_r + 2 \\zeta_r \\omega_r \\dot y_r + \\omega_r^2 y_r = -(\\Phi^T M S)_{rj}\\, a(t),
    \\qquad \\zeta_r = \\eta_r / 2, \\quad \\eta_r = \\frac{\\phi_r^T K_\\eta \\phi_r}{\\lambda_r}

with the mass-normalised undamped modes Φ. Approximations, both standard for
elastomer mounts in the time domain: hysteretic damping (not causal in the time
domain) is replaced by the viscous damping equivalent at each mode's own
frequency, and the off-diagonal terms of ``Φ^T K_η Φ`` (non-proportional damping,
different loss factors per isolator) are neglected. The frequency-domain analyses
keep both exactly; for equal loss factors the modal damping is exact at resonance.

Each modal equation is integrated exactly (:mod:`isolab.core.pulse_response`: the
first-order-hold recursion for piecewise-linear pulses, an exact sine term for the
half-sine), so the results at the samples carry no time-step error. The outputs:

- absolute acceleration of each point, ``T(P) (z'' + S a) = -T(P) Φ (2ζω y' + ω² y)``
  (the input term cancels by completeness of the modes) [g];
- relative displacement across each isolator along its own p, q, r axes,
  ``R_i T(a_i) z`` (sway space) [m];
- excursion of the body-box corners relative to the base, ``T(c) z``, per global
  axis (clearance) [m];

their signed maxima and minima and the times of them, time histories, and the
maximax shock response spectrum (:mod:`isolab.core.srs`).

Time grid (chosen automatically, per design): during the pulse, every breakpoint
of the shape plus a uniform fill with step ``min(T/200, T_min/40)`` (T the pulse
duration, T_min the shortest modal period in the batch); after it a free tail of
three periods of the design's lowest mode, sampled every ``T_r/40`` for the
shortest period ``T_r`` among the modes still alive (free decay above 1e-8: a soft
mode of a poor layout does not force the fast modes' step over its whole tail).
Peaks are found on the samples and sharpened by a safeguarded Newton iteration on
the exact response (:func:`~isolab.core.pulse_response.refine_extrema`), so they are
exact, not sampled (times of peaks to ~1e-10 s). A design's tail is doubled (up to
48 periods of its lowest mode) until no later peak is possible: the envelope
``Σ_r |γ_r G_r(t_end)|`` of the free decay at the window end must not exceed the
peaks found (within 1e-6 of the largest output of the same kind;
``window_complete``). Designs are processed in groups of similar sample counts,
each group one set of batched array operations.

Frequency-dependent isolators (hook): the modal data come from a
:class:`ShockModes`; :meth:`ShockModes.from_model` uses the constant stiffness
and loss factors of a :class:`~isolab.core.analysis.MountModel`. For
frequency-dependent types build one with :meth:`ShockModes.from_loss_factors` from,
for each mode r, the frequency, shape and loss factor of the self-consistent
eigenproblem ``K'(f_r) φ_r = ω_r² M φ_r`` (``η_r = φ_r^T K_η(f_r) φ_r / λ_r``), and
pass it as ``modes=``: each mode then has the stiffness and damping of its own
frequency (the approximation: the stiffness of a mode does not change with the
pulse's frequency content). Shapes taken from different K'(f_r) are not exactly
M-orthogonal; the analysis keeps the input feed-through
``T(P)(S - Φ Φ^T M S)`` that completeness would cancel, so the absolute acceleration
stays consistent.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .assembly import point_transfer, rotation_matrix
from .errors import ModelError
from .model import MountSystem
from .pulse_response import LinearSignals, PulseResponse, refine_extrema
from .pulses import ShockCase, ShockPulse
from .units import STANDARD_GRAVITY

__all__ = [
    "ShockExcitation",
    "ShockModes",
    "ShockExtremes",
    "ShockHistory",
    "ShockSpectrum",
    "ShockResult",
    "shock_response",
    "analyze_shock",
    "box_corners",
    "MAX_DAMPING_RATIO",
]

#: modal damping ratios are kept below critical (the modal solution needs a complex pole pair)
MAX_DAMPING_RATIO = 1.0 - 1e-8
#: the window is complete when the free-decay envelope is below the peak + this fraction of the group's largest
_WINDOW_TOLERANCE = 1e-6
_MAX_TAIL_PERIODS = 48.0
#: a mode whose free decay has fallen below this fraction no longer sets the tail's time step
_ALIVE = 1e-8
#: bytes of sampled outputs held at once; larger batches are processed in chunks of designs
_CHUNK_BYTES = 64e6


# --------------------------------------------------------------------------- the excitation


@dataclass(frozen=True)
class ShockExcitation:
    """The shock load cases of a project and what to compute for them.

    Parameters
    ----------
    cases : sequence of ShockCase — each pulse on each axis and polarity
    q : float — quality factor of the shock response spectra (ζ = 1/(2Q))
    srs_frequencies_hz : (F,) or None — compute the maximax SRS there [Hz]; None: no spectra
    history_samples : int — samples of the time histories kept for plots (0: none)
    """

    cases: tuple
    q: float = 10.0
    srs_frequencies_hz: np.ndarray | None = None
    history_samples: int = 2000

    def __post_init__(self):
        cases = tuple(self.cases)
        if not cases:
            raise ModelError("excitation.shock: expected at least one pulse")
        object.__setattr__(self, "cases", cases)

    @property
    def pulses(self) -> list:
        """The distinct pulses, in order of their first case."""
        out: list = []
        for c in self.cases:
            if not any(c.pulse is p for p in out):
                out.append(c.pulse)
        return out

    def peaks_only(self) -> "ShockExcitation":
        """The same cases without spectra and histories (what a search or a Monte Carlo needs)."""
        return ShockExcitation(self.cases, self.q, None, 0)


# --------------------------------------------------------------------------- modal data


@dataclass(frozen=True)
class ShockModes:
    """The modal data of the shock response (leading batch axes ``...``).

    Attributes
    ----------
    frequencies_hz : (..., 6) natural frequency of each mode [Hz]
    damping_ratio : (..., 6) modal damping ratio ζ_r [-]
    shapes : (..., 6, 6) mass-normalised mode shapes, one per column
    mass : (6, 6) mass matrix [kg, kg·m²]
    stable : (...) bool — False where a mode has no stiffness (results are +inf there)
    """

    frequencies_hz: np.ndarray
    damping_ratio: np.ndarray
    shapes: np.ndarray
    mass: np.ndarray
    stable: np.ndarray

    @classmethod
    def from_model(cls, model) -> "ShockModes":
        """Modes of a (batched) :class:`~isolab.core.analysis.MountModel`, ζ_r = η_r / 2.

        ``η_r = φ_r^T K_η φ_r / λ_r`` is the modal loss factor (the energy-weighted
        loss factor of the isolators in mode r).
        """
        modal = model.modal
        phi = modal.shapes
        lam = modal.eigenvalues
        k_eta = np.einsum("...ir,...ij,...jr->...r", phi, model.matrices.damping_stiffness, phi)
        with np.errstate(divide="ignore", invalid="ignore"):
            eta = np.where(lam > 0, k_eta / np.where(lam > 0, lam, 1.0), 0.0)
        return cls(
            frequencies_hz=modal.frequencies_hz,
            damping_ratio=0.5 * eta,
            shapes=phi,
            mass=np.asarray(model.matrices.mass, dtype=float),
            stable=np.asarray(modal.stable),
        )

    @classmethod
    def from_loss_factors(cls, frequencies_hz, modal_loss_factor, shapes, mass, stable=None) -> "ShockModes":
        """Modes from per-mode data, ζ_r = η_r / 2 (the hook for frequency-dependent isolators).

        Parameters
        ----------
        frequencies_hz : (..., 6) — each mode's (self-consistent) natural frequency [Hz]
        modal_loss_factor : (..., 6) — η_r = φ_r^T K_η(f_r) φ_r / λ_r at that frequency [-]
        shapes : (..., 6, 6) — mass-normalised shapes, one per column
        mass : (6, 6) [kg, kg·m²]
        stable : (...) bool, default: every frequency positive
        """
        f = np.asarray(frequencies_hz, dtype=float)
        eta = np.asarray(modal_loss_factor, dtype=float)
        if stable is None:
            stable = np.all(f > 0, axis=-1)
        return cls(frequencies_hz=f, damping_ratio=0.5 * eta, shapes=np.asarray(shapes, dtype=float),
                   mass=np.asarray(mass, dtype=float), stable=np.asarray(stable, dtype=bool))

    @property
    def batch_shape(self) -> tuple:
        return self.frequencies_hz.shape[:-1]


# --------------------------------------------------------------------------- results


@dataclass(frozen=True)
class ShockExtremes:
    """Signed extremes of responses over time and when they occur.

    Attributes
    ----------
    maximum, minimum : (..., C, X, 3) — largest and smallest value
    maximum_time_s, minimum_time_s : (..., C, X, 3) — their times [s]
    """

    maximum: np.ndarray
    maximum_time_s: np.ndarray
    minimum: np.ndarray
    minimum_time_s: np.ndarray

    @property
    def peak(self) -> np.ndarray:
        """Largest magnitude ``max(maximum, -minimum)``."""
        return np.maximum(self.maximum, -self.minimum) + 0.0  # + 0.0: no -0.0 in output

    @property
    def peak_time_s(self) -> np.ndarray:
        return np.where(self.maximum >= -self.minimum, self.maximum_time_s, self.minimum_time_s)


@dataclass(frozen=True)
class ShockHistory:
    """Time histories for plots, exact at their samples.

    Attributes
    ----------
    time_s : (C, N) sample times of each case [s] (uniform, plus the pulse breakpoints)
    input_g : (C, N) base acceleration [g]
    acceleration_g : (..., C, P, 3, N) absolute acceleration of each point [g]
    isolator_deflection_m : (..., C, n, 3, N) deflection along p, q, r [m]
    """

    time_s: np.ndarray
    input_g: np.ndarray
    acceleration_g: np.ndarray
    isolator_deflection_m: np.ndarray


@dataclass(frozen=True)
class ShockSpectrum:
    """Maximax shock response spectra (absolute acceleration of a base-excited SDOF).

    Attributes
    ----------
    frequencies_hz : (F,) oscillator frequencies [Hz]
    q : float — oscillator quality factor, ζ = 1/(2Q)
    input_g : (C, F) spectrum of the input pulse [g]
    acceleration_g : (..., C, P, 3, F) spectrum of the response at each point and axis [g]
    """

    frequencies_hz: np.ndarray
    q: float
    input_g: np.ndarray
    acceleration_g: np.ndarray


@dataclass(frozen=True)
class ShockResult:
    """Shock response of a (batched) mount system to its load cases.

    Attributes
    ----------
    cases : tuple of ShockCase (C)
    input_peak_g : (C,) peak of each input pulse [g]
    acceleration : ShockExtremes [g], (..., C, P, 3) — absolute acceleration of the points
    isolator_deflection : ShockExtremes [m], (..., C, n, 3) — along each isolator's p, q, r
    corner_excursion : ShockExtremes [m], (..., C, K, 3) — box corners relative to the base
    corners_m : (..., K, 3) the corners used (box corners, or the isolator attachment points) [m]
    window_s : (..., C) end of the analysed time window [s]
    time_step_s : (C,) largest integration step during the pulse [s]
    window_complete : (..., C) bool — no later peak is possible (see the module docstring)
    stable : (...) bool — False for layouts with a rigid-body mode (their peaks are +inf)
    history, spectrum : ShockHistory, ShockSpectrum or None (when asked for)
    point_names, isolator_names : names when known (from :func:`analyze_shock`)
    """

    cases: tuple
    input_peak_g: np.ndarray
    acceleration: ShockExtremes
    isolator_deflection: ShockExtremes
    corner_excursion: ShockExtremes
    corners_m: np.ndarray
    window_s: np.ndarray
    time_step_s: np.ndarray
    window_complete: np.ndarray
    stable: np.ndarray
    history: ShockHistory | None = None
    spectrum: ShockSpectrum | None = None
    point_names: tuple = field(default=())
    isolator_names: tuple = field(default=())

    @property
    def case_names(self) -> list:
        return [c.name for c in self.cases]

    @property
    def acceleration_g(self) -> np.ndarray:
        """(..., C, P, 3) peak absolute acceleration per point and axis [g]."""
        return self.acceleration.peak

    @property
    def isolator_deflection_m(self) -> np.ndarray:
        """(..., C, n, 3) peak deflection of each isolator along p, q, r [m]."""
        return self.isolator_deflection.peak

    @property
    def corner_excursion_m(self) -> np.ndarray:
        """(..., C, K, 3) peak excursion of each corner per global axis [m]."""
        return self.corner_excursion.peak

    @property
    def clearance_m(self) -> np.ndarray:
        """(..., C, 3) clearance needed per global axis: the largest corner excursion [m]."""
        return self.corner_excursion.peak.max(axis=-2)

    @property
    def sway_envelope_m(self) -> tuple:
        """(lowest, highest) excursion of each corner over all cases, each (..., K, 3) [m]."""
        return self.corner_excursion.minimum.min(axis=-3), self.corner_excursion.maximum.max(axis=-3)


# --------------------------------------------------------------------------- helpers


def box_corners(size_m, center_m=(0.0, 0.0, 0.0)) -> np.ndarray:
    """(8, 3) corners of the body box of edge lengths ``size_m`` (3,) centred at ``center_m`` [m]."""
    size = np.asarray(size_m, dtype=float).reshape(-1)
    center = np.asarray(center_m, dtype=float).reshape(-1)
    if size.size != 3 or not np.all(np.isfinite(size)) or np.any(size <= 0):
        raise ModelError(f"body.dimensions_mm: expected 3 positive numbers, got {size.tolist()}")
    if center.size != 3 or not np.all(np.isfinite(center)):
        raise ModelError(f"body.box_center_mm: expected 3 finite numbers, got {center.tolist()}")
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
    return center + 0.5 * signs * size


def _poles(frequencies_hz, damping_ratio):
    """σ_r = -ζω + iω√(1-ζ²) and c_r = 1/(2iω√(1-ζ²)) of the modes (y = 2 Re(c G))."""
    w = 2 * np.pi * frequencies_hz
    zeta = np.clip(damping_ratio, 0.0, MAX_DAMPING_RATIO)
    wd = w * np.sqrt(1 - zeta**2)
    return -zeta * w + 1j * wd, 1.0 / (2j * wd)


def _output_coefficients(freq, zeta, phi, mass, axes, l_acc, l_disp):
    """Poles σ (S, 6), γ (S, A*O, 6) and δ (S, A*O) of the outputs for base axes ``axes``.

    l_acc : (S, Oa, 6) rows T(P) Φ (accelerations [g]); l_disp : (S, Od, 6) rows
    R T(X) Φ or T(X) Φ (displacements [m]). Outputs are ``Re Σ_r γ_r G_r + δ a``.
    """
    sigma, c = _poles(freq, zeta)
    part = -np.swapaxes(phi, -1, -2) @ mass[:, :3] * STANDARD_GRAVITY  # (S, 6, 3) [m/s² per g]
    gammas, deltas = [], []
    for j in axes:
        b = 2 * c * part[:, :, j]  # y_r = Re(b_r G_r) [m]
        g_acc = l_acc * (b * sigma**2)[:, None, :] / STANDARD_GRAVITY  # -(2ζω y' + ω² y) = Re(b σ² G)
        g_disp = l_disp * b[:, None, :]
        # input feed-through T(P)(S - Φ Φ^T M S) e_j: zero by completeness for consistent modes
        d_acc = np.einsum("sor,sr->so", l_acc, part[:, :, j]) / STANDARD_GRAVITY
        d_acc += np.tile(np.eye(3)[j], l_acc.shape[1] // 3)
        gammas.append(np.concatenate([g_acc, g_disp], axis=1))
        deltas.append(np.concatenate([d_acc, np.zeros(l_disp.shape[:2])], axis=1))
    return sigma, np.concatenate(gammas, axis=1), np.concatenate(deltas, axis=1)


# --------------------------------------------------------------------------- time grid


def _tail_grid(freq, zeta, length, samples_per_period, counts_only=False):
    """Sample times after the pulse, per design: (S, M) offsets [s] (padded with the last), or counts (S,).

    Multirate: while mode r is alive (its free decay ``e^{-ζ_r ω_r τ}`` above
    ``_ALIVE``) the step is at most ``T_r / samples_per_period``; a mode that has died
    no longer constrains it. Every design ends exactly at its ``length``.
    """
    s_count = freq.shape[0]
    period = 1.0 / freq
    with np.errstate(divide="ignore"):
        alive = np.where(zeta > 0, math.log(1 / _ALIVE) / (np.maximum(zeta, 1e-300) * 2 * np.pi * freq), np.inf)
    order = np.argsort(alive, axis=1)
    a_sorted = np.take_along_axis(alive, order, axis=1)
    p_sorted = np.take_along_axis(period, order, axis=1)
    # phase p runs while the modes p.. (in order of decay) are alive
    suffix = np.minimum.accumulate(p_sorted[:, ::-1], axis=1)[:, ::-1]
    steps = np.concatenate([suffix, period.max(axis=1, keepdims=True)], axis=1) / samples_per_period
    bounds = np.concatenate([np.zeros((s_count, 1)), np.minimum(a_sorted, length[:, None]), length[:, None]], axis=1)
    starts, ends = bounds[:, :-1], bounds[:, 1:]
    counts = np.where(ends > starts, np.ceil((ends - starts) / steps * (1 - 1e-12)), 0).astype(int)
    total = counts.sum(axis=1)
    if counts_only:
        return total
    m = int(total.max())
    out = np.repeat(length[:, None], m, axis=1)
    flat_counts = counts.ravel()
    phase = np.repeat(np.arange(flat_counts.size), flat_counts)
    first = np.cumsum(flat_counts) - flat_counts
    local = np.arange(phase.size) - first[phase]
    t = np.minimum(starts.ravel()[phase] + steps.ravel()[phase] * (local + 1), ends.ravel()[phase])
    design = phase // counts.shape[1]
    design_first = np.cumsum(total) - total
    out[design, np.arange(phase.size) - design_first[design]] = t
    return out


def _chunks(counts, nodes, outputs):
    """Groups of designs (index arrays) of similar sample counts, each within the memory budget."""
    order = np.argsort(counts, kind="stable")
    groups, start = [], 0
    while start < order.size:
        stop = start + 1
        while stop < order.size:
            widest = counts[order[stop]] + nodes
            if (stop + 1 - start) * widest * outputs * 24 > _CHUNK_BYTES or \
                    counts[order[stop]] > 2 * counts[order[start]] + 64:
                break
            stop += 1
        groups.append(order[start:stop])
        start = stop
    return groups


# --------------------------------------------------------------------------- search


#: sampled values held at once while searching for the extremes (cache-sized blocks of designs)
_BLOCK_VALUES = 1e6


def _real_form(g, gamma, delta, a):
    """Re(γ G) + δ a = C @ H with real C (S, O, 2R+1) and H (S, 2R+1, Q), from (S, Q, R) G, (S, O, R) γ."""
    h = np.concatenate([g.real, g.imag, np.broadcast_to(a[..., None], g.shape[:-1] + (1,))], axis=-1)
    c = np.concatenate([gamma.real, -gamma.imag, delta[..., None]], axis=-1)
    return c, np.ascontiguousarray(np.swapaxes(h, -1, -2))


def _combine(g, gamma, delta, a):
    """Re(γ G) + δ a, (S, O, Q) for (S, Q, R) G, (S, O, R) γ, (S, O) δ, (Q,) a."""
    c, h = _real_form(g, gamma, delta, a)
    return c @ h


@dataclass
class _PulseRun:
    """One pulse on a group of designs: the exact response and its output signals."""

    response: PulseResponse
    poles: np.ndarray  # (S, 6)
    states: np.ndarray  # (S, K+1, 6)
    gamma: np.ndarray  # (S, A*O, 6)
    delta: np.ndarray  # (S, A*O)
    tail: np.ndarray  # (S, Mt) sample times after the pulse [s], per design

    def signals(self) -> LinearSignals:
        return LinearSignals(self.response, self.poles, self.states, self.gamma, self.delta)

    @property
    def end_s(self) -> np.ndarray:
        """(S,) end of each design's window [s]."""
        return self.tail[:, -1]

    def extremes(self):
        """(max, t_max, min, t_min), each (S, A*O), refined to the exact extrema."""
        nodes = self.response.nodes_s
        s_count, o_count = self.gamma.shape[:2]
        times = np.concatenate([np.broadcast_to(nodes, (s_count, nodes.size)), self.tail], axis=1)  # (S, M)
        dt = self.tail - self.response.duration_s
        g_tail = self.states[:, -1, None, :] * np.exp(self.poles[:, None, :] * dt[:, :, None])
        g = np.concatenate([self.states, g_tail], axis=1)
        a = np.concatenate([self.response.segments.acceleration_g(nodes), np.zeros(self.tail.shape[1])])
        c, h = _real_form(g, self.gamma, self.delta, a)
        m = times.shape[1]
        i_max = np.empty((s_count, o_count), dtype=int)
        i_min = np.empty((s_count, o_count), dtype=int)
        v_max = np.empty((s_count, o_count))
        v_min = np.empty((s_count, o_count))
        block = max(1, int(_BLOCK_VALUES // (o_count * m)))
        for lo in range(0, s_count, block):  # blocks of designs, so that the samples stay in cache
            sl = slice(lo, lo + block)
            values = c[sl] @ h[sl]  # (s, A*O, M)
            i_max[sl] = np.argmax(values, axis=-1)
            i_min[sl] = np.argmin(values, axis=-1)
            v_max[sl] = np.take_along_axis(values, i_max[sl][:, :, None], axis=-1)[:, :, 0]
            v_min[sl] = np.take_along_axis(values, i_min[sl][:, :, None], axis=-1)[:, :, 0]
        out = []
        sig = self.signals()
        for sign, i, v in ((1.0, i_max, v_max), (-1.0, i_min, v_min)):
            t_mid = np.take_along_axis(times, i, axis=1)
            t_lo = np.take_along_axis(times, np.maximum(i - 1, 0), axis=1)
            t_hi = np.take_along_axis(times, np.minimum(i + 1, m - 1), axis=1)
            t, value = refine_extrema(sig, t_lo, t_mid, t_hi, v, sign)
            out += [value, t]
        return tuple(out)

    def envelope_end(self) -> np.ndarray:
        """Σ_r |γ_r G_r(t_end)|: no value after the window exceeds it, (S, A*O)."""
        dt = self.end_s - self.response.duration_s
        g_end = self.states[:, -1, :] * np.exp(self.poles * dt[:, None])
        return np.abs(self.gamma * g_end[:, None, :]).sum(axis=-1)


def _run_window(response, sigma, states, gamma, delta, freq, zeta, length, cap, samples_per_period, groups, n_axes,
                stable):
    """Extremes over windows long enough that no later peak is possible.

    Each design's free tail lasts ``length`` (S,) first; designs whose free-decay
    envelope at the window end still exceeds their peaks are run again (only they)
    with the tail doubled, up to ``cap`` (S,).

    Returns (max, t_max, min, t_min, window_end (S,), done (S, A*O), the first run).
    """
    members = np.arange(sigma.shape[0])
    length = np.array(length, dtype=float)
    out, first = None, None
    while True:
        tail = response.duration_s + _tail_grid(freq[members], zeta[members], length[members], samples_per_period)
        run = _PulseRun(response, sigma[members], states[members], gamma[members], delta[members], tail)
        ext = run.extremes()
        done = _window_done(run.envelope_end(), ext[0], ext[2], groups, n_axes) | ~stable[members, None]
        if out is None:
            first = run
            out = [np.array(x) for x in ext] + [run.end_s.copy(), done]
        else:
            for store, new in zip(out[:4], ext):
                store[members] = new
            out[4][members] = run.end_s
            out[5][members] = done
        again = ~np.all(done, axis=-1) & (length[members] < cap[members])
        if not np.any(again):
            break
        members = members[again]
        length[members] = np.minimum(2 * length[members], cap[members])
    return (*out, first)


def _window_done(env, vmax, vmin, groups, n_axes):
    """(S, A*O) True where the free-decay envelope after the window is below the peaks found."""
    s = env.shape[0]
    n_out = env.shape[1] // n_axes
    e = env.reshape(s, n_axes, n_out)
    hi = vmax.reshape(s, n_axes, n_out)
    lo = -vmin.reshape(s, n_axes, n_out)
    done = np.ones(e.shape, dtype=bool)
    for a, b in groups:
        if a == b:
            continue
        peak = np.maximum(hi[:, :, a:b], lo[:, :, a:b])
        tol = _WINDOW_TOLERANCE * peak.max(axis=-1, keepdims=True)
        done[:, :, a:b] = (e[:, :, a:b] <= np.maximum(hi[:, :, a:b], 0) + tol) & (
            e[:, :, a:b] <= np.maximum(lo[:, :, a:b], 0) + tol)
    return done.reshape(s, n_axes * n_out)


def _history_times(pulse: ShockPulse, end_s: float, samples: int) -> np.ndarray:
    """``samples`` plot times on [0, end]: uniform, plus the pulse breakpoints and their left limits."""
    breaks = pulse.breakpoints_s()
    before = breaks[1:] - 1e-9 * pulse.duration_s  # so that jumps plot as jumps
    special = np.concatenate([breaks, before])
    special = special[(special >= 0) & (special <= end_s)]
    uniform = np.linspace(0.0, end_s, max(samples - special.size, 2))
    t = np.unique(np.concatenate([uniform, special]))
    if t.size < samples:  # pad with the last time so that every case has the same length
        t = np.concatenate([t, np.full(samples - t.size, t[-1])])
    return t[:samples]


def _fill_history(hist, run: _PulseRun, end_s, cases, idx, axes, n_out, n_p, n_i, members, pulse, samples):
    t = _history_times(pulse, end_s, samples)
    (g,) = run.response.at(run.poles, run.states, t)
    a = run.response.segments.acceleration_g(t)
    values = _combine(g, run.gamma, run.delta, a)  # (S, A*O, N)
    for i in idx:
        s = cases[i].polarity
        base = axes.index(cases[i].axis) * n_out
        hist["t"][i] = t
        hist["in"][i] = s * a
        hist["acc"][members, i] = s * values[:, base:base + 3 * n_p]
        hist["iso"][members, i] = s * values[:, base + 3 * n_p:base + 3 * (n_p + n_i)]


# --------------------------------------------------------------------------- the analysis


def shock_response(
    model,
    cases,
    points_m,
    corners_m=None,
    *,
    modes: ShockModes | None = None,
    srs_frequencies_hz=None,
    q: float = 10.0,
    history_samples: int = 0,
    pulse_steps: int = 200,
    samples_per_period: int = 40,
    tail_periods: float = 3.0,
) -> ShockResult:
    """Peak responses of a (batched) mount system to shock load cases.

    Parameters
    ----------
    model : MountModel — (batched) system; ``model.arrays`` gives the isolators
    cases : sequence of ShockCase (see :func:`~isolab.core.pulses.shock_cases`)
    points_m : (P, 3) or (..., P, 3) — response points relative to the CG [m] (CG first,
        as :func:`~isolab.core.analysis.response_points`)
    corners_m : (K, 3) or (..., K, 3) — body-box corners [m] (:func:`box_corners`);
        default: the isolator attachment points
    modes : ShockModes — modal data; default ``ShockModes.from_model(model)`` (the
        hook for frequency-dependent isolators)
    srs_frequencies_hz : (F,) — compute the maximax SRS at these frequencies [Hz]
    q : float — SRS quality factor (ζ = 1/(2Q))
    history_samples : int — time histories of this many samples (0: none)
    pulse_steps, samples_per_period, tail_periods : time-grid settings (module docstring)

    Returns
    -------
    ShockResult
    """
    cases = tuple(cases)
    if not cases:
        raise ModelError("excitation.shock: expected at least one load case")
    for i, c in enumerate(cases):
        if not isinstance(c, ShockCase):
            raise ModelError(f"excitation.shock: case {i} is not a ShockCase")
    for key, value, low in (("pulse_steps", pulse_steps, 1), ("samples_per_period", samples_per_period, 4),
                            ("history_samples", history_samples, 0)):
        if int(value) != value or value < low:
            raise ModelError(f"shock {key}: expected an integer >= {low}, got {value!r}")
    if history_samples == 1:
        raise ModelError("shock history_samples: expected 0 (no histories) or at least 2")
    if not (math.isfinite(tail_periods) and tail_periods > 0):
        raise ModelError(f"shock tail_periods: expected a positive number, got {tail_periods!r}")
    if srs_frequencies_hz is not None:
        from .srs import check_srs_settings

        check_srs_settings(srs_frequencies_hz, q)
    if modes is None:
        modes = ShockModes.from_model(model)
    arrays = model.arrays
    batch = np.broadcast_shapes(modes.batch_shape, np.shape(points_m)[:-2], arrays.batch_shape,
                                () if corners_m is None else np.shape(corners_m)[:-2])
    s_count = int(np.prod(batch, dtype=int))

    def flat(x, tail_ndim):
        x = np.asarray(x, dtype=float)
        tail = x.shape[x.ndim - tail_ndim:]
        return np.broadcast_to(x, batch + tail).reshape((s_count,) + tail)

    stable = np.broadcast_to(np.asarray(modes.stable, dtype=bool), batch).reshape(-1)
    freq = flat(modes.frequencies_hz, 1).copy()
    zeta = np.clip(flat(modes.damping_ratio, 1), 0.0, MAX_DAMPING_RATIO)
    phi = flat(modes.shapes, 2)
    points = flat(points_m, 2)
    iso_pos = flat(arrays.positions_m, 2)
    iso_rot = rotation_matrix(flat(arrays.orientation_rad, 2))
    corners = iso_pos if corners_m is None else flat(corners_m, 2)
    n_p, n_i, n_c = points.shape[1], iso_pos.shape[1], corners.shape[1]

    # unstable members get a harmless stand-in and +inf at the end
    ok_f = freq[stable] if np.any(stable) else np.ones((1, 6))
    f_lo, f_hi = float(ok_f.min()), float(ok_f.max())
    if not (f_lo > 0 and math.isfinite(f_hi)):
        raise ModelError("shock: the natural frequencies must be positive and finite")
    freq[~stable] = np.geomspace(f_lo, f_hi, 6)
    period_min = 1.0 / f_hi

    # output rows L = T(X) Φ (accelerations) and R T(X) Φ, T(X) Φ (displacements)
    l_acc = (point_transfer(points) @ phi[:, None]).reshape(s_count, 3 * n_p, 6)
    l_iso = (iso_rot @ point_transfer(iso_pos) @ phi[:, None]).reshape(s_count, 3 * n_i, 6)
    l_cor = (point_transfer(corners) @ phi[:, None]).reshape(s_count, 3 * n_c, 6)
    l_disp = np.concatenate([l_iso, l_cor], axis=1)
    n_out = 3 * (n_p + n_i + n_c)
    groups = [(0, 3 * n_p), (3 * n_p, 3 * (n_p + n_i)), (3 * (n_p + n_i), n_out)]

    pulses = list(dict.fromkeys(c.pulse for c in cases))
    c_count = len(cases)
    res = {k: np.empty((s_count, c_count, n_out)) for k in ("max", "tmax", "min", "tmin")}
    window = np.empty((s_count, c_count))
    complete = np.empty((s_count, c_count), dtype=bool)
    step = np.empty(c_count)
    hist: dict[str, Any] | None = None
    if history_samples:
        hist = {"t": [None] * c_count, "in": [None] * c_count,
                "acc": np.empty((s_count, c_count, 3 * n_p, int(history_samples))),
                "iso": np.empty((s_count, c_count, 3 * n_i, int(history_samples)))}
    srs_parts = []
    slowest = freq.min(axis=1)
    tail0 = tail_periods / slowest
    cap = max(tail_periods, _MAX_TAIL_PERIODS) / slowest

    for pulse in pulses:
        idx = [i for i, c in enumerate(cases) if c.pulse == pulse]
        axes = sorted({cases[i].axis for i in idx})
        response = PulseResponse(pulse.segments(min(pulse.duration_s / pulse_steps, period_min / samples_per_period)))
        counts = _tail_grid(freq, zeta, tail0, samples_per_period, counts_only=True)
        for members in _chunks(counts, len(response.nodes_s), len(axes) * n_out):
            sigma, gamma, delta = _output_coefficients(freq[members], zeta[members], phi[members], modes.mass, axes,
                                                       l_acc[members], l_disp[members])
            states = response.node_states(sigma)
            vmax, tmax, vmin, tmin, end, done, run = _run_window(
                response, sigma, states, gamma, delta, freq[members], zeta[members], tail0[members], cap[members],
                samples_per_period, groups, len(axes), stable[members])
            for i in idx:
                a = axes.index(cases[i].axis)
                cols = slice(a * n_out, (a + 1) * n_out)
                if cases[i].polarity > 0:
                    res["max"][members, i], res["tmax"][members, i] = vmax[:, cols], tmax[:, cols]
                    res["min"][members, i], res["tmin"][members, i] = vmin[:, cols], tmin[:, cols]
                else:
                    res["max"][members, i], res["tmax"][members, i] = -vmin[:, cols], tmin[:, cols]
                    res["min"][members, i], res["tmin"][members, i] = -vmax[:, cols], tmax[:, cols]
                window[members, i] = end
                complete[members, i] = np.all(done[:, cols], axis=-1)
                step[i] = float(np.max(np.diff(response.nodes_s)))
            if hist is not None:
                _fill_history(hist, run, float(end.max()), cases, idx, axes, n_out, n_p, n_i, members, pulse,
                              int(history_samples))
            if srs_frequencies_hz is not None:
                tail_step = float(np.min(1.0 / freq[members])) / samples_per_period
                srs_parts.append((pulse, idx, axes, members, run, float(end.max()), tail_step))

    unstable = ~stable
    if np.any(unstable):
        fill: tuple[tuple[str, float], ...] = (("max", np.inf), ("min", -np.inf), ("tmax", 0.0), ("tmin", 0.0))
        for key, fill_value in fill:
            res[key][unstable] = fill_value
        complete[unstable] = False

    def extremes(lo, hi, count):
        shape = batch + (c_count, count, 3)
        return ShockExtremes(*(res[k][:, :, lo:hi].reshape(shape) for k in ("max", "tmax", "min", "tmin")))

    history = None
    if hist is not None:
        n_h = int(history_samples)
        hist["acc"][unstable] = np.inf
        hist["iso"][unstable] = np.inf
        history = ShockHistory(
            time_s=np.array(hist["t"]),
            input_g=np.array(hist["in"]),
            acceleration_g=hist["acc"].reshape(batch + (c_count, n_p, 3, n_h)),
            isolator_deflection_m=hist["iso"].reshape(batch + (c_count, n_i, 3, n_h)),
        )
    spectrum = None
    if srs_frequencies_hz is not None:
        from .srs import shock_spectra

        spectrum = shock_spectra(srs_parts, cases, srs_frequencies_hz, q, s_count, n_p, batch, stable)

    return ShockResult(
        cases=cases,
        input_peak_g=np.array([c.pulse.peak_g for c in cases]),
        acceleration=extremes(*groups[0], n_p),
        isolator_deflection=extremes(*groups[1], n_i),
        corner_excursion=extremes(*groups[2], n_c),
        corners_m=corners.reshape(batch + (n_c, 3)),
        window_s=window.reshape(batch + (c_count,)),
        time_step_s=step,
        window_complete=complete.reshape(batch + (c_count,)),
        stable=stable.reshape(batch),
        history=history,
        spectrum=spectrum,
    )


def analyze_shock(system: MountSystem, cases, box_size_m=None, box_center_m=(0.0, 0.0, 0.0), *,
                  srs_frequencies_hz=None, q: float = 10.0, history_samples: int = 2000, modes=None) -> ShockResult:
    """Shock analysis of one mount system at its reported points (CG first).

    Without ``box_size_m`` the clearance is that of the isolator attachment points.

    Raises
    ------
    UnstableLayoutError
        when the isolators leave a rigid-body mode.
    """
    from dataclasses import replace

    from .analysis import MountModel, response_points

    model = MountModel.build(system.arrays())
    model.modal.require_stable()
    names, positions = response_points(system)
    corners = None if box_size_m is None else box_corners(box_size_m, box_center_m)
    result = shock_response(model, cases, positions, corners, modes=modes, srs_frequencies_hz=srs_frequencies_hz,
                            q=q, history_samples=history_samples)
    return replace(result, point_names=tuple(names), isolator_names=tuple(i.name for i in system.isolators))
