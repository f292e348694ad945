"""The bounded YAML reader: limits enforced on the event stream, before anything is built."""

from __future__ import annotations

import time

import pytest

from isolab.io import safe_yaml
from isolab.io.catalog import CatalogError, loads_catalog
from isolab.io.project import ProjectError, load_project, loads_project
from isolab.io.safe_yaml import YamlError, load_yaml, read_yaml_text
from isolab.io import EXAMPLES_DIR


def _bomb(levels=10, width=10):
    """A "billion laughs" document: width**levels values once expanded, under 1 kB of text."""
    lines = ["a0: &a0 [" + ", ".join(["lol"] * width) + "]"]
    for k in range(1, levels):
        lines.append(f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * width) + "]")
    return "\n".join(lines) + "\n"


def test_alias_bomb_is_refused_before_expansion():
    t0 = time.process_time()  # this process' CPU time: what the check costs, whatever else the machine runs
    with pytest.raises(YamlError, match=r"^a5\[3\]: the file holds more than 500 000 values \(aliases "
                                        r"expanded\) \(YAML line 6, column \d+\)"):
        load_yaml(_bomb())
    assert time.process_time() - t0 < 0.5


def test_too_many_aliases():
    text = "a: &x 1\nb: [" + ", ".join(["*x"] * (safe_yaml.MAX_ALIASES + 1)) + "]\n"
    with pytest.raises(YamlError, match=rf"^b\[{safe_yaml.MAX_ALIASES}\]: the file uses more than {safe_yaml.MAX_ALIASES} YAML aliases"):
        load_yaml(text)


def test_aliases_within_the_limits_are_read_as_copies():
    data = load_yaml("base: &b {x: 1.5, y: [1, 2]}\nother: *b\nlist: [*b, *b]\n")
    assert data["other"] == {"x": 1.5, "y": [1, 2]} and data["list"] == [data["base"]] * 2


@pytest.mark.parametrize("text, message", [
    ("a: " + "[" * 40 + "]" * 40, r"^a\[0\]\[0\]\[0\]\[0\]\[0\]\.\.\.: lists and mappings nested deeper than 32 levels \(YAML line 1, column 35\)"),
    ("a: " + "{b: " * 40 + "1" + "}" * 40, r"nested deeper than 32 levels"),
    ("a:\n" + "- " * 40 + "1\n", r"nested deeper than 32 levels"),
    ("a: &x [1, *x]", r"^a\[1\]: the alias \*x is inside its own anchor \(a recursive structure\) \(YAML line 1, column 11\)"),
    ("a: *nothing", r"found undefined alias \*nothing"),
    ("a: " + "9" * 5000, r"\(YAML\) line 1, column 4: cannot read the value '9999.*\.\.\.' \(Exceeds the limit"),
    ("when: 2024-13-45", r"\(YAML\) line 1, column 7: cannot read the value '2024-13-45' \(month must be in 1..12\)"),
    ("? [a]\n: 1", r"found unhashable key"),
    ("a: [1, 2", r"\(YAML syntax\) line 2, column 1: did not find expected ',' or ']' \(while parsing a flow sequence\)"),
    ("a: \x00", r"\(YAML syntax\) character 4: unacceptable character #x0000"),
    ("a: !!python/object:os.system x", r"could not determine a constructor for the tag"),
    ("a: 1\n---\nb: 2\n", r"line 2, column 1: but found another document \(expected a single document in the stream\)"),
])
def test_bad_yaml_is_one_line(text, message):
    with pytest.raises(YamlError, match=message) as info:
        load_yaml(text)
    assert "\n" not in info.value.problem


def test_a_mapping_with_too_many_keys_is_refused_early():
    text = "{" + ", ".join(f"k{i}: {i}" for i in range(200_000)) + "}"
    t0 = time.process_time()  # CPU time, as above
    with pytest.raises(YamlError, match=rf"^\(top level\): a mapping with more than {safe_yaml.MAX_KEYS} keys"):
        load_yaml(text)
    assert time.process_time() - t0 < 3.0
    load_yaml("{" + ", ".join(f"k{i}: {i}" for i in range(safe_yaml.MAX_KEYS)) + "}")  # the limit itself is fine


def test_value_count_and_file_size(monkeypatch, tmp_path):
    monkeypatch.setattr(safe_yaml, "MAX_VALUES", 100)
    assert len(load_yaml("a: [" + ", ".join(["1"] * 97) + "]")["a"]) == 97  # + the list, its key, the mapping
    with pytest.raises(YamlError, match="the file holds more than 100 values"):
        load_yaml("a: [" + ", ".join(["1"] * 98) + "]")
    monkeypatch.setattr(safe_yaml, "MAX_FILE_BYTES", 2**20)
    big = tmp_path / "big.isoproj"
    big.write_text("description: " + "x" * 2**20 + "\n")
    with pytest.raises(YamlError, match="the file is larger than 1 MB"):
        read_yaml_text(big)
    with pytest.raises(ProjectError, match=r"big.isoproj: the file is larger than 1 MB"):
        load_project(big)
    with pytest.raises(YamlError, match="the file is larger than 1 MB"):
        load_yaml("x" * (2**20 + 1))


def test_project_and_catalog_readers_use_it():
    text = (EXAMPLES_DIR / "oh6a_instrument_panel.isoproj").read_text(encoding="utf-8")
    with pytest.raises(ProjectError, match=r"the file holds more than 500 000 values"):
        loads_project(text + _bomb().replace("a0:", "x0:"))
    with pytest.raises(CatalogError, match=r"nested deeper than 32 levels"):
        loads_catalog("[" * 50 + "]" * 50)
    # anchors in a real project: one stiffness written once
    project = loads_project(text.replace("stiffness_n_per_m: [10000.0, 10000.0, 10000.0]",
                                         "stiffness_n_per_m: &k [10000.0, 10000.0, 10000.0]", 1)
                            .replace("stiffness_n_per_m: [10000.0, 10000.0, 10000.0]", "stiffness_n_per_m: *k"))
    assert all(iso.stiffness_n_per_m == [10000.0] * 3 for iso in project.model.isolators)
