"""`mimic sim render` and `mimic dataset scenes`: camera images of scenes, with their ground truth."""

from __future__ import annotations

import typer


def register(sim: typer.Typer, dataset: typer.Typer) -> None:
    """Add this module's commands to the `sim` and `dataset` groups."""
