"""How every command reports: one JSON document on stdout with --json, messages on stderr.

Exit codes are public: 0 success, 1 the task failed, 2 bad input.
"""

from __future__ import annotations

import json
import re
import sys
from typing import Any

EXIT_OK = 0
EXIT_TASK_FAILED = 1
EXIT_BAD_INPUT = 2


_emitted = False  # a document is on stdout already: an error after it must not print a second one


def emit_json(doc: Any) -> None:
    """Print one JSON document on stdout, nothing else."""
    global _emitted
    sys.stdout.write(json.dumps(doc, indent=2, ensure_ascii=False) + "\n")
    sys.stdout.flush()
    _emitted = True


def emitted() -> bool:
    return _emitted


def start_command() -> None:
    """A new command starts with nothing emitted (main may run many times in one process)."""
    global _emitted
    _emitted = False


def wants_json(argv: list[str]) -> bool:
    """`--json` among the options (not after `--`, where it would be an argument)."""
    head = argv[: argv.index("--")] if "--" in argv else argv
    return "--json" in head


_WHERE = re.compile(r"^(?P<file>.+?)(?::(?P<line>\d+)(?::(?P<col>\d+))?)?(?: frame \d+)?$")


def error_document(exc: BaseException, code: str | None = None) -> dict[str, Any]:
    """`{"error": {"code", "message", "file", "line", "col", "hint"}}` for a failure under --json.

    kb/planner errors carry a `location` (file, line, col); perception's a `where` string; others
    neither (file, line and col are then null). `code` is the error's own code (E104, S012, ...).
    """
    file: str | None = None
    line: int | None = None
    col: int | None = None
    location = getattr(exc, "location", None)
    if location is not None and hasattr(location, "path"):
        file, line, col = str(location.path), location.line or None, location.col or None
    else:
        where = getattr(exc, "where", None)
        match = _WHERE.match(where) if isinstance(where, str) else None
        if match:
            file = match["file"]
            line = int(match["line"]) if match["line"] else None
            col = int(match["col"]) if match["col"] else None
    formatted = getattr(exc, "format_message", None)  # click's usage errors build their text
    message = formatted() if callable(formatted) else getattr(exc, "message", None)
    return {
        "error": {
            "code": code or getattr(exc, "code", None),
            "message": message if isinstance(message, str) else str(exc),
            "file": file,
            "line": line,
            "col": col,
            "hint": getattr(exc, "hint", None),
        }
    }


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
