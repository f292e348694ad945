"""Maximax shock response spectrum (SRS): peak absolute acceleration of base-excited SDOFs.

An oscillator of natural frequency f and quality factor Q (ζ = 1/(2Q)) on a base
moving with acceleration ``x(t)`` has the relative displacement
``u'' + 2ζω u' + ω² u = -x`` and the absolute acceleration
``ü + x = -(2ζω u' + ω² u)``; the maximax SRS is ``max_t |ü + x|`` over the pulse and
the free vibration after it.

Computed exactly, without a loop per frequency or time step. With the oscillator's
pole ``p = -ζω + iω√(1-ζ²)`` and ``c = 1/(2iω√(1-ζ²))``, its absolute acceleration
is ``2 Re(p² v)``, ``v' = p v - c x``. The input ``x`` is the pulse itself (input
SRS) or a point's response ``x = Re Σ_r γ_r G(s_r, t) + δ a(t)`` (response SRS, in the
notation of :mod:`isolab.core.pulse_response`), and since the cascade of two first-order
systems is ``v = d (G(s) - G(p))/(s - p)`` for ``v' = p v + d G(s)``:

.. math::

    \\ddot u + x = \\operatorname{Re}\\Big[\\mu\\, G(p, t) + \\sum_r \\gamma_r \\kappa_r G(s_r, t)\\Big],
    \\quad
    \\kappa_r = -\\frac{p^2 c}{s_r - p} - \\frac{\\overline{p^2 c}}{s_r - \\bar p},
    \\quad
    \\mu = -2p^2 c \\Big[\\delta - \\sum_r \\Big(\\frac{\\gamma_r}{2(s_r - p)}
        + \\frac{\\bar\\gamma_r}{2(\\bar s_r - p)}\\Big)\\Big]

— again a sum of exact pulse responses, evaluated on a grid per oscillator (the
pulse nodes subdivided to 32 samples per oscillator period; after the pulse the
same step until the oscillator's own free vibration has decayed by 1e-8, then the
response's tail step) and sharpened by the Newton iteration of
:func:`~isolab.core.pulse_response.refine_extrema`. The window runs past the end of
the response window and at least one oscillator period past the pulse, and is
doubled where the free-decay envelope at its end could still exceed the maximum
found. An oscillator whose pole coincides with a modal pole (to 1e-6) is moved by
2e-6 in frequency (the spectrum is smooth; the limit would need another kernel).
"""

from __future__ import annotations

import math

import numpy as np

from .errors import ModelError
from .pulse_response import LinearSignals, PulseResponse, refine_extrema
from .pulses import ShockPulse

__all__ = ["srs_frequencies_hz", "pulse_spectrum", "response_spectrum", "shock_spectra", "check_srs_settings"]

#: samples per oscillator period on the search grid (the peaks are then refined)
SAMPLES_PER_PERIOD = 32
#: the oscillator's own transient counts until it has decayed by this factor
_DECAY = 1e-8
_COINCIDENT = 1e-6
_MAX_DOUBLINGS = 5
_CHUNK_ELEMENTS = 4e6


def srs_frequencies_hz(f_min_hz: float = 1.0, f_max_hz: float = 2000.0, per_octave: int = 6) -> np.ndarray:
    """Log-spaced SRS frequencies: ``per_octave`` per octave from f_min to f_max [Hz] (both included)."""
    if not (0 < f_min_hz < f_max_hz and math.isfinite(f_max_hz)):
        raise ModelError(f"SRS frequencies: expected 0 < f_min < f_max, got {f_min_hz!r}, {f_max_hz!r}")
    if int(per_octave) != per_octave or per_octave < 1:
        raise ModelError(f"SRS frequencies: expected a positive whole number per octave, got {per_octave!r}")
    n = int(math.ceil(per_octave * math.log2(f_max_hz / f_min_hz) - 1e-9)) + 1
    return np.geomspace(f_min_hz, f_max_hz, n)


#: the most time samples of one spectrum's search (1 to 100 000 Hz needs about 5e5: seconds of work)
MAX_SRS_SAMPLES = 2e6


def check_srs_settings(frequencies_hz, q) -> np.ndarray:
    """The frequencies as a (F,) array, or ModelError for bad frequencies or Q."""
    f = np.asarray(frequencies_hz, dtype=float).reshape(-1)
    if f.size == 0 or not np.all(np.isfinite(f)) or np.any(f <= 0):
        raise ModelError("SRS frequencies: expected positive finite frequencies [Hz]")
    if not (math.isfinite(q) and q > 0.5):
        raise ModelError(f"SRS q: expected a quality factor > 0.5 (under-damped oscillators), got {q!r}")
    return f


def pulse_spectrum(pulse: ShockPulse, frequencies_hz, q: float = 10.0) -> np.ndarray:
    """(F,) maximax SRS of a pulse [g] at ``frequencies_hz`` with quality factor ``q``."""
    f = check_srs_settings(frequencies_hz, q)
    response = PulseResponse(pulse.segments(pulse.duration_s / 200))
    nodes = len(response.nodes_s)
    # one signal, the pulse itself: no modal poles (R = 0), feed-through δ = 1
    out = response_spectrum(response, np.zeros((1, 0), dtype=complex), np.zeros((1, nodes, 0), dtype=complex),
                            np.zeros((1, 1, 0), dtype=complex), np.ones((1, 1)), f, q, window_s=0.0,
                            tail_step_s=math.inf)
    return out[0, 0]


def response_spectrum(response: PulseResponse, poles, states, gamma, delta, frequencies_hz, q, window_s,
                      tail_step_s, samples_per_period: int = SAMPLES_PER_PERIOD) -> np.ndarray:
    """Maximax SRS of signals ``Re Σ_r γ_r G(s_r, t) + δ a(t)`` of one pulse.

    Parameters
    ----------
    response : PulseResponse — the pulse
    poles : (S, R) modal poles s_r [1/s]; states : (S, K+1, R) their node states
    gamma : (S, Z, R) complex, delta : (S, Z) — the Z signals (accelerations [g])
    frequencies_hz : (F,) oscillator frequencies [Hz]; q : quality factor
    window_s : float — the search runs at least to here [s] (the response window)
    tail_step_s : float — sample step that resolves the signals after the pulse [s]
        (``inf`` for the input pulse alone)

    Returns
    -------
    (S, Z, F) maximax absolute acceleration [g]
    """
    f = check_srs_settings(frequencies_hz, q)
    poles = np.asarray(poles, dtype=complex)
    zeta = 1.0 / (2 * q)
    w = 2 * np.pi * f
    p = -zeta * w + 1j * w * math.sqrt(1 - zeta**2)
    if poles.size:
        close = np.abs(poles[:, None, :] - p[None, :, None]) < _COINCIDENT * np.abs(p)[None, :, None]
        shift = np.any(close, axis=(0, 2))
        w = np.where(shift, w * (1 + 2 * _COINCIDENT), w)
        p = -zeta * w + 1j * w * math.sqrt(1 - zeta**2)
    wd = p.imag
    c = 1.0 / (2j * wd)
    period_d = 2 * np.pi / wd
    with np.errstate(over="ignore", invalid="ignore"):  # absurd frequencies overflow: refused below, or by the
        states_p = response.node_states(p[None, :])[0]  # (K+1, F)     analysis's finiteness check
    duration = response.duration_s
    t_end = np.maximum(window_s, duration + period_d)
    s_count, z_count = np.shape(delta)
    result = np.zeros((s_count, z_count, f.size))
    todo = np.arange(f.size)
    for _ in range(_MAX_DOUBLINGS + 1):
        counts = _grid(response, period_d[todo], t_end[todo], zeta * w[todo], tail_step_s, samples_per_period,
                       counts_only=True)
        if not float(np.sum(counts, dtype=float)) <= MAX_SRS_SAMPLES or np.any(counts < 0):  # < 0: int overflow
            raise ModelError(
                f"SRS frequencies (analysis.frequency_range_hz {f.min():.6g} to {f.max():.6g} Hz): the shock response "
                f"spectra need {float(np.sum(counts, dtype=float)):.3g} time samples, more than {MAX_SRS_SAMPLES:.0e}; "
                "narrow the range (shock spectra rarely go beyond 0.1 to 20 000 Hz)")
        per_chunk = max(1, int(_CHUNK_ELEMENTS // (s_count * (z_count + 2 * poles.shape[-1] + 2))))
        cut = np.searchsorted(np.cumsum(counts), np.arange(per_chunk, counts.sum(), per_chunk), side="right")
        edges = np.unique(np.concatenate([[0], cut, [todo.size]]))
        failed = []
        for a, b in zip(edges[:-1], edges[1:]):
            js = todo[a:b]
            value, envelope = _maximax(response, poles, states, gamma, delta, p[js], c[js], states_p[:, js],
                                       period_d[js], t_end[js], zeta * w[js], tail_step_s, samples_per_period)
            result[:, :, js] = value
            tol = 1e-9 * value.max(axis=(0, 1)) + 1e-12 * value.max()
            bad = np.any(envelope > value * (1 + 1e-9) + tol, axis=(0, 1))
            failed.append(js[bad])
        todo = np.concatenate(failed) if failed else np.array([], dtype=int)
        if not todo.size:
            break
        t_end[todo] = duration + 2 * (t_end[todo] - duration)
    return result


def _grid(response, period_d, t_end, decay_rate, tail_step, n_per, counts_only=False):
    """Flat search grid of several oscillators: times (N,), owner (N,), group starts (J,)."""
    nodes = response.nodes_s
    duration = nodes[-1]
    hk = np.diff(nodes)
    k_count = len(hk)
    h = period_d / n_per
    m = np.maximum(1, np.ceil(hk.max() / h * (1 - 1e-12))).astype(int)
    if math.isfinite(tail_step):
        t_fine = np.minimum(t_end, duration + math.log(1 / _DECAY) / decay_rate)
        step2 = np.minimum(h, tail_step)
        n3 = np.ceil(np.maximum(t_end - t_fine, 0) / tail_step * (1 - 1e-12)).astype(int)
    else:
        t_fine, step2, n3 = t_end, h, np.zeros(len(h), dtype=int)
    n1 = k_count * m
    n2 = np.ceil((t_fine - duration) / step2 * (1 - 1e-12)).astype(int) + 1
    counts = n1 + n2 + n3
    if counts_only:
        return counts
    starts = np.cumsum(counts) - counts
    owner = np.repeat(np.arange(len(h)), counts)
    i = np.arange(int(counts.sum())) - starts[owner]
    mo = m[owner]
    k = np.minimum(i // mo, k_count - 1)
    t1 = nodes[k] + hk[k] * (i % mo) / mo
    i2 = i - n1[owner]
    t2 = np.minimum(duration + step2[owner] * i2, t_fine[owner] if np.ndim(t_fine) else t_fine)
    t_fine_o = np.broadcast_to(t_fine, h.shape)[owner]
    t3 = np.minimum(t_fine_o + (tail_step if math.isfinite(tail_step) else 0.0) * (i2 - n2[owner] + 1), t_end[owner])
    t = np.where(i < n1[owner], t1, np.where(i2 < n2[owner], t2, t3))
    return t, owner, starts, counts


def _maximax(response, poles, states, gamma, delta, p, c, states_p, period_d, t_end, decay_rate, tail_step, n_per):
    """(S, Z, J) maximax and (S, Z, J) free-decay envelope at each oscillator's window end."""
    t, owner, starts, counts = _grid(response, period_d, t_end, decay_rate, tail_step, n_per)
    n_r = poles.shape[-1]
    p2c = p**2 * c  # (J,)
    duration = response.duration_s
    # coefficients: μ (S, J, Z) on G(p), Λ = γ κ (S, J, Z, R) on G(s_r)
    if n_r:
        d1 = poles[:, None, :] - p[None, :, None]  # (S, J, R)
        d2 = poles[:, None, :] - np.conj(p)[None, :, None]
        kappa = -p2c[None, :, None] / d1 - np.conj(p2c)[None, :, None] / d2
        inner = (gamma[:, None, :, :] / (2 * d1[:, :, None, :])
                 + np.conj(gamma)[:, None, :, :] / (2 * (np.conj(poles)[:, None, None, :] - p[None, :, None, None])))
        mu = -2 * p2c[None, :, None] * (delta[:, None, :] - inner.sum(axis=-1))
        lam = gamma[:, None, :, :] * kappa[:, :, None, :]
    else:
        kappa = np.zeros((poles.shape[0], p.size, 0), dtype=complex)
        mu = -2 * p2c[None, :, None] * delta[:, None, :]
        lam = np.zeros(mu.shape + (0,), dtype=complex)
    # samples
    k, tau = response.locate(t)
    (g_p,) = response.propagate(p[owner], states_p[k, owner], k, tau)
    mu_o = mu[:, owner, :]  # (S, N, Z)
    values = mu_o.real * g_p.real[None, :, None] - mu_o.imag * g_p.imag[None, :, None]
    if n_r:
        (g_s,) = response.at(poles, states, t)  # (S, N, R)
        hh = np.concatenate([(kappa[:, owner, :] * g_s).real, -(kappa[:, owner, :] * g_s).imag], axis=-1)
        values += hh @ np.swapaxes(np.concatenate([gamma.real, gamma.imag], axis=-1), -1, -2)
    mag = np.abs(values)
    top = np.maximum.reduceat(mag, starts, axis=1)  # (S, J, Z)
    index = np.where(mag == top[:, owner, :], np.arange(t.size)[None, :, None], t.size)
    arg = np.minimum.reduceat(index, starts, axis=1)  # (S, J, Z)
    first, last = starts[None, :, None], (starts + counts - 1)[None, :, None]
    t_mid, t_lo, t_hi = t[arg], t[np.maximum(arg - 1, first)], t[np.minimum(arg + 1, last)]
    v_mid = np.take_along_axis(values, arg, axis=1)
    sign = np.where(v_mid < 0, -1.0, 1.0)
    # exact refinement: signals with the poles [p_j, s_1..s_R]
    s_count, j_count = poles.shape[0], p.size
    poles7 = np.concatenate([np.broadcast_to(p[None, :, None], (s_count, j_count, 1)),
                             np.broadcast_to(poles[:, None, :], (s_count, j_count, n_r))], axis=-1)
    k1 = states_p.shape[0]
    states7 = np.concatenate([np.broadcast_to(states_p.T[None, :, :, None], (s_count, j_count, k1, 1)),
                              np.broadcast_to(states[:, None, :, :], (s_count, j_count, k1, n_r))], axis=-1)
    gamma7 = np.concatenate([mu[..., None], lam], axis=-1)
    signals = LinearSignals(response, poles7, states7, gamma7, np.zeros(mu.shape))
    _, v = refine_extrema(signals, t_lo, t_mid, t_hi, v_mid, sign)
    value = np.abs(v)  # (S, J, Z)
    # envelope of the free decay after each window end
    dt = t_end - duration
    env = np.abs(mu * (states_p[-1] * np.exp(p * dt))[None, :, None])
    if n_r:
        g_end = states[:, -1, None, :] * np.exp(poles[:, None, :] * dt[None, :, None])  # (S, J, R)
        env = env + np.abs(lam * g_end[:, :, None, :]).sum(axis=-1)
    return np.swapaxes(value, 1, 2), np.swapaxes(env, 1, 2)


def shock_spectra(parts, cases, frequencies_hz, q, s_count, n_points, batch, stable):
    """The :class:`~isolab.core.shock.ShockSpectrum` of :func:`~isolab.core.shock.shock_response` runs."""
    from .shock import ShockSpectrum

    f = check_srs_settings(frequencies_hz, q)
    inputs = {}
    out = np.zeros((s_count, len(cases), 3 * n_points, f.size))
    for pulse, idx, axes, members, run, window_s, tail_step in parts:
        if pulse not in inputs:
            inputs[pulse] = pulse_spectrum(pulse, f, q)
        n_out = run.gamma.shape[1] // len(axes)
        rows = np.concatenate([a * n_out + np.arange(3 * n_points) for a in range(len(axes))])
        spec = response_spectrum(run.response, run.poles, run.states, run.gamma[:, rows], run.delta[:, rows], f, q,
                                 window_s, tail_step)
        for i in idx:
            a = axes.index(cases[i].axis)
            out[members, i] = spec[:, a * 3 * n_points:(a + 1) * 3 * n_points]
    out[~stable] = np.inf
    return ShockSpectrum(
        frequencies_hz=f,
        q=float(q),
        input_g=np.array([inputs[c.pulse] for c in cases]),
        acceleration_g=out.reshape(batch + (len(cases), n_points, 3, f.size)),
    )
