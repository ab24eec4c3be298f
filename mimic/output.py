"""How every command reports: one JSON document on stdout with --json, messages on stderr.

Exit codes are public: 0 success, 1 the task failed, 2 bad input.
"""

from __future__ import annotations

import json
import sys
from typing import Any

EXIT_OK = 0
EXIT_TASK_FAILED = 1
EXIT_BAD_INPUT = 2


def emit_json(doc: Any) -> None:
    """Print one JSON document on stdout, nothing else."""
    sys.stdout.write(json.dumps(doc, indent=2, ensure_ascii=False) + "\n")
    sys.stdout.flush()


def message(text: str) -> None:
    """A message for the person: always stderr, so stdout stays clean for --json."""
    sys.stderr.write(text.rstrip("\n") + "\n")


def exit_code_of(exc: BaseException) -> int | None:
    """Our errors carry `exit_code` (kb.errors, planner, robot.errors all do); others do not."""
    code = getattr(exc, "exit_code", None)
    return code if isinstance(code, int) else None


def render(exc: BaseException) -> str:
    render_fn = getattr(exc, "render", None)
    return render_fn() if callable(render_fn) else f"error: {exc}"
