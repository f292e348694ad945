"""CSV report: one file per table and per plotted curve set, units in the headers.

Every file has one header row (``frequency [Hz]``, ``dy [mm]``) and then data rows
at full precision, so it reads straight into a spreadsheet, numpy or pandas;
``index.csv`` lists the files with their titles and notes. All files are written
atomically together: a failed report leaves the previous files untouched.
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

from ..core.analysis import AnalysisResult
from ..io.atomic import AtomicFiles, check_output_path
from ._text import csv_number
from .curves import curve_tables, transmissibility
from .montecarlo_tables import montecarlo_curves, montecarlo_tables
from .optimization_tables import optimization_curves, optimization_tables
from .isolator_type_tables import isolator_type_curves
from .shock_tables import shock_curves
from .tables import Table, analysis_tables

__all__ = ["write_csv_report", "csv_tables", "table_to_csv"]


def _write_rows(stream, table: Table) -> None:
    writer = csv.writer(stream)
    writer.writerow(table.headers)
    for row in table.rows:
        writer.writerow([csv_number(v) for v in row])


def table_to_csv(table: Table) -> str:
    buf = io.StringIO()
    _write_rows(buf, table)
    return buf.getvalue()


def csv_tables(project, result: AnalysisResult, *, montecarlo=None, optimization=None) -> list[Table]:
    """Every table and curve set of the report, in file order."""
    tables = list(analysis_tables(project, result).values())
    tables += list(curve_tables(project, result, transmissibility(project, result)).values())
    tables += list(shock_curves(result).values())
    tables += list(isolator_type_curves(project).values())
    tables += montecarlo_tables(montecarlo)
    tables += list(montecarlo_curves(montecarlo).values())
    tables += optimization_tables(project, result, optimization)
    tables += list(optimization_curves(optimization).values())
    return tables


def write_csv_report(project, result: AnalysisResult, directory, *, montecarlo=None, optimization=None) -> list[Path]:
    """Write the report's tables and curves as CSV files into ``directory`` (created with its missing parents).

    Returns
    -------
    list of Path — the files written, ``index.csv`` first

    Raises
    ------
    NotADirectoryError / OSError
        when ``directory`` is a file or cannot be written; previous files are kept.
    """
    directory = Path(directory)
    if directory.exists() and not directory.is_dir():
        raise NotADirectoryError(f"CSV report: {str(directory)!r} is a file, expected a folder")
    check_output_path(directory, "CSV report", folder=True)
    tables = csv_tables(project, result, montecarlo=montecarlo, optimization=optimization)
    keys = [t.key for t in tables]
    if len(set(keys)) != len(keys):
        raise RuntimeError(f"CSV report: duplicate table names {sorted({k for k in keys if keys.count(k) > 1})}")
    index_text = io.StringIO()
    w = csv.writer(index_text)
    w.writerow(["file", "title", "rows", "note"])
    for t in tables:
        w.writerow([f"{t.key}.csv", t.title, len(t.rows), t.note])
    # each file is streamed to its temporary file (no whole-report text in memory); all
    # are renamed together at the end, or none
    with AtomicFiles("CSV report") as files:
        files.write(directory / "index.csv", index_text.getvalue().encode("utf-8"))
        for t in tables:
            fh = files.open(directory / f"{t.key}.csv")
            stream = io.TextIOWrapper(fh, encoding="utf-8", newline="", write_through=False)
            _write_rows(stream, t)
            stream.flush()
            stream.detach()  # the transaction closes the file
    return files.given
