"""PDF and CSV reports of an analysis (with optional Monte Carlo and optimization results).

No Qt: the command line (``isolab analyze --report OUT.pdf --csv DIR``) and the GUI
both write reports through :func:`write_pdf_report` and :func:`write_csv_report`.
Tables are built once (:mod:`.tables`, :mod:`.curves`, :mod:`.montecarlo_tables`,
:mod:`.optimization_tables`) and rendered by both writers.
"""

from .csv_report import write_csv_report
from .pdf_report import build_pdf_report, write_pdf_report

__all__ = ["write_pdf_report", "build_pdf_report", "write_csv_report"]
