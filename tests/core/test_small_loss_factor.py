"""Light damping: peaks resolved down to eta = 1e-4, undamped resonances near the PSD refused; loss factor required."""

import dataclasses

import numpy as np
import pytest

from isolab.cli import main
from isolab.core import AccelerationPsd, ModelError, MountModel, RandomExcitation, analyze, random_grid
from isolab.core.grid import RESOLVED_LOSS_FACTOR_MIN
from isolab.core.montecarlo import MonteCarloSettings, run_montecarlo
from isolab.io import EXAMPLES_DIR, ProjectError, load_project, loads_project


@pytest.fixture(scope="module")
def c130():
    p = load_project(EXAMPLES_DIR / "c130b_propeller.isoproj")
    return p.system(), p.random()


def _with_loss(system, eta):
    return system.with_isolators([dataclasses.replace(i, loss_factor=eta) for i in system.isolators])


@pytest.mark.parametrize("eta", [1e-4, 3e-4, 1e-3])
def test_light_damping_does_not_depend_on_the_grid(c130, eta):
    system, random = c130
    s = _with_loss(system, eta)
    model = MountModel.build(s.arrays())
    points = analyze(s).point_positions_m
    rms = []
    for density in (1, 4):
        grid = random_grid(random, model.modal.frequencies_hz, eta, density=density)
        rms.append(model.random(points, random, grid, isolators=False).acceleration_grms)
    np.testing.assert_allclose(rms[0], rms[1], rtol=2e-3)
    # lighter damping, higher peaks: the response grows as the loss factor falls
    assert rms[0].max() > analyze(_with_loss(system, 10 * eta), None, random).random.acceleration_grms.max()


def test_the_rms_follows_the_damping_law_for_light_damping(c130):
    # a lightly damped resonance inside a flat PSD: the mean square goes as 1/eta, so
    # RMS(eta) * sqrt(eta) tends to a constant as eta falls (it did not below 2e-3 before)
    system, random = c130
    flat = RandomExcitation(AccelerationPsd([5.0, 40.0], [0.01, 0.01]), ("y",))
    values = [analyze(_with_loss(system, eta), None, flat).random.acceleration_grms[0, 1] * np.sqrt(eta)
              for eta in (4e-4, 2e-4, 1e-4)]
    np.testing.assert_allclose(values, values[-1], rtol=0.02)


def test_undamped_resonance_in_the_psd_range_is_refused(c130):
    system, random = c130
    undamped = _with_loss(system, 0.0)
    with pytest.raises(ModelError, match=r"loss factor is 0, below 0.0001, and a natural frequency .* lies in or near"):
        analyze(undamped, None, random)
    with pytest.raises(ModelError, match="cannot be resolved"):
        run_montecarlo(undamped, MonteCarloSettings(samples=4), None, random)
    with pytest.raises(ModelError, match="below 0.0001"):
        analyze(_with_loss(system, 0.5 * RESOLVED_LOSS_FACTOR_MIN), None, random)
    # far from the PSD's range the undamped response is smooth, and computed
    above = RandomExcitation(AccelerationPsd([40.0, 300.0], [0.01, 0.01]))
    r = analyze(undamped, None, above).random
    assert np.all(np.isfinite(r.acceleration_grms)) and r.acceleration_grms.max() < 0.1


def test_undamped_project_exits_2(tmp_path, capsys):
    text = (EXAMPLES_DIR / "c130b_propeller.isoproj").read_text().replace("loss_factor: 0.2", "loss_factor: 0.0")
    path = tmp_path / "undamped.isoproj"
    path.write_text(text)
    assert main(["analyze", str(path), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "loss factor" in err and "Traceback" not in err


def test_a_missing_loss_factor_is_a_clear_error():
    text = (EXAMPLES_DIR / "thesis_ch3_orthogonal.isoproj").read_text()
    assert text.count(", loss_factor: 0.2") == 4
    with pytest.raises(ProjectError) as info:
        loads_project(text.replace(", loss_factor: 0.2", "", 1))
    assert info.value.problems == ["isolators[0].loss_factor: required key is missing: the isolator's hysteretic "
                                   "loss factor eta (elastomers about 0.05-0.3; 0 = undamped), or give the type of "
                                   "one of the project's isolator_types"]
    assert loads_project(text).model.isolators[0].loss_factor == 0.2
