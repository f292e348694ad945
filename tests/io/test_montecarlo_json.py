"""Monte Carlo JSON (io.montecarlo_json): the dynamic isolator deflections in mm, per isolator and axis."""

import json

import numpy as np
import pytest

from isolab.core import analyze
from isolab.core.montecarlo import ISOLATOR_QUANTITIES, MonteCarloSettings, run_montecarlo
from isolab.io import EXAMPLES_DIR, load_project
from isolab.io.montecarlo_json import FILE_QUANTITIES, montecarlo_to_dict


def test_isolator_deflections_in_the_json():
    project = load_project(EXAMPLES_DIR / "oh6a_helicopter_sine_on_random.isoproj")
    system, harmonic, random = project.system(), project.harmonic(), project.random()
    zero = MonteCarloSettings(samples=3, stiffness_pct=0, loss_factor_pct=0, position_m=0, orientation_rad=0)
    mc = run_montecarlo(system, zero, harmonic, random, keep_samples=True, isolators=True)
    doc = json.loads(json.dumps(montecarlo_to_dict(mc, "heli", per_sample=True)))
    nominal = analyze(system, harmonic, random)
    rms = doc["statistics"]["random_isolator_deflection_mm_rms"]
    assert rms["unit"] == "mm-rms" and rms["shape"] == [4, 3]
    assert np.array(rms["nominal"]) == pytest.approx(nominal.random.isolator_deflection_rms_m * 1e3, rel=1e-14)
    assert np.array(rms["max"]) == pytest.approx(nominal.random.isolator_deflection_rms_m * 1e3, rel=1e-12)
    sigma3 = doc["statistics"]["random_isolator_deflection_mm_3sigma"]
    assert sigma3["unit"] == "mm" and np.array(sigma3["p50"]) == pytest.approx(3 * np.array(rms["p50"]), rel=1e-14)
    amp = doc["statistics"]["harmonic_isolator_deflection_mm"]
    assert amp["shape"] == [len(harmonic.tones), 4, 3]
    assert np.array(amp["min"]) == pytest.approx(nominal.harmonic.isolator_deflection_m * 1e3, rel=1e-12)
    total = doc["statistics"]["harmonic_isolator_deflection_sum_mm"]
    assert np.array(total["mean"]) == pytest.approx(np.array(amp["mean"]).sum(axis=0), rel=1e-12)
    assert np.array(doc["per_sample"]["random_isolator_deflection_mm_rms"]).shape == (3, 4, 3)
    assert {FILE_QUANTITIES[k][0] for k in ISOLATOR_QUANTITIES} <= set(doc["statistics"])
