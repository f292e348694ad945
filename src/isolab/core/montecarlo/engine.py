"""The fast batched random response of the Monte Carlo samples, and the dynamic isolator deflections."""

from __future__ import annotations

import threading
from dataclasses import replace

import numpy as np

from ..analysis import MountModel
from ..excitation import HarmonicExcitation, RandomExcitation
from ..model import STANDARD_GRAVITY
from ..psd import quadrature_weights
from ..random_response import RandomResult

__all__ = ["batch_random_response"]

#: samples x frequencies per block of the partial fractions (:func:`_power_batch`): a block's
#: (samples, 12, F) work array, ~0.8 MB, stays in the cache (twice as fast as the whole batch)
_BLOCK_VALUES = 8192


def _power_batch(model: MountModel, points_m, excitation: RandomExcitation, f, work=None, isolator_modal=None,
                 w_isolator=None, rms_weights=None):
    """(B, 3P, F) response power per unit input level, ``diag(T S_in T^H) / S``, by partial fractions;
    with ``rms_weights`` (F, W) only its quadratures ``power @ rms_weights`` (B, 3P, W), without
    forming the power (what an RMS value needs: ``Σ_f w_f g(f)`` per pole, then the weights).

    With ``isolator_modal`` (B, n, 3, 6) (``ModalReceptance.point_modal`` at the isolators) and
    ``w_isolator`` (F,) (see :func:`_quadrature`) it also returns the (B, 3n) mean-square relative deflections
    across the isolators [m²], else None.

    With the modal receptance ``y_j(ω) = Σ_r M_rj g_r``, ``g_r = 1/(μ_r − ω²)`` and
    ``g_r ḡ_s = (g_r − ḡ_s) / (μ̄_s − μ_r)``, the diagonal of ``T S_in T^H`` per unit
    input level is

    .. math::

        \\sum_j |y_j|^2 = 2\\,\\mathrm{Re} \\sum_r c_r g_r(\\omega), \\qquad
        c_r = L_r \\sum_s \\bar L_s \\frac{C_{rs}}{\\bar\\mu_s - \\mu_r}, \\quad
        C_{rs} = \\sum_j R_{rj} \\bar R_{sj}

    (``C = r r^H`` with ``r = Σ_j R_j`` for coherent axes): per sample one real
    (3P × 12)·(12 × F) product instead of complex sums over the grid. For RMS values only
    (``rms_weights``) not even that: :func:`_quadratures_batch` sums the partial fractions
    against the weights directly.

    Isolator deflections: the rigid body follows a static base, ``T(0) = Σ_r L_r R_r / μ_r = I``,
    so ``T(ω) − I = ω² Σ_r (L_r / μ_r) R_r g_r`` (no cancellation at low frequency) and
    ``|T − I|²`` is the same form with ``L_r / μ_r`` and a factor ω⁴ that goes into the
    quadrature weights. Only the RMS is needed: ``Σ_f w_f |T − I|²`` is the weights times
    ``Σ_f g(f) w_f``, one (12 × F)·(F) product per sample.
    """
    rec = model.modal_receptance
    mu = rec.poles  # (B, 6)
    lp = rec.point_modal(points_m)  # (B, P, 3, 6)
    cols = np.flatnonzero(excitation.mask)
    right = rec.modal_right[..., :, cols]  # (B, 6, J)
    if excitation.correlation == "coherent":
        right = right.sum(axis=-1, keepdims=True)
    h = np.matmul(right, np.swapaxes(right.conj(), -1, -2)) / (mu.conj()[..., None, :] - mu[..., :, None])
    h_t = np.ascontiguousarray(np.swapaxes(h, -1, -2))  # a product with a transposed view is slower
    b = mu.shape[0]
    # g = 1/(α − ω² + iβ) with t = (α − ω²)/β and q = 1/(1 + t²): g = (t q − i q)/β, and
    # 2 Re(c g) = (2 c.re/β) t q + (2 c.im/β) q; the 1/β goes into the weights
    inv_beta = 1.0 / mu.imag  # (B, 6), > 0 (damped poles)
    inv_beta2 = np.tile(inv_beta, 2)[:, None, :]

    def weights_of(left):  # (B, K, 12) weights of the power at the rows of ``left`` (B, P, 3, 6)
        c = (left * np.matmul(left.conj(), h_t[:, None])).reshape(b, -1, 6)
        return np.concatenate([2.0 * c.real, 2.0 * c.imag], axis=-1) * inv_beta2

    weights = weights_of(lp)
    k = weights.shape[1]
    w2 = (2 * np.pi * f) ** 2
    base = np.stack([np.ones_like(w2), w2])  # (2, F)
    # t = α/β − ω²/β as one small product per sample: (6 × 2)·(2 × F)
    coef = np.stack([mu.real * inv_beta, -inv_beta], axis=-1)  # (B, 6, 2)
    work = {} if work is None else work
    # the batch in blocks whose (block, 12, F) work array stays in the cache: the element-wise
    # passes are memory-bound over the whole batch (twice the time); per sample the same products
    size = max(1, min(b, _BLOCK_VALUES // f.size))
    if rms_weights is not None:
        power, gw = _quadratures_batch(coef, base, rms_weights, w_isolator if isolator_modal is not None else None,
                                       work, size)
        power = np.matmul(weights, power)  # (B, K, W)
    else:
        power = _buffer(work, "power", (b, k, f.size))
        gw = None if isolator_modal is None else np.empty((b, 12))  # Σ_f g(f) w_f of the isolator deflections
        t = _buffer(work, "t", (size, 6, f.size))
        g = _buffer(work, "g", (size, 12, f.size))
        for start in range(0, b, size):
            stop = min(b, start + size)
            n = stop - start
            tb, gb = t[:n], g[:n]
            tq, q = gb[:, :6], gb[:, 6:]
            np.matmul(coef[start:stop], base, out=tb)
            np.multiply(tb, tb, out=q)
            q += 1.0
            np.divide(1.0, q, out=q)
            np.multiply(tb, q, out=tq)
            np.matmul(weights[start:stop], gb, out=power[start:stop])
            if gw is not None:
                np.matmul(gb, w_isolator, out=gw[start:stop])
    if gw is None:  # no isolator deflections asked
        return power, None
    li = isolator_modal.reshape(b, -1, 6) / mu[:, None, :]  # (B, 3n, 6): L_r / μ_r
    c = li * np.matmul(li.conj(), h_t)
    wi = np.concatenate([2.0 * c.real, 2.0 * c.imag], axis=-1) * inv_beta2  # (B, 3n, 12)
    ms = np.matmul(wi, gw[..., None])[..., 0]  # (B, 3n)
    return power, ms


#: the expanded ``1 + t²`` of :func:`_quadratures_batch` where every |Re μ / Im μ| is at most this (modal loss
#: factors above ~0.03): its error at a resonance is then below ~1000 u ≈ 2e-13 relative
_EXPANDED_RATIO_MAX = 30.0


def _quadratures_batch(coef, base, rms_weights, w_isolator, work, size):
    """The quadratures of the partial fractions ``g = (t q, q)``, ``q = 1/(1 + t²)``, ``t = coef · base``,
    for a batch: ``Σ_f g(f) w_f`` (B, 12, W) for the columns of ``rms_weights`` (F, W) and, with ``w_isolator``
    (F,), (B, 12) for it (else None).

    ``t = a − b ω²`` is linear in ω², so ``Σ_f w_f t_f q_f = a Σ_f w_f q_f − b Σ_f w_f ω_f² q_f``: only q is
    formed (one or three element-wise passes over (6, F) per sample, not five over (12, F)), and one
    product of all the samples' q (6B × F) with the weights and the weights times ω² (F × 2W) gives
    every sum.
    """
    b, f = coef.shape[0], base.shape[1]
    wq = rms_weights if w_isolator is None else np.column_stack([rms_weights, w_isolator])  # (F, W')
    wq = np.concatenate([wq, wq * base[1][:, None]], axis=1)  # (F, 2W'): w and w ω²
    half = wq.shape[1] // 2
    sums = np.empty((b, 6, wq.shape[1]))
    q = _buffer(work, "q", (size, 6, f))
    # 1 + t² = (1 + a²) + 2 a c ω² + c² ω⁴ (t = a + c ω²) is one product, but it cancels to ~1 at a
    # resonance, with an error of ~a² u: taken where a = Re μ / Im μ (~1 / the modal loss factor) is
    # small enough, else t is formed and squared
    a, c = coef[..., :1], coef[..., 1:]  # (B, 6, 1): t = a + c ω², c = −b
    expanded = np.max(np.abs(a)) <= _EXPANDED_RATIO_MAX
    if expanded:
        factors, powers = np.concatenate([1.0 + a * a, 2.0 * a * c, c * c], axis=-1), np.vstack([base, base[1] ** 2])
    else:
        factors, powers = coef, base  # (B, 6, K) · (K, F): 1 + t² with powers 1, ω², ω⁴, or t
    k = factors.shape[-1]
    for start in range(0, b, size):
        stop = min(b, start + size)
        qb = q[: stop - start]
        np.matmul(factors[start:stop].reshape(-1, k), powers, out=qb.reshape(-1, f))  # 1 + t², or t
        if not expanded:
            np.multiply(qb, qb, out=qb)
            qb += 1.0
        np.divide(1.0, qb, out=qb)
        np.matmul(qb.reshape(-1, f), wq, out=sums[start:stop].reshape(-1, wq.shape[1]))
    s0, s1 = sums[..., :half], sums[..., half:]
    g = np.concatenate([a * s0 + c * s1, s0], axis=1)  # (B, 12, W')
    w = rms_weights.shape[1]
    return g[..., :w], (None if w_isolator is None else g[..., w])


def _buffer(work: dict, name: str, shape) -> np.ndarray:
    """A work array reused from batch to batch (fresh large arrays cost page faults)."""
    arr = work.get(name)
    if arr is None or arr.shape != tuple(shape):
        arr = work[name] = np.empty(shape)
    return arr


_THREAD = threading.local()


def _thread_work() -> dict:
    """This thread's work arrays (:func:`_buffer`) for callers without their own: the optimizer's
    population chunks of one shape, batch after batch, on the GUI's or the cluster's threads."""
    work = getattr(_THREAD, "work", None)
    if work is None:
        work = _THREAD.work = {}
    return work


def _quadrature(excitation, f):
    """(F, 2) weights of the mean-square acceleration [g²] and displacement [m²] per unit |T|², S(f), and
    (F,) weights of the mean-square isolator deflection [m²] per unit ``|T − I|² / ω⁴``.

    The core's quadrature: exact for the log-log input times |T|² (or |T − I|²) linear
    between grid points, as in :func:`~isolab.core.random_response.random_response`.
    """
    s = excitation.psd(f)
    w = np.stack([quadrature_weights(f, s),
                  quadrature_weights(f, s, extra_power=-4.0) * (STANDARD_GRAVITY / (2 * np.pi) ** 2) ** 2], axis=1)
    return w, s, w[:, 1] * (2 * np.pi * f) ** 4


class _RandomBatch:
    """Random results of a batch: |T|² per unit input (B, 3P, F), RMS values, PSDs on demand;
    ``isolator_deflection_rms_m`` (B, n, 3) when the isolators' mean squares (B, 3n) are given.
    Without the power (``power_kf`` None) the mean squares ``ms`` (B, 3P, 2) give the RMS values only."""

    def __init__(self, excitation, f, power_kf, quadrature=None, isolator_ms=None, ms=None):
        self.excitation, self.f, self.power_kf = excitation, f, power_kf
        w, self.s, _ = _quadrature(excitation, f) if quadrature is None else quadrature
        if ms is None:
            ms = np.matmul(power_kf, w)  # (B, K, 2)
        b, k, _ = ms.shape
        np.maximum(ms, 0.0, out=ms)
        self.acceleration_grms = np.sqrt(ms[..., 0]).reshape(b, k // 3, 3)
        self.displacement_rms_m = np.sqrt(ms[..., 1]).reshape(b, k // 3, 3)
        self.isolator_deflection_rms_m = (None if isolator_ms is None
                                          else np.sqrt(np.maximum(isolator_ms, 0.0)).reshape(b, -1, 3))

    @property
    def power(self) -> np.ndarray:
        """(B, F, P, 3) view."""
        if self.power_kf is None:
            raise ValueError("this batch kept its RMS values only (no power per frequency)")
        b, k, f = self.power_kf.shape
        return np.swapaxes(self.power_kf, 1, 2).reshape(b, f, k // 3, 3)

    def result(self, with_psd=True) -> RandomResult:
        """A core RandomResult (no isolator quantities; PSDs only when asked)."""
        b = self.acceleration_grms.shape[0]
        if with_psd:
            power = self.power
            acc = power * self.s[:, None, None]
        else:
            acc = np.zeros((self.acceleration_grms.shape[0], 0) + self.acceleration_grms.shape[1:])
        to_disp = (STANDARD_GRAVITY / (2 * np.pi * self.f) ** 2) ** 2
        empty = np.zeros((b, 0, 3))
        return RandomResult(
            frequencies_hz=self.f,
            input_psd_g2_per_hz=self.s,
            input_grms=self.excitation.psd.grms(),
            excited_axes=self.excitation.mask,
            acceleration_psd_g2_per_hz=acc,
            displacement_psd_m2_per_hz=acc * to_disp[:, None, None] if with_psd else acc,
            acceleration_grms=self.acceleration_grms,
            displacement_rms_m=self.displacement_rms_m,
            isolator_deflection_rms_m=empty,
            isolator_deflection_local_rms_m=empty,
            isolator_force_rms_n=empty,
        )


def _random(model, points_m, excitation, f, quadrature=None, work=None, isolator_modal=None,
            isolators=None, rms_only=False) -> _RandomBatch:
    """Random response of a batch; with ``isolator_modal`` (``ModalReceptance.point_modal`` at the
    isolators) also the RMS isolator deflections (with frequency-dependent isolators: ``isolators=True``; the
    direct solve per frequency of :class:`~isolab.core.direct_response.DirectReceptance`).
    ``rms_only``: the partial fractions keep the RMS values only (no power per frequency)."""
    quadrature = _quadrature(excitation, f) if quadrature is None else quadrature
    isolators = (isolator_modal is not None) if isolators is None else bool(isolators)
    if model.direct is not None:
        power, ms = model.direct.random_power(points_m, excitation, f, isolators, weights=quadrature[0][:, 1],
                                              deflection_only=True)
        b = power.shape[0]
        power = np.ascontiguousarray(np.swapaxes(power.reshape(b, f.size, -1), 1, 2))  # (B, 3P, F)
        return _RandomBatch(excitation, f, power, quadrature, None if ms is None else ms[0].reshape(b, -1))
    # the partial fractions need damped poles (Im μ > 0 for every mode); with a
    # (nearly) undamped mode use the transmissibility directly
    mu = model.modal_receptance.poles
    if np.all(mu.imag > 1e-6 * np.abs(mu)):
        if rms_only:
            ms, iso_ms = _power_batch(model, points_m, excitation, f, work, isolator_modal, quadrature[2],
                                      rms_weights=quadrature[0])
            return _RandomBatch(excitation, f, None, quadrature, iso_ms, ms=ms)
        power, iso_ms = _power_batch(model, points_m, excitation, f, work, isolator_modal, quadrature[2])
    else:
        cols = np.flatnonzero(excitation.mask)

        def power_of(t):  # (B, F, P, 3, 3) -> (B, F, P, 3) power per unit input level
            t = t[..., cols]
            if excitation.correlation == "coherent":
                t = t.sum(axis=-1, keepdims=True)
            return (t.real**2 + t.imag**2).sum(axis=-1)

        power = power_of(model.transmissibility(points_m, f))
        power = np.ascontiguousarray(np.swapaxes(power.reshape(power.shape[0], f.size, -1), 1, 2))
        iso_ms = None
        if isolators:
            rel = power_of(model.modal_receptance.relative_transmissibility(model.arrays.positions_m, f))  # (B, F, n, 3)
            iso_ms = np.einsum("bfni,f->bni", rel, quadrature[0][:, 1]).reshape(rel.shape[0], -1)
    return _RandomBatch(excitation, f, power, quadrature, iso_ms)


# --------------------------------------------------------------------------- isolator deflections


def _harmonic_deflection(model: MountModel, isolator_modal, excitation: HarmonicExcitation) -> np.ndarray:
    """(B, T, n, 3) amplitude of the relative displacement across each isolator [m].

    :func:`~isolab.core.harmonic.harmonic_response`'s ``isolator_deflection_m``,
    ``|(T_{a_i} − I) A e| g0 / ω²``, without the local axes and forces it also computes.
    """
    rec = model.modal_receptance
    f = excitation.frequencies_hz
    base = excitation.amplitudes_g[:, None] * excitation.mask  # (T, 3) [g]
    gr = rec.modal_factor(f) * np.einsum("...rj,tj->...tr", rec.modal_right, base)  # (B, T, 6)
    b = gr.shape[0]
    y = np.matmul(isolator_modal.reshape(b, -1, 6), np.swapaxes(gr, -1, -2))  # (B, 3n, T)
    y = np.swapaxes(y, -1, -2).reshape(b, f.size, -1, 3) - base[:, None, :]
    return np.abs(y) * (STANDARD_GRAVITY / (2 * np.pi * f) ** 2)[:, None, None]


def _nominal_psd(arrays, points, random, grid):
    """(F, P, 3) acceleration PSD of the nominal design on the common grid [g²/Hz]."""
    one = replace(arrays, positions_m=arrays.positions_m[None], stiffness_n_per_m=arrays.stiffness_n_per_m[None],
                  loss_factor=arrays.loss_factor[None], orientation_rad=arrays.orientation_rad[None])
    power = _random(MountModel.build(one), points[None], random, grid).power[0]
    return np.maximum(power, 0.0) * random.psd(grid)[:, None, None]


def batch_random_response(model: MountModel, points_m, excitation: RandomExcitation, frequencies_hz,
                          with_psd: bool = False) -> RandomResult:
    """The random response of a flat batch (B, ...) of constant-isolator systems by the fast partial
    fractions of :func:`_power_batch` (the Monte Carlo engine): RMS values (PSDs only ``with_psd``),
    no isolator quantities. ``points_m`` (P, 3) or (B, P, 3) [m]; ``frequencies_hz`` the grid (F,)."""
    f = np.asarray(frequencies_hz, dtype=float)
    work = _thread_work()
    return _random(model, points_m, excitation, f, _reused_quadrature(work, excitation, f), work,
                   rms_only=not with_psd).result(with_psd=with_psd)


def _reused_quadrature(work: dict, excitation: RandomExcitation, f) -> tuple:
    """:func:`_quadrature` of the (frozen) excitation on the grid f, kept in ``work`` for the next batch on
    the same grid (the optimizer's population chunks share one grid)."""
    kept = work.get("quadrature")
    if kept is not None and kept[0] is excitation and np.array_equal(kept[1], f):
        return kept[2]
    quadrature = _quadrature(excitation, f)
    work["quadrature"] = (excitation, f.copy(), quadrature)
    return quadrature
