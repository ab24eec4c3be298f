"""`mimic plan ...`: ground key primitives on detected objects and explain the plan."""

from __future__ import annotations

import typer


def register(app: typer.Typer) -> None:
    @app.command("plan")
    def plan() -> None:
        """Plan a task (not built yet)."""
        raise typer.Exit(1)
