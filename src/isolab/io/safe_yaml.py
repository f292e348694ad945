"""The one YAML reader of isolab: safe, and bounded in size, aliases, values and nesting.

Every YAML file isolab reads (projects, catalogs) goes through :func:`load_yaml`. Before
any value is built, the event stream of the text is checked in one pass (nothing is
expanded: an alias counts the values of its anchor without copying them):

- the text is at most :data:`MAX_FILE_BYTES`;
- at most :data:`MAX_ALIASES` aliases (``*name``), and no alias inside its own anchor;
- at most :data:`MAX_VALUES` values once every alias is expanded (a "billion laughs"
  file of 1 kB that expands to 10^9 values is refused here, in microseconds);
- nested at most :data:`MAX_DEPTH` levels;
- at most :data:`MAX_KEYS` keys in one mapping.

Only then the text is built into Python values by the safe loader (libyaml's when
available); a value the constructor cannot build (an integer of 5000 digits, a date
like 2024-13-45) is a :class:`YamlError` naming its line too. Every problem is a
:class:`YamlError` with one line of text, never a Python exception of another type.
"""

from __future__ import annotations

import gc
from typing import Any

import yaml

from ..core.errors import IsolabError

__all__ = ["YamlError", "load_yaml", "read_yaml_text", "check_yaml_events", "MAX_FILE_BYTES", "MAX_ALIASES", "MAX_VALUES",
           "MAX_DEPTH", "MAX_KEYS"]

#: the largest YAML text read (a project with a 100 000-breakpoint PSD is about 3 MB)
MAX_FILE_BYTES = 32 * 2**20
#: the most aliases (``*name``) in one file (isolab itself never writes any)
MAX_ALIASES = 1000
#: the most values (scalars, lists, mappings) in one file, every alias expanded (a 100 000-breakpoint
#: PSD is 300 000; parsing 500 000 takes about 3 s)
MAX_VALUES = 500_000
#: the deepest nesting of lists and mappings (a project file needs 6)
MAX_DEPTH = 32
#: the most keys in one mapping
MAX_KEYS = 10_000


class YamlError(IsolabError, ValueError):
    """A YAML text that cannot or may not be read; ``problem`` is one line ("line 3, column 5: ...")."""

    def __init__(self, problem: str):
        super().__init__(problem)
        self.problem = problem


def _where(mark) -> str:
    return f"line {mark.line + 1}, column {mark.column + 1}" if mark is not None else "unknown position"


_BASE_LOADER: Any = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _Frame:
    __slots__ = ("is_mapping", "children", "values", "anchor", "key")

    def __init__(self, is_mapping: bool, anchor):
        self.is_mapping = is_mapping
        self.children = 0
        self.values = 1
        self.anchor = anchor
        self.key = "?"

    def part(self) -> str:
        """This collection's part of the key path of its current child."""
        return f".{self.key}" if self.is_mapping else f"[{max(self.children - 1, 0)}]"


def _enter(frame: _Frame, event) -> None:
    """A child event (scalar, alias or collection start) of ``frame`` begins: count it, note a key."""
    if frame.is_mapping and not frame.children & 1:  # a key
        value = getattr(event, "value", None)
        frame.key = value if isinstance(value, str) and len(value) <= 40 else "?"
    frame.children += 1


def _problem(stack: list, event, text: str) -> YamlError:
    parts = [frame.part() for frame in stack]
    path = ("".join(parts[:6]) + ("..." if len(parts) > 6 else "")).lstrip(".") or "(top level)"
    return YamlError(f"{path}: {text} (YAML {_where(event.start_mark)})")


def check_yaml_events(text: str) -> None:
    """Check the limits of the module docstring on the event stream of ``text`` (nothing is built).

    Raises YamlError naming the key path and the line where a limit was passed, or the YAML syntax error.
    """
    loader = _BASE_LOADER(text)
    anchors: dict[str, int | None] = {}  # anchor -> expanded values (None while its collection is open)
    stack: list[_Frame] = []
    aliases = 0
    total = 0
    try:
        while loader.check_event():
            event = loader.get_event()
            kind = type(event)
            if kind is yaml.ScalarEvent or kind is yaml.AliasEvent:
                if stack:
                    _enter(stack[-1], event)
                if kind is yaml.AliasEvent:
                    aliases += 1
                    if aliases > MAX_ALIASES:
                        raise _problem(stack, event, f"the file uses more than {MAX_ALIASES} YAML aliases (*name)")
                    if event.anchor not in anchors:
                        raise _problem(stack, event, f"found undefined alias *{event.anchor}")
                    size = anchors[event.anchor]
                    if size is None:
                        raise _problem(stack, event, f"the alias *{event.anchor} is inside its own anchor "
                                                     "(a recursive structure)")
                else:
                    size = 1
                    if event.anchor is not None:
                        anchors[event.anchor] = 1
                total += size
                if stack:
                    frame = stack[-1]
                    frame.values += size
                    if frame.is_mapping and frame.children > 2 * MAX_KEYS:
                        raise _problem(stack[:-1], event, f"a mapping with more than {MAX_KEYS} keys")
            elif kind is yaml.SequenceStartEvent or kind is yaml.MappingStartEvent:
                if stack:
                    _enter(stack[-1], event)
                if len(stack) >= MAX_DEPTH:
                    raise _problem(stack, event, f"lists and mappings nested deeper than {MAX_DEPTH} levels")
                if event.anchor is not None:
                    anchors[event.anchor] = None
                stack.append(_Frame(kind is yaml.MappingStartEvent, event.anchor))
                total += 1
            elif kind is yaml.SequenceEndEvent or kind is yaml.MappingEndEvent:
                frame = stack.pop()
                if frame.anchor is not None:
                    anchors[frame.anchor] = frame.values
                if stack:
                    stack[-1].values += frame.values
                    if stack[-1].is_mapping and stack[-1].children > 2 * MAX_KEYS:
                        raise _problem(stack[:-1], event, f"a mapping with more than {MAX_KEYS} keys")
            elif kind is yaml.DocumentEndEvent:
                anchors.clear()  # anchors do not reach into the next document
            if total > MAX_VALUES:
                raise _problem(stack, event, f"the file holds more than {MAX_VALUES:_} values (aliases "
                                             "expanded)".replace("_", " "))
    except yaml.YAMLError as exc:
        raise YamlError(_syntax_problem(exc)) from None
    finally:
        loader.dispose()


def _syntax_problem(exc: yaml.YAMLError) -> str:
    mark = getattr(exc, "problem_mark", None)
    problem = getattr(exc, "problem", None) or (str(exc).strip().splitlines() or ["cannot be read"])[0]
    where = _where(mark)
    if mark is None and isinstance(getattr(exc, "position", None), int):
        where = f"character {exc.position + 1}"  # type: ignore[attr-defined]
    context = getattr(exc, "context", None)
    return f"(YAML syntax) {where}: {problem}" + (f" ({context})" if context else "")


class _Loader(_BASE_LOADER):
    """The safe loader whose constructors report a value they cannot build as a YAML error with its line."""

    def construct_object(self, node, deep=False):
        try:
            return super().construct_object(node, deep)
        except yaml.YAMLError:
            raise
        except (ValueError, TypeError, OverflowError, ArithmeticError) as exc:
            raise yaml.constructor.ConstructorError(
                None, None, f"cannot read the value {_short(node)} ({exc})", node.start_mark) from None


def _short(node) -> str:
    value = node.value if isinstance(node.value, str) else f"<{node.id}>"
    return repr(value if len(value) <= 40 else value[:37] + "...")


def read_yaml_text(path) -> str:
    """The UTF-8 text of the file ``path``, reading at most :data:`MAX_FILE_BYTES` (+1) bytes.

    Raises YamlError for a larger file, otherwise what ``open`` and decoding raise (OSError, UnicodeError).
    """
    with open(path, "rb") as fh:
        data = fh.read(MAX_FILE_BYTES + 1)
    if len(data) > MAX_FILE_BYTES:
        raise YamlError(f"the file is larger than {MAX_FILE_BYTES // 2**20} MB")
    return data.decode("utf-8")


def load_yaml(text: str) -> Any:
    """The decoded YAML ``text`` (one document) after the checks of the module docstring.

    Raises YamlError with one line of text.
    """
    if not isinstance(text, str):
        raise YamlError(f"expected YAML text, got {type(text).__name__}")
    if len(text) > MAX_FILE_BYTES or len(text.encode("utf-8", "surrogatepass")) > MAX_FILE_BYTES:
        raise YamlError(f"the file is larger than {MAX_FILE_BYTES // 2**20} MB")
    enabled = gc.isenabled()
    gc.disable()  # the loader allocates millions of small objects and frees none: collecting is wasted time
    try:
        check_yaml_events(text)
        try:
            return yaml.load(text, Loader=_Loader)
        except yaml.YAMLError as exc:
            raise YamlError(_syntax_problem(exc).replace("(YAML syntax)", "(YAML)")) from None
        except (RecursionError, MemoryError) as exc:  # not expected after the checks; never a traceback
            raise YamlError(f"(YAML) the file cannot be read ({type(exc).__name__})") from None
    finally:
        if enabled:
            gc.enable()
