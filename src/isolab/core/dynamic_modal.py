"""Modes of isolators whose stiffness depends on frequency: self-consistent frequencies.

Mode r of a frequency-dependent mount vibrates at the frequency where the storage
stiffness ``K'(f) = Σ_i ρ_i(f) K_i`` puts it:

.. math::

    \\omega_r^2 = \\lambda_r\\bigl(K'(f_r), M\\bigr), \\qquad f_r = \\omega_r / 2\\pi

(``λ_r`` the r-th eigenvalue, ascending). In ``u = ln ω²`` this is the fixed point
``u = g_r(u) = ln λ_r(K'(e^{u/2}/2π))``. Because ``ρ_min K_s ≤ K'(f) ≤ ρ_max K_s`` for
every f, the root lies in ``[ln ρ_min λ_r^s, ln ρ_max λ_r^s]`` (``λ^s`` of the static
stiffness ``K_s``); and as every table rises slower than ``f²``
(:data:`~isolab.core.isolator_types.MAX_STORAGE_SLOPE`) ``g_r' < 1``, so the root is
unique. It is found by a safeguarded secant iteration inside that bracket (fixed-point
steps where the secant leaves it, bisection where neither makes progress), batched
over modes and batch members, to ``|u − g_r(u)| ≤ 1e-13`` (1e-13 relative in f).

When every isolator has the same ratio curve, ``K'(f) = ρ(f) K_s``: the static shapes
stay exact and ``λ_r = ρ(f) λ_r^s`` needs no eigenvalue solve per iteration.

Each mode's shape is the mass-normalised eigenvector of ``K'(f_r)`` and its loss factor
``η_r = φ_r^T K''(f_r) φ_r / φ_r^T K'(f_r) φ_r`` with ``K'' = Σ_i ρ_i η_i s_i K_i``: the
damping of that mode near its own resonance (the resolving frequency grid, and the
modal damping ``ζ_r = η_r / 2`` of a shock analysis, use it). Shapes at different
frequencies are not exactly orthogonal through one stiffness matrix; the direct
frequency-response solve (:mod:`isolab.core.direct_response`) does not use them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ModelError
from .frequency_dependence import FrequencyDependence
from .modal import RIGID_BODY_TOLERANCE, ModalResult, modal_analysis

__all__ = ["DynamicModalResult", "self_consistent_modal", "modal_loss_factors", "SELF_CONSISTENCY_TOLERANCE"]

#: the iteration stops when |ln ω² − ln λ_r(K'(f))| is below this (relative 5e-14 in f)
SELF_CONSISTENCY_TOLERANCE = 1e-13

_MAX_ITERATIONS = 200


@dataclass(frozen=True)
class DynamicModalResult(ModalResult):
    """Modes with frequency-dependent isolators (leading batch axes ``...``).

    The :class:`ModalResult` fields hold the self-consistent modes: ``eigenvalues``
    ``ω_r² = λ_r(K'(f_r))``, ``frequencies_hz`` f_r, ``shapes`` (mode r from
    ``K'(f_r)``), their kinetic-energy fractions; ``stable`` is that of the static
    stiffness (``K'(f) ≥ ρ_min K_s``: stable at every frequency exactly when the static
    stiffness is).

    Attributes
    ----------
    static_stiffness : ModalResult — modes of the static stiffness at the temperature
    loss_factor : (..., 6) — modal loss factor of each mode at its own frequency [-]
    iterations : int — iterations the slowest mode needed
    """

    static_stiffness: ModalResult
    loss_factor: np.ndarray
    iterations: int

    @property
    def static_stiffness_frequencies_hz(self) -> np.ndarray:
        """(..., 6) natural frequencies with the static stiffness [Hz] (SPEC §8, reported beside)."""
        return self.static_stiffness.frequencies_hz


def _reduce(l_inv, k):
    a = l_inv @ k @ np.swapaxes(l_inv, -1, -2)
    return 0.5 * (a + np.swapaxes(a, -1, -2))


def _frequency_hz(u):
    return np.exp(0.5 * u) / (2 * np.pi)


def self_consistent_modal(mass, isolator_matrices, dependence: FrequencyDependence, loss_factor,
                          static: ModalResult | None = None) -> DynamicModalResult:
    """Self-consistent modes of a (batched) frequency-dependent mount system.

    Parameters
    ----------
    mass : (6, 6) — mass matrix [kg, kg·m²]
    isolator_matrices : (..., n, 6, 6) — static stiffness of each isolator
        (:func:`~isolab.core.direct_response.isolator_matrices`)
    dependence : FrequencyDependence — the isolators' tables
    loss_factor : (..., n) — loss-factor scale of each isolator [-]
    static : ModalResult, optional — modes of the static stiffness ``Σ K_i`` if known
    """
    m = np.asarray(mass, dtype=float)
    k_i = np.asarray(isolator_matrices, dtype=float)
    if static is None:
        static = modal_analysis(m, k_i.sum(axis=-3))
    l_inv = np.linalg.inv(np.linalg.cholesky(m))
    lam_s = static.eigenvalues  # (..., 6)
    batch = lam_s.shape[:-1]
    scale = np.maximum(np.abs(lam_s[..., -1:]), np.finfo(float).tiny)
    active = np.isfinite(lam_s) & (lam_s > RIGID_BODY_TOLERANCE * scale)  # rigid modes stay at 0 Hz
    lo_ratio, hi_ratio = dependence.ratio_bounds()  # (..., n)
    rho_lo = np.broadcast_to(lo_ratio.min(axis=-1)[..., None], batch + (6,))
    rho_hi = np.broadcast_to(hi_ratio.max(axis=-1)[..., None], batch + (6,))
    common = dependence.common_ratio
    safe_lam = np.where(active, lam_s, 1.0)

    def g(u):  # ln λ_r(K'(f_r)) for every mode r at its own u_r, (..., 6)
        rho = dependence.stiffness_ratio_at(_frequency_hz(u)[..., None, :])  # (..., n, 6)
        if common:
            return np.log(rho[..., 0, :]) + np.log(safe_lam)
        kp = np.einsum("...ir,...ijk->...rjk", rho, k_i)  # (..., 6 modes, 6, 6)
        a = _reduce(l_inv, kp)
        a = np.where(active[..., None, None], a, np.eye(6))
        lam = np.linalg.eigvalsh(a)  # (..., 6 modes, 6 eigenvalues)
        lam_r = np.diagonal(lam, axis1=-2, axis2=-1)
        return np.log(np.maximum(lam_r, np.finfo(float).tiny))

    with np.errstate(all="ignore"):
        u, iterations = _solve_fixed_point(g, active, np.log(rho_lo * safe_lam), np.log(rho_hi * safe_lam),
                                           np.log(safe_lam))
        f_r = _frequency_hz(np.where(active, u, 0.0))[..., None, :]
        rho, shape = dependence.ratio_and_loss_shape(f_r)  # (..., n, 6)
        if common:
            lam = np.where(active, rho[..., 0, :] * lam_s, 0.0)
            phi = static.shapes
        else:
            kp = np.einsum("...ir,...ijk->...rjk", rho, k_i)
            a = np.where(active[..., None, None], _reduce(l_inv, kp), np.eye(6))
            lam_all, y = np.linalg.eigh(a)  # (..., 6 modes, 6), (..., 6 modes, 6, 6)
            lam = np.where(active, np.diagonal(lam_all, axis1=-2, axis2=-1), 0.0)
            # eigenvector r of the matrix of mode r, as column r
            phi = np.swapaxes(l_inv, -1, -2) @ np.diagonal(y, axis1=-3, axis2=-1)
            phi = _fix_signs(np.where(active[..., None, :], phi, static.shapes))
        freq = np.sqrt(np.maximum(lam, 0.0)) / (2 * np.pi)
        eta = modal_loss_factors(phi, k_i, loss_factor, rho, shape)
    return DynamicModalResult(
        eigenvalues=np.where(active, lam, lam_s),
        frequencies_hz=np.where(active, freq, static.frequencies_hz),
        shapes=phi,
        stable=static.stable,
        mass=m,
        static_stiffness=static,
        loss_factor=eta,
        iterations=iterations,
    )


def _solve_fixed_point(g, active, lo, hi, start):
    """Root of ``h(u) = g(u) − u`` (decreasing) in [lo, hi] for every entry; returns (u, iterations).

    Secant steps while they stay inside the bracket and at least halve the residual,
    else a fixed-point step ``u + h`` inside the bracket, else bisection.
    """
    tol = SELF_CONSISTENCY_TOLERANCE
    lo = np.where(active, lo, 0.0)
    hi = np.where(active, hi, 0.0)
    x0 = np.clip(np.where(active, start, 0.0), lo, hi)
    h0 = g(x0) - x0
    lo, hi = _narrow(lo, hi, x0, h0)
    done = ~active | (np.abs(h0) <= tol)
    result = np.where(done, x0, 0.0)
    # where the bracket is already tiny (a constant ratio) any point of it is the root
    tiny = ~done & (hi - lo <= tol)
    result = np.where(tiny, 0.5 * (lo + hi), result)
    done |= tiny
    x1 = np.clip(x0 + h0, lo, hi)  # the plain fixed-point step
    iterations = 1
    while not np.all(done):
        if iterations >= _MAX_ITERATIONS:
            raise ModelError(
                "isolator types: the self-consistent natural frequencies did not converge in "
                f"{_MAX_ITERATIONS} iterations; check the stiffness-ratio tables"
            )
        h1 = g(x1) - x1
        iterations += 1
        lo, hi = _narrow(lo, hi, x1, h1)
        mid = 0.5 * (lo + hi)
        hit = ~done & (np.abs(h1) <= tol)
        closed = ~done & ~hit & (hi - lo <= tol)
        result = np.where(hit, x1, np.where(closed, mid, result))
        done |= hit | closed
        secant = x1 - h1 * (x1 - x0) / (h1 - h0)
        fixed = x1 + h1
        x2 = np.where((secant > lo) & (secant < hi), secant, np.where((fixed > lo) & (fixed < hi), fixed, mid))
        x2 = np.where(np.abs(h1) > 0.5 * np.abs(h0), mid, x2)  # no progress: bisect
        x0, h0, x1 = x1, h1, np.where(done, x1, x2)
    return result, iterations


def _narrow(lo, hi, x, h):
    """Shrink the bracket [lo, hi] of the root of the decreasing residual h with a new point."""
    return np.where(h > 0, np.maximum(lo, x), lo), np.where(h < 0, np.minimum(hi, x), hi)


def _fix_signs(phi):
    idx = np.argmax(np.abs(phi), axis=-2)[..., None, :]
    sign = np.sign(np.take_along_axis(phi, idx, axis=-2))
    return phi * np.where(sign == 0, 1.0, sign)


def modal_loss_factors(shapes, isolator_matrices, loss_factor, stiffness_ratio=None, loss_shape=None) -> np.ndarray:
    """Loss factor of each mode, ``η_r = φ_r^T K'' φ_r / φ_r^T K' φ_r``, (..., 6) [-].

    Parameters
    ----------
    shapes : (..., 6, 6) — mode shapes, one per column
    isolator_matrices : (..., n, 6, 6) — static stiffness of each isolator
    loss_factor : (..., n) — loss factor (scale) of each isolator [-]
    stiffness_ratio, loss_shape : (..., n, 6), optional — each isolator's ratio and loss
        shape at each mode's frequency (:class:`FrequencyDependence`); 1 when omitted, which
        gives the modal loss factor of constant isolators, ``φ_r^T K_η φ_r / φ_r^T K φ_r``
    """
    phi = np.asarray(shapes, dtype=float)
    e = np.einsum("...jr,...ijk,...kr->...ir", phi, np.asarray(isolator_matrices, dtype=float), phi)  # (..., n, 6)
    rho = 1.0 if stiffness_ratio is None else stiffness_ratio
    s = 1.0 if loss_shape is None else loss_shape
    storage = (rho * e).sum(axis=-2)
    loss = (rho * s * np.asarray(loss_factor, dtype=float)[..., None] * e).sum(axis=-2)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(storage > 0, loss / np.where(storage > 0, storage, 1.0), 0.0)
