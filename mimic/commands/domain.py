"""`mimic domain check FILE`: check a PDDL domain or problem; errors name file:line:col (exit 2)."""

from __future__ import annotations

from pathlib import Path

import typer

from mimic.output import emit_json, message

app = typer.Typer(help="The PDDL domain: check a domain or problem file.", no_args_is_help=True)


@app.command()
def check(
    file: Path = typer.Argument(..., help="A PDDL domain or problem file."),
    domain_file: Path = typer.Option(
        Path("domains/manipulation.pddl"), "--domain", help="The domain a problem file is checked against."
    ),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON document on stdout."),
) -> None:
    """Parse and check FILE only (a domain, or a problem against --domain)."""
    from planner.check import check_file

    report = check_file(file, domain_file)
    if as_json:
        emit_json(report.to_json())
    else:
        message(report.text())
