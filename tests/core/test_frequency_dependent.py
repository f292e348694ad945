"""Frequency- and temperature-dependent isolators (SPEC §8): the direct per-frequency
solve, self-consistent modes, and their agreement with closed forms and the constant model."""

import dataclasses

import numpy as np
import pytest
from scipy.linalg import eigh
from scipy.optimize import brentq

from isolab.core import (
    AccelerationPsd,
    HarmonicExcitation,
    Isolator,
    ModelError,
    MountModel,
    MountSystem,
    RandomExcitation,
    RigidBody,
    Tone,
    analyze,
    random_grid,
)
from isolab.core.direct_response import DirectReceptance
from isolab.core.dynamic_modal import DynamicModalResult, modal_loss_factors
from isolab.core.frequency_dependence import FrequencyDependence
from isolab.core.isolator_types import IsolatorType
from isolab.core.montecarlo import MonteCarloSettings, sample_designs
from isolab.core.typical_isolators import NEOPRENE_SHIFT_TABLE, typical_neoprene
from isolab.core.units import STANDARD_GRAVITY

from .conftest import chapter3_system, optomechanical_system

A, B = 0.1, 0.15  # half spacing of the symmetric layout [m]
KX, KY, KZ = 3000.0, 5000.0, 7000.0
MASS = 4.0
TABLE = ((1.0, 1.15, 0.08), (8.0, 1.30, 0.11), (30.0, 1.50, 0.15), (200.0, 1.75, 0.19), (2000.0, 2.1, 0.22))
OTHER = ((2.0, 1.05, 0.20), (50.0, 1.6, 0.12), (500.0, 1.9, 0.10))

TONES = HarmonicExcitation(tuple(Tone(f, a) for f, a in [(8.1, 0.27), (32.4, 1.75), (51.8, 1.05), (64.8, 1.05),
                                                        (97.2, 1.05), (207.2, 1.05), (310.8, 1.05)]))
PSD = AccelerationPsd.from_pairs([[5, 0.002], [15, 0.04], [60, 0.04], [300, 0.004], [2000, 0.0005]])
RANDOM = RandomExcitation(PSD)
COHERENT = RandomExcitation(PSD, ("x", "y"), "coherent")


def close(actual, expected, rtol):
    """Entry-wise relative agreement; entries far below the array's largest are compared absolutely."""
    actual, expected = np.asarray(actual), np.asarray(expected)
    assert actual.shape == expected.shape
    scale = np.max(np.abs(expected)) if expected.size else 0.0
    np.testing.assert_allclose(actual, expected, rtol=rtol, atol=rtol * scale)


def close_results(a, b, rtol):
    for f in dataclasses.fields(a):
        close(getattr(a, f.name), getattr(b, f.name), rtol)


def forced_solve(model):
    """The same model with the exact modal shortcut of a common complex factor switched off."""
    return dataclasses.replace(model, direct=dataclasses.replace(model.direct, common_factor=False))


def both_paths(model):
    assert model.direct is not None
    return [model, forced_solve(model)] if model.direct.common_factor else [model]


def typed(system, types):
    return system.with_isolators([dataclasses.replace(iso, stiffness_n_per_m=np.array(t.stiffness_n_per_m),
                                                      loss_factor=t.nominal_loss_factor, isolator_type=t)
                                  for iso, t in zip(system.isolators, types)])


def symmetric_system(isolator_type=None, eta=0.1):
    body = RigidBody(MASS, 0.03, 0.05, 0.04)
    corners = [(1, 1), (-1, 1), (-1, -1), (1, -1)]
    if isolator_type is None:
        isolators = [Isolator(f"I{i}", [sx * A, 0.0, sz * B], [KX, KY, KZ], eta) for i, (sx, sz) in enumerate(corners)]
    else:
        isolators = [Isolator.of_type(f"I{i}", [sx * A, 0.0, sz * B], isolator_type)
                     for i, (sx, sz) in enumerate(corners)]
    return MountSystem(body, isolators, [0, -STANDARD_GRAVITY, 0])


def table_type(table, stiffness=(KX, KY, KZ), name="T", **kw):
    return IsolatorType(name, tuple(stiffness), dynamic_table=table, **kw)


# --------------------------------------------------------------------------- the constant model as a special case


def constant_types(system, etas):
    return [table_type(((1.0, 1.0, eta), (1000.0, 1.0, eta)), iso.stiffness_n_per_m, f"C{i}")
            for i, (iso, eta) in enumerate(zip(system.isolators, etas))]


@pytest.mark.parametrize("etas", [(0.2, 0.2, 0.2, 0.2), (0.05, 0.2, 0.3, 0.12)])
def test_ratio_one_and_constant_loss_equals_the_constant_model(etas):
    constant = chapter3_system(True)
    constant = constant.with_isolators([dataclasses.replace(iso, loss_factor=eta)
                                        for iso, eta in zip(constant.isolators, etas)])
    table = typed(constant, constant_types(constant, etas))
    assert table.frequency_dependent
    for rnd in (RANDOM, COHERENT):
        a = analyze(constant, TONES, rnd)
        b = analyze(table, TONES, rnd)
        assert b.model.direct is not None and a.model.direct is None
        assert isinstance(b.modal, DynamicModalResult)
        for key in ("eigenvalues", "frequencies_hz", "shapes", "kinetic_energy_fraction"):
            close(getattr(b.modal, key), getattr(a.modal, key), 1e-12)
        close(b.modal.static_stiffness_frequencies_hz, a.modal.frequencies_hz, 1e-12)
        close_results(b.static, a.static, 1e-12)
        close_results(b.harmonic, a.harmonic, 1e-12)
        close_results(b.random, a.random, 1e-12)
        f = np.geomspace(0.5, 3000, 400)
        close(b.transmissibility(f)[1], a.transmissibility(f)[1], 1e-12)
        # the modal loss factors of constant isolators
        k_i = b.model.direct.isolator_matrices
        close(b.modal.loss_factor, modal_loss_factors(a.modal.shapes, k_i, np.array(etas)), 1e-12)


def test_direct_solve_equals_modal_path_for_constant_isolators_batched():
    system = chapter3_system(True)
    system = system.with_isolators([dataclasses.replace(iso, loss_factor=eta)
                                    for iso, eta in zip(system.isolators, (0.05, 0.2, 0.3, 0.12))])
    settings = MonteCarloSettings(samples=6, seed=4, stiffness_pct=20, loss_factor_pct=30, position_m=0.005,
                                  orientation_rad=np.radians(5), point_m=0.003)
    arrays, points = sample_designs(system, settings)
    modal = MountModel.build(arrays)
    direct = MountModel.build(dataclasses.replace(arrays, frequency_dependence=FrequencyDependence.constant(4)))
    assert modal.direct is None and direct.receptance is None
    close(direct.modal.frequencies_hz, modal.modal.frequencies_hz, 1e-12)
    f = np.geomspace(0.5, 3000, 300)
    close(direct.transmissibility(points, f), modal.transmissibility(points, f), 1e-10)
    close_results(direct.harmonic(points, TONES), modal.harmonic(points, TONES), 1e-10)
    grid = random_grid(RANDOM, modal.modal.frequencies_hz, 0.05)
    for rnd in (RANDOM, COHERENT):
        close_results(direct.random(points, rnd, grid), modal.random(points, rnd, grid), 1e-10)


# --------------------------------------------------------------------------- closed forms


def test_single_axis_closed_form_per_frequency():
    t = table_type(TABLE)
    system = symmetric_system(t)
    f = np.geomspace(0.3, 3000, 500)
    ratio, eta = t.stiffness_ratio_and_loss(f)
    k1 = 4 * KY * ratio  # storage stiffness of the vertical mode
    w2 = (2 * np.pi * f) ** 2
    expected = k1**2 * (1 + eta**2) / ((k1 - MASS * w2) ** 2 + (k1 * eta) ** 2)
    tones = HarmonicExcitation(tuple(Tone(x, 0.5) for x in (3.0, 9.0, 17.0, 60.0)), ("y",))
    r = analyze(system, tones, RandomExcitation(PSD, ("y",)))
    cg = np.zeros((1, 3))
    ft = r.harmonic.frequencies_hz
    rt, et = t.stiffness_ratio_and_loss(ft)
    kct = 4 * KY * rt * (1 + 1j * et)
    w2t = (2 * np.pi * ft) ** 2
    tt = kct / (kct - MASS * w2t)
    rel = 0.5 * STANDARD_GRAVITY / w2t * np.abs(tt - 1)
    g = r.random.frequencies_hz
    rg, eg = t.stiffness_ratio_and_loss(g)
    k1g = 4 * KY * rg
    w2g = (2 * np.pi * g) ** 2
    t2 = k1g**2 * (1 + eg**2) / ((k1g - MASS * w2g) ** 2 + (k1g * eg) ** 2)
    kc = k1 * (1 + 1j * eta)
    for model in both_paths(r.model):
        tr = model.transmissibility(cg, f)
        close(np.abs(tr[:, 0, 1, 1]) ** 2, expected, 1e-12)
        close(tr[:, 0, 1, 1], kc / (kc - MASS * w2), 1e-12)
        assert np.abs(tr[:, 0, 0, 1]).max() < 1e-12 and np.abs(tr[:, 0, 2, 1]).max() < 1e-12
        # harmonic amplitudes, isolator deflection and force of the tones
        h = model.harmonic(cg, tones)
        close(h.acceleration_g[:, 0, 1], 0.5 * np.abs(tt), 1e-12)
        close(h.isolator_deflection_m[:, :, 1], np.repeat(rel[:, None], 4, axis=1), 1e-11)
        close(h.isolator_deflection_local_m[:, :, 1], np.repeat(rel[:, None], 4, axis=1), 1e-11)
        close(h.isolator_force_n[:, :, 1], np.repeat((rel * np.abs(kct / 4))[:, None], 4, axis=1), 1e-11)
        # random: the response PSD at the CG on the analysis grid
        rnd = model.random(cg, RandomExcitation(PSD, ("y",)), g)
        close(rnd.acceleration_psd_g2_per_hz[:, 0, 1], t2 * PSD(g), 1e-12)


def test_single_dof_self_consistent_frequency_equals_a_scalar_root_find():
    t = table_type(TABLE)
    r = analyze(symmetric_system(t))

    def residual(f):
        return f - np.sqrt(4 * KY * t.stiffness_ratio_and_loss(f)[0] / MASS) / (2 * np.pi)

    expected = brentq(residual, 0.1, 1000.0, xtol=1e-14, rtol=1e-15)
    mode = int(np.argmax(r.modal.kinetic_energy_fraction[:, 1]))  # the vertical translation
    assert r.modal.kinetic_energy_fraction[mode, 1] == pytest.approx(1.0, abs=1e-12)
    assert r.modal.frequencies_hz[mode] == pytest.approx(expected, rel=1e-9)
    assert abs(r.modal.frequencies_hz[mode] / expected - 1) < 1e-12
    static = np.sqrt(4 * KY / MASS) / (2 * np.pi)
    assert r.modal.static_stiffness_frequencies_hz[mode] == pytest.approx(static, rel=1e-12)
    # the mode's loss factor is the table's at its own frequency
    assert r.modal.loss_factor[mode] == pytest.approx(t.stiffness_ratio_and_loss(expected)[1], rel=1e-12)


def test_coupled_self_consistent_frequencies_equal_scalar_root_finds():
    system = chapter3_system(True)
    types = [table_type(TABLE, iso.stiffness_n_per_m, "A") if i < 2 else table_type(OTHER, iso.stiffness_n_per_m, "B")
             for i, iso in enumerate(system.isolators)]
    system = typed(system, types)
    r = analyze(system)
    assert not system.arrays().frequency_dependence.common_ratio
    k_i = r.model.direct.isolator_matrices
    m = system.body.mass_matrix

    def storage(f):
        return sum(t.stiffness_ratio_and_loss(f)[0] * k for t, k in zip(types, k_i))

    lam_s = eigh(k_i.sum(axis=0), m, eigvals_only=True)
    for mode in range(6):
        def residual(f, mode=mode):
            return f - np.sqrt(eigh(storage(f), m, eigvals_only=True)[mode]) / (2 * np.pi)

        lo = np.sqrt(lam_s[mode] * 1.0) / (2 * np.pi)
        hi = np.sqrt(lam_s[mode] * 2.2) / (2 * np.pi)
        expected = brentq(residual, lo, hi, xtol=1e-14, rtol=1e-15)
        assert r.modal.frequencies_hz[mode] == pytest.approx(expected, rel=1e-9)
        # the shape is the mass-normalised eigenvector of K'(f_r)
        phi = r.modal.shapes[:, mode]
        w2 = (2 * np.pi * r.modal.frequencies_hz[mode]) ** 2
        kp = storage(r.modal.frequencies_hz[mode])
        close(kp @ phi, w2 * (m @ phi), 1e-11)
        assert phi @ m @ phi == pytest.approx(1.0, rel=1e-12)
        # and its loss factor the energy ratio of loss to storage stiffness at f_r
        kpp = sum(t.complex_factor(r.modal.frequencies_hz[mode]).imag * k for t, k in zip(types, k_i))
        assert r.modal.loss_factor[mode] == pytest.approx(phi @ kpp @ phi / (phi @ kp @ phi), rel=1e-12)
    close(r.modal.static_stiffness_frequencies_hz, np.sqrt(lam_s) / (2 * np.pi), 1e-12)
    assert np.all(np.diff(r.modal.frequencies_hz) > 0)


def test_static_deflection_uses_the_static_stiffness_at_the_temperature():
    t = table_type(TABLE, static_factor=((-40, 2.0), (23, 1.0), (71, 0.9)))
    for temp, factor in ((-40.0, 2.0), (23.0, 1.0), (47.0, 0.95), (90.0, 0.9)):
        r = analyze(symmetric_system(t).at_temperature(temp))
        assert r.static.cg_translation_m == pytest.approx(
            [0, -MASS * STANDARD_GRAVITY / (4 * KY * factor), 0], rel=1e-12, abs=1e-18)
        assert r.modal.static_stiffness_frequencies_hz.max() == pytest.approx(
            analyze(symmetric_system(eta=0.1)).modal.frequencies_hz.max() * np.sqrt(factor), rel=1e-12)


def test_type_without_table_stays_on_the_modal_path_with_its_static_factor():
    t = IsolatorType("plain", (KX, KY, KZ), loss_factor=0.1, static_factor=((-40, 2.0), (23, 1.0)))
    system = symmetric_system(t).at_temperature(-8.5)
    assert not system.frequency_dependent
    r = analyze(system, TONES)
    assert r.model.direct is None
    scaled = symmetric_system(eta=0.1).with_isolators(
        [dataclasses.replace(iso, stiffness_n_per_m=iso.stiffness_n_per_m * 1.5)
         for iso in symmetric_system(eta=0.1).isolators])
    close(r.modal.frequencies_hz, analyze(scaled).modal.frequencies_hz, 1e-12)
    close_results(r.harmonic, analyze(scaled, TONES).harmonic, 1e-12)


# --------------------------------------------------------------------------- temperature


def test_shift_equals_rescaling_the_table_frequencies():
    stiffness = (9000.0, 11000.0, 8000.0)
    shifted = IsolatorType("S", stiffness, dynamic_table=TABLE, shift_table=NEOPRENE_SHIFT_TABLE)
    base = optomechanical_system()
    for temp in (-40.0, -10.0, 60.0):
        a_t = 10 ** float(shifted.log10_shift(temp))
        rescaled = IsolatorType("R", stiffness, dynamic_table=tuple((f / a_t, r, e) for f, r, e in TABLE))
        a = analyze(typed(base, [shifted] * 4).at_temperature(temp), TONES, RANDOM)
        b = analyze(typed(base, [rescaled] * 4), TONES, RANDOM)
        for key in ("frequencies_hz", "shapes", "loss_factor"):
            close(getattr(a.modal, key), getattr(b.modal, key), 1e-12)
        close_results(a.harmonic, b.harmonic, 1e-12)
        close_results(a.random, b.random, 1e-12)
        f = np.geomspace(1, 1000, 200)
        close(a.transmissibility(f)[1], b.transmissibility(f)[1], 1e-12)
        # and through the general solve
        solved = forced_solve(a.model)
        close(solved.transmissibility(a.point_positions_m, f), b.transmissibility(f)[1], 1e-12)
        close_results(solved.random(a.point_positions_m, RANDOM, b.random.frequencies_hz), b.random, 1e-12)


def test_common_factor_shortcut_equals_the_general_solve():
    neo = typical_neoprene([9000.0, 12000.0, 10000.0])
    system = typed(chapter3_system(True), [neo] * 4).at_temperature(-10.0)
    model = MountModel.build(system.arrays())
    assert model.direct.common_factor
    solved = forced_solve(model)
    pts = np.array([[0.0, 0.0, 0.0], [0.1, 0.02, 0.05]])
    f = np.geomspace(0.5, 3000, 300)
    close(model.transmissibility(pts, f), solved.transmissibility(pts, f), 1e-12)
    close_results(model.harmonic(pts, TONES), solved.harmonic(pts, TONES), 1e-12)
    grid = random_grid(RANDOM, model.modal.frequencies_hz, model.loss_factor_min)
    for rnd in (RANDOM, COHERENT):
        close_results(model.random(pts, rnd, grid), solved.random(pts, rnd, grid), 1e-12)


def test_cold_part_is_stiffer_and_wlf_pole_is_refused():
    neo = typical_neoprene([10000.0] * 3)
    system = typed(optomechanical_system(), [neo] * 4)
    f = {temp: analyze(system.at_temperature(temp)).modal.frequencies_hz for temp in (-40.0, 23.0, 71.0)}
    assert np.all(f[-40.0] > f[23.0]) and np.all(f[23.0] > f[71.0])
    wlf = typical_neoprene([10000.0] * 3, wlf=True)
    with pytest.raises(ModelError, match=r"temperature_c: -80 °C is at or below the pole of the WLF shift"):
        typed(optomechanical_system(), [wlf] * 4).at_temperature(-80.0)


# --------------------------------------------------------------------------- batches and Monte Carlo


def two_type_system():
    base = chapter3_system(True)
    types = [typical_neoprene(iso.stiffness_n_per_m, "N") if i % 2 else
             table_type(OTHER, iso.stiffness_n_per_m, "B", shift_table=((-50, 1.0), (23, 0.0), (80, -0.8)))
             for i, iso in enumerate(base.isolators)]
    return typed(base, types).at_temperature(0.0)


def test_batched_equals_one_by_one():
    system = two_type_system()
    settings = MonteCarloSettings(samples=5, seed=9, stiffness_pct=15, loss_factor_pct=25, position_m=0.004,
                                  orientation_rad=np.radians(4), point_m=0.002)
    arrays, points = sample_designs(system, settings)
    assert arrays.frequency_dependence is not None and arrays.stiffness_n_per_m.shape == (5, 4, 3)
    batch = MountModel.build(arrays)
    grid = random_grid(RANDOM, batch.modal.frequencies_hz, batch.loss_factor_min)
    f = np.geomspace(1, 500, 120)
    results = (batch.static(), batch.harmonic(points, TONES), batch.random(points, RANDOM, grid),
               batch.transmissibility(points, f))
    for s in range(5):
        one = dataclasses.replace(arrays, positions_m=arrays.positions_m[s], stiffness_n_per_m=arrays.stiffness_n_per_m[s],
                                  loss_factor=arrays.loss_factor[s], orientation_rad=arrays.orientation_rad[s])
        model = MountModel.build(one)
        for key in ("frequencies_hz", "shapes", "loss_factor", "static_stiffness_frequencies_hz"):
            close(getattr(batch.modal, key)[s], getattr(model.modal, key), 1e-12)
        singles = (model.static(), model.harmonic(points[s], TONES), model.random(points[s], RANDOM, grid),
                   model.transmissibility(points[s], f))
        for got, want in zip(results[:3], singles[:3]):
            for fld in dataclasses.fields(got):
                value = getattr(got, fld.name)
                if np.ndim(value) and np.shape(value)[0] == 5:
                    value = value[s]
                close(value, getattr(want, fld.name), 1e-12)
        close(results[3][s], singles[3], 1e-12)


def test_monte_carlo_deviations_scale_the_static_stiffness_and_the_loss_curve():
    neo = typical_neoprene([10000.0] * 3)
    system = typed(optomechanical_system(), [neo] * 4).at_temperature(23.0)
    arrays = system.arrays()
    deviated = dataclasses.replace(arrays, stiffness_n_per_m=arrays.stiffness_n_per_m * 1.07,
                                   loss_factor=arrays.loss_factor * 1.2)
    # the same as a type with 7 % stiffer springs and 20 % more loss at every frequency
    scaled = IsolatorType("scaled", tuple(1.07 * k for k in neo.stiffness_n_per_m),
                          dynamic_table=tuple((f, r, 1.2 * e) for f, r, e in neo.dynamic_table),
                          shift_table=neo.shift_table, static_factor=neo.static_factor)
    reference = typed(optomechanical_system(), [scaled] * 4).at_temperature(23.0)
    a, b = MountModel.build(deviated), MountModel.build(reference.arrays())
    f = np.geomspace(1, 1000, 150)
    pts = np.zeros((1, 3))
    close(a.transmissibility(pts, f), b.transmissibility(pts, f), 1e-12)
    close(a.modal.frequencies_hz, b.modal.frequencies_hz, 1e-12)
    direct = DirectReceptance.from_arrays(deviated, a.matrices)
    close(direct.complex_factors(f)[0], scaled.complex_factor(f, 23.0), 1e-13)


@pytest.mark.parametrize("temperature", [-40.0, 23.0, 71.0])
def test_grid_resolves_every_peak_with_frequency_dependent_isolators(temperature):
    neo = typical_neoprene([10000.0] * 3)
    system = typed(optomechanical_system(), [neo] * 4).at_temperature(temperature)
    model = MountModel.build(system.arrays())
    pts = np.array([[0.0, 0.0, 0.0], [-0.0784, -0.0544, -0.0535]])
    base = model.random(pts, RANDOM)
    fine = model.random(pts, RANDOM, grid=random_grid(RANDOM, model.modal.frequencies_hz, model.loss_factor_min,
                                                      density=4.0))
    assert fine.frequencies_hz.size > 3.5 * base.frequencies_hz.size
    for key in ("acceleration_grms", "displacement_rms_m", "isolator_deflection_rms_m",
                "isolator_deflection_local_rms_m", "isolator_force_rms_n"):
        close(getattr(base, key), getattr(fine, key), 1e-3)


def test_rms_of_single_axis_case_equals_quadrature_of_closed_form():
    from scipy.integrate import quad

    t = table_type(TABLE)
    r = analyze(symmetric_system(t), random=RandomExcitation(PSD, ("y",)))

    def psd_out(f):
        ratio, eta = t.stiffness_ratio_and_loss(f)
        k1 = 4 * KY * ratio
        w2 = (2 * np.pi * f) ** 2
        return k1**2 * (1 + eta**2) / ((k1 - MASS * w2) ** 2 + (k1 * eta) ** 2) * PSD(f)

    edges = np.unique(np.concatenate([PSD.frequencies_hz, [f for f, _, _ in TABLE if 5 < f < 2000]]))
    ms = sum(quad(psd_out, lo, hi, epsabs=0, epsrel=1e-12, limit=400)[0] for lo, hi in zip(edges[:-1], edges[1:]))
    assert r.random.acceleration_grms[0, 1] == pytest.approx(np.sqrt(ms), rel=1e-3)


def test_transmissibility_tends_to_identity_at_low_frequency_and_rigid_layout_is_reported():
    r = analyze(two_type_system())
    _, t = r.transmissibility(np.array([1e-3]))
    assert t[0, 0] == pytest.approx(np.eye(3), abs=1e-6)
    body = RigidBody(1.0, 0.01, 0.01, 0.01)
    one = MountSystem(body, [Isolator.of_type("I1", [0, 0, 0], table_type(TABLE, (1e3, 1e3, 1e3)))])
    with pytest.raises(ModelError, match="rigid-body mode"):
        analyze(one)


def test_designs_with_different_types_batched_equal_one_by_one():
    # a population choosing different catalog parts: the tables themselves carry the batch axis
    base = chapter3_system(True)
    neo = [typical_neoprene(iso.stiffness_n_per_m) for iso in base.isolators]
    other = [table_type(OTHER, iso.stiffness_n_per_m, "B") for iso in base.isolators]
    designs = [typed(base, neo), typed(base, [neo[0], other[1], neo[2], other[3]]), typed(base, other)]
    singles = [d.at_temperature(40.0).arrays() for d in designs]
    stacked = dataclasses.replace(
        singles[0],
        positions_m=np.stack([a.positions_m for a in singles]),
        stiffness_n_per_m=np.stack([a.stiffness_n_per_m for a in singles]),
        loss_factor=np.stack([a.loss_factor for a in singles]),
        orientation_rad=np.stack([a.orientation_rad for a in singles]),
        frequency_dependence=FrequencyDependence.stack([a.frequency_dependence for a in singles]),
    )
    batch = MountModel.build(stacked)
    pts = np.array([[0.0, 0.0, 0.0], [0.05, -0.02, 0.03]])
    grid = random_grid(RANDOM, batch.modal.frequencies_hz, batch.loss_factor_min)
    f = np.geomspace(1, 500, 100)
    rb, hb, tb = batch.random(pts, RANDOM, grid), batch.harmonic(pts, TONES), batch.transmissibility(pts, f)
    for s, arrays in enumerate(singles):
        one = MountModel.build(arrays)
        for key in ("frequencies_hz", "shapes", "loss_factor"):
            close(getattr(batch.modal, key)[s], getattr(one.modal, key), 1e-12)
        close(tb[s], one.transmissibility(pts, f), 1e-12)
        r1, h1 = one.random(pts, RANDOM, grid), one.harmonic(pts, TONES)
        for key in ("acceleration_grms", "isolator_deflection_rms_m", "isolator_force_rms_n"):
            close(getattr(rb, key)[s], getattr(r1, key), 1e-12)
        for key in ("acceleration_g", "isolator_deflection_local_m"):
            close(getattr(hb, key)[s], getattr(h1, key), 1e-12)


def test_monte_carlo_entry_points_equal_the_full_results():
    # what a frequency-dependent Monte Carlo batch calls: power per unit input and the
    # isolators' deflections alone
    system = two_type_system()
    settings = MonteCarloSettings(samples=3, seed=2, loss_factor_pct=20)
    arrays, points = sample_designs(system, settings)
    model = MountModel.build(arrays)
    grid = random_grid(RANDOM, model.modal.frequencies_hz, model.loss_factor_min)
    full = model.random(points, RANDOM, grid)
    from isolab.core.psd import quadrature_weights
    w_disp = quadrature_weights(grid, PSD(grid), extra_power=-4.0) * (STANDARD_GRAVITY / (2 * np.pi) ** 2) ** 2
    power, ms = model.direct.random_power(points, RANDOM, grid, isolators=True, weights=w_disp, deflection_only=True)
    close(power * PSD(grid)[:, None, None], full.acceleration_psd_g2_per_hz, 1e-13)
    assert ms.shape == (1, 3, 4, 3)
    close(np.sqrt(ms[0]), full.isolator_deflection_rms_m, 1e-13)
    h_full = model.harmonic(points, TONES)
    h_defl = model.direct.harmonic(points, TONES, deflection_only=True)
    close(h_defl.isolator_deflection_m, h_full.isolator_deflection_m, 1e-13)
    close(h_defl.acceleration_g, h_full.acceleration_g, 1e-13)
    assert h_defl.isolator_force_n.shape[-2] == 0
