"""Bad model input: each case and the message it must give."""

import numpy as np
import pytest

from isolab.core import (
    AccelerationPsd,
    HarmonicExcitation,
    Isolator,
    ModelError,
    MountSystem,
    PointOfInterest,
    RandomExcitation,
    RigidBody,
    Tone,
)

GOOD_ISO = dict(name="I1", position_m=[0, 0, 0], stiffness_n_per_m=[1, 1, 1], loss_factor=0.1)


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: RigidBody(0, 1, 1, 1), r"body.mass_kg: expected a positive number, got 0"),
        (lambda: RigidBody(float("nan"), 1, 1, 1), r"body.mass_kg: expected a finite number"),
        (lambda: RigidBody("heavy", 1, 1, 1), r"body.mass_kg: expected a number, got 'heavy'"),
        (lambda: RigidBody(1, -1, 1, 1), r"body.inertia_kgm2.ixx: expected a positive number"),
        (lambda: RigidBody(1, 1, 1, 1, ixy=2), r"body.inertia_kgm2: the inertia tensor is not positive definite"),
        (lambda: RigidBody(1, 1, 1, 5), r"body.inertia_kgm2: .* triangle inequality"),
        (lambda: Isolator(**{**GOOD_ISO, "stiffness_n_per_m": [1, 1]}),
         r"isolator.stiffness_n_per_m: expected 3 numbers, got 2"),
        (lambda: Isolator(**{**GOOD_ISO, "stiffness_n_per_m": [1, 0, 1]}),
         r"isolator.stiffness_n_per_m: expected 3 positive numbers, got \[1.0, 0.0, 1.0\]"),
        (lambda: Isolator(**{**GOOD_ISO, "loss_factor": -0.1}), r"isolator.loss_factor: expected a non-negative"),
        (lambda: Isolator(**{**GOOD_ISO, "loss_factor": 3}), r"isolator.loss_factor: expected a value between 0 and 2"),
        (lambda: Isolator(**{**GOOD_ISO, "name": ""}), r"isolator.name: expected a non-empty name"),
        (lambda: Isolator(**{**GOOD_ISO, "position_m": [0, np.inf, 0]}), r"isolator.position: expected finite"),
        (lambda: Isolator(**{**GOOD_ISO, "loss_factor": -1}, where="isolators[2]"), r"isolators\[2\].loss_factor"),
        (lambda: PointOfInterest("Lens", [1, 2]), r"point.position: expected 3 numbers, got 2"),
        (lambda: MountSystem(RigidBody(1, 1, 1, 1), []), r"isolators: expected at least one isolator"),
        (lambda: MountSystem(RigidBody(1, 1, 1, 1), [Isolator(**GOOD_ISO), Isolator(**GOOD_ISO)]),
         r"isolators\[1\].name: the name 'I1' is used twice"),
        (lambda: MountSystem(RigidBody(1, 1, 1, 1), [Isolator(**GOOD_ISO)], gravity_ms2=[0, -9.8]),
         r"gravity_ms2: expected 3 numbers, got 2"),
        (lambda: AccelerationPsd.from_pairs([[10, 0.1]]), r"expected at least 2 breakpoints"),
        (lambda: AccelerationPsd.from_pairs([[10, 0.1], [5, 0.1]]),
         r"psd_g2_per_hz\[1\]: frequencies must increase, got 5 Hz after 10 Hz"),
        (lambda: AccelerationPsd.from_pairs([[10, 0.1], [20, -1]]), r"psd_g2_per_hz\[1\]: level must be non-negative"),
        (lambda: AccelerationPsd.from_pairs([[0, 0.1], [20, 1]]), r"psd_g2_per_hz\[0\]: frequency must be positive"),
        (lambda: HarmonicExcitation(()), r"excitation.harmonic.tones: expected at least one tone"),
        (lambda: HarmonicExcitation((Tone(-5, 1),)), r"tones\[0\].frequency_hz: expected a positive number"),
        (lambda: HarmonicExcitation((Tone(5, 1),), ("x", "w")), r"excitation.harmonic.axes\[1\]: expected one of x, y, z"),
        (lambda: RandomExcitation(AccelerationPsd.from_pairs([[1, 1], [2, 1]]), ("x",), "partly"),
         r"correlation: expected 'uncorrelated' or 'coherent'"),
    ],
)
def test_bad_input_message(make, message):
    with pytest.raises(ModelError, match=message):
        make()


def test_model_error_is_a_value_error():
    assert issubclass(ModelError, ValueError)
