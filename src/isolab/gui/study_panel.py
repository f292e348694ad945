"""The common part of the Monte Carlo and optimization pages: one study on a worker thread,
and a result that belongs to the design it ran on.

A study result is stored in the document with the model it ran on
(:meth:`ProjectDocument.set_study`). File ▸ New / Open stops a running study and clears
the page (``project_replaced``); an edit marks the shown result as belonging to an earlier
design (an undo back to that design makes it current again).
"""

from __future__ import annotations

from .panels_model import Panel
from .workers import TaskRunner

__all__ = ["StudyPanel", "STALE_TEXT"]

STALE_TEXT = ("These results are for an earlier design: the project has changed since the run "
              "(Edit ▸ Undo back to it, or run again).")


class StudyPanel(Panel):
    """A page that runs one long study at a time on a :class:`TaskRunner`.

    A subclass sets ``study_name``, builds ``run_button``, ``stop_button``, ``progress``
    (a QProgressBar with the range 0..1000), ``message`` (a QLabel) and ``stale_note`` (a
    NoteLabel), calls :meth:`connect_runner`, and implements :meth:`run`,
    :meth:`clear_study` and the ``_on_partial`` / ``_on_finished`` / ``_on_cancelled`` /
    ``_on_failed`` handlers. The runner's task ids make sure that a superseded run never
    reaches the handlers.
    """

    study_name = ""

    def connect_runner(self) -> None:
        self.runner = TaskRunner(self)
        self.runner.progress.connect(self._progress)
        self.runner.partial.connect(self._on_partial)
        self.runner.finished.connect(self._on_finished)
        self.runner.cancelled.connect(self._on_cancelled)
        self.runner.failed.connect(self._on_failed)
        self.runner.running_changed.connect(self._running)
        self.run_button.clicked.connect(self.run)
        self.stop_button.clicked.connect(self.stop)
        self.document.project_replaced.connect(self._project_replaced)
        self.document.project_changed.connect(self._show_stale)
        self.document.studies_changed.connect(self._show_stale)

    def run(self) -> int:  # pragma: no cover - every subclass defines it
        raise NotImplementedError

    def clear_study(self) -> None:  # pragma: no cover - every subclass defines it
        raise NotImplementedError

    def stop(self) -> None:
        self.runner.stop()

    def shutdown(self) -> None:
        self.runner.shutdown()

    @property
    def running(self) -> bool:
        return self.runner.running

    def result_current(self) -> bool:
        """True when the shown result is the document's and ran on the current design."""
        return self.document.study_current(self.study_name)

    def _project_replaced(self) -> None:
        """A new or opened project: a running study is abandoned and the page cleared."""
        self.runner.cancel_and_forget()
        self.clear_study()
        self._show_stale()

    def _show_stale(self) -> None:
        shown = getattr(self, "result", None) is not None
        stale = shown and not self.runner.running and not self.result_current()
        self.stale_note.show_problems([STALE_TEXT] if stale else [])
        self.study_state_changed(stale)

    def study_state_changed(self, stale: bool) -> None:
        """Called when the shown result becomes stale or current again (default: nothing)."""

    def _running(self, running: bool) -> None:
        self.run_button.setEnabled(not running)
        self.stop_button.setEnabled(running)
        self._show_stale()

    def _progress(self, fraction: float, message: str) -> None:
        self.progress.setValue(int(round(1000 * fraction)))
        self.message.setText(message)

    def _on_partial(self, partial) -> None:
        """A partial result while running (default: ignored)."""
