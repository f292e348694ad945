"""Analytic cases and physical invariants beyond the thesis."""

import dataclasses

import numpy as np
import pytest

from isolab.core import (
    AccelerationPsd,
    HarmonicExcitation,
    Isolator,
    MountModel,
    MountSystem,
    RandomExcitation,
    RigidBody,
    Tone,
    UnstableLayoutError,
    analyze,
    assemble,
    direct_transmissibility,
    isolation_performance_pct,
    point_transfer,
    random_grid,
    rotation_matrix,
)
from isolab.core.analysis import response_points
from isolab.core.model import STANDARD_GRAVITY

from .conftest import chapter3_system, optomechanical_system

MM = 1e-3
A, B = 0.1, 0.15  # half spacing of the symmetric layout [m]
KX, KY, KZ = 3000.0, 5000.0, 7000.0
MASS, IXX, IYY, IZZ = 4.0, 0.03, 0.05, 0.04


def symmetric_system(eta=0.1, points=()):
    body = RigidBody(MASS, IXX, IYY, IZZ)
    isolators = [
        Isolator(f"I{i}", [sx * A, 0.0, sz * B], [KX, KY, KZ], eta)
        for i, (sx, sz) in enumerate([(1, 1), (-1, 1), (-1, -1), (1, -1)])
    ]
    return MountSystem(body, isolators, [0, -STANDARD_GRAVITY, 0], points)


def test_symmetric_layout_decouples_into_pure_translations_and_rotations():
    r = analyze(symmetric_system())
    expected = np.sqrt(np.array([
        4 * KX / MASS, 4 * KY / MASS, 4 * KZ / MASS,
        4 * KY * B**2 / IXX, 4 * (KX * B**2 + KZ * A**2) / IYY, 4 * KY * A**2 / IZZ,
    ])) / (2 * np.pi)
    assert np.sort(r.modal.frequencies_hz) == pytest.approx(np.sort(expected), rel=1e-12)
    # each mode lives in one dof: its kinetic energy fraction is 1 there
    energy = r.modal.kinetic_energy_fraction
    assert np.sort(energy.max(axis=1)) == pytest.approx(np.ones(6), abs=1e-12)
    for mode, f in enumerate(r.modal.frequencies_hz):
        dof = int(np.argmax(energy[mode]))
        assert f == pytest.approx(expected[dof], rel=1e-12)


def test_single_dof_vertical_transmissibility_and_static_sag():
    eta = 0.15
    system = symmetric_system(eta)
    f = np.array([0.5, 3.0, 5.6, 11.0, 40.0, 300.0])
    r = analyze(system)
    _, t = r.transmissibility(f)
    k = 4 * KY * (1 + 1j * eta)
    w2 = (2 * np.pi * f) ** 2
    single = k / (k - w2 * MASS)
    assert t[:, 0, 1, 1] == pytest.approx(single, rel=1e-10)
    assert np.abs(t[:, 0, 0, 1]).max() < 1e-12  # y input does not move x
    # static: the body sinks m g / (4 ky), does not rotate
    assert r.static.cg_translation_m == pytest.approx([0, -MASS * STANDARD_GRAVITY / (4 * KY), 0], abs=1e-15)
    assert np.abs(r.static.rotation_rad).max() < 1e-15


def test_single_dof_harmonic_amplitude():
    eta = 0.1
    system = symmetric_system(eta)
    f0 = np.sqrt(4 * KY / MASS) / (2 * np.pi)
    r = analyze(system, HarmonicExcitation((Tone(f0, 0.5), Tone(3 * f0, 0.5)), ("y",)))
    ratio = np.abs([(1 + 1j * eta) / (1 + 1j * eta - 1), (1 + 1j * eta) / (1 + 1j * eta - 9)])
    assert r.harmonic.acceleration_g[:, 0, 1] == pytest.approx(0.5 * ratio, rel=1e-10)
    w2 = (2 * np.pi * np.array([f0, 3 * f0])) ** 2
    assert r.harmonic.displacement_m[:, 0, 1] == pytest.approx(0.5 * ratio * STANDARD_GRAVITY / w2, rel=1e-10)
    assert r.harmonic.acceleration_sum_g[0, 1] == pytest.approx(0.5 * ratio.sum(), rel=1e-10)
    # relative deflection across an isolator at the CG plane: |T - 1| · base displacement
    rel = np.abs(np.array([(1 + 1j * eta) / (1 + 1j * eta - 1), (1 + 1j * eta) / (1 + 1j * eta - 9)]) - 1)
    assert r.harmonic.isolator_deflection_m[:, 0, 1] == pytest.approx(0.5 * rel * STANDARD_GRAVITY / w2, rel=1e-10)
    force = rel * 0.5 * STANDARD_GRAVITY / w2 * KY * abs(1 + 1j * eta)
    assert r.harmonic.isolator_force_n[:, 0, 1] == pytest.approx(force, rel=1e-10)


@pytest.mark.parametrize("system", [chapter3_system(False), chapter3_system(True), optomechanical_system()])
def test_mass_and_stiffness_symmetric_positive_definite(system):
    arrays = system.arrays()
    m = assemble(arrays)
    for mat in (m.mass, m.stiffness):
        assert mat == pytest.approx(mat.T, abs=1e-12 * np.abs(mat).max())
        assert np.linalg.eigvalsh(mat).min() > 0
    assert np.linalg.eigvalsh(m.damping_stiffness).min() > -1e-9 * np.abs(m.damping_stiffness).max()


def test_rotation_convention_is_rx_ry_rz():
    ax, ay, az = np.radians([12.0, -31.0, 47.0])
    rx = np.array([[1, 0, 0], [0, np.cos(ax), -np.sin(ax)], [0, np.sin(ax), np.cos(ax)]])
    ry = np.array([[np.cos(ay), 0, np.sin(ay)], [0, 1, 0], [-np.sin(ay), 0, np.cos(ay)]])
    rz = np.array([[np.cos(az), -np.sin(az), 0], [np.sin(az), np.cos(az), 0], [0, 0, 1]])
    assert rotation_matrix([ax, ay, az]) == pytest.approx(rx @ ry @ rz, abs=1e-15)


def test_point_transfer_is_rigid_motion():
    q = np.array([1e-3, -2e-3, 0.5e-3, 0.01, -0.02, 0.03])
    p = np.array([0.1, -0.2, 0.3])
    assert point_transfer(p) @ q == pytest.approx(q[:3] + np.cross(q[3:], p), abs=1e-15)


@pytest.mark.parametrize("system", [chapter3_system(True), optomechanical_system()])
def test_transmissibility_tends_to_identity_at_low_frequency(system):
    r = analyze(system)
    _, t = r.transmissibility(np.array([1e-3]))
    for p in range(t.shape[1]):
        assert t[0, p] == pytest.approx(np.eye(3), abs=1e-6)


def test_modal_domain_equals_direct_solve_with_different_loss_factors():
    system = chapter3_system(True)
    isolators = [dataclasses.replace(iso, loss_factor=eta) for iso, eta in zip(system.isolators, [0.05, 0.2, 0.3, 0.12])]
    system = system.with_isolators(isolators)
    model = MountModel.build(system.arrays())
    f = np.geomspace(1, 200, 300)
    _, points = response_points(system)
    modal = model.transmissibility(points, f)
    direct = direct_transmissibility(model.matrices, points, f)
    assert modal == pytest.approx(direct, rel=1e-9, abs=1e-12)


def test_modal_domain_equals_direct_with_repeated_frequencies_and_unequal_damping():
    system = symmetric_system()
    # make x and z translation modes coincide, with different loss factors per isolator
    isolators = [dataclasses.replace(iso, stiffness_n_per_m=np.array([KX, KY, KX]), loss_factor=eta)
                 for iso, eta in zip(system.isolators, [0.05, 0.3, 0.1, 0.2])]
    system = system.with_isolators(isolators)
    model = MountModel.build(system.arrays())
    f = np.geomspace(1, 100, 200)
    pts = np.array([[0.0, 0.0, 0.0], [0.2, 0.1, -0.1]])
    assert model.transmissibility(pts, f) == pytest.approx(direct_transmissibility(model.matrices, pts, f), rel=1e-8, abs=1e-12)


def test_random_modal_equals_direct_integration():
    system = chapter3_system(True)
    exc = RandomExcitation(AccelerationPsd.from_pairs([[10, 0.05], [50, 0.05]]), ("x", "y", "z"))
    r = analyze(system, random=exc)
    f = r.random.frequencies_hz
    t = direct_transmissibility(r.model.matrices, r.point_positions_m, f)
    psd = (np.abs(t) ** 2).sum(axis=-1) * exc.psd(f)[:, None, None]
    rms = np.sqrt(np.trapezoid(psd, f, axis=0))
    assert r.random.acceleration_grms == pytest.approx(rms, rel=2e-3)
    assert r.random.acceleration_psd_g2_per_hz == pytest.approx(psd, rel=1e-9, abs=1e-15)


def test_random_coherent_vs_uncorrelated_single_axis_identical():
    system = optomechanical_system()
    psd = AccelerationPsd.from_pairs([[10, 0.02], [100, 0.02], [500, 0.002]])
    a = analyze(system, random=RandomExcitation(psd, ("z",), "uncorrelated")).random
    b = analyze(system, random=RandomExcitation(psd, ("z",), "coherent")).random
    assert a.acceleration_grms == pytest.approx(b.acceleration_grms, rel=1e-12)


def test_random_rms_converged_to_0p1_percent():
    system = chapter3_system(False)
    exc = RandomExcitation(AccelerationPsd.from_pairs([[5, 0.01], [20, 0.05], [80, 0.05], [2000, 0.001]]))
    model = MountModel.build(system.arrays())
    _, pts = response_points(system)
    base = model.random(pts, exc)
    fine = model.random(pts, exc, grid=random_grid(exc, model.modal.frequencies_hz, 0.2, density=4.0))
    for name in ("acceleration_grms", "displacement_rms_m", "isolator_deflection_rms_m"):
        assert getattr(base, name) == pytest.approx(getattr(fine, name), rel=1e-3)


def test_random_rms_converged_for_light_damping():
    system = chapter3_system(True)
    isolators = [dataclasses.replace(iso, loss_factor=0.02) for iso in system.isolators]
    system = system.with_isolators(isolators)
    exc = RandomExcitation(AccelerationPsd.from_pairs([[10, 0.05], [50, 0.05]]))
    model = MountModel.build(system.arrays())
    _, pts = response_points(system)
    base = model.random(pts, exc)
    fine = model.random(pts, exc, grid=random_grid(exc, model.modal.frequencies_hz, 0.02, density=4.0))
    assert base.acceleration_grms == pytest.approx(fine.acceleration_grms, rel=1e-3)


@pytest.mark.parametrize("system", [chapter3_system(True), optomechanical_system()])
def test_kinetic_energy_fractions_sum_to_one_and_shapes_mass_normalised(system):
    r = analyze(system)
    assert r.modal.kinetic_energy_fraction.sum(axis=1) == pytest.approx(np.ones(6), abs=1e-12)
    phi = r.modal.shapes
    m = system.body.mass_matrix
    assert phi.T @ m @ phi == pytest.approx(np.eye(6), abs=1e-10)
    k = assemble(system.arrays()).stiffness
    assert phi.T @ k @ phi == pytest.approx(np.diag((2 * np.pi * r.modal.frequencies_hz) ** 2), rel=1e-9, abs=1e-6)


@pytest.mark.parametrize("system", [chapter3_system(True), optomechanical_system()])
def test_static_isolator_forces_carry_the_weight(system):
    r = analyze(system)
    total = r.static.isolator_force_n.sum(axis=0)
    assert total == pytest.approx(-system.body.mass_kg * system.gravity_ms2, rel=1e-10)
    # moments about the CG balance too (gravity acts at the CG)
    moment = np.cross(system.arrays().positions_m, r.static.isolator_force_n).sum(axis=0)
    assert np.abs(moment).max() < 1e-10


def test_local_axes_of_an_inclined_isolator():
    system = chapter3_system(True)
    r = analyze(system)
    rot = rotation_matrix(system.arrays().orientation_rad)
    for i in range(4):
        assert r.static.isolator_deflection_local_m[i] == pytest.approx(rot[i] @ r.static.isolator_deflection_m[i])
        k_local = system.isolators[i].stiffness_n_per_m
        assert r.static.isolator_force_local_n[i] == pytest.approx(-k_local * r.static.isolator_deflection_local_m[i])


def test_batched_model_equals_single_systems():
    systems = [chapter3_system(False), chapter3_system(True)]
    arrays = [s.arrays() for s in systems]
    batched = dataclasses.replace(
        arrays[0],
        positions_m=np.stack([a.positions_m for a in arrays]),
        stiffness_n_per_m=np.stack([a.stiffness_n_per_m for a in arrays]),
        loss_factor=np.stack([a.loss_factor for a in arrays]),
        orientation_rad=np.stack([a.orientation_rad for a in arrays]),
    )
    model = MountModel.build(batched)
    exc = HarmonicExcitation((Tone(15.0, 0.9), Tone(40.0, 0.3)), ("y", "z"))
    pts = np.array([[0, 0, 0], [0.1, 0.02, 0.05]])
    h = model.harmonic(pts, exc)
    st = model.static()
    for i, s in enumerate(systems):
        single = analyze(s, exc)
        assert model.modal.frequencies_hz[i] == pytest.approx(single.modal.frequencies_hz, rel=1e-12)
        assert st.isolator_deflection_m[i] == pytest.approx(single.static.isolator_deflection_m, rel=1e-10)
        assert h.acceleration_g[i] == pytest.approx(single.harmonic.acceleration_g, rel=1e-10)


def test_isolation_performance_eq74():
    # a_in sqrt(3) = 3 sqrt(3); |a_out| = sqrt(1 + 4 + 4) = 3
    assert isolation_performance_pct(3.0, np.ones(3), np.array([1.0, 2.0, 2.0])) == pytest.approx(
        (3 * np.sqrt(3) - 3) / (3 * np.sqrt(3)) * 100)


def test_too_few_isolators_is_an_unstable_layout_not_a_crash():
    body = RigidBody(2.0, 0.01, 0.01, 0.01)
    system = MountSystem(body, [Isolator("only", [0, -0.05, 0], [1000, 1000, 1000], 0.1)])
    with pytest.raises(UnstableLayoutError, match="rigid-body mode / unstable mount layout"):
        analyze(system)
    model = MountModel.build(system.arrays())
    assert not model.modal.stable
    assert model.modal.frequencies_hz[:3] == pytest.approx([0, 0, 0])


def test_collinear_isolators_leave_a_rotation_free():
    body = RigidBody(2.0, 0.01, 0.01, 0.01)
    isos = [Isolator(f"I{i}", [x, 0, 0], [1000, 1000, 1000], 0.1) for i, x in enumerate([-0.1, 0.0, 0.1])]
    with pytest.raises(UnstableLayoutError):
        analyze(MountSystem(body, isos))


def test_uncorrelated_axes_superpose_and_coherent_axes_add_in_phase():
    system = chapter3_system(True)
    psd = AccelerationPsd.from_pairs([[10, 0.05], [60, 0.02]])
    model = MountModel.build(system.arrays())
    _, pts = response_points(system)
    grid = random_grid(RandomExcitation(psd), model.modal.frequencies_hz, 0.2)
    every = model.random(pts, RandomExcitation(psd, ("x", "y", "z")), grid=grid)
    single = [model.random(pts, RandomExcitation(psd, (a,)), grid=grid) for a in "xyz"]
    # uncorrelated inputs: mean squares add
    assert every.acceleration_grms**2 == pytest.approx(sum(s.acceleration_grms**2 for s in single), rel=1e-12)
    assert every.isolator_deflection_rms_m**2 == pytest.approx(
        sum(s.isolator_deflection_rms_m**2 for s in single), rel=1e-12)
    # coherent inputs: the complex responses add before squaring
    coherent = model.random(pts, RandomExcitation(psd, ("x", "y", "z"), "coherent"), grid=grid)
    t = direct_transmissibility(model.matrices, pts, grid)
    expected = np.abs(t.sum(axis=-1)) ** 2 * psd(grid)[:, None, None]
    assert coherent.acceleration_psd_g2_per_hz == pytest.approx(expected, rel=1e-9, abs=1e-14)
