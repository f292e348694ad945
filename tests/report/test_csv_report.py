"""CSV report: one file per table and curve set, units in the headers, numbers that round-trip."""

import csv

import numpy as np
import pytest

from isolab.core.limits import evaluate_limits
from isolab.io import example_paths
from isolab.report import csv_report, write_csv_report

EXAMPLES = [p.stem for p in example_paths()]


def read(path):
    with open(path, newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    return rows[0], rows[1:]


def column(path, header):
    head, rows = read(path)
    j = head.index(header)
    return np.array([float(r[j]) for r in rows])


@pytest.fixture(scope="module")
def written(cases, tmp_path_factory):
    folder = tmp_path_factory.mktemp("csv")
    return {name: (folder / name, write_csv_report(c.project, c.result, folder / name)) for name, c in cases.items()}


@pytest.mark.parametrize("name", EXAMPLES)
def test_every_file_parses_with_unique_unit_headers(cases, written, name):
    folder, files = written[name]
    assert sorted(files) == sorted(folder.iterdir())
    assert files[0].name == "index.csv"
    _, index = read(folder / "index.csv")
    assert sorted(r[0] for r in index) == sorted(f.name for f in files[1:])
    for f in files:
        head, rows = read(f)
        assert len(head) == len(set(head)), f"{f.name}: duplicate headers {head}"
        assert all(len(r) == len(head) for r in rows), f.name
    expected = {"body", "isolators", "points", "modal", "energy_distribution", "static_body", "static_isolators",
                "static_isolator_forces", "limits", "transmissibility"}
    c = cases[name]
    if c.result.harmonic is not None:
        expected |= {"tones", "harmonic_points", "harmonic_sum", "harmonic_isolators"}
    if c.result.random is not None:
        expected |= {"input_psd", "random_points", "random_isolators", "response_acceleration_psd",
                     "response_displacement_psd"}
    assert expected <= {f.stem for f in files}
    assert read(folder / "modal.csv")[0] == ["mode", "frequency [Hz]", "angular frequency [rad/s]"]


@pytest.mark.parametrize("name", EXAMPLES)
def test_csv_numbers_are_the_computed_numbers(cases, written, name):
    c = cases[name]
    r = c.result
    folder, _ = written[name]
    assert np.array_equal(column(folder / "modal.csv", "frequency [Hz]"), r.modal.frequencies_hz)
    ke = np.column_stack([column(folder / "energy_distribution.csv", f"{d} [%]")
                          for d in ("x", "y", "z", "rx", "ry", "rz")])
    assert np.allclose(ke, r.modal.kinetic_energy_fraction * 100, rtol=1e-14, atol=0)
    for i, a in enumerate("xyz"):
        assert np.allclose(column(folder / "static_isolators.csv", f"d{a} [mm]"),
                           r.static.isolator_deflection_m[:, i] * 1e3, rtol=1e-15, atol=0)
        assert np.allclose(column(folder / "static_isolator_forces.csv", f"F{a} [N]"), r.static.isolator_force_n[:, i],
                           rtol=1e-15, atol=0)
    head, rows = read(folder / "static_body.csv")
    assert rows[1][:2] == ["body rotation", "deg"]
    assert np.allclose([float(v) for v in rows[1][2:]], np.degrees(r.static.rotation_rad), rtol=1e-15, atol=0)
    if r.harmonic is not None:
        h = r.harmonic
        t, p = len(h.frequencies_hz), len(r.point_names)
        for i, a in enumerate("xyz"):
            acc = column(folder / "harmonic_points.csv", f"a{a} [g]").reshape(p, t)
            assert np.array_equal(acc, h.acceleration_g[:, :, i].T)
            defl = column(folder / "harmonic_isolators.csv", f"d{a} [mm]").reshape(-1, t)
            assert np.allclose(defl, h.isolator_deflection_m[:, :, i].T * 1e3, rtol=1e-15, atol=0)
        assert np.allclose(column(folder / "harmonic_sum.csv", "dy [mm]"), h.displacement_sum_m[:, 1] * 1e3,
                           rtol=1e-15, atol=0)
    if r.random is not None:
        rr = r.random
        for i, a in enumerate("xyz"):
            assert np.array_equal(column(folder / "random_points.csv", f"a{a} [g-rms]"), rr.acceleration_grms[:, i])
            assert np.allclose(column(folder / "random_isolators.csv", f"3-sigma d{a} [mm]"),
                               3e3 * rr.isolator_deflection_rms_m[:, i], rtol=1e-15, atol=0)
        assert np.array_equal(column(folder / "random_points.csv", "isolation performance [%]"),
                              rr.isolation_performance_pct)
        f = column(folder / "response_acceleration_psd.csv", "frequency [Hz]")
        assert np.array_equal(f, rr.frequencies_hz)
        assert np.array_equal(column(folder / "response_acceleration_psd.csv", "input [g^2/Hz]"),
                              rr.input_psd_g2_per_hz)
        for p, point in enumerate(r.point_names):
            assert np.array_equal(column(folder / "response_acceleration_psd.csv", f"{point} z [g^2/Hz]"),
                                  rr.acceleration_psd_g2_per_hz[:, p, 2])
        # the PSD breakpoints integrate to the input RMS
        assert column(folder / "input_psd.csv", "cumulative [g-rms]")[-1] == pytest.approx(rr.input_grms, rel=1e-12)


@pytest.mark.parametrize("name", ["thesis_ch3_inclined", "oh6a_instrument_panel"])
def test_transmissibility_curves_match_the_model(cases, written, name):
    c = cases[name]
    folder, _ = written[name]
    f = column(folder / "transmissibility.csv", "frequency [Hz]")
    lo, hi = c.project.model.analysis.frequency_range_hz
    assert f[0] == lo and f[-1] == hi and np.all(np.diff(f) > 0)
    _, t = c.result.transmissibility(frequencies_hz=f)
    for p, point in enumerate(c.result.point_names):
        for i, out in enumerate("xyz"):
            for j, inp in enumerate("xyz"):
                got = column(folder / "transmissibility.csv", f"{point} |T_{out}{inp}| [-]")
                assert np.allclose(got, np.abs(t[:, p, i, j]), rtol=1e-12, atol=1e-300)
    # quasi-static: the base motion goes straight through
    assert column(folder / "transmissibility.csv", "CG |T_yy| [-]")[0] == pytest.approx(1.0, abs=0.02)


def test_limits_file_matches_the_core_evaluation(cases, written):
    c = cases["oh6a_instrument_panel"]
    folder, _ = written["oh6a_instrument_panel"]
    checks = evaluate_limits(c.project.limits(), c.result.modal, c.result.static, c.result.harmonic, c.result.random,
                             c.result.point_names, [i.name for i in c.result.system.isolators])
    head, rows = read(folder / "limits.csv")
    assert head == ["limit", "sense", "limit value", "worst value", "unit", "where", "margin [%]", "status"]
    assert [r[7] for r in rows] == ["PASS" if c_.ok else "FAIL" for c_ in checks]
    assert [float(r[3]) for r in rows] == [float(c_.display_value) for c_ in checks]
    assert [float(r[6]) for r in rows] == pytest.approx([float(c_.margin) * 100 for c_ in checks], rel=1e-14)


def test_csv_failure_keeps_previous_files(cases, tmp_path, monkeypatch):
    c = cases["thesis_ch3_orthogonal"]
    folder = tmp_path / "csv"
    files = write_csv_report(c.project, c.result, folder)
    before = {f: f.read_bytes() for f in files}
    calls = {"n": 0}
    original = csv_report._write_rows  # each file is streamed: fail while writing the sixth

    def fails_late(stream, table):
        calls["n"] += 1
        if calls["n"] == 6:
            raise RuntimeError("table failed")
        return original(stream, table)

    monkeypatch.setattr(csv_report, "_write_rows", fails_late)
    with pytest.raises(RuntimeError, match="table failed"):
        write_csv_report(c.project, c.result, folder)
    assert {f: f.read_bytes() for f in folder.iterdir()} == before


def test_csv_target_that_is_a_file_is_a_clear_error(cases, tmp_path):
    c = cases["thesis_ch3_orthogonal"]
    target = tmp_path / "out"
    target.write_text("keep me")
    with pytest.raises(NotADirectoryError, match="is a file"):
        write_csv_report(c.project, c.result, target)
    assert target.read_text() == "keep me"


def test_csv_creates_the_folder(cases, tmp_path):
    c = cases["thesis_ch3_orthogonal"]
    files = write_csv_report(c.project, c.result, tmp_path / "a" / "b")
    assert all(f.parent == tmp_path / "a" / "b" for f in files)
