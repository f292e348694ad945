"""Long computations on a ``QThreadPool`` without freezing the window.

:class:`TaskRunner` starts a function ``fn(progress, cancel)`` on a worker thread;
``progress(fraction, message)`` and the result come back as queued Qt signals. A
new :meth:`TaskRunner.start` cancels and disconnects the previous task, and every
signal carries its task id, so a superseded run can never overwrite a newer
result (the idea of Orange3's ``ConcurrentMixin``). Worker threads are batch work for
the scheduler (Linux ``SCHED_BATCH``): the window's thread preempts them when it wakes,
so that a long computation does not take the processor from the event loop, while
against other programs they keep their fair share (a positive niceness, used before,
let every busy program on the machine take it: a Monte Carlo beside two busy cores
ran 9x slower than alone).
"""

from __future__ import annotations

import os
import threading
import time

from PySide6.QtCore import QObject, QRunnable, QThreadPool, Signal

from ..core.cancel import CancelToken
from ..core.errors import Cancelled, IsolabError

__all__ = ["TaskRunner", "TaskSignals", "Progress"]


class TaskSignals(QObject):
    """Emitted from the worker thread; delivered in the receiver's (GUI) thread."""

    progress = Signal(int, float, str)   # task id, fraction, message
    partial = Signal(int, object)        # task id, an intermediate result
    finished = Signal(int, object)       # task id, result
    cancelled = Signal(int, object)      # task id, partial result (or None)
    failed = Signal(int, str)            # task id, message


class Progress:
    """The ``progress(fraction, message)`` callable handed to a task (rate-limited).

    ``progress.partial(result)`` sends an intermediate result (a preview) to the GUI.
    """

    def __init__(self, task_id, signals: TaskSignals, min_interval_s=0.05):
        self._task_id = task_id
        self._signals = signals
        self._last = 0.0
        self._min_interval = min_interval_s

    def __call__(self, fraction, message=""):
        now = time.monotonic()
        if fraction >= 1.0 or now - self._last >= self._min_interval:
            self._last = now
            self._signals.progress.emit(self._task_id, float(fraction), str(message))

    def partial(self, result) -> None:
        self._signals.partial.emit(self._task_id, result)


def _as_batch_work() -> None:
    """Make the calling (worker) thread batch work for the scheduler (Linux ``SCHED_BATCH``, per thread:
    its fair share, never preempting the window's thread on wake-up); elsewhere it keeps the
    process's scheduling."""
    if not hasattr(os, "sched_setscheduler") or not hasattr(os, "SCHED_BATCH"):
        return
    try:
        os.sched_setscheduler(threading.get_native_id(), os.SCHED_BATCH, os.sched_param(0))
    except OSError:  # not permitted here: the worker keeps the process's scheduling
        pass


class _Worker(QRunnable):
    def __init__(self, task_id, fn, signals: TaskSignals, token: CancelToken):
        super().__init__()
        self.setAutoDelete(False)  # Python keeps it (and its signals) alive until it has ended
        self.done = False
        self.task_id = task_id
        self.fn = fn
        self.signals = signals
        self.token = token
        self.progress = Progress(task_id, signals)

    def run(self):
        _as_batch_work()
        try:
            result = self.fn(self.progress, self.token)
        except Cancelled as exc:
            self.signals.cancelled.emit(self.task_id, exc.partial)
        except Exception as exc:  # reported in the panel, never lost in the thread
            msg = str(exc) if isinstance(exc, IsolabError) else f"{type(exc).__name__}: {exc}"
            self.signals.failed.emit(self.task_id, msg)
        else:
            if self.token.cancelled:
                self.signals.cancelled.emit(self.task_id, result)
            else:
                self.signals.finished.emit(self.task_id, result)
        finally:
            self.done = True


class TaskRunner(QObject):
    """One kind of long task (e.g. Monte Carlo) at a time; see the module docstring.

    Signals carry only the current task's events: ``progress(fraction, message)``,
    ``partial(result)``, ``finished(result)``, ``cancelled(partial)``, ``failed(message)`` and
    ``running_changed(bool)``.
    """

    progress = Signal(float, str)
    partial = Signal(object)
    finished = Signal(object)
    cancelled = Signal(object)
    failed = Signal(str)
    running_changed = Signal(bool)

    def __init__(self, parent=None, pool: QThreadPool | None = None):
        super().__init__(parent)
        self.pool = pool or QThreadPool.globalInstance()
        self._task_id = 0
        self._token: CancelToken | None = None
        self._signals: TaskSignals | None = None
        self._running = False
        self._workers = []  # started workers, kept alive until they have ended

    @property
    def running(self) -> bool:
        return self._running

    @property
    def task_id(self) -> int:
        return self._task_id

    def start(self, fn) -> int:
        """Run ``fn(progress, cancel)`` on the pool; a running task is cancelled and ignored."""
        self._supersede()
        self._task_id += 1
        self._token = CancelToken()
        signals = TaskSignals()
        signals.progress.connect(self._on_progress)
        signals.partial.connect(self._on_partial)
        signals.finished.connect(self._on_finished)
        signals.cancelled.connect(self._on_cancelled)
        signals.failed.connect(self._on_failed)
        self._signals = signals
        self._set_running(True)
        self._workers = [w for w in self._workers if not w.done]
        worker = _Worker(self._task_id, fn, signals, self._token)
        self._workers.append(worker)
        self.pool.start(worker)
        return self._task_id

    def stop(self) -> None:
        """Ask the current task to stop; it reports ``cancelled`` with what it completed."""
        if self._token is not None:
            self._token.cancel()

    def cancel_and_forget(self) -> None:
        """Cancel the current task and drop whatever it still reports (its project is gone)."""
        self._supersede()
        self._set_running(False)

    def _supersede(self):
        if self._token is not None:
            self._token.cancel()
        if self._signals is not None:
            for sig in (self._signals.progress, self._signals.partial, self._signals.finished, self._signals.cancelled,
                        self._signals.failed):
                try:
                    sig.disconnect()
                except (RuntimeError, TypeError):
                    pass
        self._signals = None
        self._token = None

    def _set_running(self, running):
        if running != self._running:
            self._running = running
            self.running_changed.emit(running)

    def _current(self, task_id) -> bool:
        return task_id == self._task_id and self._signals is not None

    def _done(self):
        self._signals = None
        self._token = None
        self._set_running(False)

    def _on_progress(self, task_id, fraction, message):
        if self._current(task_id):
            self.progress.emit(fraction, message)

    def _on_partial(self, task_id, result):
        if self._current(task_id):
            self.partial.emit(result)

    def _on_finished(self, task_id, result):
        if self._current(task_id):
            self._done()
            self.finished.emit(result)

    def _on_cancelled(self, task_id, partial):
        if self._current(task_id):
            self._done()
            self.cancelled.emit(partial)

    def _on_failed(self, task_id, message):
        if self._current(task_id):
            self._done()
            self.failed.emit(message)

    def shutdown(self, wait_ms: int = 5000) -> None:
        """Cancel the current task and wait for the pool's threads (closing the window)."""
        self._supersede()
        self._set_running(False)
        self.pool.waitForDone(wait_ms)
