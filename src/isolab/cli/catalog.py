"""``isolab catalog``: list the parts of an isolator catalog, import a vendor's dynamic tables."""

from __future__ import annotations

import sys

from ..io.catalog import BUNDLED_CATALOG, dumps_catalog, import_dynamic_tables, load_catalog, read_vendor_csv
from ._output import write_text

__all__ = ["register"]


def register(sub) -> None:
    p = sub.add_parser("catalog", help="isolator catalogs: list parts, import a vendor's dynamic tables (CSV)")
    cmds = p.add_subparsers(dest="catalog_command", required=True)
    ls = cmds.add_parser("list", help="a table of the parts of a catalog (rated loads, stiffness, travel)")
    ls.add_argument("catalog", nargs="?", default=None,
                    help=f"the catalog file (default: the bundled typical families, {BUNDLED_CATALOG.name})")
    ls.set_defaults(func=_cmd_list)
    imp = cmds.add_parser("import-csv", help="put a vendor table (part, frequency, stiffness ratio, loss factor rows) "
                                             "into the dynamic tables of a catalog's parts")
    imp.add_argument("table", help="the CSV file")
    imp.add_argument("--catalog", required=True, help="the catalog whose parts the rows belong to")
    imp.add_argument("--out", required=True, metavar="OUT.yaml", help="the new catalog ('-' = stdout)")
    imp.add_argument("--reference-temperature", type=float, default=None, metavar="C",
                     help="temperature of the vendor's table [°C] (default: each part's reference temperature)")
    imp.set_defaults(func=_cmd_import)


def _cmd_list(args) -> int:
    from ..report.isolator_type_tables import catalog_table
    from ..report.terminal import table_text

    catalog = load_catalog(args.catalog or BUNDLED_CATALOG)
    sys.stdout.write(table_text(catalog_table(catalog)) + "\n")
    return 0


def _cmd_import(args) -> int:
    catalog = load_catalog(args.catalog)
    new = import_dynamic_tables(catalog, read_vendor_csv(args.table), args.table, args.reference_temperature)
    write_text(args.out, dumps_catalog(new))
    return 0
