"""Shock: pulses, the exact modal time integration, peaks, windows and the SRS.

References are independent of the code under test: closed forms of the undamped
SDOF, scipy's DOP853 at rtol 1e-12 integrated piece by piece between the pulse's
breakpoints, and a full 6-DOF integration with the same (modal viscous) damping.
"""

import dataclasses

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

from isolab.core import (
    Isolator,
    ModelError,
    MountModel,
    MountSystem,
    PointOfInterest,
    RigidBody,
    point_transfer,
    rotation_matrix,
)
from isolab.core.analysis import response_points
from isolab.core.units import STANDARD_GRAVITY as G0
from isolab.core.pulse_response import PulseResponse
from isolab.core.pulses import SHOCK_PRESETS, ShockCase, ShockPulse, preset_pulse, shock_cases
from isolab.core.shock import ShockModes, analyze_shock, box_corners, shock_response
from isolab.core.srs import pulse_spectrum, srs_frequencies_hz

from .conftest import chapter3_system, optomechanical_system

A, B = 0.1, 0.15  # half spacing of the symmetric layout [m]
KX, KY, KZ = 3000.0, 5000.0, 7000.0
MASS = 4.0
K_AXIS = (KX, KY, KZ)
T_PULSE = 0.011


def symmetric_system(eta, points=(), stiffness=(KX, KY, KZ)):
    """Four equal mounts in the CG plane y = 0: x, y, z translations decouple from the rotations."""
    body = RigidBody(MASS, 0.03, 0.05, 0.04)
    isolators = [Isolator(f"I{i}", [sx * A, 0.0, sz * B], stiffness, eta)
                 for i, (sx, sz) in enumerate([(1, 1), (-1, 1), (-1, -1), (1, -1)])]
    return MountSystem(body, isolators, [0, -G0, 0], points)


def omega(axis, stiffness=(KX, KY, KZ)):
    return np.sqrt(4 * stiffness[axis] / MASS)


# --------------------------------------------------------------------------- independent references

def shape_g(pulse: ShockPulse):
    """The pulse as a plain function of time [g] (written out again here, not taken from the code)."""
    p, d = pulse.peak_g, pulse.duration_s
    if pulse.kind == "half_sine":
        return lambda t: p * np.sin(np.pi * t / d) if 0 <= t < d else 0.0
    if pulse.kind == "terminal_peak_sawtooth":
        return lambda t: p * t / d if 0 <= t < d else 0.0
    if pulse.kind == "initial_peak_sawtooth":
        return lambda t: p * (1 - t / d) if 0 <= t < d else 0.0
    if pulse.kind == "trapezoid":
        r, f = pulse.rise_s, pulse.fall_s
        return lambda t: p * min(1.0, t / r, (d - t) / f) if 0 <= t < d else 0.0
    rows = pulse.time_history
    return lambda t: float(np.interp(t, rows[:, 0], rows[:, 1])) if rows[0, 0] <= t < rows[-1, 0] else 0.0


def integrate(rhs, y0, breaks, t):
    """solve_ivp (DOP853, rtol 1e-12) piece by piece between breakpoints, states at times t."""
    edges = np.unique(np.concatenate([[0.0], breaks, [t.max()]]))
    edges = edges[edges <= t.max()]
    out = np.empty((len(y0), t.size))
    y = np.array(y0, dtype=float)
    for e0, e1 in zip(edges[:-1], edges[1:]):
        sol = solve_ivp(rhs, (e0, e1), y, method="DOP853", rtol=1e-12, atol=1e-16, dense_output=True)
        inside = (t >= e0) & (t <= e1)
        if np.any(inside):
            out[:, inside] = sol.sol(t[inside])
        y = sol.y[:, -1]
    return out


def sdof_reference(pulse, w, zeta, t):
    """Base-excited SDOF x'' + 2ζω x' + ω² x = -a: relative displacement [m], absolute acceleration [g]."""
    a = shape_g(pulse)

    def rhs(tt, y):
        return [y[1], -a(tt) * G0 - 2 * zeta * w * y[1] - w**2 * y[0]]

    x, v = integrate(rhs, [0.0, 0.0], pulse.breakpoints_s(), np.asarray(t, dtype=float))
    return x, -(2 * zeta * w * v + w**2 * x) / G0


def undamped_half_sine(peak_g, duration, w, t):
    """Closed form of x'' + ω² x = -P g sin(Ωt) on [0, T], free after; Ω = π/T (also at Ω = ω)."""
    t = np.asarray(t, dtype=float)
    amp = peak_g * G0
    om = np.pi / duration

    def forced(tt):
        if abs(w - om) < 1e-12 * w:  # resonance
            return -amp / (2 * w**2) * (np.sin(w * tt) - w * tt * np.cos(w * tt)), \
                -amp / (2 * w**2) * (w**2 * tt * np.sin(w * tt))
        c = -amp / (w**2 - om**2)
        return c * (np.sin(om * tt) - om / w * np.sin(w * tt)), c * (om * np.cos(om * tt) - om * np.cos(w * tt))

    x_in, _ = forced(np.minimum(t, duration))
    x_t, v_t = forced(duration)
    tau = t - duration
    x_out = x_t * np.cos(w * tau) + v_t / w * np.sin(w * tau)
    return np.where(t <= duration, x_in, x_out)


def dense_peak(fun, t0, t1, n=200001):
    """max |fun| on [t0, t1] by dense sampling and a bounded scalar refinement."""
    t = np.linspace(t0, t1, n)
    v = np.abs(fun(t))
    i = int(np.argmax(v))
    res = minimize_scalar(lambda s: -abs(float(fun(np.array([s]))[0])), bounds=(t[max(i - 1, 0)], t[min(i + 1, n - 1)]),
                          method="bounded", options={"xatol": 1e-15})
    return max(v[i], -res.fun)


def pulses():
    table = [[0.0, 0.0], [0.002, 8.0], [0.005, 3.0], [0.009, 11.0], [0.012, 0.0]]
    return [
        ShockPulse("HS", "half_sine", 15.0, T_PULSE),
        ShockPulse("TPS", "terminal_peak_sawtooth", 20.0, T_PULSE),
        ShockPulse("IPS", "initial_peak_sawtooth", 20.0, T_PULSE),
        ShockPulse("TRAP", "trapezoid", 30.0, T_PULSE, 0.001, 0.003),
        ShockPulse("TAB", "table", time_history=table),
    ]


# --------------------------------------------------------------------------- the integrator


@pytest.mark.parametrize("pulse", pulses(), ids=lambda p: p.name)
def test_blocked_scan_equals_the_sequential_recursion(pulse):
    segments = pulse.segments(pulse.duration_s / 150)
    response = PulseResponse(segments)
    w = 2 * np.pi * np.array([3.0, 40.0, 900.0, 20000.0])
    zeta = np.array([0.0, 0.1, 0.05, 0.3])
    sigma = -zeta * w + 1j * w * np.sqrt(1 - zeta**2)
    states = response.node_states(sigma)
    g = np.zeros(sigma.shape, dtype=complex)
    ref = [g]
    for k, h in enumerate(np.diff(segments.nodes_s)):  # the step-by-step recursion, one step at a time
        g = np.exp(sigma * h) * g + response.increment(sigma, k, h)
        ref.append(g)
    ref = np.array(ref)
    assert np.abs(states - ref).max(axis=0) / np.abs(ref).max(axis=0) == pytest.approx(0, abs=1e-13)


def test_half_sine_segments_are_exact_at_any_node_spacing():
    pulse = ShockPulse("HS", "half_sine", 10.0, T_PULSE)
    sigma = np.array([-0.1 * 300 + 300j * np.sqrt(0.99)])
    coarse = PulseResponse(pulse.segments(T_PULSE / 3))
    fine = PulseResponse(pulse.segments(T_PULSE / 400))
    t = np.linspace(0, 0.05, 77)
    g_coarse = coarse.at(sigma, coarse.node_states(sigma), t)[0]
    g_fine = fine.at(sigma, fine.node_states(sigma), t)[0]
    assert np.abs(g_coarse - g_fine).max() <= 1e-13 * np.abs(g_fine).max()


# --------------------------------------------------------------------------- SDOF known answers


@pytest.mark.parametrize("resonant", [False, True])
def test_undamped_sdof_half_sine_equals_closed_form(resonant):
    w = omega(1)
    duration = np.pi / w if resonant else T_PULSE  # resonant: the sine at the natural frequency
    pulse = ShockPulse("HS", "half_sine", 12.0, duration)
    r = analyze_shock(symmetric_system(0.0), shock_cases(pulse, ["y"], "positive"), history_samples=1500)
    t = r.history.time_s[0]
    x = undamped_half_sine(12.0, duration, w, t)
    acc = -w**2 * x / G0
    scale = np.abs(acc).max()
    assert np.abs(r.history.acceleration_g[0, 0, 1] - acc).max() <= 1e-9 * scale
    assert np.abs(r.history.isolator_deflection_m[0, :, 1] - x).max() <= 1e-9 * np.abs(x).max()
    # the peaks are exact, not sampled
    peak = dense_peak(lambda s: w**2 * undamped_half_sine(12.0, duration, w, s) / G0, 0, r.window_s[0])
    assert r.acceleration_g[0, 0, 1] == pytest.approx(peak, rel=1e-9)
    defl = dense_peak(lambda s: undamped_half_sine(12.0, duration, w, s), 0, r.window_s[0])
    assert r.isolator_deflection_m[0, :, 1] == pytest.approx(np.full(4, defl), rel=1e-9)


@pytest.mark.parametrize("pulse", pulses(), ids=lambda p: p.name)
def test_damped_sdof_equals_reference_integration(pulse):
    eta = 0.2
    axis = 0
    w, zeta = omega(axis), eta / 2
    r = analyze_shock(symmetric_system(eta), shock_cases(pulse, ["x"], "positive"), history_samples=1200)
    t = r.history.time_s[0]
    x, acc = sdof_reference(pulse, w, zeta, t)
    assert np.abs(r.history.acceleration_g[0, 0, axis] - acc).max() <= 1e-6 * np.abs(acc).max()
    assert np.abs(r.history.isolator_deflection_m[0, :, axis] - x).max() <= 1e-6 * np.abs(x).max()
    assert np.abs(r.history.input_g[0] - [shape_g(pulse)(s) for s in t]).max() <= 1e-12 * pulse.peak_g
    # peaks against the densely sampled reference (which can only be lower, by < 1e-8)
    tt = np.linspace(0, r.window_s[0], 400001)
    xr, ar = sdof_reference(pulse, w, zeta, tt)
    assert r.acceleration_g[0, 0, axis] == pytest.approx(np.abs(ar).max(), rel=1e-6)
    assert r.acceleration_g[0, 0, axis] >= np.abs(ar).max() * (1 - 1e-9)
    assert r.isolator_deflection_m[0, 0, axis] == pytest.approx(np.abs(xr).max(), rel=1e-6)
    i = int(np.argmax(np.abs(ar)))
    assert r.acceleration.peak_time_s[0, 0, axis] == pytest.approx(tt[i], abs=2 * (tt[1] - tt[0]))


def test_decoupled_layout_equals_three_sdof_translations_and_no_rotation():
    eta = 0.1
    points = [PointOfInterest("P", [0.07, -0.04, 0.12]), PointOfInterest("Q", [-0.1, 0.05, -0.02])]
    system = symmetric_system(eta, points)
    pulse = ShockPulse("TPS", "terminal_peak_sawtooth", 20.0, T_PULSE)
    size, centre = [0.3, 0.2, 0.4], [0.01, 0.02, 0.0]
    r = analyze_shock(system, shock_cases(pulse), size, centre, history_samples=800)
    assert r.case_names == ["TPS x+", "TPS x-", "TPS y+", "TPS y-", "TPS z+", "TPS z-"]
    for c, case in enumerate(r.cases):
        j, s = case.axis, case.polarity
        t = r.history.time_s[c]
        x, acc = sdof_reference(pulse, omega(j), eta / 2, t)
        # every point moves with the CG along the excited axis: no rotation is excited
        for p in range(3):
            assert np.abs(r.history.acceleration_g[c, p, j] - s * acc).max() <= 1e-6 * np.abs(acc).max()
            others = np.delete(r.history.acceleration_g[c, p], j, axis=0)
            assert np.abs(others).max() <= 1e-9 * np.abs(acc).max()
        assert np.abs(r.history.isolator_deflection_m[c, :, j] - s * x).max() <= 1e-6 * np.abs(x).max()
        tt = np.linspace(0, r.window_s[c], 200001)
        xr, ar = sdof_reference(pulse, omega(j), eta / 2, tt)
        assert r.acceleration_g[c, :, j] == pytest.approx(np.full(3, np.abs(ar).max()), rel=1e-6)
        assert r.isolator_deflection_m[c, :, j] == pytest.approx(np.full(4, np.abs(xr).max()), rel=1e-6)
        # the box corners translate with the body: excursion = SDOF relative displacement
        assert r.corner_excursion.maximum[c, :, j] == pytest.approx(np.full(8, (s * xr).max()), rel=1e-6)
        assert r.corner_excursion.minimum[c, :, j] == pytest.approx(np.full(8, (s * xr).min()), rel=1e-6)
        assert r.clearance_m[c, j] == pytest.approx(np.abs(xr).max(), rel=1e-6)
        assert np.delete(r.clearance_m[c], j).max() <= 1e-9 * np.abs(xr).max()
    assert r.corners_m == pytest.approx(box_corners(size, centre))


def test_coupled_layout_equals_full_six_dof_integration():
    """Inclined isolators with different loss factors: all outputs against M z'' + C z' + K z = -M S a."""
    system = chapter3_system(True)
    isolators = [dataclasses.replace(iso, loss_factor=eta) for iso, eta in zip(system.isolators, [0.1, 0.2, 0.3, 0.15])]
    system = system.with_isolators(isolators)
    model = MountModel.build(system.arrays())
    names, points = response_points(system)
    pulse = ShockPulse("TRAP", "trapezoid", 25.0, 0.008, 0.001, 0.002)
    case = ShockCase("TRAP z-", pulse, 2, -1)
    corners = box_corners([0.2, 0.05, 0.15], [0.0, 0.01, 0.0])
    r = shock_response(model, [case], points, corners, history_samples=900)
    modes = ShockModes.from_model(model)
    m, phi, w = modes.mass, modes.shapes, 2 * np.pi * modes.frequencies_hz
    c = m @ phi @ np.diag(2 * modes.damping_ratio * w) @ phi.T @ m  # the modal damping the shock analysis uses
    k, m_inv = model.matrices.stiffness, np.linalg.inv(m)
    a = shape_g(pulse)

    def rhs(t, y):
        base = np.zeros(6)
        base[2] = a(t) * G0  # -S a_b with a_b = -a e_z (negative polarity)
        return np.concatenate([y[6:], m_inv @ (-c @ y[6:] - k @ y[:6]) + base])

    t = r.history.time_s[0]
    y = integrate(rhs, np.zeros(12), pulse.breakpoints_s(), t)
    z, absolute = y[:6], m_inv @ (-c @ y[6:] - k @ y[:6])  # absolute = z'' + S a
    acc = np.einsum("pij,jt->pit", point_transfer(points), absolute) / G0
    arrays = system.arrays()
    defl = np.einsum("nij,njk,kt->nit", rotation_matrix(arrays.orientation_rad), point_transfer(arrays.positions_m), z)
    corner = np.einsum("cij,jt->cit", point_transfer(corners), z)
    assert np.abs(r.history.acceleration_g[0] - acc).max() <= 1e-8 * np.abs(acc).max()
    assert np.abs(r.history.isolator_deflection_m[0] - defl).max() <= 1e-8 * np.abs(defl).max()
    tt = np.linspace(0, r.window_s[0], 100001)
    yy = integrate(rhs, np.zeros(12), pulse.breakpoints_s(), tt)
    corner_tt = np.einsum("cij,jt->cit", point_transfer(corners), yy[:6])
    acc_tt = np.einsum("pij,jt->pit", point_transfer(points), m_inv @ (-c @ yy[6:] - k @ yy[:6])) / G0
    scale = np.abs(acc_tt).max()
    assert np.abs(r.acceleration_g[0] - np.abs(acc_tt).max(axis=-1)).max() <= 1e-6 * scale
    assert np.abs(r.corner_excursion.maximum[0] - corner_tt.max(axis=-1)).max() <= 1e-6 * np.abs(corner).max()
    assert np.abs(r.corner_excursion.minimum[0] - corner_tt.min(axis=-1)).max() <= 1e-6 * np.abs(corner).max()
    assert r.window_complete.all()


# --------------------------------------------------------------------------- invariants


def test_zero_input_gives_zero():
    pulse = ShockPulse("ZERO", "table", time_history=[[0.0, 0.0], [0.01, 0.0], [0.02, 0.0]])
    r = analyze_shock(optomechanical_system(), shock_cases(pulse), [0.26, 0.12, 0.27],
                      srs_frequencies_hz=[5.0, 50.0, 500.0])
    for ext in (r.acceleration, r.isolator_deflection, r.corner_excursion):
        assert np.all(ext.maximum == 0) and np.all(ext.minimum == 0)
    assert np.all(r.history.acceleration_g == 0)
    assert np.all(r.spectrum.input_g == 0) and np.all(r.spectrum.acceleration_g == 0)


def test_responses_scale_linearly_with_peak_g():
    system = optomechanical_system()
    runs = [analyze_shock(system, shock_cases(ShockPulse("HS", "half_sine", p, T_PULSE)), [0.26, 0.12, 0.27],
                          srs_frequencies_hz=[8.0, 30.0, 300.0]) for p in (10.0, 30.0)]
    for name in ("acceleration", "isolator_deflection", "corner_excursion"):
        low, high = getattr(runs[0], name), getattr(runs[1], name)
        assert high.peak == pytest.approx(3 * low.peak, rel=1e-12)
        assert high.peak_time_s == pytest.approx(low.peak_time_s, abs=1e-9)  # a flat maximum: time to ~sqrt(eps)
    assert runs[1].spectrum.acceleration_g == pytest.approx(3 * runs[0].spectrum.acceleration_g, rel=1e-12)
    assert runs[1].spectrum.input_g == pytest.approx(3 * runs[0].spectrum.input_g, rel=1e-12)


def test_polarity_flips_the_sign():
    r = analyze_shock(chapter3_system(True), shock_cases(preset_pulse("functional_20g_11ms_sawtooth"), ["y"]),
                      [0.2, 0.05, 0.15])
    plus, minus = 0, 1
    assert r.cases[minus].polarity == -1
    for ext in (r.acceleration, r.isolator_deflection, r.corner_excursion):
        assert ext.maximum[minus] == pytest.approx(-ext.minimum[plus], abs=1e-15)
        assert ext.minimum_time_s[minus] == pytest.approx(ext.maximum_time_s[plus], abs=1e-15)
        assert ext.peak[minus] == pytest.approx(ext.peak[plus], rel=1e-15)
    h = r.history
    assert h.acceleration_g[minus] == pytest.approx(-h.acceleration_g[plus], abs=1e-15)
    assert h.input_g[minus] == pytest.approx(-h.input_g[plus], abs=1e-15)


def test_batched_population_equals_designs_one_by_one():
    system = optomechanical_system()
    arrays = system.arrays()
    rng = np.random.default_rng(3)
    s = 5
    batched = dataclasses.replace(
        arrays,
        stiffness_n_per_m=arrays.stiffness_n_per_m * rng.uniform(0.4, 2.5, (s, 4, 3)),
        positions_m=arrays.positions_m + rng.uniform(-0.01, 0.01, (s, 4, 3)),
        loss_factor=arrays.loss_factor * rng.uniform(0.5, 1.5, (s, 4)),
        orientation_rad=rng.uniform(-0.2, 0.2, (s, 4, 3)),
    )
    points = np.array([[0.0, 0.0, 0.0], [-0.0784, -0.0544, -0.0535]]) + rng.uniform(-0.005, 0.005, (s, 2, 3))
    corners = box_corners([0.26, 0.12, 0.27])
    cases = shock_cases(ShockPulse("TPS", "terminal_peak_sawtooth", 20.0, T_PULSE), ["x", "z"]) + \
        shock_cases(ShockPulse("HS", "half_sine", 15.0, 0.006), ["y"], "negative")
    srs = [4.0, 15.0, 120.0]
    together = shock_response(MountModel.build(batched), cases, points, corners, srs_frequencies_hz=srs)
    assert together.acceleration_g.shape == (s, 5, 2, 3)
    for i in range(s):
        one = dataclasses.replace(arrays, stiffness_n_per_m=batched.stiffness_n_per_m[i],
                                  positions_m=batched.positions_m[i], loss_factor=batched.loss_factor[i],
                                  orientation_rad=batched.orientation_rad[i])
        alone = shock_response(MountModel.build(one), cases, points[i], corners, srs_frequencies_hz=srs)
        for name in ("acceleration", "isolator_deflection", "corner_excursion"):
            a, b = getattr(together, name), getattr(alone, name)
            assert a.peak[i] == pytest.approx(b.peak, rel=1e-9, abs=1e-12 * b.peak.max())
        assert together.spectrum.acceleration_g[i] == pytest.approx(alone.spectrum.acceleration_g, rel=1e-9)
        assert alone.window_complete.all()


def test_unstable_member_gives_infinite_peaks_and_no_crash():
    system = optomechanical_system()
    arrays = system.arrays()
    stiffness = np.stack([arrays.stiffness_n_per_m, arrays.stiffness_n_per_m])
    positions = np.stack([arrays.positions_m, np.zeros((4, 3))])  # all at the CG: no rotational stiffness
    batched = dataclasses.replace(arrays, stiffness_n_per_m=stiffness, positions_m=positions,
                                  loss_factor=np.stack([arrays.loss_factor] * 2),
                                  orientation_rad=np.stack([arrays.orientation_rad] * 2))
    r = shock_response(MountModel.build(batched), shock_cases(preset_pulse("half_sine_15g_11ms")), np.zeros((1, 3)))
    assert r.stable.tolist() == [True, False]
    assert np.all(np.isfinite(r.acceleration_g[0])) and np.all(np.isinf(r.acceleration_g[1]))
    assert not r.window_complete[1].any()


def test_time_grid_and_window():
    system = optomechanical_system()
    model = MountModel.build(system.arrays())
    pulse = ShockPulse("HS", "half_sine", 15.0, 0.02)
    r = shock_response(model, shock_cases(pulse, ["x"], "positive"), np.zeros((1, 3)), history_samples=500)
    f = model.modal.frequencies_hz
    assert r.time_step_s[0] <= min(0.02 / 200, 1 / (40 * f.max())) * (1 + 1e-12)
    assert r.window_s[0] >= 0.02 + 3 / f.min()
    assert r.window_complete.all()
    assert r.history.time_s.shape == (1, 500)
    assert np.all(np.diff(r.history.time_s[0]) >= 0) and r.history.time_s[0, -1] == pytest.approx(r.window_s[0])


def test_lightly_damped_tail_is_lengthened_until_no_later_peak(monkeypatch):
    """x and z translations at close frequencies, coupled by inclined mounts, beat: the cross-axis
    peak comes long after the pulse. The window grows until the decay envelope rules out a later peak."""
    import isolab.core.shock as shock

    body = RigidBody(4.0, 0.03, 0.05, 0.04)
    isolators = [Isolator(f"I{i}", [sx * A, 0, sz * B], [3000, 5000, 3090], 0.01, np.radians([0, 20, 0]))
                 for i, (sx, sz) in enumerate([(1, 1), (-1, 1), (-1, -1), (1, -1)])]
    model = MountModel.build(MountSystem(body, isolators).arrays())
    cases = [ShockCase("HS x+", ShockPulse("HS", "half_sine", 10.0, 0.005), 0)]
    grown = shock_response(model, cases, np.zeros((1, 3)), tail_periods=1.0)
    assert grown.window_complete.all()
    monkeypatch.setattr(shock, "_MAX_TAIL_PERIODS", 1.0)
    short = shock_response(model, cases, np.zeros((1, 3)), tail_periods=1.0)
    assert not short.window_complete.any()
    assert short.acceleration_g[0, 0, 2] < 0.2 * grown.acceleration_g[0, 0, 2]  # the beat peak is missed
    monkeypatch.setattr(shock, "_MAX_TAIL_PERIODS", 200.0)
    long = shock_response(model, cases, np.zeros((1, 3)), tail_periods=200.0)
    assert grown.acceleration_g == pytest.approx(long.acceleration_g, rel=1e-9, abs=1e-15)
    assert grown.window_s[0] < long.window_s[0]


def test_modes_hook_sets_the_modal_damping():
    system = symmetric_system(0.1)
    model = MountModel.build(system.arrays())
    modes = ShockModes.from_model(model)
    assert modes.damping_ratio == pytest.approx(np.full(6, 0.05), rel=1e-12)
    heavier = dataclasses.replace(modes, damping_ratio=2 * modes.damping_ratio)
    cases = shock_cases(preset_pulse("half_sine_15g_11ms"), ["y"], "positive")
    via_hook = shock_response(model, cases, np.zeros((1, 3)), modes=heavier)
    direct = shock_response(MountModel.build(symmetric_system(0.2).arrays()), cases, np.zeros((1, 3)))
    assert via_hook.acceleration_g == pytest.approx(direct.acceleration_g, rel=1e-12)


# --------------------------------------------------------------------------- shock response spectra


def sdof_srs_reference(pulse, f, q):
    w, zeta = 2 * np.pi * f, 1 / (2 * q)
    t = np.linspace(0, pulse.duration_s + 3 / f, 300001)
    _, acc = sdof_reference(pulse, w, zeta, t)
    i = int(np.argmax(np.abs(acc)))
    t_fine = np.linspace(t[max(i - 1, 0)], t[min(i + 1, t.size - 1)], 2001)
    return max(np.abs(acc).max(), np.abs(sdof_reference(pulse, w, zeta, t_fine)[1]).max())


@pytest.mark.parametrize("pulse", pulses()[:2], ids=lambda p: p.name)
def test_input_srs_matches_independent_sdof_sweep(pulse):
    f = np.array([3.0, 45.0, 250.0, 1300.0])
    srs = pulse_spectrum(pulse, f, q=10.0)
    ref = np.array([sdof_srs_reference(pulse, fj, 10.0) for fj in f])
    assert srs == pytest.approx(ref, rel=1e-8)


def test_input_srs_known_shape():
    pulse = ShockPulse("HS", "half_sine", 10.0, T_PULSE)
    # nearly undamped: low-frequency asymptote ω ΔV (ΔV = 2 P T / π for the half-sine)
    f_low = np.array([0.01, 0.02]) / T_PULSE
    srs = pulse_spectrum(pulse, f_low, q=1e7)
    asymptote = 2 * np.pi * f_low * pulse.velocity_change_m_per_s / G0
    assert pulse.velocity_change_m_per_s == pytest.approx(2 * 10.0 * G0 * T_PULSE / np.pi, rel=1e-14)
    assert srs == pytest.approx(asymptote, rel=3e-3)
    # undamped half-sine: the residual spectrum in closed form, 2 r |cos(π f T)| / |r² - 1| P with r = 2 f T
    f_res = np.array([0.2, 0.7, 1.2]) / T_PULSE
    r = 2 * f_res * T_PULSE
    residual = 10.0 * 2 * r * np.abs(np.cos(np.pi * f_res * T_PULSE)) / np.abs(r**2 - 1)
    primary = [dense_peak(lambda s, w=2 * np.pi * f: w**2 * undamped_half_sine(10.0, T_PULSE, w, s) / G0, 0, T_PULSE)
               for f in f_res]
    assert pulse_spectrum(pulse, f_res, q=1e9) == pytest.approx(np.maximum(residual, primary), rel=1e-7)
    # high frequency: the oscillator follows the input
    assert pulse_spectrum(pulse, [50 / T_PULSE], q=10.0)[0] == pytest.approx(10.0, rel=2e-3)
    f = srs_frequencies_hz(1.0, 2000.0, 6)
    assert f[0] == 1.0 and f[-1] == pytest.approx(2000.0) and np.allclose(np.diff(np.log2(f)), np.log2(2000) / 66)


def test_response_srs_equals_oscillator_on_the_body():
    """SRS at a point of the decoupled layout: body SDOF + oscillator integrated together."""
    eta = 0.1
    system = symmetric_system(eta)
    pulse = ShockPulse("TPS", "terminal_peak_sawtooth", 20.0, T_PULSE)
    wb = omega(1)
    f = np.array([2.0, 9.0, wb / (2 * np.pi), 60.0, 700.0])  # the third coincides with the body pole (ζ = 0.05)
    r = analyze_shock(system, shock_cases(pulse, ["y"], "positive"), srs_frequencies_hz=f, q=10.0)
    a = shape_g(pulse)
    for j, fj in enumerate(f):
        w, zeta = 2 * np.pi * fj, 0.05

        def rhs(t, y, w=w):
            x_abs_b = -(2 * 0.05 * wb * y[1] + wb**2 * y[0])  # body absolute acceleration [m/s²]
            return [y[1], -a(t) * G0 - 2 * 0.05 * wb * y[1] - wb**2 * y[0],
                    y[3], -x_abs_b - 2 * zeta * w * y[3] - w**2 * y[2]]

        end = max(r.window_s[0], T_PULSE + 2 / fj) + 2 / fj
        t = np.linspace(0, end, 400001)
        y = integrate(rhs, np.zeros(4), pulse.breakpoints_s(), t)
        ref = np.abs(2 * zeta * w * y[3] + w**2 * y[2]).max() / G0
        rel = 1e-5 if j == 2 else 1e-7  # the coincident oscillator is moved by 2e-6 in frequency
        assert r.spectrum.acceleration_g[0, 0, 1, j] == pytest.approx(ref, rel=rel)
    assert r.spectrum.input_g[0] == pytest.approx(pulse_spectrum(pulse, f), rel=1e-12)


# --------------------------------------------------------------------------- pulses, cases, presets


def test_pulse_shapes_and_segments():
    for pulse in pulses():
        t = np.linspace(-0.001, 0.013, 1401)
        expected = np.array([shape_g(pulse)(s) for s in t])
        assert pulse.acceleration_g(t) == pytest.approx(expected, abs=1e-12 * pulse.peak_g)
        seg = pulse.segments(pulse.duration_s / 37)
        assert np.max(np.diff(seg.nodes_s)) <= pulse.duration_s / 37 * (1 + 1e-12)
        assert set(np.round(pulse.breakpoints_s(), 15)) <= set(np.round(seg.nodes_s, 15))
    table = ShockPulse("T", "table", peak_g=5.0, time_history=[[0.001, -2.0], [0.004, 4.0]])
    assert table.peak_g == 5.0 and table.duration_s == 0.004
    assert table.acceleration_g([0.0005, 0.001, 0.004]) == pytest.approx([0.0, -2.5, 0.0])


def test_shock_cases_names_and_polarity():
    pulse = preset_pulse("crash_hazard_40g_11ms_sawtooth", "CH-40g")
    assert [c.name for c in shock_cases(pulse, ["z", "x"], "both")] == ["CH-40g z+", "CH-40g z-", "CH-40g x+",
                                                                           "CH-40g x-"]
    neg = shock_cases(pulse, ["y"], "negative")
    assert [(c.name, c.axis, c.polarity) for c in neg] == [("CH-40g y-", 1, -1)]
    assert len(shock_cases(pulse)) == 6


def test_presets_are_labelled_typical():
    assert {"functional_20g_11ms_sawtooth", "crash_hazard_40g_11ms_sawtooth", "half_sine_15g_11ms"} <= set(SHOCK_PRESETS)
    for preset in SHOCK_PRESETS.values():
        assert "(typical)" in preset.title
        assert preset.pulse().label
    fs = preset_pulse("functional_20g_11ms_sawtooth")
    assert (fs.kind, fs.peak_g, fs.duration_s) == ("terminal_peak_sawtooth", 20.0, 0.011)


W = "excitation.shock[2]"


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: ShockPulse("S", "square", 10, 0.01, where=W), r"excitation.shock\[2\].pulse: expected one of half_sine"),
        (lambda: ShockPulse("", "half_sine", 10, 0.01, where=W), r"\.name: expected a non-empty name"),
        (lambda: ShockPulse("S", "half_sine", 10, 0.0, where=W), r"excitation.shock\[2\].duration_ms: expected a "
                                                                  r"positive duration, got 0 ms"),
        (lambda: ShockPulse("S", "half_sine", 10, -0.011, where=W), r"\.duration_ms: .*got -11 ms"),
        (lambda: ShockPulse("S", "half_sine", 10, None, where=W), r"\.duration_ms: a half_sine pulse needs"),
        (lambda: ShockPulse("S", "half_sine", float("nan"), 0.01, where=W), r"\.peak_g: expected a finite number"),
        (lambda: ShockPulse("S", "half_sine", -5, 0.01, where=W), r"\.peak_g: expected a positive peak"),
        (lambda: ShockPulse("S", "half_sine", "big", 0.01, where=W), r"\.peak_g: expected a number, got 'big'"),
        (lambda: ShockPulse("S", "half_sine", 10, float("inf"), where=W), r"\.duration_ms: expected a finite"),
        (lambda: ShockPulse("S", "trapezoid", 10, 0.01, 0.006, 0.005, where=W),
         r"\.rise_ms: rise \+ fall \(6 ms \+ 5 ms\) exceeds the duration 10 ms"),
        (lambda: ShockPulse("S", "trapezoid", 10, 0.01, None, 0.005, where=W), r"\.rise_ms: a trapezoid pulse needs"),
        (lambda: ShockPulse("S", "trapezoid", 10, 0.01, 0.001, -0.001, where=W), r"\.fall_ms: expected a non-negative"),
        (lambda: ShockPulse("S", "half_sine", 10, 0.01, rise_s=0.001, where=W), r"\.rise_ms: only a trapezoid"),
        (lambda: ShockPulse("S", "table", where=W), r"\.time_history: a table pulse needs rows"),
        (lambda: ShockPulse("S", "table", time_history=[[0, 1]], where=W), r"\.time_history: expected at least 2 rows"),
        (lambda: ShockPulse("S", "table", time_history=[[0, 1], [0.002, 2], [0.001, 0]], where=W),
         r"\.time_history\[2\]\[0\]: times must increase, got 0.001 s after 0.002 s"),
        (lambda: ShockPulse("S", "table", time_history=[[0, 1], [0.002, float("nan")]], where=W),
         r"\.time_history\[1\]\[1\]: expected a finite number"),
        (lambda: ShockPulse("S", "table", time_history=[[-0.001, 1], [0.002, 2]], where=W),
         r"\.time_history\[0\]\[0\]: expected a time >= 0 s"),
        (lambda: ShockPulse("S", "table", time_history=[[0, 1, 2], [0.002, 2, 3]], where=W),
         r"\.time_history\[0\]: expected a row \[t_s, a_g\] of 2 numbers, got 3"),
        (lambda: ShockPulse("S", "table", time_history=[[0, 0], [0.002, 0]], peak_g=3, where=W),
         r"\.peak_g: the time history is all zero"),
        (lambda: ShockPulse("S", "table", 1.0, 0.005, time_history=[[0, 0], [0.002, 1]], where=W),
         r"\.duration_ms: a table pulse lasts as long as its time history \(2 ms\)"),
        (lambda: shock_cases(ShockPulse("S", "half_sine", 10, 0.01, where=W), ["x", "w"]),
         r"excitation.shock\[2\].axes\[1\]: expected one of x, y, z, got 'w'"),
        (lambda: shock_cases(ShockPulse("S", "half_sine", 10, 0.01, where=W), ["x", "x"]), r"\.axes\[1\]: axis x"),
        (lambda: shock_cases(ShockPulse("S", "half_sine", 10, 0.01, where=W), ["x"], "up"),
         r"excitation.shock\[2\].polarity: expected one of both, positive, negative, got 'up'"),
        (lambda: box_corners([0.1, 0, 0.1]), r"body.dimensions_mm: expected 3 positive numbers"),
        (lambda: preset_pulse("big_bang"), r"shock preset: expected one of"),
    ],
)
def test_bad_shock_input_names_the_field(make, message):
    with pytest.raises(ModelError, match=message):
        make()


def test_bad_analysis_settings():
    model = MountModel.build(optomechanical_system().arrays())
    cases = shock_cases(preset_pulse("half_sine_15g_11ms"))
    with pytest.raises(ModelError, match="expected at least one load case"):
        shock_response(model, [], np.zeros((1, 3)))
    with pytest.raises(ModelError, match="samples_per_period: expected an integer >= 4"):
        shock_response(model, cases, np.zeros((1, 3)), samples_per_period=2)
    with pytest.raises(ModelError, match=r"SRS q: expected a quality factor > 0.5"):
        shock_response(model, cases, np.zeros((1, 3)), srs_frequencies_hz=[10.0], q=0.2)
    with pytest.raises(ModelError, match=r"SRS frequencies: expected positive finite"):
        shock_response(model, cases, np.zeros((1, 3)), srs_frequencies_hz=[10.0, -1.0])


def test_batched_points_on_one_design_and_the_loss_factor_hook():
    system = optomechanical_system()
    model = MountModel.build(system.arrays())
    points = np.array([[[0.0, 0.0, 0.0]], [[0.05, -0.02, 0.1]]])  # (2, 1, 3): Monte Carlo point deviations only
    cases = shock_cases(preset_pulse("half_sine_15g_11ms"), ["z"], "positive")
    both = shock_response(model, cases, points)
    assert both.acceleration_g.shape == (2, 1, 1, 3)
    for i in range(2):
        assert both.acceleration_g[i] == pytest.approx(shock_response(model, cases, points[i]).acceleration_g, rel=1e-12)
    modes = ShockModes.from_model(model)
    eta = np.einsum("ir,ij,jr->r", modes.shapes, model.matrices.damping_stiffness, modes.shapes) / \
        model.modal.eigenvalues
    hook = ShockModes.from_loss_factors(modes.frequencies_hz, eta, modes.shapes, modes.mass)
    assert shock_response(model, cases, points[1], modes=hook).acceleration_g == \
        pytest.approx(both.acceleration_g[1], rel=1e-12)
