"""Shared models: the thesis' chapter 3 verification body and chapter 5 optomechanical unit."""

import numpy as np
import pytest

from isolab.core import Isolator, MountSystem, PointOfInterest, RigidBody

MM = 1e-3


def chapter3_system(inclined: bool) -> MountSystem:
    body = RigidBody(2.2271, 0.002162, 0.009304, 0.007719)
    positions = [(35, -5, -55), (-55, -5, -55), (-85, -5, 55), (85, -5, 55)]
    stiffness = [(6000, 4000, 6000)] * 2 + [(6000, 8000, 6000)] * 2
    angles = [15, 10, -20, -15]
    isolators = [
        Isolator(f"I{i + 1}", np.array(positions[i]) * MM, stiffness[i], 0.2,
                 np.radians([angles[i] if inclined else 0.0, 0.0, 0.0]))
        for i in range(4)
    ]
    return MountSystem(body, isolators, [0, -9.81, 0], [PointOfInterest("Corner", np.array([100, 20, 50]) * MM)])


def optomechanical_system(stiffness=10000.0) -> MountSystem:
    body = RigidBody(6.4, 0.032372241, 0.083823364, 0.070838523, 0.00084333816, 0.0021969757, -0.00012560933)
    positions = [(-78, 0, 121.5), (120, 0, 121.5), (120, 0, -128.5), (-78, 0, -128.5)]
    isolators = [Isolator(f"I{i + 1}", np.array(p) * MM, [stiffness] * 3, 0.2) for i, p in enumerate(positions)]
    return MountSystem(body, isolators, [0, -9.81, 0], [PointOfInterest("Lens", np.array([-78.4, -54.4, -53.5]) * MM)])


@pytest.fixture
def orthogonal():
    return chapter3_system(False)


@pytest.fixture
def inclined():
    return chapter3_system(True)


@pytest.fixture
def optomechanical():
    return optomechanical_system()
