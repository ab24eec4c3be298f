"""`mimic sim ...`: run a task's trials in the simulated cell; draw and save scenes.

The commands only parse arguments and call `mimic.simulate` / `mimic.scenes`; pybullet and OMPL
are imported inside them, never when the command line starts.
"""

from __future__ import annotations

from pathlib import Path

import typer

from mimic.config import default_domains
from mimic.output import EXIT_TASK_FAILED, emit_json, message

app = typer.Typer(help="The simulated cell: run a task's trials, draw and save scenes.", no_args_is_help=True)

DOMAINS = typer.Option(default_domains(), "--domains", help="Folder with objects.yaml and tasks/.")
JSON = typer.Option(False, "--json", help="Print one JSON document on stdout.")
SCENE = typer.Option(None, "--scene", help="Use this scene file for every trial instead of random ones.")
RECORD = typer.Option(None, "--record", help="Save the first trial as a video (.mp4 or .gif).")
OUTPUT = typer.Option(..., "-o", "--output", help="Scene file to write (YAML).")


@app.command()
def run(
    task: str = typer.Option(..., "--task", help="A task name (domains/tasks/NAME.yaml) or a task file."),
    trials: int = typer.Option(1, "--trials", help="How many trials, each with its own random scene."),
    seed: int = typer.Option(0, "--seed", help="Trial i uses seed SEED + i for its scene and planner."),
    scene: Path = SCENE,
    record: Path = RECORD,
    camera: str = typer.Option("side", "--camera", help="Camera for --record: side or top."),
    gui: bool = typer.Option(False, "--gui", help="Show the pybullet window."),
    planner: str = typer.Option("RRTConnect", "--planner", help="OMPL geometric planner by name."),
    time_limit: float = typer.Option(2.0, "--time-limit", help="Seconds each planner call may take."),
    domains: Path = DOMAINS,
    as_json: bool = JSON,
) -> None:
    """Run a task's trials; exit 1 when any trial fails."""
    from mimic.simulate import SimReport, simulate
    from planner.errors import NoPlanError

    finished = SimReport(task)  # the trials so far, for a document even when Ctrl-C stops the run

    def progress(i: int, result: object) -> None:
        finished.trials.append(result)  # type: ignore[arg-type]
        ok = "ok" if result.success else "FAILED"  # type: ignore[attr-defined]
        message(f"trial {i + 1}/{trials} (seed {result.seed}): {ok}: {result.reason}")  # type: ignore[attr-defined]

    if record is not None:  # before the imports and the plan: an unwritable video costs no trial
        from kb.errors import InputError
        from robot.record import RecordError, check_output

        try:
            check_output(record)
        except RecordError as exc:
            raise InputError(str(exc), "give a .mp4 or .gif path in a folder you can write", "M107") from None
    try:
        report = simulate(
            task,
            trials,
            seed,
            scene_file=scene,
            record=record,
            camera=camera,
            gui=gui,
            planner=planner,
            time_limit=time_limit,
            domains=domains,
            progress=progress,
            progress_plan=lambda steps: message("plan: " + ", ".join(str(s) for s in steps)),
        )
    except NoPlanError as exc:
        if as_json:  # a script still gets its one document: no trial ran, and why
            emit_json({"task": task, "trials": [], "success_rate": 0.0, "reason": exc.message})
        raise
    except KeyboardInterrupt:
        if as_json:  # the trials that finished are kept, and the document says the run was cut short
            emit_json({**finished.to_json(), "interrupted": True, "trials_asked": trials})
        message(f"interrupted after {len(finished.trials)}/{trials} trials")
        raise
    if as_json:
        emit_json(report.to_json())
    else:
        message(
            f"{report.task}: {sum(t.success for t in report.trials)}/{len(report.trials)} trials succeeded "
            f"({report.success_rate:.0%})"
        )
    if record is not None:
        message(f"recorded the first trial to {record}")
    if report.success_rate < 1.0:
        raise typer.Exit(EXIT_TASK_FAILED)


@app.command("scene")
def scene_cmd(
    output: Path = OUTPUT,
    seed: int = typer.Option(0, "--seed", help="Seed of the random placement."),
    task: str = typer.Option("pick-place", "--task", help="Whose workspace objects to place."),
    domains: Path = DOMAINS,
    as_json: bool = JSON,
) -> None:
    """Draw a random collision-free, reachable scene for a task's workspace and write it."""
    from kb.errors import InputError
    from mimic.scenes import write_scene
    from mimic.simulate import draw_scene, ground, object_specs, quiet_imports
    from mimic.tasks import load_task

    quiet_imports()
    spec = load_task(task, domains)
    if not output.parent.is_dir() and str(output.parent):
        raise InputError(f"cannot write {output}: folder {output.parent} does not exist", None, "M107")
    specs = object_specs(spec.workspace_objects, domains)
    scene = draw_scene(spec, seed, specs, ground(spec, spec.workspace_objects, domains))
    write_scene(output, scene, spec.name)
    if as_json:
        emit_json(
            {
                "scene": str(output),
                "task": spec.name,
                "seed": seed,
                "objects": [{"class": o.cls, "x": o.x, "y": o.y, "theta": o.theta} for o in scene.objects],
            }
        )
    else:
        message(f"wrote {output}: {', '.join(o.cls for o in scene.objects)}")
