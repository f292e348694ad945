"""Cooperative cancellation and progress reporting for long computations.

Long functions take ``progress=`` (a callable ``progress(fraction, message)``) and
``cancel=`` (a :class:`CancelToken`); they check the token between batches and
raise :class:`~isolab.core.errors.Cancelled` carrying what was completed. They
never know about threads or Qt.
"""

from __future__ import annotations

import threading

from .errors import Cancelled

__all__ = ["CancelToken", "check_cancel", "report_progress"]


class CancelToken:
    """A thread-safe flag: ``cancel()`` from any thread, ``cancelled`` to test it."""

    def __init__(self):
        self._event = threading.Event()

    def cancel(self) -> None:
        self._event.set()

    @property
    def cancelled(self) -> bool:
        return self._event.is_set()


def check_cancel(cancel, partial=None) -> None:
    """Raise :class:`Cancelled` (with ``partial``) if the token has been cancelled."""
    if cancel is not None and cancel.cancelled:
        raise Cancelled("cancelled", partial)


def report_progress(progress, fraction, message="") -> None:
    """Call the progress callback if there is one."""
    if progress is not None:
        progress(float(fraction), str(message))
