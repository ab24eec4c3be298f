"""`mimic perceive` and `mimic train recognizer`: a demonstration video becomes key primitives."""

from __future__ import annotations

import typer


def register(app: typer.Typer, train: typer.Typer) -> None:
    """Add `perceive` to the top level and `recognizer` to the `train` group."""
