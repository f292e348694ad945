"""The batched eigen-decomposition of nearly diagonal complex symmetric matrices (the modal receptance's)."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from isolab.core.complex_symmetric import eig_nearly_diagonal_symmetric
from isolab.core.montecarlo import MonteCarloSettings, sample_designs
from isolab.core.assembly import assemble
from isolab.core.modal import modal_analysis
from isolab.io import EXAMPLES_DIR, load_project


def _modal_damping(lam, e):
    d = 1j * e
    d[..., range(lam.shape[-1]), range(lam.shape[-1])] += lam
    return d


def _check(d, mu, x, x_inv, tol=1e-12):
    scale = np.abs(d).max(axis=(-1, -2), keepdims=True)
    assert np.all(np.abs(d @ x - x * mu[..., None, :]) <= tol * scale)
    assert np.all(np.abs(x_inv @ x - np.eye(d.shape[-1])) <= tol)
    ref = np.linalg.eigvals(d)
    assert np.allclose(np.sort_complex(mu), np.sort_complex(ref), rtol=0, atol=1e-12 * scale[..., 0].max())


def test_nearly_diagonal_batch_refines_and_matches_lapack():
    rng = np.random.default_rng(3)
    lam = np.sort(rng.uniform(1e3, 5e4, (400, 6)), axis=-1)
    e = rng.standard_normal((400, 6, 6))
    e = 1e-3 * (e + np.swapaxes(e, -1, -2)) * np.sqrt(lam[:, :, None] * lam[:, None, :])
    e[:, range(6), range(6)] += 0.2 * lam
    d = _modal_damping(lam, e)
    mu, x, x_inv, general = eig_nearly_diagonal_symmetric(d)
    _check(d, mu, x, x_inv)
    refined = ~general
    assert refined.mean() > 0.5  # most members took the refinement, not LAPACK
    # the refinement keeps the order of the diagonal and X^T X = I
    assert np.allclose(mu[refined].real, lam[refined], rtol=1e-2)
    assert np.allclose(np.swapaxes(x[refined], -1, -2), x_inv[refined])


def test_equal_eigenvalues_and_defective_blocks_go_to_the_general_method():
    lam = np.array([[1.0, 1.0, 2.0], [1.0, 2.0, 3.0]])
    e = np.zeros((2, 3, 3))
    e[0, 0, 1] = e[0, 1, 0] = 0.1  # a repeated real eigenvalue split by damping
    e[1, 0, 1] = e[1, 1, 0] = 0.4  # |correction| 0.4: too close for the refinement (0.5 would be defective)
    d = _modal_damping(lam, e)
    mu, x, x_inv, general = eig_nearly_diagonal_symmetric(d)
    assert general.tolist() == [True, True]
    _check(d, mu, x, x_inv)


def test_diagonal_members_are_their_own_decomposition():
    d = np.diag([1.0 + 0.1j, 2.0 + 0.3j, 5.0 + 0.2j])[None]
    mu, x, x_inv, general = eig_nearly_diagonal_symmetric(d)
    assert not general[0]
    assert np.array_equal(mu, np.diagonal(d, axis1=-2, axis2=-1))
    assert np.array_equal(x[0], np.eye(3))


def test_monte_carlo_batches_of_the_thesis_cases_mostly_refine():
    """The matrices the robust optimizer decomposes: deviated isolators of the thesis cases."""
    for path in sorted(EXAMPLES_DIR.glob("thesis_case[1357]_*.isoproj")):
        system = load_project(path).system()
        batched, _ = sample_designs(system, MonteCarloSettings(samples=200, seed=5))
        m = assemble(batched)
        modal = modal_analysis(m.mass, m.stiffness)
        phi = modal.shapes
        d = _modal_damping(modal.eigenvalues, np.swapaxes(phi, -1, -2) @ m.damping_stiffness @ phi)
        mu, x, x_inv, general = eig_nearly_diagonal_symmetric(d)
        _check(d, mu, x, x_inv)
        assert general.mean() < 0.1, path.name


@settings(max_examples=60, deadline=None)
@given(arrays(np.float64, (4, 4), elements=st.floats(-1e3, 1e3)),
       arrays(np.float64, (4, 4), elements=st.floats(-1e3, 1e3)))
def test_any_complex_symmetric_matrix_is_decomposed(a, b):
    d = (a + a.T) + 1j * (b + b.T)
    mu, x, x_inv, general = eig_nearly_diagonal_symmetric(d[None])
    if not general[0]:
        _check(d[None], mu, x, x_inv, tol=1e-10)
    else:  # LAPACK: D X = X diag(mu) to its own accuracy
        scale = max(np.abs(d).max(), 1.0)
        assert np.abs(d @ x[0] - x[0] * mu[0]).max() <= 1e-9 * scale


def test_nearly_equal_eigenvalues_are_refined_to_the_same_accuracy_or_decomposed_by_lapack():
    # pairs of eigenvalues 1e-9..1e-1 apart with couplings 1e-6..1e-1: the refinement's last
    # correction certifies a member only where its rounding (~ κ u) cannot spoil X^T X = I
    rng = np.random.default_rng(11)
    b = 20000
    lam = np.sort(rng.uniform(1e2, 1e6, (b, 6)), axis=-1)
    rows, k = np.arange(b), rng.integers(0, 5, b)
    close = rng.random(b) < 0.5
    lam[rows, k + 1] = np.where(close, lam[rows, k] * (1 + 10.0 ** rng.uniform(-9, -1, b)), lam[rows, k + 1])
    e = rng.standard_normal((b, 6, 6))
    e = (e + np.swapaxes(e, -1, -2)) * 10.0 ** rng.uniform(-6, -1, (b, 1, 1)) * np.sqrt(lam[:, :, None] * lam[:, None, :])
    e[:, range(6), range(6)] += rng.uniform(0.01, 0.5, (b, 1)) * lam
    d = _modal_damping(lam, e)
    mu, x, x_inv, general = eig_nearly_diagonal_symmetric(d)
    refined = ~general
    assert 0.3 < refined.mean() < 0.9  # both paths taken
    scale = np.abs(d).max(axis=(-1, -2))
    residual = np.abs(d @ x - x * mu[..., None, :]).max(axis=(-1, -2)) / scale
    ortho = np.abs(x_inv @ x - np.eye(6)).max(axis=(-1, -2))
    assert residual.max() <= 1e-12 and ortho.max() <= 1e-12
