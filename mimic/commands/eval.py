"""`mimic eval`: the paper's Tables I and II reproduced in simulation (see mimic.evaluate).

Exit 0 when the evaluation ran, whatever the rates (a rate is a measurement, not a verdict);
with `--min-rate R`, 1 when any task's rate is below R. 2 for bad input, before any trial runs.
"""

from __future__ import annotations

import sys
from pathlib import Path

import typer

from mimic.config import default_domains
from mimic.output import EXIT_TASK_FAILED, emit_json, message

TASKS = typer.Option("all", "--tasks", help="`all` (the paper's seven) or NAME,NAME,...")
TRIALS = typer.Option(10, "--trials", help="Trials per task (the paper ran 10 on the real arm).")
SEED = typer.Option(
    0, "--seed", help="The demonstrations are rendered from SEED; trial i runs from SEED + i."
)
JOBS = typer.Option(1, "--jobs", help="Trials at once, each in a process of its own.")
EXECUTOR = typer.Option(
    "local", "--executor", help="local (processes here) or ray (a Ray cluster: pip install mimic[cluster])."
)
ADDRESS = typer.Option(
    None, "--address", help="The Ray cluster for --executor ray (else RAY_ADDRESS, else a local one)."
)
REPORT = typer.Option(None, "--report", help="Folder for report.md, results.json and success.png (replaced).")
MIN_RATE = typer.Option(None, "--min-rate", help="Exit 1 when any task's success rate is below this (0..1).")
OPEN_LOOP = typer.Option(False, "--open-loop", help="Execute without re-sensing between steps.")
DOMAINS = typer.Option(default_domains(), "--domains", help="Folder with objects.yaml and tasks/.")
JSON = typer.Option(False, "--json", help="Print one JSON document on stdout.")


def eval_cmd(
    tasks: str = TASKS,
    trials: int = TRIALS,
    seed: int = SEED,
    jobs: int = JOBS,
    executor: str = EXECUTOR,
    address: str = ADDRESS,
    report: Path = REPORT,
    min_rate: float = MIN_RATE,
    open_loop: bool = OPEN_LOOP,
    domains: Path = DOMAINS,
    as_json: bool = JSON,
) -> None:
    """Run every task's demonstration and trials through the whole pipeline; ours beside the paper's."""
    from mimic import evaluate as ev

    ev.check_options(trials, jobs, seed, executor, address, min_rate)
    chosen = ev.resolve_tasks(tasks, domains)
    if executor == "ray":
        ev.import_ray()  # the install hint before anything else runs
    draft = ev.ReportDraft(report) if report is not None else None  # refused here, before any trial
    try:
        ev.check_pipeline()
        runner = ev.make_runner(executor, jobs, address)
        backend = ev.backend_for(domains, closed_loop=not open_loop)
        doc = ev.evaluate(
            chosen, trials=trials, seed=seed, backend=backend, runner=runner, progress=ev.stderr_progress
        )
        doc.update({"executor": executor, "closed_loop": not open_loop})
        if draft is not None:
            draft.write(doc, sys.argv[1:] if sys.argv[1:2] == ["eval"] else None)
            draft.commit()
    except BaseException:
        if draft is not None:
            draft.drop()  # nothing half-written: the old report (if any) stays as it was
        raise
    if as_json:
        emit_json(doc)
    for t in doc["tasks"]:
        lo, hi = t["interval_95"]
        paper = t["paper"]
        causes = ", ".join(f"{ev.CAUSE_WORDS[c]} {n}" for c, n in t["failures"].items() if n)
        message(
            f"{t['task']}: {t['successes']}/{t['trials']} ({t['success_rate']:.0%}, 95% {lo:.0%}-{hi:.0%})"
            + (f"; paper {paper['successes']}/{paper['trials']}" if paper else "")
            + (f"; failures: {causes}" if causes else "")
            + f"  [{', '.join(t['demo_objects'])} -> {', '.join(t['workspace_objects'])}]"
        )
    if report is not None:
        message(f"report in {report}/report.md")
    if min_rate is not None:
        low = ev.below(doc, min_rate)
        if low:
            message(f"below --min-rate {min_rate:g}: {', '.join(low)}")
            raise typer.Exit(EXIT_TASK_FAILED)


def register(app: typer.Typer) -> None:
    """Add `mimic eval` to the top-level app."""
    app.command("eval")(eval_cmd)
