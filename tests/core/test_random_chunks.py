"""The random response in frequency chunks: the same numbers, progress per chunk, a clear size limit."""

import importlib

import numpy as np
import pytest

from isolab.core import ModelError, analyze, random_response
from isolab.io import EXAMPLES_DIR, load_project


@pytest.fixture(scope="module")
def c130():
    p = load_project(EXAMPLES_DIR / "c130b_propeller.isoproj")
    return p.system(), p.random()


def test_chunks_change_nothing_but_rounding(c130, monkeypatch):
    module = importlib.import_module("isolab.core.random_response")  # isolab.core.random_response is the function

    system, random = c130
    whole = analyze(system, None, random)
    r0 = whole.random
    monkeypatch.setattr(module, "_CHUNK_NUMBERS", 500)  # a few frequencies per chunk
    seen = []
    model = whole.model
    r1 = model.random(whole.point_positions_m, random, r0.frequencies_hz,
                      progress=lambda f, m: seen.append((f, m)))
    assert len(seen) > 20 and seen[-1][0] == 1.0 and [f for f, _ in seen] == sorted(f for f, _ in seen)
    assert seen[-1][1] == f"random response: frequencies {r0.frequencies_hz.size}/{r0.frequencies_hz.size}"
    assert np.array_equal(r1.acceleration_psd_g2_per_hz, r0.acceleration_psd_g2_per_hz)
    assert np.array_equal(r1.displacement_psd_m2_per_hz, r0.displacement_psd_m2_per_hz)
    for name in ("acceleration_grms", "displacement_rms_m", "isolator_deflection_rms_m",
                 "isolator_deflection_local_rms_m", "isolator_force_rms_n"):
        np.testing.assert_allclose(getattr(r1, name), getattr(r0, name), rtol=1e-13, err_msg=name)


def test_too_large_a_response_is_refused_with_its_sizes(c130, monkeypatch):
    module = importlib.import_module("isolab.core.random_response")  # isolab.core.random_response is the function

    system, random = c130
    whole = analyze(system, None, random)
    f = whole.random.frequencies_hz
    monkeypatch.setattr(module, "RESPONSE_PSD_MAX_NUMBERS", f.size * 2 * 3 - 1)
    with pytest.raises(ModelError, match=rf"random response: {f.size} frequencies x 2 points make response PSDs of "
                                         r".* numbers .* use fewer points, or a PSD with fewer breakpoints"):
        random_response(whole.model.receptance, whole.point_positions_m, random, f)
    monkeypatch.setattr(module, "RESPONSE_PSD_MAX_NUMBERS", f.size * 2 * 3)
    random_response(whole.model.receptance, whole.point_positions_m, random, f)
