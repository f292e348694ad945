import numpy as np
import pytest

from isolab.core import AccelerationPsd, loglog_integrate, loglog_segment_integral, resolving_grid


def test_flat_psd_grms():
    assert AccelerationPsd.from_pairs([[10, 0.05], [50, 0.05]]).grms() == pytest.approx(np.sqrt(0.05 * 40))


def test_sloped_segment_is_exact_power_law_integral():
    # S = 0.01 (f/20)^-2 from 20 to 200 Hz: integral = 0.01 * 20 * (1 - 20/200)
    psd = AccelerationPsd.from_pairs([[20, 0.01], [200, 0.01 * (200 / 20) ** -2]])
    assert psd.mean_square_g2() == pytest.approx(0.01 * 20 * (1 - 0.1), rel=1e-12)
    # slope -1 (b = -1) uses the logarithm
    psd = AccelerationPsd.from_pairs([[10, 1.0], [100, 0.1]])
    assert psd.mean_square_g2() == pytest.approx(10 * np.log(10), rel=1e-9)


def test_interpolation_is_log_log_and_zero_outside():
    psd = AccelerationPsd.from_pairs([[10, 0.01], [100, 1.0]])
    assert psd(np.array([31.6227766])) == pytest.approx([0.1], rel=1e-6)
    assert psd(np.array([5.0, 150.0])) == pytest.approx([0.0, 0.0])
    assert psd(np.array([10.0, 100.0])) == pytest.approx([0.01, 1.0])


def test_loglog_integrate_exact_on_power_law_and_close_on_smooth():
    f = np.geomspace(1, 1000, 7)
    assert loglog_integrate(f, f**3) == pytest.approx((1000**4 - 1) / 4, rel=1e-12)
    f = np.linspace(0.1, 3, 400)
    assert loglog_integrate(f, np.exp(-f)) == pytest.approx(np.exp(-0.1) - np.exp(-3), rel=1e-5)
    assert loglog_segment_integral(1.0, 0.0, 2.0, 2.0) == pytest.approx(1.0)


def test_grid_includes_breakpoints_and_resolves_peaks():
    g = resolving_grid(10, 2000, [[12.0, 30.0]], 0.05, [68.0, 71.4])
    assert g[0] == 10 and g[-1] == 2000
    assert np.all(np.diff(g) > 0)
    assert np.isin([68.0, 71.4], g).all()
    near = g[(g > 11) & (g < 13)]
    assert np.diff(np.log(near)).max() <= 0.05 / 24 * 1.0001


def test_quadrature_weights_exact_for_power_law_times_linear():
    from isolab.core.psd import quadrature_weights

    f = np.array([10.0, 20.0, 50.0, 100.0])
    s = 0.02 * (f / 10.0) ** 1.5
    h = 3.0 + 0.1 * f  # linear over the whole range
    w = quadrature_weights(f, s)
    # ∫ 0.02 (f/10)^1.5 (3 + 0.1 f) df from 10 to 100
    c = 0.02 / 10**1.5
    exact = c * (3 * (100**2.5 - 10**2.5) / 2.5 + 0.1 * (100**3.5 - 10**3.5) / 3.5)
    assert w @ h == pytest.approx(exact, rel=1e-12)
    # with f^-4 (displacement) and a slope of exactly +3 (c + 1 = 0 in the moment)
    s = 1e-3 * (f / 10.0) ** 3
    w = quadrature_weights(f, s, extra_power=-4.0)
    exact = 1e-3 / 10**3 * np.log(100 / 10)
    assert w @ np.ones_like(f) == pytest.approx(exact, rel=1e-9)
    # a zero level makes the segment linear
    w = quadrature_weights([1.0, 2.0], [0.0, 2.0])
    assert w @ np.array([1.0, 1.0]) == pytest.approx(1.0)
