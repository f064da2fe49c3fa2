"""TEMPORARY stand-in (runtime branch) for the compiler branch's errors module; replaced at merge."""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Diagnostic:
    path: str
    line: int | None
    col: int | None
    message: str


class BebopError(Exception):
    def __init__(self, diagnostics):
        self.diagnostics = list(diagnostics)
        super().__init__(self.render())

    def render(self) -> str:
        out = []
        for d in self.diagnostics:
            where = d.path if d.line is None else f"{d.path}:{d.line}:{d.col}"
            out.append(f"{where}: error: {d.message}")
        return "\n".join(out)
