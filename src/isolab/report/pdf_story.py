"""A report's story (reportlab flowables) built from headings, tables, figures and lines."""

from __future__ import annotations

from xml.sax.saxutils import escape

import numpy as np
from reportlab.lib import colors
from reportlab.lib.units import mm
from reportlab.platypus import KeepTogether, Paragraph
from reportlab.platypus import Table as RLTable
from reportlab.platypus import TableStyle

from ._text import pretty
from .pdf_page import FRAME_HEIGHT, FRAME_WIDTH
from .pdf_style import para, styles, table_flowables
from .pdf_vector import FigureSheet
from .tables import Table, summarised

__all__ = ["Story", "PDF_TABLE_MAX_ROWS"]

#: a longer table is summarised in the PDF (the CSV report holds every row)
PDF_TABLE_MAX_ROWS = 60


class Story:
    """Collects the flowables of a document; headings stay on the page of what follows them."""

    def __init__(self):
        self.st = styles()
        self.sheet = FigureSheet()
        self.flowables = []

    def heading(self, text: str, level: int = 1):
        self.flowables.append(para(text, self.st["h1" if level == 1 else "h2"]))

    def text(self, text: str, style: str = "body"):
        self.flowables.append(para(text, self.st[style]))

    def bullets(self, lines):
        for line in lines:
            self.text("• " + line)

    def table(self, table: Table | None, title: bool = True):
        if table is not None:
            self._keep(table_flowables(summarised(table, PDF_TABLE_MAX_ROWS), self.st, FRAME_WIDTH, title))

    def figures(self, figures_and_captions):
        for fig, caption in figures_and_captions:
            block = self.sheet.block(fig, para(caption, self.st["caption"]), FRAME_WIDTH, FRAME_HEIGHT - 40)
            self._keep([block])

    def info(self, rows):
        """A two-column key/value block (the title block)."""
        cell = self.st["cell"]
        data = [[Paragraph(f"<b>{escape(k)}</b>", cell), Paragraph(escape(v), cell)] for k, v in rows]
        t = RLTable(data, colWidths=[34 * mm, FRAME_WIDTH - 34 * mm], hAlign="LEFT")
        t.setStyle(TableStyle([("VALIGN", (0, 0), (-1, -1), "TOP"), ("TOPPADDING", (0, 0), (-1, -1), 1),
                               ("BOTTOMPADDING", (0, 0), (-1, -1), 1), ("LEFTPADDING", (0, 0), (-1, -1), 0),
                               ("LINEBELOW", (0, -1), (-1, -1), 0.6, colors.HexColor("#9aa3ad"))]))
        self.flowables.append(t)

    def checks(self, checks, names):
        """One coloured line per limit check named in ``names``: limit, worst value, pass/fail, margin."""
        for c in checks:
            if c.name not in names:
                continue
            ok = bool(np.all(c.ok))
            rel = "≤" if c.sense == "max" else "≥"
            where = f" at {c.where}" if c.where else ""
            unit = "" if c.unit in ("", "-") else f" {pretty(c.unit)}"
            self.text(f"Limit: {c.label} {rel} {c.display_limit:.4g}{unit} — worst {float(c.display_value):.4g}"
                      f"{unit}{where}: {'PASS' if ok else 'FAIL'} (margin {float(c.margin) * 100:+.1f} %)",
                      "check_ok" if ok else "check_fail")

    def _keep(self, flowables):
        heads = []
        while self.flowables and isinstance(self.flowables[-1], Paragraph) \
                and self.flowables[-1].style.name in ("h1", "h2"):
            heads.insert(0, self.flowables.pop())
        if heads:
            first = flowables[0]
            inner = first._content if isinstance(first, KeepTogether) else [first]
            flowables = [KeepTogether(heads + list(inner))] + list(flowables[1:])
        self.flowables.extend(flowables)
