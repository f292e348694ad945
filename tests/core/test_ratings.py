"""Rating quantities (SPEC §8): static loads along and across the axial axis, static + dynamic deflection."""

import numpy as np
import pytest

from isolab.core import AccelerationPsd, HarmonicExcitation, Isolator, ModelError, MountSystem, RandomExcitation
from isolab.core import RigidBody, Tone, analyze
from isolab.core.isolator_types import IsolatorType, Rating
from isolab.core.ratings import RANDOM_SIGMA, rating_quantities
from isolab.core.units import STANDARD_GRAVITY

MASS, K = 4.0, 6000.0
TABLE = ((1.0, 1.2, 0.1), (100.0, 1.6, 0.15))


def square(angle_deg=0.0, isolator_type=None):
    body = RigidBody(MASS, 0.03, 0.05, 0.04)
    corners = [(1, 1), (-1, 1), (-1, -1), (1, -1)]
    isolators = []
    for i, (sx, sz) in enumerate(corners):
        pos, rot = [sx * 0.1, 0.0, sz * 0.15], np.radians([0.0, 0.0, angle_deg])
        if isolator_type is None:
            isolators.append(Isolator(f"I{i}", pos, [K, K, K], 0.1, rot))
        else:
            isolators.append(Isolator.of_type(f"I{i}", pos, isolator_type, rot))
    return MountSystem(body, isolators, [0, -STANDARD_GRAVITY, 0])


def test_loads_along_and_across_an_inclined_axial_axis():
    # isotropic springs: each carries a quarter of the weight vertically whatever its angle
    r = analyze(square(30.0))
    q = rating_quantities(r.static, ["q"] * 4)
    w = MASS * STANDARD_GRAVITY / 4
    assert q.axial_load_n == pytest.approx(np.full(4, w * np.cos(np.radians(30))), rel=1e-12)
    assert q.radial_load_n == pytest.approx(np.full(4, w * np.sin(np.radians(30))), rel=1e-12)
    q_p = rating_quantities(r.static, ["p"] * 4)
    assert q_p.axial_load_n == pytest.approx(np.full(4, w * np.sin(np.radians(30))), rel=1e-12)
    sag = w / K
    assert q.axial_deflection_m == pytest.approx(np.full(4, sag * np.cos(np.radians(30))), rel=1e-12)
    assert q.radial_deflection_m == pytest.approx(np.full(4, sag * np.sin(np.radians(30))), rel=1e-12)


def test_deflection_adds_harmonic_sum_and_three_sigma_random():
    t = IsolatorType("T", (K, K, K), dynamic_table=TABLE, rating=Rating(axial_axis="q", max_deflection_m=(3e-3, 3e-3)))
    system = square(0.0, t)
    tones = HarmonicExcitation((Tone(5.0, 0.3), Tone(40.0, 0.5)), ("y",))
    rnd = RandomExcitation(AccelerationPsd.from_pairs([[5, 0.01], [200, 0.01]]), ("y",))
    r = analyze(system, tones, rnd)
    only_static = rating_quantities(r.static, ["q"] * 4)
    both = rating_quantities(r.static, ["q"] * 4, r.harmonic, r.random)
    dyn = (r.harmonic.isolator_deflection_local_m[:, :, 1].sum(axis=0)
           + RANDOM_SIGMA * r.random.isolator_deflection_local_rms_m[:, 1])
    assert both.axial_deflection_m == pytest.approx(only_static.axial_deflection_m + dyn, rel=1e-12)
    assert only_static.axial_deflection_m == pytest.approx(np.full(4, MASS * STANDARD_GRAVITY / (4 * K)), rel=1e-12)
    assert np.all(dyn > 0)


def test_bad_axes():
    r = analyze(square())
    with pytest.raises(ModelError, match="one axis per isolator"):
        rating_quantities(r.static, ["q"])
    with pytest.raises(ModelError, match="p, q or r"):
        rating_quantities(r.static, ["y"] * 4)
