"""`mimic sim demonstrate` and `mimic dataset demos`: a person demonstrates in the simulated cell."""

from __future__ import annotations

import typer


def register(sim: typer.Typer, dataset: typer.Typer) -> None:
    """Add this module's commands to the `sim` and `dataset` groups."""
