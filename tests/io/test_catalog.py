"""Isolator catalogs: the bundled typical families, bad catalogs, vendor CSV import, the CLI."""

import numpy as np
import pytest

from isolab.cli import main
from isolab.io.catalog import (BUNDLED_CATALOG, CatalogError, dumps_catalog, import_dynamic_tables, load_catalog,
                               loads_catalog)
from isolab.io.profile_csv import CsvError


def test_the_bundled_catalog_holds_three_typical_families_at_three_sizes():
    catalog = load_catalog(BUNDLED_CATALOG)
    assert len(catalog.types) == 9
    assert all("(typical)" in n for n in catalog.names())
    types = catalog.core_types()
    ne10 = types["NE-10 neoprene (typical)"]
    np.testing.assert_allclose(ne10.stiffness_n_per_m, [10000 / 1.2, 10000, 10000 / 1.2])
    assert ne10.rating.axial_load_n == (5.0, 40.0) and ne10.rating.max_deflection_m == pytest.approx((6e-3, 6e-3))
    # stiffer when cold: the static factor and the frequency shift both raise the stiffness
    assert ne10.static_stiffness_factor(-40.0) == pytest.approx(2.0)
    ratio_cold, _ = ne10.stiffness_ratio_and_loss(10.0, -40.0)
    ratio_room, _ = ne10.stiffness_ratio_and_loss(10.0, 23.0)
    assert ratio_cold > ratio_room


def test_a_catalog_round_trips_through_its_writer():
    catalog = load_catalog(BUNDLED_CATALOG)
    again = loads_catalog(dumps_catalog(catalog))
    assert again.types == catalog.types and again.name == catalog.name


@pytest.mark.parametrize("text, message", [
    ("[]", r"expected a non-empty list"),
    ("- {name: A}\n", r"\[0\]: .*static_stiffness_n_per_m|\[0\]"),
    ("- {name: A, static_stiffness_n_per_m: [1, 1, 1], bogus: 1}\n", r"\[0\]\.bogus: unknown key"),
    ("- {name: A, static_stiffness_n_per_m: [1, 1, 1]}\n- {name: A, static_stiffness_n_per_m: [1, 1, 1]}\n",
     r"\[1\]\.name: the name 'A' is used twice"),
    ("types:\n- {name: A, static_stiffness_n_per_m: [1, -1, 1]}\n", r"types\[0\]\.static_stiffness_n_per_m"),
    ("- name: A\n  static_stiffness_n_per_m: [1, 1, 1]\n  dynamic: {table: [{frequency_hz: 10, stiffness_ratio: 1, "
     "loss_factor: 0.1}, {frequency_hz: 5, stiffness_ratio: 1.1, loss_factor: 0.1}]}\n",
     r"\[0\]\.dynamic\.table\[1\]\.frequency_hz: frequencies must increase"),
    ("{format: isolab-catalog/9, types: []}", r"format: expected 'isolab-catalog/1'"),
])
def test_bad_catalogs_name_the_problem(text, message):
    with pytest.raises(CatalogError, match=message):
        loads_catalog(text, "c.yaml")


VENDOR = """part,frequency [Hz],stiffness ratio [-],loss factor [-]
NR-10 natural rubber (typical),1,1.05,0.04
NR-10 natural rubber (typical),100,1.25,0.06
NR-10 natural rubber (typical),1000,1.5,0.09
"""


def test_a_vendor_table_replaces_the_dynamic_table_of_its_part():
    catalog = load_catalog(BUNDLED_CATALOG)
    new = import_dynamic_tables(catalog, VENDOR)
    kind = new.core_types()["NR-10 natural rubber (typical)"]
    assert kind.dynamic_table == ((1.0, 1.05, 0.04), (100.0, 1.25, 0.06), (1000.0, 1.5, 0.09))
    ratio, eta = kind.stiffness_ratio_and_loss(10.0)
    assert ratio == pytest.approx(1.15) and eta == pytest.approx(0.05)  # linear in log f
    assert new.get("NE-10 neoprene (typical)") == catalog.get("NE-10 neoprene (typical)")


@pytest.mark.parametrize("csv_text, error, message", [
    (VENDOR.replace("NR-10 natural rubber (typical),100", "NR-99,100"), CatalogError, r"part 'NR-99' is not in"),
    (VENDOR.replace(",100,", ",1,"), CsvError, r"row 3, column 'frequency_hz': frequencies of .* must increase"),
    (VENDOR.replace("1.25", "abc"), CsvError, r"row 3, column 'stiffness_ratio': expected a number"),
    ("part,frequency [Hz]\nA,1\n", CsvError, r"row 1: expected the columns"),
    (VENDOR.replace("1.25,0.06", "-1.25,0.06"), CatalogError, r"stiffness_ratio"),
])
def test_bad_vendor_tables_name_row_and_column(csv_text, error, message):
    with pytest.raises(error, match=message):
        import_dynamic_tables(load_catalog(BUNDLED_CATALOG), csv_text)


def test_cli_list_and_import(tmp_path, capsys):
    assert main(["catalog", "list"]) == 0
    out = capsys.readouterr().out
    assert "NE-10 neoprene (typical)" in out and "axial load max [N]" in out
    table = tmp_path / "vendor.csv"
    table.write_text(VENDOR)
    out_file = tmp_path / "new.yaml"
    assert main(["catalog", "import-csv", str(table), "--catalog", str(BUNDLED_CATALOG), "--out", str(out_file)]) == 0
    assert load_catalog(out_file).get("NR-10 natural rubber (typical)").dynamic.table[0].stiffness_ratio == 1.05
    bad = tmp_path / "bad.yaml"
    bad.write_text("- {name: A}\n")
    assert main(["catalog", "list", str(bad)]) == 2
    assert "Traceback" not in capsys.readouterr().err


def test_a_cached_catalog_is_read_again_only_when_its_file_changes(tmp_path):
    import os

    from isolab.io.catalog import Catalog, cached_catalog

    bundled = load_catalog(BUNDLED_CATALOG)
    path = tmp_path / "parts.yaml"
    path.write_text(dumps_catalog(Catalog("two", bundled.types[:2])), encoding="utf-8")
    first = cached_catalog(path)
    assert cached_catalog(path) is first and first.names() == bundled.names()[:2]
    path.write_text(dumps_catalog(Catalog("three", bundled.types[:3])), encoding="utf-8")
    st = path.stat()
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns + 1_000_000))  # a later modification time
    again = cached_catalog(path)
    assert again is not first and again.names() == bundled.names()[:3]
    path.write_text("types: [{name: X}]\n", encoding="utf-8")
    with pytest.raises(CatalogError):
        cached_catalog(path)
    with pytest.raises(CatalogError, match="no such file"):
        cached_catalog(tmp_path / "missing.yaml")
