"""``isolab gui [PROJECT]``: the desktop application."""

from __future__ import annotations

__all__ = ["register", "run_gui"]


def register(sub) -> None:
    p = sub.add_parser("gui", help="open the desktop application (the default)")
    p.add_argument("project", nargs="?", help="a .isoproj project file to open")
    p.set_defaults(func=lambda args: run_gui(args.project))


def run_gui(project) -> int:
    from ..core.errors import IsolabError

    try:
        from ..gui.app import run
    except ImportError as exc:  # Qt missing on a headless install
        raise IsolabError(
            f"the GUI needs PySide6 and pyqtgraph ({exc}); install with: pip install 'isolab[gui]'"
        ) from None
    return run(project)
