"""``isolab optimize`` (being written; see the issue)."""

from __future__ import annotations

from ..core.errors import IsolabError

__all__ = ["register"]


def register(sub) -> None:
    p = sub.add_parser("optimize", help="(in progress)")
    p.add_argument("project")
    p.set_defaults(func=_run)


def _run(args) -> int:
    raise IsolabError("isolab optimize is not available in this build yet")
