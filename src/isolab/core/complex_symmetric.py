"""Batched eigen-decomposition of nearly diagonal complex symmetric matrices.

The modal dynamic stiffness of a hysteretically damped mount, ``D = Λ + i Φ^T K_η Φ``
(:mod:`~isolab.core.frequency_response`), is complex *symmetric* (``D^T = D``, not
Hermitian) and, in the basis of the real modes, close to diagonal: its off-diagonal
part comes only from loss factors that differ between the isolators. Its eigenvectors
can be normalised ``X^T X = I`` (the bilinear, not the Hermitian, product) so that
``X^{-1} = X^T``.

Starting from ``X = I`` the iterative refinement of Ogita and Aishima (2018, *Japan J.
Indust. Appl. Math.* 35, 1007–1035), written with transposes only and so valid for the
complex symmetric case, converges quadratically when the eigenvalues are apart compared
with the off-diagonal part:

.. math::

    R = I - X^T X, \\quad S = X^T D X, \\quad
    \\tilde\\lambda_i = \\frac{s_{ii}}{1 - r_{ii}}, \\quad
    E_{ij} = \\frac{s_{ij} + \\tilde\\lambda_j r_{ij}}{\\tilde\\lambda_j - \\tilde\\lambda_i}\\ (i \\ne j),
    \\quad E_{ii} = \\frac{r_{ii}}{2}, \\quad X \\leftarrow X (I + E)

— four batched 6×6 products per step instead of a LAPACK ``geev`` and an inverse per
matrix (issue 14: sample × design evaluations per second). Members whose eigenvalues
are too close for the refinement (a correction larger than :data:`_CORRECTION_LIMIT`),
that do not converge, or whose final residual is not small, are decomposed by
``numpy.linalg.eig`` instead, so that every member meets the same accuracy.
"""

from __future__ import annotations

import numpy as np

__all__ = ["eig_nearly_diagonal_symmetric"]

#: a member whose correction E exceeds this in any entry has eigenvalues too close for the refinement
_CORRECTION_LIMIT = 0.25
#: corrections below this are converged: one more step takes them to rounding (quadratic convergence)
_CONVERGED = 1e-8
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
    eye = np.eye(n)
    # the first step from X = I needs no products: R = 0, S = D
    lam = np.array(d[:, idx, idx])
    e = _correction(d, np.zeros_like(d), lam, idx)
    size = np.abs(e).max(axis=(-1, -2))
    x = e
    x[:, idx, idx] = 1.0
    general = ~(size <= _CORRECTION_LIMIT)  # also NaN: eigenvalues too close
    mu = lam
    todo = np.flatnonzero(~general & (size > _CONVERGED))  # members still refining
    for _ in range(_MAX_STEPS):
        if todo.size == 0:
            break
        xs = x[todo]
        xt = np.swapaxes(xs, -1, -2)
        r = eye - xt @ xs
        s = xt @ (d[todo] @ xs)
        lam = s[:, idx, idx] / (1.0 - r[:, idx, idx])
        e = _correction(s, r, lam, idx)
        size = np.abs(e).max(axis=(-1, -2))
        close = ~(size <= _CORRECTION_LIMIT)
        x[todo] = xs + xs @ e
        general[todo[close]] = True
        # a correction of size ε leaves an error of order ε² (quadratic convergence)
        todo = todo[~close & (size > _CONVERGED)]
    general[todo] = True  # did not converge
    ok = np.flatnonzero(~general)
    x_inv = np.empty_like(x)
    if ok.size:
        xo = x[ok]
        # the Rayleigh quotients of the final vectors, and their check
        xt = np.swapaxes(xo, -1, -2)
        dx = d[ok] @ xo
        mu[ok] = (xt @ dx)[:, idx, idx]
        norm = np.abs(d[ok]).max(axis=(-1, -2))
        residual = np.abs(dx - xo * mu[ok][:, None, :]).max(axis=(-1, -2)) / np.where(norm > 0, norm, 1.0)
        ortho = np.abs(xt @ xo - eye).max(axis=(-1, -2))
        bad = ~((residual <= _RESIDUAL_LIMIT) & (ortho <= _RESIDUAL_LIMIT))
        general[ok[bad]] = True
        x_inv[ok] = xt
    rest = np.flatnonzero(general)
    if rest.size:
        mu[rest], x[rest] = np.linalg.eig(d[rest])
        x_inv[rest] = np.linalg.inv(x[rest])
    return mu.reshape(shape[:-1]), x.reshape(shape), x_inv.reshape(shape), general.reshape(shape[:-2])


def _correction(s, r, lam, idx):
    """The refinement's correction E from ``S = X^T D X``, ``R = I − X^T X`` and the Rayleigh quotients."""
    gap = lam[:, None, :] - lam[:, :, None]  # λ_j − λ_i
    gap[:, idx, idx] = 1.0
    with np.errstate(divide="ignore", invalid="ignore"):  # equal eigenvalues: inf/NaN, caught as too close
        e = (s + lam[:, None, :] * r) / gap
    e[:, idx, idx] = 0.5 * r[:, idx, idx]
    return e
