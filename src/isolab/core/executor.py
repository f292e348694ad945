"""Where blocks of work run: in this process or on a Dask cluster (SPEC §10, scale-out).

Large studies (Monte Carlo, population evaluations of the optimizer, robust
optimization's sample x design blocks) split their work into *blocks* and hand them
to an :class:`Executor`:

- a block function is a pure module-level function ``fn(context, item) -> result``:
  ``context`` is the large read-only input shared by every block (sent to a cluster
  once per map), ``item`` the small description of one block (sample range,
  designs); the result depends only on them, never on which process computes it;
- :meth:`Executor.map` returns the results **in the order of the items**, computing
  up to a window ahead, so that a caller merging them (streamed statistics,
  concatenated populations) does so in the same order and gets the same numbers as
  in-process; it stops yielding when the cancel token is set (outstanding blocks are
  cancelled), so the caller sees fewer results than items and reports the partial
  result as before.

:class:`InProcessExecutor` runs the blocks here (one after the other, or on a few
threads); :class:`DaskExecutor` on a ``dask.distributed`` cluster given by its
scheduler address (``tcp://host:8786``). :func:`executor_for` picks one from an
address or None. dask is an optional extra (``pip install isolab[cluster]``) and is
imported only when an address is given.
"""

from __future__ import annotations

import math
import time
from collections import deque
from concurrent.futures import ThreadPoolExecutor
from typing import Any, Callable, Iterable, Iterator, Protocol, Sequence

from .errors import ModelError

__all__ = ["Executor", "InProcessExecutor", "DaskExecutor", "ClusterError", "executor_for",
           "CONNECT_TIMEOUT_S", "check_scheduler_address", "split_evenly", "chunk_count"]

#: how long connecting to a scheduler (and waiting for its first worker) may take [s]
CONNECT_TIMEOUT_S = 10.0

#: blocks in flight per slot of the cluster (keeps every worker busy while results are merged)
_WINDOW_PER_SLOT = 2

#: how often a wait for a block checks the cancel token [s]
_POLL_S = 0.05

#: address schemes of dask.distributed's communication layers
_SCHEMES = ("tcp", "tls", "ucx", "ws", "wss", "inproc")


class ClusterError(ModelError):
    """A scheduler address cannot be used (dask missing, scheduler unreachable, no workers): exit 2."""


class Executor(Protocol):
    """Runs pure block functions over items; see the module docstring."""

    @property
    def slots(self) -> int:
        """Blocks it evaluates at the same time (1: one after the other in this process)."""
        ...

    @property
    def remote(self) -> bool:
        """True when blocks run in other processes (the context is pickled)."""
        ...

    def map(self, fn: Callable[[Any, Any], Any], context: Any, items: Iterable[Any], *,
            cancel=None) -> Iterator[Any]:
        """``fn(context, item)`` of every item, yielded in item order; stops early when ``cancel`` is set."""
        ...

    def close(self) -> None:
        ...


class InProcessExecutor:
    """Blocks in this process: one after the other (``threads=1``, the default) or on a few threads."""

    remote = False

    def __init__(self, threads: int = 1):
        self.slots = max(int(threads), 1)
        self._pool = ThreadPoolExecutor(self.slots) if self.slots > 1 else None

    def map(self, fn, context, items, *, cancel=None):
        if self._pool is None:
            for item in items:
                if cancel is not None and cancel.cancelled:
                    return
                yield fn(context, item)
            return
        pending: deque = deque()
        source = iter(items)
        try:
            while True:
                while len(pending) < _WINDOW_PER_SLOT * self.slots:
                    item = next(source, _END)
                    if item is _END:
                        break
                    pending.append(self._pool.submit(fn, context, item))
                if not pending:
                    return
                if cancel is not None and cancel.cancelled:
                    return
                yield pending.popleft().result()
        finally:
            for future in pending:
                future.cancel()

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True)
            self._pool = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


_END = object()


def check_scheduler_address(address: str, where: str) -> str:
    """The address stripped, or ClusterError naming ``where`` when it is not ``scheme://host:port``."""
    if not isinstance(address, str):
        raise ClusterError(f"{where}: expected a scheduler address like tcp://host:8786, got {address!r}")
    text = address.strip()
    scheme, sep, rest = text.partition("://")
    if not sep or scheme not in _SCHEMES or not rest or rest.startswith(":") or " " in rest:
        raise ClusterError(f"{where}: expected a scheduler address like tcp://host:8786, got {address!r}")
    return text


class DaskExecutor:
    """Blocks on a ``dask.distributed`` cluster.

    Parameters
    ----------
    address : the scheduler's address, ``tcp://host:port``
    where : what the address came from (``--scheduler``, ``montecarlo.scheduler``), for messages
    connect_timeout_s : how long connecting and waiting for a first worker may take [s]
        (default :data:`CONNECT_TIMEOUT_S`)

    The workers need the same isolab (and numpy) as this process. Each :meth:`map`
    sends its context to the cluster once (``scatter``, cached while the same object
    is mapped again, as the optimizer does every generation).
    """

    remote = True

    def __init__(self, address: str, *, where: str = "--scheduler", connect_timeout_s: float | None = None):
        self.address = check_scheduler_address(address, where)
        self.where = where
        try:
            import distributed
        except ImportError:
            raise ClusterError(
                f"{where}: running on a Dask cluster needs dask.distributed, which is not installed: "
                "pip install 'isolab[cluster]' (or leave the scheduler out to run in-process)") from None
        self._distributed = distributed
        timeout = max(float(CONNECT_TIMEOUT_S if connect_timeout_s is None else connect_timeout_s), 0.1)
        try:
            self.client = distributed.Client(self.address, timeout=timeout, set_as_default=False)
        except (OSError, TimeoutError, ValueError) as exc:
            raise ClusterError(
                f"{where}: cannot reach the Dask scheduler at {self.address} ({exc}); start one with "
                f"'dask scheduler' and workers with 'dask worker {self.address}', or leave the scheduler out "
                "to run in-process") from None
        try:
            self.client.wait_for_workers(1, timeout=timeout)
        except (OSError, TimeoutError) as exc:
            self.client.close()
            raise ClusterError(
                f"{where}: the Dask scheduler at {self.address} has no workers ({exc}); start some with "
                f"'dask worker {self.address}'") from None
        self._scattered: tuple | None = None  # (context, its future)
        self._slots = (0.0, 1)  # (when asked, worker threads)

    @property
    def slots(self) -> int:
        """Worker threads of the cluster (at least 1; asked of the scheduler at most once a second)."""
        asked, slots = self._slots
        now = time.monotonic()
        if now - asked > 1.0:
            try:
                slots = max(sum(self.client.nthreads().values()), 1)
            except (OSError, TimeoutError):  # the scheduler went away: map reports it
                slots = 1
            self._slots = (now, slots)
        return slots

    def _context(self, context):
        if self._scattered is None or self._scattered[0] is not context:
            if self._scattered is not None:
                self._scattered[1].release()
            # in a list: one future for the whole context (a tuple or dict would be scattered item by item)
            self._scattered = (context, self.client.scatter([context], broadcast=True, hash=False)[0])
        return self._scattered[1]

    def map(self, fn, context, items, *, cancel=None):
        shared = self._context(context)
        window = _WINDOW_PER_SLOT * self.slots
        pending: deque = deque()
        source = iter(items)
        try:
            while True:
                while len(pending) < window:
                    item = next(source, _END)
                    if item is _END:
                        break
                    pending.append(self.client.submit(fn, shared, item, pure=False))
                if not pending:
                    return
                head = pending[0]
                pause = 0.001
                while not head.done():  # a local check; the wait grows to _POLL_S
                    if cancel is not None and cancel.cancelled:
                        return
                    time.sleep(pause)
                    pause = min(2 * pause, _POLL_S)
                if cancel is not None and cancel.cancelled:
                    return
                try:
                    result = head.result()
                except self._distributed.KilledWorker as exc:
                    raise ClusterError(f"{self.where}: a Dask worker died computing a block ({exc})") from None
                pending.popleft()
                yield result
        finally:
            if pending:
                self.client.cancel(list(pending))

    def close(self) -> None:
        if self._scattered is not None:
            self._scattered = None
        self.client.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def executor_for(address: str | None, *, where: str, threads: int = 1,
                 connect_timeout_s: float | None = None) -> "InProcessExecutor | DaskExecutor":
    """A :class:`DaskExecutor` for a scheduler address, else an :class:`InProcessExecutor` with ``threads``."""
    if address is None or (isinstance(address, str) and not address.strip()):
        return InProcessExecutor(threads)
    return DaskExecutor(address, where=where, connect_timeout_s=connect_timeout_s)


def split_evenly(n: int, parts: int) -> Sequence[range]:
    """``parts`` (at most ``n``) consecutive ranges covering 0..n-1, sizes differing by at most one."""
    parts = max(1, min(int(parts), int(n)))
    size, extra = divmod(int(n), parts)
    out, a = [], 0
    for i in range(parts):
        b = a + size + (1 if i < extra else 0)
        out.append(range(a, b))
        a = b
    return out


def chunk_count(n: int, slots: int, minimum: int = 1) -> int:
    """Chunks of at least ``minimum`` items each for ``n`` items on ``slots`` slots (at least 1)."""
    return max(1, min(int(slots), int(math.ceil(n / max(int(minimum), 1)))))
