"""Matplotlib figures as vector graphics inside a reportlab document.

reportlab cannot import PDF pages, so the report is built in two passes:

1. a :class:`VectorFigure` placeholder of each figure's size takes its place in the
   reportlab story and records the page and position it lands on; the figures are
   rendered together by matplotlib's own PDF backend (vector paths, embedded TrueType
   text, each font subset once);
2. :meth:`FigureSheet.merge` turns every figure page into a Form XObject and paints
   it onto its placeholder with pypdf (no rasterising: paths stay paths, text stays
   text).
"""

from __future__ import annotations

import io

import pypdf
from matplotlib.backends.backend_pdf import PdfPages
from pypdf.generic import ArrayObject, DecodedStreamObject, DictionaryObject, FloatObject, NameObject
from reportlab.platypus import Flowable

__all__ = ["FigureSheet", "VectorFigure", "FigureBlock"]


class FigureSheet:
    """The figures of one document: their PDF renderings and where they were placed."""

    def __init__(self):
        self._figures = []
        self._placed = {}

    def add(self, fig, width: float, max_height: float | None = None) -> "VectorFigure":
        """The placeholder of ``fig``, ``width`` [pt] wide (aspect kept, at most ``max_height``).

        The figures are rendered together at :meth:`merge` (one PDF, so each font is
        subset and embedded once for all of them).
        """
        w_in, h_in = fig.get_size_inches()
        scale = width / (w_in * 72.0)
        if max_height is not None and h_in * 72.0 * scale > max_height:
            scale = max_height / (h_in * 72.0)
        self._figures.append(fig)
        return VectorFigure(self, len(self._figures) - 1, w_in * 72.0 * scale, h_in * 72.0 * scale)

    def render(self) -> bytes:
        """All figures as one PDF, one page each, by matplotlib's PDF backend."""
        buf = io.BytesIO()
        with PdfPages(buf, metadata={"Creator": None, "Producer": None, "CreationDate": None}) as pages:
            for fig in self._figures:
                pages.savefig(fig)
        return buf.getvalue()

    def block(self, fig, caption, width: float, max_height: float | None = None, min_scale: float = 0.8):
        """A figure with its caption below, shrinking (down to ``min_scale``) to use a page's remaining space."""
        return FigureBlock(self.add(fig, width, max_height), caption, min_scale)

    def place(self, index, page, x, y, width, height):
        self._placed[index] = (page, x, y, width, height)

    def merge(self, document_pdf: bytes) -> bytes:
        """The document with every placed figure painted onto its page.

        Each figure page becomes a Form XObject (its content stream copied verbatim,
        its resources cloned) painted with one ``cm`` + ``Do``: no content parsing,
        so it is fast and exact.
        """
        missing = set(range(len(self._figures))) - set(self._placed)
        if missing:
            raise RuntimeError(f"report layout: {len(missing)} figure(s) were never placed on a page")
        writer = pypdf.PdfWriter(clone_from=pypdf.PdfReader(io.BytesIO(document_pdf)))
        figures = pypdf.PdfReader(io.BytesIO(self.render())) if self._figures else None
        paint = {}
        for index, (page, x, y, width, height) in sorted(self._placed.items()):
            src = figures.pages[index]
            box = [float(v) for v in src.mediabox]
            name = f"/IsolabFigure{index}"
            form = DecodedStreamObject()
            form.set_data(_content_bytes(src))
            form.update({
                NameObject("/Type"): NameObject("/XObject"),
                NameObject("/Subtype"): NameObject("/Form"),
                NameObject("/BBox"): ArrayObject([FloatObject(v) for v in box]),
                NameObject("/Resources"): src["/Resources"].get_object().clone(writer),
            })
            ref = writer._add_object(form.flate_encode())
            target = writer.pages[page - 1]
            resources = target.setdefault(NameObject("/Resources"), DictionaryObject()).get_object()
            xobjects = resources.setdefault(NameObject("/XObject"), DictionaryObject()).get_object()
            xobjects[NameObject(name)] = ref
            sx = width / (box[2] - box[0])
            sy = height / (box[3] - box[1])
            paint.setdefault(page - 1, []).append(
                f"q {sx:.6f} 0 0 {sy:.6f} {x - box[0] * sx:.4f} {y - box[1] * sy:.4f} cm {name} Do Q\n")
        for page_index, ops in paint.items():
            target = writer.pages[page_index]
            stream = DecodedStreamObject()
            stream.set_data("".join(ops).encode("ascii"))
            new = writer._add_object(stream.flate_encode())
            contents = target.get("/Contents")
            items = ArrayObject()
            if contents is not None:
                obj = contents.get_object()
                if isinstance(obj, ArrayObject):
                    items.extend(obj)
                else:
                    items.append(contents)
            items.append(new)
            target[NameObject("/Contents")] = items
        out = io.BytesIO()
        writer.write(out)
        return out.getvalue()


def _content_bytes(page) -> bytes:
    contents = page["/Contents"].get_object()
    if isinstance(contents, ArrayObject):
        return b"\n".join(c.get_object().get_data() for c in contents)
    return contents.get_data()


class VectorFigure(Flowable):
    """Placeholder of a figure: reserves its box, records where it is drawn."""

    def __init__(self, sheet: FigureSheet, index: int, width: float, height: float):
        super().__init__()
        self.sheet = sheet
        self.index = index
        self.width = width
        self.height = height
        self.hAlign = "CENTER"

    def wrap(self, available_width, available_height):
        return self.width, self.height

    def draw(self):
        x, y = self.canv.absolutePosition(0, 0)
        self.sheet.place(self.index, self.canv.getPageNumber(), x, y, self.width, self.height)


class FigureBlock(Flowable):
    """A :class:`VectorFigure` and its caption, never split; the figure shrinks to fit when it can."""

    def __init__(self, figure: VectorFigure, caption: Flowable, min_scale: float = 0.8):
        super().__init__()
        self.figure = figure
        self.caption = caption
        self.min_scale = min_scale
        self._scale = 1.0
        self._cap_h = 0.0

    def wrap(self, available_width, available_height):
        _, self._cap_h = self.caption.wrap(available_width, available_height)
        fig_h = self.figure.height
        room = available_height - self._cap_h
        self._scale = 1.0
        if fig_h > room >= self.min_scale * fig_h:
            self._scale = room / fig_h
        self.width = available_width
        self.height = fig_h * self._scale + self._cap_h
        return self.width, self.height

    def split(self, available_width, available_height):
        return []  # go whole to the next frame, where wrap() is asked again

    def draw(self):
        fig = self.figure
        natural = (fig.width, fig.height)
        fig.width, fig.height = natural[0] * self._scale, natural[1] * self._scale
        try:
            fig.drawOn(self.canv, (self.width - fig.width) / 2, self._cap_h)
        finally:
            fig.width, fig.height = natural
        self.caption.drawOn(self.canv, 0, 0)
