"""The worst mutants the fuzzer found (bench/fuzz_cli.py) stay fixed: every corpus file through
``isolab validate`` and ``isolab analyze --json -``; and the largest ones, made on the fly, in a
child process with a time limit and a memory cap."""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import pytest

from isolab.io import EXAMPLES_DIR

from .hostile import KEY_PATH, alias_bomb, check_run, first_problem, run_cli

CORPUS = sorted((Path(__file__).parent / "corpus").glob("*.isoproj"))


def test_the_corpus_is_there():
    assert len(CORPUS) >= 15


@pytest.mark.parametrize("path", CORPUS, ids=lambda p: p.stem)
def test_corpus_file(path):
    for argv in (["validate", str(path)], ["analyze", "--quiet", "--json", "-", str(path)]):
        t0 = time.perf_counter()
        status, out, err = run_cli(argv)
        check_run(status, out, err, json_expected=argv[0] == "analyze")
        assert time.perf_counter() - t0 < 10.0


BASE = (EXAMPLES_DIR / "thesis_ch3_orthogonal.isoproj").read_text(encoding="utf-8")
#: what the child may use: 10 s would be the fuzzer's limit on a quiet machine; the suite runs loaded
TIME_LIMIT_S, MEMORY_CAP = 30.0, 2 * 2**30

LARGE = {
    "alias_bomb_in_axes": (BASE.replace("psd_g2_per_hz:", "axes: " + alias_bomb(10, 10) + "\n    psd_g2_per_hz:", 1),
                           r"excitation\.random\.axes\[\d+\].*: the file holds more than 500 000 values"),
    "mapping_of_200000_keys": (BASE + "\nextra: {" + ", ".join(f"k{i}: {i}" for i in range(200_000)) + "}\n",
                               r"extra: a mapping with more than 10000 keys"),
    "nested_100000_levels": (BASE + "\nextra: " + "[" * 100_000 + "]" * 100_000 + "\n",
                             r"\(YAML syntax\) line 33, column \d+: exceeded maximum nesting depth"),  # libyaml's own
    "list_of_a_million_items": (BASE + "\nextra: [" + ", ".join(["1.5"] * 1_000_000) + "]\n",
                                r"extra\[\d+\]: the file holds more than 500 000 values"),
    "file_of_40_mb": (BASE + "\ndescription2: '" + "x" * (40 * 2**20) + "'\n", r"\(file\) .*: the file is larger than 32 MB"),
}


def _cap():
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_CAP, MEMORY_CAP))


@pytest.mark.parametrize("case", sorted(LARGE))
def test_large_hostile_files_in_a_child_process(case, tmp_path):
    text, message = LARGE[case]
    path = tmp_path / f"{case}.isoproj"
    path.write_text(text, encoding="utf-8")
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "isolab", "analyze", "--quiet", "--json", "-", str(path)],
                          capture_output=True, text=True, timeout=TIME_LIMIT_S, preexec_fn=_cap, env=env)
    elapsed = time.perf_counter() - t0
    assert proc.returncode == 2, proc.stderr[-2000:]
    assert "Traceback" not in proc.stderr and KEY_PATH.match(first_problem(proc.stderr)), proc.stderr[:500]
    import re

    assert re.search(message, proc.stderr), proc.stderr[:1000]
    assert elapsed < TIME_LIMIT_S
