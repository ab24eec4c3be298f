"""The `mimic` command line: a thin shell over plain functions in kb, planner, robot and mimic.

Each command group lives in `mimic/commands/`; those modules import heavy libraries only inside the
command that needs them, so `mimic kb query` never loads torch or pybullet.
"""

from __future__ import annotations

import os
import sys
from typing import Any

import typer

from mimic.commands import calibrate as calibrate_commands
from mimic.commands import demonstrate as demonstrate_commands
from mimic.commands import domain as domain_commands
from mimic.commands import eval as eval_commands
from mimic.commands import kb as kb_commands
from mimic.commands import perceive as perceive_commands
from mimic.commands import plan as plan_commands
from mimic.commands import render as render_commands
from mimic.commands import robot as robot_commands
from mimic.commands import run as run_commands
from mimic.commands import sense as sense_commands
from mimic.commands import sim as sim_commands
from mimic.output import (
    EXIT_BAD_INPUT,
    emit_json,
    emitted,
    error_document,
    exit_code_of,
    message,
    render,
    start_command,
    wants_json,
)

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


def _version(value: bool) -> None:
    if value:
        from importlib.metadata import PackageNotFoundError, version

        try:
            typer.echo(f"mimic {version('mimic')}")
        except PackageNotFoundError:
            typer.echo("mimic (not installed: version unknown)")
        raise typer.Exit(0)


@app.callback()
def _root(
    show_version: bool = typer.Option(
        False, "--version", callback=_version, is_eager=True, help="Print mimic's version and exit."
    ),
) -> None:
    """A UR5 repeats a tabletop task a person demonstrated once."""


plan_commands.register(app)
demonstrate_commands.register(sim=sim_commands.app, dataset=dataset_app)
render_commands.register(sim=sim_commands.app, dataset=dataset_app)
perceive_commands.register(app, train=train_app)
sense_commands.register(app, train=train_app)
calibrate_commands.register(app)
robot_commands.register(app)
eval_commands.register(app)
run_commands.register(app)


def main(argv: list[str] | None = None) -> None:
    """Entry point: run the app, turn our errors into their exit codes, keep tracebacks away.

    Under `--json` a failure that leaves stdout empty prints one error document there (see
    mimic.output.error_document), as well as the message on stderr, so a script always reads JSON.
    """
    click_error, usage_error = _click_errors()
    args = list(sys.argv[1:] if argv is None else argv)
    as_json = wants_json(args)
    start_command()
    code = 0
    failure: BaseException | None = None
    failure_code: str | None = None
    try:
        result = app(args=args, standalone_mode=False)
        if isinstance(result, int):  # without standalone mode click returns typer.Exit's code
            code = result
            if code == 130:  # typer turns Ctrl-C into a silent Exit(130); no command exits 130 itself
                code, failure, failure_code = _interrupted(KeyboardInterrupt())
    except SystemExit as exc:  # typer.Exit and click's own exits
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    except KeyboardInterrupt as exc:
        code, failure, failure_code = _interrupted(exc)
    except Exception as exc:  # noqa: BLE001 - the one place where every error is reported
        if isinstance(exc, typer.Exit):
            code = exc.exit_code
        elif isinstance(exc, click_error):
            exc.show()
            code = EXIT_BAD_INPUT if isinstance(exc, usage_error) else exc.exit_code
            failure, failure_code = exc, "usage"
        elif isinstance(exc, typer.Abort):
            message("aborted")
            code, failure, failure_code = 1, exc, "aborted"
        else:
            known = exit_code_of(exc)
            if known is None:
                raise
            message(render(exc))
            code, failure = known, exc
    if as_json and failure is not None and not emitted():
        try:
            emit_json(error_document(failure, failure_code))
        except OSError:
            pass  # stdout is gone (a closed pipe): the message on stderr is all that can be said
    _exit(code, hard=argv is None)


def _click_errors() -> tuple[Any, Any]:
    """(ClickException, UsageError) of the click that typer runs on: typer >= 0.20 vendors its own."""
    try:
        from typer._click import exceptions
    except ImportError:
        from click import exceptions  # type: ignore[no-redef]
    return exceptions.ClickException, exceptions.UsageError


def _interrupted(exc: KeyboardInterrupt) -> tuple[int, BaseException, str]:
    message("interrupted (Ctrl-C): stopped before the command finished")
    exc.args = exc.args or ("interrupted",)
    return 130, exc, "interrupted"


def _exit(code: int, hard: bool) -> None:
    """End the command. `hard` (the process's own entry point, `mimic` or `python -m mimic`) ends the
    interpreter at once where OMPL is loaded: its nanobind bindings print leak warnings at exit that
    users must not see. Called with an argv (tests, other Python code) it raises SystemExit only, so
    the caller's process lives on."""
    sys.stdout.flush()
    sys.stderr.flush()
    if hard and "ompl" in sys.modules:
        os._exit(code)
    sys.exit(code)
