"""`mimic run` (a demonstration video → the task done in the simulated cell) and `mimic demo` (the
main job: the bundled video on a random workspace, with a report folder).

The commands parse arguments and call `mimic.run.run_pipeline`; torch, pybullet and OMPL load
inside them.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import typer

from mimic.config import BUNDLED_DOMAINS, default_domains
from mimic.output import EXIT_TASK_FAILED, emit_json, message

DEMOS_DIR = BUNDLED_DOMAINS / "demos"
BUNDLED_VIDEO = DEMOS_DIR / "pick-place.mp4"

DEMO = typer.Option(..., "--demo", help="The demonstration video (mp4, avi, ... or a folder of frames).")
TASK = typer.Option(None, "--task", help="A task NAME or file: its workspace objects and success checks.")
SCENE = typer.Option(None, "--scene", help="A scene file: where the workspace objects stand.")
OBJECTS = typer.Option(None, "--objects", help="Workspace objects, placed at random: banana,plastic-box")
SEED = typer.Option(0, "--seed", help="Seed of the random workspace and placement.")
SIM = typer.Option(True, "--sim", help="Execute in the simulated cell (the default; the only executor yet).")
EXPLAIN = typer.Option(False, "--explain", help="Print the whole explanation.")
RECORD = typer.Option(None, "--record", help="Save the run as a video (.mp4 or .gif).")
REPORT = typer.Option(None, "--report", help="Write the report folder (pictures + explanation.md).")
OPEN_LOOP = typer.Option(False, "--open-loop", help="Do not look again after a step (no recovery).")
FAULT = typer.Option(None, "--fault", help="Inject a fault into the real cell: nudge or slip.")
DETECTOR = typer.Option("learned", "--detector", help="learned (default), colour or oracle.")
MODEL = typer.Option(None, "--model", help="Recogniser model file (default: the shipped one).")
DOMAINS = typer.Option(default_domains(), "--domains", help="Folder with objects.yaml, corpus/, tasks/.")
JSON = typer.Option(False, "--json", help="Print one JSON document on stdout.")
DEMO_SEED = typer.Option(0, "--seed", help="Seed of the random workspace.")
DEMO_OUT = typer.Option(Path("out/demo"), "--out", help="The report folder to write.")
DEMO_VIDEO = typer.Option(BUNDLED_VIDEO, "--video", help="The demonstration (default: the bundled one).")


def _split(text: str | None) -> list[str] | None:
    return None if text is None else [t.strip() for t in text.split(",") if t.strip()]


def _check_outputs(record: Path | None, report: Path | None) -> None:
    from kb.errors import InputError
    from mimic.report import check_report_dir
    from robot.record import RecordError, check_output

    if record is not None:
        try:
            check_output(record)
        except RecordError as exc:
            raise InputError(str(exc), None, "R111") from None
    if report is not None:
        check_report_dir(report)


def execute(
    video: Path,
    *,
    task: str | None,
    scene: Path | None,
    objects: str | None,
    seed: int,
    record: Path | None,
    report: Path | None,
    open_loop: bool,
    fault: str | None,
    detector: str,
    model: Path | None,
    domains: Path,
    explain: bool,
    as_json: bool,
    quiet: bool = False,
) -> Any:
    """Perceive, run, report; returns the RunResult (exit 1 is the caller's to raise)."""
    from mimic.report import staging_dir, write_report
    from mimic.run import perceive_demo, run_pipeline
    from mimic.scenes import read_scene
    from mimic.simulate import check_scene_objects, check_seed
    from mimic.tasks import load_task
    from mimic.workspace import random_workspace

    check_seed(seed)
    _check_outputs(record, report)
    spec = load_task(task, domains) if task is not None else None
    fixed = None
    if scene is not None:
        fixed, _ = read_scene(scene, domains)
        if spec is not None:
            check_scene_objects(spec, fixed, str(scene))
    t0 = time.perf_counter()
    message(f"perceiving {video} ...")
    perceived = perceive_demo(video, model)
    perception_s = time.perf_counter() - t0
    doc = perceived.to_json()
    message("key primitives: " + ", ".join(doc["key_primitives"]))
    workspace = _split(objects)
    if spec is None and fixed is None and workspace is None:
        workspace = random_workspace(doc, seed, domains)
        message(f"a workspace the video never showed (seed {seed}): {', '.join(workspace)}")
    staged = staging_dir(report) if report is not None else None
    try:
        gif = staged / "execution.gif" if staged is not None and record is None else record
        result = run_pipeline(
            doc,
            task=spec,
            workspace=workspace,
            scene=fixed,
            seed=seed,
            closed_loop=not open_loop,
            fault=fault,
            record=gif,
            detector=detector,
            domains=domains,
            progress=None if quiet else (lambda line: message(f"  {line}")),
        )
        result.stages["perception"] = perception_s
        if staged is not None and report is not None:
            written = write_report(staged, report, perceived, result, str(video))
            staged = None
            message(f"wrote {report}/: {', '.join(written)}")
    finally:
        if staged is not None:
            import shutil

            shutil.rmtree(staged, ignore_errors=True)
    if as_json:
        emit_json(result.to_json())
    elif explain:
        from mimic.report import explanation_markdown

        typer.echo(explanation_markdown(result, [], str(video)))
    verdict = "SUCCESS" if result.success else f"FAILED ({result.cause})"
    message(f"{verdict}: {result.reason}")
    return result


def register(app: typer.Typer) -> None:
    @app.command("run")
    def run(
        demo: Path = DEMO,
        task: str = TASK,
        scene: Path = SCENE,
        objects: str = OBJECTS,
        seed: int = SEED,
        sim: bool = SIM,
        record: Path = RECORD,
        report: Path = REPORT,
        open_loop: bool = OPEN_LOOP,
        fault: str = FAULT,
        detector: str = DETECTOR,
        model: Path = MODEL,
        domains: Path = DOMAINS,
        explain: bool = EXPLAIN,
        as_json: bool = JSON,
    ) -> None:
        """A demonstration video in, the task done in the simulated cell out: perceive, sense, ground,
        plan, execute with a closed loop; exit 1 when the task was not done."""
        result = execute(
            demo,
            task=task,
            scene=scene,
            objects=objects,
            seed=seed,
            record=record,
            report=report,
            open_loop=open_loop,
            fault=fault,
            detector=detector,
            model=model,
            domains=domains,
            explain=explain,
            as_json=as_json,
        )
        if not result.success:
            raise typer.Exit(EXIT_TASK_FAILED)

    @app.command("demo")
    def demo_command(
        seed: int = DEMO_SEED,
        out: Path = DEMO_OUT,
        video: Path = DEMO_VIDEO,
        as_json: bool = JSON,
    ) -> None:
        """The main job: the bundled demonstration perceived, a random workspace with objects it never
        showed sensed, planned and executed in the simulated cell; a report folder."""
        from kb.errors import InputError

        if not Path(video).exists():
            raise InputError(
                f"{video}: the bundled demonstration video is missing",
                "reinstall mimic, or give --video FILE",
                "R112",
            )
        if str(out.parent) and not out.parent.exists():
            out.parent.mkdir(parents=True, exist_ok=True)
        result = execute(
            video,
            task=None,
            scene=None,
            objects=None,
            seed=seed,
            record=None,
            report=out,
            open_loop=False,
            fault=None,
            detector="learned",
            model=None,
            domains=BUNDLED_DOMAINS,
            explain=False,
            as_json=as_json,
        )
        message(f"open {out / 'explanation.md'}")
        if not result.success:
            raise typer.Exit(EXIT_TASK_FAILED)
