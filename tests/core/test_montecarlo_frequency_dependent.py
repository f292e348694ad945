"""Monte Carlo with frequency- and temperature-dependent isolator types (issue 12)."""

import dataclasses

import numpy as np
import pytest

from isolab.core import analyze
from isolab.core.montecarlo import MonteCarloSettings, run_montecarlo
from isolab.io import EXAMPLES_DIR, load_project

RATED = EXAMPLES_DIR / "oh6a_neoprene_temperatures.isoproj"
C130 = EXAMPLES_DIR / "c130b_propeller.isoproj"


@pytest.fixture(scope="module")
def project():
    return load_project(RATED)


def _zero(samples=6, temperature_c=None):
    return MonteCarloSettings(samples=samples, seed=3, stiffness_pct=0.0, loss_factor_pct=0.0, position_m=0.0,
                              orientation_rad=0.0, point_m=0.0, temperature_c=temperature_c)


@pytest.mark.parametrize("temperature", [-40.0, 23.0, 71.0])
def test_zero_deviations_reproduce_the_analysis_at_the_temperature(project, temperature):
    random = load_project(C130).random()
    mc = run_montecarlo(project.system(), _zero(temperature_c=temperature), project.harmonic(), random,
                        project.limits(), keep_samples=True, isolators=True)
    nominal = analyze(project.system().at_temperature(temperature), project.harmonic(), random)
    assert mc.valid.all()
    np.testing.assert_allclose(mc.per_sample["frequencies_hz"], np.broadcast_to(nominal.modal.frequencies_hz, (6, 6)),
                               rtol=1e-9)
    np.testing.assert_allclose(mc.per_sample["harmonic_acceleration_g"][0], nominal.harmonic.acceleration_g, rtol=1e-9)
    np.testing.assert_allclose(mc.per_sample["random_acceleration_grms"][0], nominal.random.acceleration_grms,
                               rtol=2e-3)  # the samples share one grid, the analysis has its own
    np.testing.assert_allclose(mc.per_sample["harmonic_isolator_deflection_m"][0],
                               nominal.harmonic.isolator_deflection_m, rtol=1e-9)
    checks = {c.name: c for c in mc.limit_checks}
    assert "rating_deflection" in checks and "rating_temperature" in checks
    nominal_checks = {c.name: c for c in nominal.check(project.limits())}
    np.testing.assert_allclose(checks["rating_axial_load"].value, nominal_checks["rating_axial_load"].value, rtol=1e-9)


def test_the_project_chooses_the_temperature_and_deviations_scatter_the_frequencies(project):
    settings = project.montecarlo_settings(samples=64)
    assert settings.temperature_c == 23.0  # montecarlo.temperature_c of the example
    mc = run_montecarlo(project.system(), settings, project.harmonic(), None, project.limits())
    f = mc.stats["frequencies_hz"]
    nominal = analyze(project.system().at_temperature(23.0)).modal.frequencies_hz
    np.testing.assert_allclose(f.nominal, nominal, rtol=1e-12)
    assert np.all(f.minimum < nominal) and np.all(f.maximum > nominal)
    # 10 % on every spring moves each self-consistent frequency by less than about 5 %
    assert np.all(f.maximum / nominal < 1.06) and np.all(f.minimum / nominal > 0.94)


def test_a_stiffer_cold_part_raises_the_frequencies_in_every_sample(project):
    cold = run_montecarlo(project.system(), dataclasses.replace(_zero(), temperature_c=-40.0), None, None)
    hot = run_montecarlo(project.system(), dataclasses.replace(_zero(), temperature_c=71.0), None, None)
    assert np.all(cold.stats["frequencies_hz"].minimum > 1.5 * hot.stats["frequencies_hz"].maximum)
