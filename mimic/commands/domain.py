"""`mimic domain ...` commands."""

from __future__ import annotations

import typer

app = typer.Typer(help="domain commands.", no_args_is_help=True)
