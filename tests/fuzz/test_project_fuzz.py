"""Property-based: hostile project files through ``isolab analyze --json -`` (in this process)."""

from __future__ import annotations

import time

from hypothesis import HealthCheck, given, settings

from .hostile import check_run, mutated_projects, run_cli


@settings(max_examples=100, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.large_base_example])
@given(data=mutated_projects())
def test_hostile_projects_exit_0_with_finite_json_or_2_with_a_key_path(data, tmp_path_factory):
    folder = tmp_path_factory.mktemp("mutant")
    path = folder / "mutant.isoproj"
    path.write_bytes(data)
    t0 = time.perf_counter()
    status, out, err = run_cli(["analyze", "--quiet", "--json", "-", str(path)])
    elapsed = time.perf_counter() - t0
    check_run(status, out, err)
    assert elapsed < 20.0, f"{elapsed:.1f} s"
