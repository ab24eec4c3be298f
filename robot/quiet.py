"""Keep OMPL's console chatter away from users, tests and benchmarks.

OMPL logs to stdout/stderr from C++ ("Info: RRTConnect: Created 4 states", "Error: Random number
generation already started" when we reseed per query); `quiet_ompl()` switches its output handler
off. nanobind prints "leaked N instances" when the interpreter exits with OMPL objects alive;
mimic/cli.py avoids that with os._exit, and `exit_quietly()` does the same for scripts.
"""

from __future__ import annotations

import os
import sys

_done = False


def quiet_ompl() -> None:
    """Silence OMPL's logging (idempotent; imports ompl)."""
    global _done
    if _done:
        return
    import ompl.util as ou

    ou.setLogLevel(ou.LogLevel.LOG_NONE)
    ou.noOutputHandler()
    _done = True


def exit_quietly(code: int = 0) -> None:
    """Flush and leave without interpreter teardown, so nanobind's leak report never prints."""
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)
