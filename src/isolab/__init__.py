"""isolab: analysis and optimization of rigid equipment on elastomeric isolators."""

__version__ = "0.1.0"
__all__ = ["__version__"]
