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
REAL = typer.Option(None, "--real", help="Run on the UR5 at this address instead of in simulation.")
IMAGE = typer.Option(None, "--image", help="With --real: the workspace image (else a RealSense frame).")
CALIBRATION = typer.Option(None, "--calibration", help="With --real: the camera's calibration file.")
CONFIRM = typer.Option(False, "--confirm", help="With --real: ask before each step.")
SPEED = typer.Option(None, "--speed", help="With --real: speed scale in (0, 1] (default: the settings').")
ROBOT = typer.Option(None, "--robot", help="With --real: the arm's settings (default domains/robot.yaml).")
PORT = typer.Option(30002, "--port", help="With --real: the secondary interface's port.")
DASHBOARD_PORT = typer.Option(29999, "--dashboard-port", help="With --real: the dashboard server's port.")
REALTIME_PORT = typer.Option(30003, "--realtime-port", help="With --real: the real-time port (joints).")
DENSE = typer.Option("movel", "--dense", help="With --real: Cartesian strokes as movel or a servoj stream.")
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
    return _finish(result, video, as_json=as_json, explain=explain)


def execute_real(
    video: Path,
    host: str,
    *,
    image: Path | None,
    calibration: Path | None,
    confirm: bool,
    speed: float | None,
    robot: Path | None,
    ports: tuple[int, int, int],
    dense: str,
    model: Path | None,
    domains: Path,
    report: Path | None,
    explain: bool,
    as_json: bool,
) -> Any:
    """`mimic run --real HOST`: perceive, sense one image, ground, and drive the UR5 step by step."""
    from kb.errors import InputError
    from mimic.commands.robot import DEFAULT_SETTINGS, _endpoint
    from mimic.report import check_report_dir, staging_dir, write_report
    from mimic.run import perceive_demo, run_real
    from mimic.sense import make_sensor, read_image
    from robot.skills.ur_executor import URExecutor
    from robot.ur_settings import load_settings

    if dense not in ("movel", "servoj"):
        raise InputError(f"--dense must be movel or servoj, got {dense!r}", None, "R113")
    settings = load_settings(robot or DEFAULT_SETTINGS).with_speed(speed)  # bad settings: before anything
    endpoint = _endpoint(host, ports[0], ports[1], ports[2], 3.0)
    if report is not None:
        check_report_dir(report)
    sensor = make_sensor("learned", calibration=calibration, domains=domains)
    if image is not None:
        frame, name = read_image(image), str(image)
    else:
        from mimic.camera import capture_realsense

        frame = capture_realsense(sensor.calibration.width, sensor.calibration.height)
        name = "RealSense"
    message(f"perceiving {video} ...")
    t0 = time.perf_counter()
    perceived = perceive_demo(video, model)
    perception_s = time.perf_counter() - t0
    message("key primitives: " + ", ".join(perceived.to_json()["key_primitives"]))

    def ask(step: str) -> bool:
        return typer.confirm(f"run {step} on the arm at {host}?", default=False, err=True)

    result = run_real(
        perceived,
        frame,
        URExecutor(endpoint, settings, dense=dense),
        image_name=name,
        sensor=sensor,
        confirm=ask if confirm else None,
        domains=domains,
        progress=lambda line: message(f"  {line}"),
    )
    result.stages["perception"] = perception_s
    if report is not None:
        write_report(staging_dir(report), report, perceived, result, str(video))
        message(f"wrote {report}/")
    return _finish(result, video, as_json=as_json, explain=explain)


def _finish(result: Any, video: Path, *, as_json: bool, explain: bool) -> Any:
    """The run's document (--json) or explanation (--explain) on stdout, the verdict on stderr."""
    if as_json:
        emit_json(result.to_json())
    elif explain:
        from mimic.report import explanation_markdown

        typer.echo(explanation_markdown(result, [], str(video)))
    message(f"{'SUCCESS' if result.success else f'FAILED ({result.cause})'}: {result.reason}")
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
        real: str = REAL,
        image: Path = IMAGE,
        calibration: Path = CALIBRATION,
        confirm: bool = CONFIRM,
        speed: float = SPEED,
        robot: Path = ROBOT,
        port: int = PORT,
        dashboard_port: int = DASHBOARD_PORT,
        realtime_port: int = REALTIME_PORT,
        dense: str = DENSE,
    ) -> None:
        """A demonstration video in, the task done out: perceive, sense, ground, plan, execute (in the
        simulated cell with a closed loop, or with --real on the UR5); exit 1 when it was not done."""
        from kb.errors import InputError

        if real is None:
            sim_only = {"--image": image, "--calibration": calibration, "--speed": speed, "--robot": robot}
            given = [k for k, v in sim_only.items() if v is not None] + (["--confirm"] if confirm else [])
            if given:
                raise InputError(
                    f"{', '.join(given)} go with --real HOST", "add --real HOST or drop them", "R113"
                )
        else:
            not_real = {
                "--task": task,
                "--scene": scene,
                "--objects": objects,
                "--record": record,
                "--fault": fault,
            }
            given = [k for k, v in not_real.items() if v is not None] + (["--open-loop"] if open_loop else [])
            if given:
                raise InputError(
                    f"{', '.join(given)} belong to simulated runs, not --real",
                    "the real workspace is what the camera sees",
                    "R113",
                )
            outcome = execute_real(
                demo,
                real,
                image=image,
                calibration=calibration,
                confirm=confirm,
                speed=speed,
                robot=robot,
                ports=(port, dashboard_port, realtime_port),
                dense=dense,
                model=model,
                domains=domains,
                report=report,
                explain=explain,
                as_json=as_json,
            )
            if not outcome.success:
                raise typer.Exit(EXIT_TASK_FAILED)
            return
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
