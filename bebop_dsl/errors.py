"""User-facing errors, shared by the compiler and the runtime.

Every mistake a user can make in a file or on the command line becomes a
:class:`BebopError` carrying one or more :class:`Diagnostic` records. The command line
prints :meth:`BebopError.render` and exits with status 2; nothing else about the error
(no Python traceback) reaches the user.

A diagnostic points at ``path:line:col`` when it knows where the mistake is; the source
line and a caret under the column are then printed too::

    tasks/lift.goal:7:6: error: unknown object `cub`
        goal at(cub, none, (0, 0, 0.1))
                ^

Diagnostics about a whole file, or about something without a position (a setting,
a command line argument), leave ``line`` as ``None`` and render as ``path: error: ...``.
"""
from __future__ import annotations

import difflib
from dataclasses import dataclass
from typing import Iterable

from bebop_dsl.limits import MAX_FILE_BYTES


@dataclass(frozen=True)
class Diagnostic:
    """One problem: where it is (``path``, 1-based ``line`` and ``col``) and what it is."""

    path: str
    line: int | None
    col: int | None
    message: str
    severity: str = "error"

    def render(self, source: str | None = None) -> str:
        """Format as ``path:line:col: error: message``, plus source line and caret."""
        if self.line is None:
            head = f"{self.path}: {self.severity}: {self.message}"
            return head
        col = self.col or 1
        head = f"{self.path}:{self.line}:{col}: {self.severity}: {self.message}"
        if source is None:
            return head
        lines = source.splitlines()
        if not 1 <= self.line <= len(lines):
            return head
        line = lines[self.line - 1]
        text = line.expandtabs(4)
        caret = " " * len(line[: col - 1].expandtabs(4)) + "^"  # the column counts a tab as one character
        return f"{head}\n    {text}\n    {caret}"


class BebopError(Exception):
    """A user error: a list of diagnostics, rendered together.

    ``sources`` maps a diagnostic's ``path`` to that file's text, so :meth:`render` can
    quote the offending line; paths without text are rendered without a quote.
    """

    def __init__(self, diagnostics: Iterable[Diagnostic] | Diagnostic | str,
                 sources: dict[str, str] | None = None):
        if isinstance(diagnostics, str):
            diagnostics = [Diagnostic("bebop", None, None, diagnostics)]
        elif isinstance(diagnostics, Diagnostic):
            diagnostics = [diagnostics]
        self.diagnostics: list[Diagnostic] = list(diagnostics)
        self.sources: dict[str, str] = dict(sources or {})
        super().__init__(self.render())

    @classmethod
    def at(cls, path: str, line: int | None, col: int | None, message: str,
           source: str | None = None) -> "BebopError":
        """A single-diagnostic error (convenience for callers outside the compiler)."""
        return cls([Diagnostic(path, line, col, message)],
                   {path: source} if source is not None else None)

    def render(self) -> str:
        """All diagnostics, one block each, followed by a count when there are several."""
        blocks = [d.render(self.sources.get(d.path)) for d in self.diagnostics]
        if len(self.diagnostics) > 1:
            blocks.append(f"{len(self.diagnostics)} errors")
        return "\n".join(blocks)

    def __str__(self) -> str:  # pragma: no cover - trivial
        return self.render()


def read_bytes(path: str) -> bytes:
    """Read a user file's bytes, at most MAX_FILE_BYTES; every I/O problem is a BebopError."""
    try:
        with open(path, "rb") as f:
            data = f.read(MAX_FILE_BYTES + 1)  # read no more than the limit, even from a pipe
    except FileNotFoundError:
        raise BebopError([Diagnostic(path, None, None, "no such file")]) from None
    except IsADirectoryError:
        raise BebopError([Diagnostic(path, None, None, "is a directory, expected a file")]) from None
    except OSError as err:
        raise BebopError([Diagnostic(path, None, None, f"cannot read: {err.strerror}")]) from None
    if len(data) > MAX_FILE_BYTES:
        raise BebopError([Diagnostic(path, None, None, f"larger than {MAX_FILE_BYTES // (1024 * 1024)} MiB, the limit "
                                                       "for a bebop input file (docs/limits.md)")])
    return data


def read_text(path: str) -> str:
    """Read a user file as UTF-8 text (see :func:`read_bytes`)."""
    data = read_bytes(path)
    try:
        return data.decode("utf-8-sig")  # a byte-order mark is not part of the text
    except UnicodeDecodeError as err:
        line = data.count(b"\n", 0, err.start) + 1
        col = err.start - (data.rfind(b"\n", 0, err.start) + 1) + 1
        raise BebopError([Diagnostic(path, line, col, f"not UTF-8 text ({err.reason} at byte {err.start})")]) from None


def did_you_mean(name: str, known) -> str:
    """' (did you mean 'x'?)' for the closest known name, or ''."""
    close = difflib.get_close_matches(str(name), list(known), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""
