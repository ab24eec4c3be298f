"""Errors of the knowledge base; the planner builds on them.

Every error a user can cause carries an `exit_code` (2: bad input, 1: the task failed) and renders
itself as one readable message. A file error names `path:line:col`, says what is wrong and how to
mend it. The command line (`mimic/`) turns any error with an `exit_code` into that exit status, so
no third-party exception reaches a user.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


class KBError(Exception):
    """Root of every error raised by `kb` (and, by subclassing, by `planner`)."""

    exit_code = 1

    def __init__(self, message: str, hint: str | None = None, code: str | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.hint = hint
        self.code = code

    def render(self) -> str:
        head = f"error[{self.code}]: " if self.code else "error: "
        text = head + self.message
        if self.hint:
            text += f"\n  hint: {self.hint}"
        return text

    def __str__(self) -> str:
        return self.render()


class InputError(KBError):
    """The user gave something we cannot use (bad argument, unknown name, empty input)."""

    exit_code = 2


@dataclass(frozen=True)
class Location:
    """A place in a user's file; line and column are 1-based, 0 when unknown."""

    path: Path | str
    line: int = 0
    col: int = 0

    def __str__(self) -> str:
        text = str(self.path)
        if self.line:
            text += f":{self.line}"
            if self.col:
                text += f":{self.col}"
        return text


class SourceError(InputError):
    """A user's file is malformed at a known place."""

    def __init__(
        self, location: Location, message: str, hint: str | None = None, code: str | None = None
    ) -> None:
        super().__init__(message, hint, code)
        self.location = location

    def render(self) -> str:
        return f"{self.location}: {super().render()}"
