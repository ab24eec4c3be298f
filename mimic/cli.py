"""The `mimic` command line: a thin shell over plain functions in kb, planner, robot and mimic.

Each command group lives in `mimic/commands/`; those modules import heavy libraries only inside the
command that needs them, so `mimic kb query` never loads torch or pybullet.
"""

from __future__ import annotations

import os
import sys

import typer

from mimic.commands import demonstrate as demonstrate_commands
from mimic.commands import domain as domain_commands
from mimic.commands import kb as kb_commands
from mimic.commands import perceive as perceive_commands
from mimic.commands import plan as plan_commands
from mimic.commands import render as render_commands
from mimic.commands import sense as sense_commands
from mimic.commands import sim as sim_commands
from mimic.output import EXIT_BAD_INPUT, exit_code_of, message, render

app = typer.Typer(
    name="mimic",
    help="A UR5 repeats a tabletop task a person demonstrated once.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)
app.add_typer(kb_commands.app, name="kb")
app.add_typer(domain_commands.app, name="domain")
app.add_typer(sim_commands.app, name="sim")
dataset_app = typer.Typer(help="Make data sets: demonstration videos, scene images.", no_args_is_help=True)
train_app = typer.Typer(help="Train the perception models on a data set.", no_args_is_help=True)
app.add_typer(dataset_app, name="dataset")
app.add_typer(train_app, name="train")
plan_commands.register(app)
demonstrate_commands.register(sim=sim_commands.app, dataset=dataset_app)
render_commands.register(sim=sim_commands.app, dataset=dataset_app)
perceive_commands.register(app, train=train_app)
sense_commands.register(app, train=train_app)


def main(argv: list[str] | None = None) -> None:
    """Entry point: run the app, turn our errors into their exit codes, keep tracebacks away."""
    code = 0
    try:
        result = app(args=argv, standalone_mode=False)
        if isinstance(result, int):  # without standalone mode click returns typer.Exit's code
            code = result
    except SystemExit as exc:  # typer.Exit and click's own exits
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    except KeyboardInterrupt:
        message("interrupted")
        code = 130
    except Exception as exc:  # noqa: BLE001 - the one place where every error is reported
        import click

        if isinstance(exc, click.exceptions.Exit):
            code = exc.exit_code
        elif isinstance(exc, click.ClickException):
            exc.show()
            code = EXIT_BAD_INPUT if isinstance(exc, click.UsageError) else exc.exit_code
        elif isinstance(exc, click.exceptions.Abort):
            message("aborted")
            code = 1
        else:
            known = exit_code_of(exc)
            if known is None:
                raise
            message(render(exc))
            code = known
    _exit(code)


def _exit(code: int) -> None:
    sys.stdout.flush()
    sys.stderr.flush()
    if "ompl" in sys.modules:
        # OMPL's nanobind bindings print leak warnings at interpreter exit; users must not see them.
        os._exit(code)
    sys.exit(code)
