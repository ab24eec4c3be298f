"""Errors of the robot package: one root that carries the exit status, as `kb.errors` does.

`RobotError.exit_code` is what the command line exits with (1: the task or the controller failed,
2: bad input, a safety violation included); `render()` is the message a user reads (what is wrong,
then how to mend it). `mimic/` turns any error with an `exit_code` into that status, so no robot
error reaches a user as a traceback. `str(error)` stays the bare message, so that an error can be
quoted inside another one.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


class RobotError(Exception):
    """Root of every error raised by `robot`."""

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


class RobotInputError(RobotError):
    """Something the user gave cannot be used (an argument, a file, a program)."""

    exit_code = 2


@dataclass(frozen=True)
class Where:
    """A place in a user's file; line and column 1-based, 0 when unknown."""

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


class RobotFileError(RobotInputError):
    """A user's file (the arm's settings, a program) is wrong at a known place."""

    def __init__(self, where: Where, message: str, hint: str | None = None, code: str | None = None) -> None:
        super().__init__(message, hint, code)
        self.location = where

    def __str__(self) -> str:
        return f"{self.location}: {self.message}"

    def render(self) -> str:
        return f"{self.location}: {super().render()}"


class SafetyError(RobotInputError):
    """A program would take the arm outside its configured limits; nothing was sent.

    `violations` lists every breach found (step, waypoint, value), the first one in the message.
    """

    def __init__(self, violations: list[str], hint: str | None = None) -> None:
        more = f" (and {len(violations) - 1} more)" if len(violations) > 1 else ""
        super().__init__(f"unsafe program refused: {violations[0]}{more}", hint, "R201")
        self.violations = violations

    def render(self) -> str:
        text = super().render()
        for v in self.violations[1:6]:
            text += f"\n  also: {v}"
        if len(self.violations) > 6:
            text += f"\n  ... {len(self.violations) - 6} more"
        return text


class LinkError(RobotError):
    """The controller could not be reached, refused, dropped the connection or stopped the arm."""

    exit_code = 1
