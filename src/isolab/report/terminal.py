"""Report tables as aligned plain text: the command line's summaries.

The same :class:`~isolab.report.tables.Table` objects the PDF, the CSV files and the
GUI show, with the same number formats (:meth:`Column.text`).
"""

from __future__ import annotations

from .tables import Table
from ._text import pretty

__all__ = ["table_text", "MAX_TERMINAL_ROWS"]

#: rows printed per table; longer tables end with a line saying how many were left out
MAX_TERMINAL_ROWS = 60


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def table_text(table: Table, *, title: bool = True, note: bool = False, max_rows: int = MAX_TERMINAL_ROWS,
               indent: str = "") -> str:
    """The table as lines of text: title, a header line, right-aligned numbers, left-aligned text."""
    headers = [pretty(c.header) for c in table.columns]
    rows = table.text_rows()
    shown = rows[:max_rows]
    # a column is right-aligned when every cell is a number (or empty)
    numeric = [c.numeric and all(_is_number(r[j]) or r[j] is None for r in table.rows[:max_rows])
               for j, c in enumerate(table.columns)]
    widths = [max([len(h)] + [len(r[j]) for r in shown]) for j, h in enumerate(headers)]

    def line(cells):
        parts = [c.rjust(w) if num else c.ljust(w) for c, w, num in zip(cells, widths, numeric)]
        return (indent + "  ".join(parts)).rstrip()

    out = [indent + table.title] if title else []
    out.append(line(headers))
    out += [line(r) for r in shown]
    if len(rows) > len(shown):
        out.append(f"{indent}... {len(rows) - len(shown)} more rows (all of them in the CSV files: --csv DIR)")
    if note and table.note:
        out.append(indent + pretty(table.note))
    return "\n".join(out)
