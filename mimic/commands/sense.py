"""`mimic sense` and `mimic train segmenter`: a workspace image becomes objects with poses."""

from __future__ import annotations

import typer


def register(app: typer.Typer, train: typer.Typer) -> None:
    """Add `sense` to the top level and `segmenter` to the `train` group."""
