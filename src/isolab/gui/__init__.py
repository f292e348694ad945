"""The desktop application (PySide6 + pyqtgraph): the only isolab package that imports Qt.

Architecture
------------
:class:`~isolab.gui.document.ProjectDocument` holds the current validated project,
its path, the dirty flag, the undo stack and the cached analysis results. Every panel
reads and writes the project only through the document (edits become new validated
:class:`~isolab.io.schema.ProjectModel` objects); panels never talk to each other.
Long work (Monte Carlo, optimization) runs on ``QThreadPool`` workers
(:mod:`isolab.gui.workers`).

Entry point: :func:`isolab.gui.app.run`.
"""
