"""The pages of the PDF report: A4, header and 'page i of n' footer, PDF outline."""

from __future__ import annotations

import io

from reportlab.lib import colors
from reportlab.lib.pagesizes import A4
from reportlab.lib.units import mm
from reportlab.pdfgen import canvas as rl_canvas
from reportlab.platypus import BaseDocTemplate, Frame, PageTemplate, Paragraph

from .. import __version__
from .pdf_style import FONT

__all__ = ["PAGE", "MARGIN", "FRAME_WIDTH", "FRAME_HEIGHT", "build_document"]

PAGE = A4
MARGIN = 18 * mm
FRAME_WIDTH = PAGE[0] - 2 * MARGIN
FRAME_HEIGHT = PAGE[1] - 2 * MARGIN - 4 * mm
_RULE = colors.HexColor("#9aa3ad")


class _Doc(BaseDocTemplate):
    """Adds a PDF outline (bookmark) entry for every heading."""

    def __init__(self, buf, **kw):
        super().__init__(buf, **kw)
        self._marks = 0

    def afterFlowable(self, flowable):
        if isinstance(flowable, Paragraph) and flowable.style.name in ("h1", "h2"):
            self._marks += 1
            key = f"sec{self._marks}"
            self.canv.bookmarkPage(key)
            self.canv.addOutlineEntry(flowable.getPlainText(), key, level=0 if flowable.style.name == "h1" else 1)


def _canvas_maker(header: str, footer: str):
    """A canvas that writes the header and 'page i of n' on every page (pages are held until save)."""

    class _Canvas(rl_canvas.Canvas):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            self._pages = []

        def showPage(self):
            self._pages.append(dict(self.__dict__))
            self._startPage()

        def save(self):
            n = len(self._pages)
            for state in self._pages:
                self.__dict__.update(state)
                self._decorate(n)
                super().showPage()
            super().save()

        def _decorate(self, n):
            self.saveState()
            self.setStrokeColor(_RULE)
            self.setLineWidth(0.5)
            top = PAGE[1] - MARGIN + 3 * mm
            self.line(MARGIN, top - 1.5 * mm, PAGE[0] - MARGIN, top - 1.5 * mm)
            self.setFont(FONT, 7)
            self.setFillColor(colors.HexColor("#555555"))
            self.drawString(MARGIN, top, header)
            self.drawRightString(PAGE[0] - MARGIN, top, f"isolab {__version__}")
            self.line(MARGIN, MARGIN - 4 * mm, PAGE[0] - MARGIN, MARGIN - 4 * mm)
            self.drawString(MARGIN, MARGIN - 7.5 * mm, footer)
            self.drawRightString(PAGE[0] - MARGIN, MARGIN - 7.5 * mm, f"page {self._pageNumber} of {n}")
            self.restoreState()

    return _Canvas


def build_document(story, *, title: str, subject: str, header: str, footer: str) -> bytes:
    """Lay ``story`` out on A4 pages and return the PDF bytes."""
    buf = io.BytesIO()
    header = header if len(header) <= 90 else header[:87] + "..."
    doc = _Doc(buf, pagesize=PAGE, leftMargin=MARGIN, rightMargin=MARGIN, topMargin=MARGIN + 4 * mm,
               bottomMargin=MARGIN, title=title, author=f"isolab {__version__}", subject=subject,
               creator=f"isolab {__version__}")
    frame = Frame(MARGIN, MARGIN, FRAME_WIDTH, FRAME_HEIGHT, id="body",
                  leftPadding=0, rightPadding=0, topPadding=0, bottomPadding=0)
    doc.addPageTemplates([PageTemplate(id="page", frames=[frame])])
    doc.build(story, canvasmaker=_canvas_maker(header, footer))
    return buf.getvalue()
