"""The optimizer's batched random response (the Monte Carlo engine's partial fractions) against the core's.

``batch_random_response`` without PSDs forms only the quadratures of the partial fractions
(``Σ w t q = a Σ w q − b Σ w ω² q``); with PSDs the power per frequency. Both must give the
core's RMS values (:func:`~isolab.core.random_response.random_response`, one system at a
time) to rounding, over scattered stiffness and loss factors from heavily to lightly damped.
"""

from dataclasses import replace

import numpy as np
import pytest

from isolab.core import MountModel, random_grid
from isolab.core.montecarlo import batch_random_response
from isolab.core.montecarlo import engine
from isolab.io import EXAMPLES_DIR, load_project


# loss factors from 0.002 (nearly undamped: sharp peaks, a = Re μ / Im μ ~ 500; 1 + t² is formed from t)
# and from 0.05 (every |a| < 30: 1 + t² as one product, engine._EXPANDED_RATIO_MAX)
@pytest.fixture(scope="module", params=[0.002, 0.05], ids=["lightly damped", "damped"])
def batch(request):
    project = load_project(EXAMPLES_DIR / "c130b_propeller.isoproj")
    arrays = project.system().arrays()
    rng = np.random.default_rng(7)
    b, n = 24, arrays.loss_factor.shape[-1]
    stiffness = arrays.stiffness_n_per_m * rng.uniform(0.6, 1.6, (b, n, 3))
    loss = np.exp(rng.uniform(np.log(request.param), np.log(0.6), (b, n)))
    batched = replace(arrays, stiffness_n_per_m=stiffness, loss_factor=loss,
                      positions_m=np.broadcast_to(arrays.positions_m, (b, n, 3)).copy(),
                      orientation_rad=np.broadcast_to(arrays.orientation_rad, (b, n, 3)).copy())
    model = MountModel.build(batched)
    points = np.array([[0.0, 0.0, 0.0], [0.1, -0.05, 0.08]])
    random = project.random()
    grid = random_grid(random, model.modal.frequencies_hz, float(loss.min()))
    return model, points, random, grid


def test_rms_quadratures_equal_the_power_per_frequency_and_the_core(batch):
    model, points, random, grid = batch
    mu = model.modal_receptance.poles
    expanded = np.max(np.abs(mu.real / mu.imag)) <= engine._EXPANDED_RATIO_MAX
    assert expanded == (model.loss_factor_min > 0.01)  # both ways of forming 1 + t² are tested
    quick = batch_random_response(model, points, random, grid)
    full = batch_random_response(model, points, random, grid, with_psd=True)
    core = model.random(points, random, grid, isolators=False)
    for name in ("acceleration_grms", "displacement_rms_m"):
        np.testing.assert_allclose(getattr(quick, name), getattr(full, name), rtol=1e-11, err_msg=name)
        np.testing.assert_allclose(getattr(quick, name), getattr(core, name), rtol=1e-11, err_msg=name)
    assert quick.acceleration_psd_g2_per_hz.shape[1] == 0  # no PSDs asked, none formed
    np.testing.assert_allclose(full.acceleration_psd_g2_per_hz, core.acceleration_psd_g2_per_hz,
                               rtol=1e-9, atol=1e-12 * float(core.acceleration_psd_g2_per_hz.max()))
