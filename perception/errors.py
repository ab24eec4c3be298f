"""Errors of perception; the command line maps `exit_code` to the exit status.

perception imports nothing else of mimic, so it has its own root. A file error names the file
(and frame, line or pixel where that helps), says what is wrong and how to mend it.
"""

from __future__ import annotations


class PerceptionError(Exception):
    """Root of every error raised by `perception`: the task failed (exit 1) unless a subclass says."""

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


class PerceptionInputError(PerceptionError):
    """Bad input: not a video or image, a corrupt model, a bad calibration (exit 2)."""

    exit_code = 2

    def __init__(
        self, message: str, hint: str | None = None, code: str | None = None, where: str | None = None
    ) -> None:
        super().__init__(message, hint, code)
        self.where = where  # "file", "file:line[:col]" or "file frame N", when known

    def render(self) -> str:
        text = super().render()
        return f"{self.where}: {text}" if self.where else text
