"""Values that pass the type checks but are physically meaningless: a ModelError naming the inputs,
never NaN or Infinity in a result, never an allocation of petabytes."""

from __future__ import annotations

import copy
import time

import numpy as np
import pytest
import yaml

from isolab.core.analysis import require_finite
from isolab.core.errors import ModelError
from isolab.core.modal import modal_analysis
from isolab.core.pulses import ShockPulse
from isolab.io import EXAMPLES_DIR
from isolab.io.project import ProjectError, parse_project


def _shock_project(**changes):
    data = yaml.safe_load((EXAMPLES_DIR / "oh6a_shock.isoproj").read_text(encoding="utf-8"))
    for path, value in changes.items():
        node = data
        keys = [int(k) if k.isdigit() else k for k in path.split("__")]
        for k in keys[:-1]:
            node = node[k]
        node[keys[-1]] = value
    return data


def test_require_finite_names_the_inputs_of_the_stage():
    modal = modal_analysis(np.eye(6), np.diag([1.0, 2, 3, 4, 5, 6]))
    require_finite("modal analysis", modal)  # finite: nothing
    broken = copy.copy(modal)
    object.__setattr__(broken, "frequencies_hz", np.array([1.0, np.inf, 2, 3, 4, 5]))
    with pytest.raises(ModelError, match=r"^body\.mass_kg, body\.inertia_kgm2 and the isolators' stiffness_n_per_m.*"
                                         r"the modal analysis is not finite \(frequencies_hz\)"):
        require_finite("modal analysis", broken)
    with pytest.raises(ModelError, match=r"^excitation\.harmonic\.tones .*the harmonic response is not finite"):
        require_finite("harmonic response", np.array([np.nan]))


def test_a_pulse_that_needs_too_many_steps_is_refused_at_once():
    pulse = ShockPulse("long", "half_sine", 10.0, 1e12, where="excitation.shock[3]")
    t0 = time.process_time()  # this process' CPU time: what the check costs, whatever else the machine runs
    with pytest.raises(ModelError, match=r"^excitation\.shock\[3\]: the pulse needs 1e\+1[0-9] time steps"):
        pulse.segments(1e-4)
    assert time.process_time() - t0 < 0.5
    assert len(pulse.segments(1e11).nodes_s) == 11  # 10 steps of the pulse, its own nodes


@pytest.mark.parametrize("key, value, message", [
    ("excitation__shock__0__duration_ms", 1e15, r"excitation\.shock\[0\]: the pulse needs .* time steps"),
    ("analysis__frequency_range_hz", [1.0, 1e15], r"SRS frequencies \(analysis\.frequency_range_hz 1 to 1e\+15 Hz\)"),
    ("analysis__frequency_range_hz", [1e-15, 2000.0], r"analysis\.frequency_range_hz 1e-15 to 2000 Hz"),
    ("body__mass_kg", 1e300, r"body\.mass_kg: expected a number of magnitude at most 1e\+15"),
    ("isolators__1__stiffness_n_per_m", [1e16, 1e4, 1e4], r"isolators\[1\]\.stiffness_n_per_m\[0\]: expected a number "
                                                          r"of magnitude at most"),
])
def test_meaningless_values_are_named(key, value, message):
    t0 = time.process_time()  # CPU time, as above
    with pytest.raises((ModelError, ProjectError), match=message):
        parse_project(_shock_project(**{key: value})).analyze()
    assert time.process_time() - t0 < 5.0
