"""Batched eigen-decomposition of nearly diagonal complex symmetric matrices.

The modal dynamic stiffness of a hysteretically damped mount, ``D = Λ + i Φ^T K_η Φ``
(:mod:`~isolab.core.frequency_response`), is complex *symmetric* (``D^T = D``, not
Hermitian) and, in the basis of the real modes, close to diagonal: its off-diagonal
part comes only from loss factors that differ between the isolators. Its eigenvectors
can be normalised ``X^T X = I`` (the bilinear, not the Hermitian, product) so that
``X^{-1} = X^T``.

Starting from the second-order perturbation of the diagonal, ``X = I + E + F`` with
``E_kj = d_kj / (d_jj − d_kk)`` and ``F_kj = (V E)_kj / (d_jj − d_kk)``, ``F_jj = −½ Σ_k E_kj²``
(V the off-diagonal part; an error of order ``|E|³``: most members then need two steps,
not three), the iterative refinement of Ogita and Aishima (2018, *Japan J.
Indust. Appl. Math.* 35, 1007–1035), written with transposes only and so valid for the
complex symmetric case, converges quadratically when the eigenvalues are apart compared
with the off-diagonal part:

.. math::

    R = I - X^T X, \\quad S = X^T D X, \\quad
    \\tilde\\lambda_i = \\frac{s_{ii}}{1 - r_{ii}}, \\quad
    E_{ij} = \\frac{s_{ij} + \\tilde\\lambda_j r_{ij}}{\\tilde\\lambda_j - \\tilde\\lambda_i}\\ (i \\ne j),
    \\quad E_{ii} = \\frac{r_{ii}}{2}, \\quad X \\leftarrow X (I + E)

— four batched 6×6 products per step instead of a LAPACK ``geev`` and an inverse per
matrix (issue 14: sample × design evaluations per second). A member's last correction ε
certifies it when ``κ (10 ε² + n u)`` is below the accuracy asked (:func:`_certified`); the
others are checked on their residual and ``X^T X``. Members whose eigenvalues are too close
for the refinement (a correction larger than :data:`_CORRECTION_LIMIT`), that do not
converge, or that fail the check, are decomposed by ``numpy.linalg.eig`` instead, so that
every member meets the same accuracy.
"""

from __future__ import annotations

import numpy as np

__all__ = ["eig_nearly_diagonal_symmetric"]

#: a member whose correction E exceeds this in any entry has eigenvalues too close for the refinement
_CORRECTION_LIMIT = 0.25
#: a correction below this is the last: it leaves an error of order its square, ~1e-14 (quadratic convergence)
_CONVERGED = 1e-7
#: at most this many refinement steps
_MAX_STEPS = 8
#: accepted relative residual ``‖D X − X diag(μ)‖ / ‖D‖`` and ``‖X^T X − I‖``
_RESIDUAL_LIMIT = 1e-12


def eig_nearly_diagonal_symmetric(d):
    """Eigenvalues and eigenvectors of complex symmetric matrices close to diagonal.

    Parameters
    ----------
    d : (..., n, n) complex symmetric matrices

    Returns
    -------
    mu : (..., n) complex eigenvalues; by the refinement in the order of the diagonal
        they grew from
    x : (..., n, n) eigenvectors (columns), ``d x = x diag(mu)``
    x_inv : (..., n, n) the inverse of ``x`` (``x^T`` where the refinement converged)
    general : (...) bool — members decomposed by ``numpy.linalg.eig`` instead (close
        eigenvalues or no convergence)
    """
    d = np.asarray(d, dtype=complex)
    shape = d.shape
    n = shape[-1]
    d = d.reshape(-1, n, n)
    idx = np.arange(n)
    # the first step from X = I needs no products: R = 0, S = D; it is the first-order
    # perturbation E of the diagonal, and the second order F (Rayleigh–Schrödinger, bilinear
    # normalisation) costs one product: X = I + E + F leaves an error of order |E|³, not |E|²
    mu = np.array(d[:, idx, idx])
    gap = mu[:, None, :] - mu[:, :, None]  # d_j − d_k
    gap[:, idx, idx] = 1.0
    # (nearly) equal diagonal entries give inf/NaN: caught as too close
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        inv_gap = 1.0 / gap
        inv_gap[:, idx, idx] = 0.0
        e = d * inv_gap  # E_kj = d_kj / (d_j − d_k), E_jj = 0
        size = np.abs(e).max(axis=(-1, -2))
        v = np.array(d)
        v[:, idx, idx] = 0.0
        x = (v @ e) * inv_gap  # F_kj = (V E)_kj / (d_j − d_k), V the off-diagonal part
        x[:, idx, idx] = 1.0 - 0.5 * np.einsum("bkj,bkj->bj", e, e)  # F_jj = −½ Σ_k E_kj²
        x += e
    general = ~(size <= _CORRECTION_LIMIT)  # also NaN: eigenvalues too close
    todo = np.flatnonzero(~general & (size > _CONVERGED))  # members still refining
    norm = np.abs(d).max(axis=(-1, -2))
    norm = np.where(norm > 0, norm, 1.0)
    # members whose last correction certifies their accuracy, and their Rayleigh quotients
    certified = np.zeros(d.shape[0], dtype=bool)
    refined_mu = np.array(mu)
    # the members still refining, kept together (gathered again only when some leave)
    xs, ds = _rows(x, todo), _rows(d, todo)
    for _ in range(_MAX_STEPS):
        if todo.size == 0:
            break
        xt = _transposed(xs)
        r = _identity_minus(xt @ xs)
        s = xt @ (ds @ xs)
        lam = s[:, idx, idx] / (1.0 - r[:, idx, idx])
        e = _correction(s, r, lam, idx)
        size = np.abs(e).max(axis=(-1, -2))
        close = ~(size <= _CORRECTION_LIMIT)
        with np.errstate(invalid="ignore", over="ignore"):  # members found too close may hold inf/NaN
            xs = xs + xs @ e
        # a correction of size ε leaves an error of order ε² (quadratic convergence)
        stay = ~close & (size > _CONVERGED)
        if not stay.all():
            done = ~close & ~stay
            if done.any():
                rows = todo[done]
                refined_mu[rows] = lam[done]
                certified[rows] = _certified(size[done], lam[done], norm[rows])
            x[todo[~stay]] = xs[~stay]
            general[todo[close]] = True
            todo, xs, ds = todo[stay], xs[stay], ds[stay]
    if todo.size:
        x[todo] = xs
        general[todo] = True  # did not converge
    xt = _transposed(x)
    # the others' Rayleigh quotients and their check (the members decomposed again below need none)
    check = np.flatnonzero(~certified & ~general)
    if check.size:
        xc, dc = _rows(x, check), _rows(d, check)
        with np.errstate(all="ignore"):  # members given up on may hold inf/NaN: they fail the check
            dx = dc @ xc
            quotient = np.einsum("bij,bij->bj", xc, dx)  # diag(X^T D X)
            dx -= xc * quotient[:, None, :]
            residual = np.abs(dx).max(axis=(-1, -2)) / norm[check]
            ortho = np.abs(_identity_minus(_rows(xt, check) @ xc)).max(axis=(-1, -2))
        refined_mu[check] = quotient
        general[check] |= ~((residual <= _RESIDUAL_LIMIT) & (ortho <= _RESIDUAL_LIMIT))
    mu = np.where(general[:, None], mu, refined_mu)
    x_inv = xt
    rest = np.flatnonzero(general)
    if rest.size:
        mu[rest], x[rest] = np.linalg.eig(d[rest])
        x_inv[rest] = np.linalg.inv(x[rest])
    return mu.reshape(shape[:-1]), x.reshape(shape), x_inv.reshape(shape), general.reshape(shape[:-2])


def _certified(size, lam, norm):
    """Members whose last correction of size ε leaves them certainly within the accuracy asked.

    With ``κ = ‖D‖ / min |λ_i − λ_j|`` the error after the correction is of order ``κ ε²``
    (quadratic convergence) plus the rounding of the correction itself, ``n κ u`` (S and R carry
    ``u ‖D‖``, divided by the gaps; u the unit round-off); a margin of 10 on the first. Their
    Rayleigh quotients before the correction are then exact to the same order. The others are
    checked on their residual.
    """
    n = lam.shape[-1]
    # the real parts' smallest gap bounds the eigenvalues' from below (|λ_i − λ_j| >= |Re λ_i − Re λ_j|):
    # κ from it is an upper bound, and the sort is cheaper than every pair's complex difference
    gap = np.diff(np.sort(lam.real, axis=-1), axis=-1).min(axis=-1)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        kappa = norm / gap
        bound = kappa * (10.0 * size**2 + n * np.finfo(float).eps)
    return bound <= _RESIDUAL_LIMIT


def _identity_minus(p):
    """``I − p`` for a batch p (B, n, n), in place (subtracting a broadcast identity runs loops of n elements)."""
    np.negative(p, out=p)
    p.reshape(p.shape[0], -1)[:, :: p.shape[-1] + 1] += 1.0
    return p


def _transposed(a):
    """The transposes of a batch (B, n, n), contiguous: a product with a transposed view takes twice as
    long as the copy and a product with a contiguous one together."""
    return np.ascontiguousarray(np.swapaxes(a, -1, -2))


def _rows(a, rows):
    """``a[rows]``, without a copy when ``rows`` are all of them (the common case: every member refines)."""
    return a if rows.size == a.shape[0] else a[rows]


def _correction(s, r, lam, idx):
    """The refinement's correction E from ``S = X^T D X``, ``R = I − X^T X`` and the Rayleigh quotients."""
    gap = lam[:, None, :] - lam[:, :, None]  # λ_j − λ_i
    gap[:, idx, idx] = 1.0
    e = lam[:, None, :] * r + s
    # (nearly) equal eigenvalues give inf/NaN: caught as too close
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        e /= gap
    e[:, idx, idx] = 0.5 * r[:, idx, idx]
    return e
