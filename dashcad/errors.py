"""The error hierarchy. Every error a user can cause is a :class:`DashcadError`;
the CLI turns it into a message on stderr and exit code 2, never a traceback."""

from __future__ import annotations

from dataclasses import dataclass


class DashcadError(Exception):
    """Base of all errors a user can act on."""

    def render(self) -> str:
        return str(self)


@dataclass(frozen=True)
class Problem:
    """One problem with a parameter file: where, what, which rule, how to fix it."""

    file: str
    key: str
    value: object
    rule: str
    fix: str
    line: int | None = None

    def render(self) -> str:
        where = self.file if self.line is None else f"{self.file}:{self.line}"
        shown = "(missing)" if self.value is _MISSING else repr(self.value)
        head = f"{where}: {self.key} = {shown}" if self.key else f"{where}: {shown}"
        return f"{head}\n  rule: {self.rule}\n  fix:  {self.fix}"


class _Missing:
    def __repr__(self) -> str:
        return "(missing)"


_MISSING = _Missing()
MISSING = _MISSING


class ParamsError(DashcadError):
    """One or more problems with parameter files, reported together."""

    def __init__(self, problems: list[Problem]):
        self.problems = list(problems)
        super().__init__(self.render())

    def render(self) -> str:
        n = len(self.problems)
        head = f"{n} problem{'s' if n != 1 else ''} in the parameters:"
        return "\n".join([head] + [p.render() for p in self.problems])


class DesignNotFound(DashcadError):
    """A design name that is neither a file nor a design in the params folder."""


class GeometryError(DashcadError):
    """A solid that failed a check (not manifold, empty, several bodies, too big...)."""


class ExportError(DashcadError):
    """An output that could not be written or failed its own check (e.g. MJCF compile)."""
