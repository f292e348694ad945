"""Help ▸ About: version, the model in a few lines, its source (the thesis) and the licence."""

from __future__ import annotations

from html import escape

from .. import __version__

__all__ = ["about_html", "THESIS_CITATION", "MODEL_SUMMARY", "LICENCE"]

THESIS_CITATION = ("Development of a Passive Vibration Isolation Analysis and Optimization Software for "
                   "Mechanical Systems. M.Sc. thesis, Graduate School of Natural and Applied Sciences, "
                   "Middle East Technical University (METU), Ankara.")
MODEL_SUMMARY = (
    "A rigid body with 6 degrees of freedom (translations of the centre of mass and small rotations about the "
    "global axes) on massless elastomeric isolators, each three orthogonal springs along its own axes with a "
    "hysteretic loss factor (stiffness (1 + iη)k); the base translates without rotating, identically under every "
    "isolator. Linear: modal, static, harmonic (all excited axes in phase), random (log-log PSD, uncorrelated or "
    "coherent axes) and transmissibility analyses; Monte Carlo tolerance scatter; optimization by differential "
    "evolution and an SLSQP polish with the limits as constraints."
)
LICENCE = "MIT licence"


def about_html() -> str:
    return (f"<h3>isolab {escape(__version__)}</h3>"
            "<p>Vibration isolation of rigid equipment on elastomeric isolators: analysis, Monte Carlo and "
            "optimization.</p>"
            f"<p><b>Model.</b> {escape(MODEL_SUMMARY)}</p>"
            f"<p><b>Source.</b> The model, the analyses and the verification cases follow the thesis "
            f"<i>{escape(THESIS_CITATION)}</i></p>"
            f"<p><b>Licence.</b> {escape(LICENCE)}. Built with NumPy, SciPy, pydantic, PySide6 (Qt) and "
            "pyqtgraph.</p>")
