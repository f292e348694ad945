"""The common part of the Monte Carlo and optimization pages: one study on a worker thread."""

from __future__ import annotations

from .panels_model import Panel
from .workers import TaskRunner

__all__ = ["StudyPanel"]


class StudyPanel(Panel):
    """A page that runs one long study at a time on a :class:`TaskRunner`.

    A subclass builds ``run_button``, ``stop_button``, ``progress`` (a QProgressBar with
    the range 0..1000) and ``message`` (a QLabel), calls :meth:`connect_runner`, and
    implements :meth:`run` and the ``_on_partial`` / ``_on_finished`` / ``_on_cancelled``
    / ``_on_failed`` handlers. The runner's task ids make sure that a superseded run
    never reaches the handlers.
    """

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

    def run(self) -> int:  # pragma: no cover - every subclass defines it
        raise NotImplementedError

    def stop(self) -> None:
        self.runner.stop()

    def shutdown(self) -> None:
        self.runner.shutdown()

    def _running(self, running: bool) -> None:
        self.run_button.setEnabled(not running)
        self.stop_button.setEnabled(running)

    def _progress(self, fraction: float, message: str) -> None:
        self.progress.setValue(int(round(1000 * fraction)))
        self.message.setText(message)

    def _on_partial(self, partial) -> None:
        """A partial result while running (default: ignored)."""
