"""The planner's errors: bad input exits 2, a demonstration that cannot become a valid plan exits 1."""

from __future__ import annotations

from kb.errors import InputError, KBError


class PlanInputError(InputError):
    """No objects, an empty sequence, an unknown primitive, a malformed name (exit 2)."""


class NoPlanError(KBError):
    """The recognised sequence cannot be grounded, nor repaired, into a valid plan (exit 1)."""

    exit_code = 1
