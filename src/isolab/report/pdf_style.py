"""Fonts, paragraph styles and table rendering of the PDF report (reportlab).

Text is set in DejaVu Sans (shipped with matplotlib, so the same face as the
figures), embedded as TrueType subsets: every glyph (², σ, η, ·) prints and the text
stays selectable and searchable.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib
from reportlab.lib import colors
from reportlab.lib.enums import TA_LEFT
from reportlab.lib.styles import ParagraphStyle
from reportlab.pdfbase import pdfmetrics
from reportlab.pdfbase.pdfmetrics import stringWidth
from reportlab.pdfbase.ttfonts import TTFont
from reportlab.platypus import KeepTogether, Paragraph, Spacer
from reportlab.platypus import Table as RLTable
from reportlab.platypus import TableStyle
from xml.sax.saxutils import escape

from ._text import pretty
from .tables import Table

__all__ = ["FONT", "FONT_BOLD", "register_fonts", "styles", "table_flowables", "para", "RED", "GREEN"]

FONT, FONT_BOLD, FONT_ITALIC = "DejaVuSans", "DejaVuSans-Bold", "DejaVuSans-Oblique"
RED = colors.HexColor("#b00020")
GREEN = colors.HexColor("#1b7a2f")
_LIGHT_RED = colors.HexColor("#fbe3e6")
_HEADER_BG = colors.HexColor("#eceff3")
_RULE = colors.HexColor("#9aa3ad")
_registered = False


def register_fonts() -> None:
    global _registered
    if _registered:
        return
    ttf = Path(matplotlib.get_data_path()) / "fonts" / "ttf"
    for name, file in ((FONT, "DejaVuSans.ttf"), (FONT_BOLD, "DejaVuSans-Bold.ttf"),
                       (FONT_ITALIC, "DejaVuSans-Oblique.ttf"), ("DejaVuSans-BoldOblique", "DejaVuSans-BoldOblique.ttf")):
        pdfmetrics.registerFont(TTFont(name, str(ttf / file)))
    pdfmetrics.registerFontFamily(FONT, normal=FONT, bold=FONT_BOLD, italic=FONT_ITALIC,
                                  boldItalic="DejaVuSans-BoldOblique")
    _registered = True


def styles() -> dict:
    register_fonts()
    base = ParagraphStyle("body", fontName=FONT, fontSize=8.5, leading=11.5, alignment=TA_LEFT, spaceAfter=4)
    return {
        "body": base,
        "title": ParagraphStyle("title", parent=base, fontName=FONT_BOLD, fontSize=16, leading=20, spaceAfter=6),
        "subtitle": ParagraphStyle("subtitle", parent=base, fontSize=9.5, leading=13, textColor=colors.HexColor("#333")),
        "h1": ParagraphStyle("h1", parent=base, fontName=FONT_BOLD, fontSize=12.5, leading=16, spaceBefore=10,
                             spaceAfter=6, keepWithNext=1),
        "h2": ParagraphStyle("h2", parent=base, fontName=FONT_BOLD, fontSize=10, leading=13, spaceBefore=8,
                             spaceAfter=4, keepWithNext=1),
        "table_title": ParagraphStyle("table_title", parent=base, fontName=FONT_BOLD, fontSize=8.5, leading=11,
                                      spaceBefore=6, spaceAfter=3, keepWithNext=1),
        "note": ParagraphStyle("note", parent=base, fontName=FONT_ITALIC, fontSize=7, leading=9,
                               textColor=colors.HexColor("#444"), spaceBefore=2, spaceAfter=6),
        "caption": ParagraphStyle("caption", parent=base, fontName=FONT_ITALIC, fontSize=7.5, leading=9.5,
                                  textColor=colors.HexColor("#333"), spaceBefore=2, spaceAfter=8),
        "cell": ParagraphStyle("cell", parent=base, fontSize=7.5, leading=9, spaceAfter=0),
        "check_ok": ParagraphStyle("check_ok", parent=base, fontSize=8, leading=10.5, textColor=GREEN, spaceAfter=1),
        "check_fail": ParagraphStyle("check_fail", parent=base, fontSize=8, leading=10.5, textColor=RED,
                                     spaceAfter=1),
    }


def para(text: str, style) -> Paragraph:
    """A paragraph of plain text (escaped: names like ``A&B <2>`` print as they are)."""
    return Paragraph(escape(text), style)


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _cell_text(value, column) -> str:
    text = column.text(value)
    return pretty(text) if column.name == "unit" and (column.fmt == "s" or not _is_number(value)) else text


def _header_lines(column) -> list:
    name = pretty(column.name)
    return [name, f"[{pretty(column.unit)}]"] if column.unit else [name]


def table_flowables(table: Table, st: dict, width: float, title: bool = True) -> list:
    """The table with its title above and note below, fitted into ``width`` [pt]."""
    cols = table.columns
    text = [[_cell_text(v, c) for v, c in zip(row, cols)] for row in table.rows]
    # a column is numeric (right-aligned) when every value in it is a number
    numeric = [c.fmt != "s" and any(_is_number(r[j]) for r in table.rows)
               and all(_is_number(r[j]) or r[j] is None for r in table.rows) for j, c in enumerate(cols)]
    pad = 7.0
    size = 7.5
    for size in (7.5, 7.0, 6.5, 6.0):
        natural = []
        for j, c in enumerate(cols):
            head = max(stringWidth(line, FONT_BOLD, size) for line in _header_lines(c))
            body = max((stringWidth(r[j], FONT, size) for r in text), default=0.0)
            natural.append(max(head, body) + pad)
        if sum(natural) <= width:
            break
    widths = list(natural)
    wrap = False
    if sum(widths) > width:
        # share what the numbers leave among the text columns, which wrap
        fixed = sum(w for w, n in zip(widths, numeric) if n)
        text_cols = [j for j, n in enumerate(numeric) if not n]
        room = max(width - fixed, 30.0 * max(len(text_cols), 1))
        total_text = sum(widths[j] for j in text_cols) or 1.0
        for j in text_cols:
            widths[j] = room * widths[j] / total_text
        wrap = True
    cell = ParagraphStyle("c", parent=st["cell"], fontSize=size, leading=size + 1.5)
    head_style = ParagraphStyle("h", parent=cell, fontName=FONT_BOLD)
    head_style_r = ParagraphStyle("hr", parent=head_style, alignment=2)
    header = [Paragraph("<br/>".join(escape(s) for s in _header_lines(c)), head_style_r if numeric[j] else head_style)
              for j, c in enumerate(cols)]
    body = []
    for r in text:
        if wrap:
            body.append([Paragraph(escape(s), cell) if not numeric[j] else s for j, s in enumerate(r)])
        else:
            body.append(r)
    # a long table may split across pages: its title becomes a first row, repeated with
    # the header on every page; a short one is kept whole with its title above
    long = len(table.rows) > 28
    h0 = 1 if (long and title) else 0
    data = ([[para(pretty(table.title), st["table_title"])] + [""] * (len(cols) - 1)] if h0 else []) + [header] + body
    b0 = h0 + 1
    style = [
        ("FONT", (0, b0), (-1, -1), FONT, size),
        ("LEADING", (0, h0), (-1, -1), size + 1.5),
        ("BACKGROUND", (0, h0), (-1, h0), _HEADER_BG),
        ("LINEABOVE", (0, h0), (-1, h0), 0.8, _RULE),
        ("LINEBELOW", (0, h0), (-1, h0), 0.6, _RULE),
        ("LINEBELOW", (0, -1), (-1, -1), 0.8, _RULE),
        ("VALIGN", (0, 0), (-1, -1), "MIDDLE"),
        ("TOPPADDING", (0, 0), (-1, -1), 1.2),
        ("BOTTOMPADDING", (0, 0), (-1, -1), 1.4),
        ("LEFTPADDING", (0, 0), (-1, -1), 3),
        ("RIGHTPADDING", (0, 0), (-1, -1), 3),
    ]
    if h0:
        style += [("SPAN", (0, 0), (-1, 0)), ("LEFTPADDING", (0, 0), (-1, 0), 0),
                  ("TOPPADDING", (0, 0), (-1, 0), 4), ("BOTTOMPADDING", (0, 0), (-1, 0), 2)]
    for j, n in enumerate(numeric):
        if n:
            style.append(("ALIGN", (j, b0), (j, -1), "RIGHT"))
    if len(body) > 4:
        for i in range(1, len(body), 2):
            style.append(("BACKGROUND", (0, b0 + i), (-1, b0 + i), colors.HexColor("#f7f8fa")))
    for i, j in table.highlight:
        cell = (j, b0 + i)
        style += [("BACKGROUND", cell, cell, _LIGHT_RED), ("TEXTCOLOR", cell, cell, RED),
                  ("FONT", cell, cell, FONT_BOLD, size)]
    for i, row in enumerate(table.rows):
        for j, v in enumerate(row):
            if v in ("PASS", "FAIL"):
                cell = (j, b0 + i)
                style += [("TEXTCOLOR", cell, cell, GREEN if v == "PASS" else RED), ("FONT", cell, cell, FONT_BOLD, size)]
    grid = RLTable(data, colWidths=widths, repeatRows=h0 + 1, hAlign="LEFT")
    grid.setStyle(TableStyle(style))
    out = []
    if title and not h0:
        out.append(para(pretty(table.title), st["table_title"]))
    out.append(grid)
    if table.note:
        out.append(para(pretty(table.note), st["note"]))
    else:
        out.append(Spacer(1, 4))
    if not long:
        return [KeepTogether(out)]
    return out

