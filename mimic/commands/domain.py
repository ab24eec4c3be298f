"""`mimic domain check FILE`: check a PDDL domain or problem; errors name file:line:col (exit 2)."""

from __future__ import annotations

from pathlib import Path

import typer

from mimic.output import emit_json, message

app = typer.Typer(help="The PDDL domain: check a domain or problem file.", no_args_is_help=True)


FILE = typer.Argument(..., help="A PDDL domain or problem file.")
DOMAIN_FILE = typer.Option(
    Path("domains/manipulation.pddl"), "--domain", help="The domain a problem file is checked against."
)
JSON = typer.Option(False, "--json", help="Print one JSON document on stdout.")


@app.command()
def check(file: Path = FILE, domain_file: Path = DOMAIN_FILE, as_json: bool = JSON) -> None:
    """Parse and check FILE only (a domain, or a problem against --domain)."""
    from planner.check import check_file

    report = check_file(file, domain_file)
    if as_json:
        emit_json(report.to_json())
    else:
        message(report.text())
