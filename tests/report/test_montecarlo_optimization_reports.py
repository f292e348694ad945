"""Monte Carlo and optimization sections of the PDF and CSV reports."""

import numpy as np
import pytest

from isolab.report import write_csv_report, write_pdf_report

from .conftest import montecarlo_of, pdf_text
from .test_csv_report import column, read
from .test_pdf_report import flat

pytest.importorskip("isolab.core.montecarlo")


@pytest.fixture(scope="module")
def mc_c130(cases):
    return montecarlo_of(cases["c130b_propeller"])


def test_montecarlo_sections(cases, mc_c130, tmp_path):
    case = cases["c130b_propeller"]
    mc = mc_c130
    pdf = write_pdf_report(case.project, case.result, tmp_path / "mc.pdf", montecarlo=mc)
    words = flat(pdf_text(pdf))
    assert "3 Monte Carlo tolerance analysis" in words
    assert "Monte Carlo: probability of violating each limit" in words
    stats = mc.stats["frequencies_hz"]
    for lo, hi in zip(stats.minimum, stats.maximum):
        assert f"{lo:.4f}" in words and f"{hi:.4f}" in words
    # the nominal sag violates the 1.5 mm limit, so every sample near it does too
    assert mc.exceed_probability["static_deflection_mm"] == 1.0
    assert "static isolator deflection 100.0 %" in words  # the summary on page 1
    assert "response acceleration PSD envelopes" in words

    files = write_csv_report(case.project, case.result, tmp_path / "csv", montecarlo=mc)
    names = {f.stem for f in files}
    assert {"montecarlo_settings", "montecarlo_frequencies_hz", "montecarlo_limits",
            "montecarlo_samples_frequencies_hz", "montecarlo_acceleration_psd_envelope"} <= names
    folder = tmp_path / "csv"
    assert np.array_equal(column(folder / "montecarlo_frequencies_hz.csv", "max [Hz]"), stats.maximum)
    assert np.array_equal(column(folder / "montecarlo_frequencies_hz.csv", "nominal [Hz]"),
                          case.result.modal.frequencies_hz)
    samples = np.column_stack([column(folder / "montecarlo_samples_frequencies_hz.csv", f"mode {k} [Hz]")
                               for k in range(1, 7)])
    assert np.array_equal(samples, mc.per_sample["frequencies_hz"])
    head, rows = read(folder / "montecarlo_limits.csv")
    p = dict(zip([r[0] for r in rows], [float(r[head.index("P(violated) [%]")]) for r in rows]))
    assert p["static isolator deflection"] == 100.0
    env = mc.psd_envelope
    got = column(folder / "montecarlo_acceleration_psd_envelope.csv", "Lens y max [g^2/Hz]")
    assert np.array_equal(got, env.acceleration_max_g2_per_hz[:, 1, 1])
    d = column(folder / "montecarlo_static_deflection_m.csv", "median [mm]")
    assert np.allclose(d, mc.stats["static_deflection_m"].median.ravel() * 1e3, rtol=1e-15, atol=0)
    # dynamic isolator deflections: statistics per isolator and axis, and every sample
    iso = mc.isolator_names[1]
    head, rows = read(folder / "montecarlo_random_isolator_deflection_3sigma_m.csv")
    items = [r[0] for r in rows]
    assert items[:3] == [f"{mc.isolator_names[0]} {a}" for a in "xyz"] and f"{iso} y" in items
    st = mc.stats["random_isolator_deflection_3sigma_m"]
    p95 = column(folder / "montecarlo_random_isolator_deflection_3sigma_m.csv", "95 % [mm]")
    np.testing.assert_allclose(p95, st.p95.ravel() * 1e3, rtol=1e-12)
    rms = column(folder / "montecarlo_samples_random_isolator_deflection_rms_m.csv", f"{iso} y [mm-rms]")
    np.testing.assert_allclose(rms, mc.per_sample["random_isolator_deflection_rms_m"][:, 1, 1] * 1e3, rtol=1e-12)
    assert "dynamic isolator deflection" in words


def test_montecarlo_without_kept_samples_and_harmonic(cases, tmp_path):
    case = cases["oh6a_instrument_panel"]
    mc = montecarlo_of(case, keep_samples=False, samples=40)
    pdf = write_pdf_report(case.project, case.result, tmp_path / "mc.pdf", montecarlo=mc)
    words = flat(pdf_text(pdf))
    assert "Monte Carlo: harmonic acceleration, sum over tones" in words
    assert "Over 40 valid samples." in words
    files = write_csv_report(case.project, case.result, tmp_path / "csv", montecarlo=mc)
    stems = {f.stem for f in files}
    assert "montecarlo_harmonic_acceleration_g" in stems  # per tone, in the CSV only
    assert "Monte Carlo: harmonic isolator deflection, sum over tones" in words
    head, rows = read(tmp_path / "csv" / "montecarlo_harmonic_isolator_deflection_m.csv")
    tones, isos = mc.tone_frequencies_hz, mc.isolator_names
    assert len(rows) == len(tones) * len(isos) * 3
    assert rows[4][0] == f"{tones[0]:g} Hz, {isos[1]} y"
    st = mc.stats["harmonic_isolator_deflection_m"]
    assert float(rows[4][head.index("max [mm]")]) == pytest.approx(st.maximum[0, 1, 1] * 1e3, rel=1e-12)
    assert "montecarlo_samples_static_deflection_m" not in stems  # not kept


@pytest.fixture(scope="module")
def optimum(cases):
    optim = pytest.importorskip("isolab.optim")
    return optim.optimize_project(cases["c130b_propeller"].project, seed=1, time_limit_s=10, population=8,
                                  generations=5)


def test_optimization_sections_after_a_montecarlo_section(cases, optimum, tmp_path):
    case = cases["c130b_propeller"]
    opt = optimum
    mc = montecarlo_of(case, keep_samples=False, samples=20)
    pdf = write_pdf_report(case.project, case.result, tmp_path / "opt.pdf", montecarlo=mc, optimization=opt)
    words = flat(pdf_text(pdf))
    assert "3 Monte Carlo tolerance analysis" in words and "4 Optimization" in words
    assert "Optimization: limits before and after" in words
    assert opt.message in words
    for f in opt.analysis.modal.frequencies_hz:
        assert format(f, ".5g") in words
    assert "Optimization convergence" in words
    files = write_csv_report(case.project, case.result, tmp_path / "csv", optimization=opt)
    folder = tmp_path / "csv"
    assert {"optimization_summary", "optimization_design", "optimization_history",
            "optimization_limits", "optimization_comparison"} <= {f.stem for f in files}
    assert len(read(folder / "optimization_history.csv")[1]) == len(opt.history)
    k = column(folder / "optimization_design.csv", "kq [N/m]")
    assert np.array_equal(k, [d["stiffness_n_per_m"][1] for d in opt.design])
    head, rows = read(folder / "optimization_comparison.csv")
    after = [float(r[2]) for r in rows if r[0].startswith("natural frequency")]
    assert np.array_equal(after, opt.analysis.modal.frequencies_hz)
    head, rows = read(folder / "optimization_limits.csv")
    assert [r[-1] for r in rows] == ["VIOLATED" if s["violated"] else "active" if s["active"] else "met"
                                     for s in opt.limits]


def test_location_optimization_draws_the_optimized_layout(cases, tmp_path):
    optim = pytest.importorskip("isolab.optim")
    case = cases["thesis_case5_discrete_fixed"]
    opt = optim.optimize_project(case.project, seed=1, time_limit_s=3, population=8, generations=3, polish=False)
    pdf = write_pdf_report(case.project, case.result, tmp_path / "loc.pdf", optimization=opt)
    words = flat(pdf_text(pdf))
    moved = any(d["position_mm"] != iso.position_mm for d, iso in zip(opt.design, case.project.model.isolators))
    assert ("Optimized design. Layout" in words) == moved
    assert "location optimization region" in words  # the design space in the layout legend
    assert opt.message in words
