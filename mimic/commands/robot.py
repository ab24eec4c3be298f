"""`mimic urscript` and `mimic robot ...`: programs for the real UR5, and the link to its controller.

- `urscript (--task NAME|FILE) [--scene FILE] -o program.script`: the task is planned, rehearsed
  once in the simulated cell (the same skills, OMPL paths, TOPP-RA timing and gripper widths as
  `mimic sim run`), and what the simulated arm did becomes one URScript program; `--per-step DIR`
  writes one program per plan step as well, for the closed loop. Nothing is written unless every
  program passes the safety check (`robot.urscript_safety`); the files are written all or none.
- `robot send FILE --host H`: the program, checked again, to the controller's secondary interface.
- `robot status|stop|play --host H`: the dashboard server (port 29999).
pybullet, OMPL and TOPP-RA load inside `urscript` only; the link commands need none of them.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import typer

from mimic.config import default_domains
from mimic.output import emit_json, message

DEFAULT_SETTINGS = Path(__file__).resolve().parents[2] / "domains" / "robot.yaml"
robot_app = typer.Typer(
    help="The real UR5: send a program, ask and drive the dashboard.", no_args_is_help=True
)
SETTINGS = typer.Option(DEFAULT_SETTINGS, "--robot", help="The arm's settings (domains/robot.yaml).")
JSON = typer.Option(False, "--json", help="Print one JSON document on stdout.")


def register(app_root: typer.Typer) -> None:
    app_root.command("urscript")(urscript)
    app_root.add_typer(robot_app, name="robot")


# -- mimic urscript --------------------------------------------------------------------------------
TASK = typer.Option(..., "--task", help="A task name (domains/tasks/NAME.yaml) or a task file.")
PROGRAM = typer.Option(None, "-o", "--output", help="The program to write (.script).")
SCENE = typer.Option(None, "--scene", help="A scene file; default: a random scene from --seed.")
SEED = typer.Option(0, "--seed", help="Seed of the random scene and of the planner.")
PER_STEP = typer.Option(None, "--per-step", help="Also write one program per plan step here.")
SPEED = typer.Option(None, "--speed", help="Speed scale in (0, 1]; default: the settings'.")
DENSE_OPT = typer.Option("movel", "--dense", help="Cartesian strokes as movel or as a servoj stream.")
EXPLAIN = typer.Option(False, "--explain", help="Say on stderr what each step sends and why.")
PLANNER = typer.Option("RRTConnect", "--planner", help="OMPL geometric planner by name.")
TIME_LIMIT = typer.Option(2.0, "--time-limit", help="Seconds each planner call may take.")
DOMAINS = typer.Option(default_domains(), "--domains", help="Folder with objects.yaml and tasks/.")


def urscript(
    task: str = TASK,
    output: Path = PROGRAM,
    scene: Path = SCENE,
    seed: int = SEED,
    per_step: Path = PER_STEP,
    speed: float = SPEED,
    dense: str = DENSE_OPT,
    explain: bool = EXPLAIN,
    settings_file: Path = SETTINGS,
    planner: str = PLANNER,
    time_limit: float = TIME_LIMIT,
    domains: Path = DOMAINS,
    as_json: bool = JSON,
) -> None:
    """Write a task's URScript program for the UR5, checked for safety; exit 2 when it is refused."""
    from kb.errors import InputError

    if output is None and per_step is None:
        raise InputError("nothing to write", "give -o program.script, --per-step DIR, or both", "M140")
    doc = make_programs(
        task,
        output,
        scene_file=scene,
        seed=seed,
        per_step=per_step,
        speed=speed,
        dense=dense,
        settings_file=settings_file,
        planner=planner,
        time_limit=time_limit,
        domains=domains,
        explain=message if explain else None,
    )
    if as_json:
        emit_json(doc)
    else:
        where = ", ".join([*([doc["program"]] if doc["program"] else []), *doc["per_step"]])
        message(
            f"{doc['name']}: {len(doc['steps'])} step(s), {doc['motions']} motion(s), "
            f"{doc['seconds']:.1f} s at speed {doc['speed_scale']}: passed the safety check; wrote {where}"
        )


def make_programs(
    task_ref: str,
    output: Path | None,
    *,
    scene_file: Path | None = None,
    seed: int = 0,
    per_step: Path | None = None,
    speed: float | None = None,
    dense: str = "movel",
    settings_file: Path = DEFAULT_SETTINGS,
    planner: str = "RRTConnect",
    time_limit: float = 2.0,
    domains: Path | None = None,
    explain: Any = None,
) -> dict[str, Any]:
    """Plan, rehearse in simulation, build, check and write the program(s); the report as a dict."""
    from kb.errors import InputError
    from kb.yamlio import atomic_write_files
    from mimic.simulate import check_seed, prepare_task
    from robot.ur_settings import load_settings
    from robot.urscript import DENSE, build_program, program_name
    from robot.urscript_safety import check_names, check_program, check_rehearsal, parse_program

    domains = domains or default_domains()
    settings = load_settings(settings_file).with_speed(speed)  # bad settings: before any planning
    if dense not in DENSE:
        raise InputError(f"unknown --dense {dense!r}", f"use one of {', '.join(DENSE)}", "M141")
    check_seed(seed)
    if output is not None and not output.parent.is_dir():  # before seconds of simulation
        raise InputError(f"cannot write {output}: no folder {output.parent}", "make the folder first", "M142")
    prep = prepare_task(task_ref, scene_file, planner=planner, time_limit=time_limit, domains=domains)
    from robot.rehearsal import rehearse

    spec, specs, grounded, checks = prep.task, prep.specs, prep.grounded, prep.checks
    steps = [(s.action, tuple(s.args)) for s in grounded]
    check_names(steps)  # before a second of simulation: a name no program may carry
    done = rehearse(specs, prep.scene(seed), steps, checks, planner=planner, time_limit=time_limit)
    check_rehearsal(done.steps, settings)
    name = program_name(spec.name)
    files: dict[Path, str] = {}
    whole = build_program(name, done.steps, settings, done.start_q, dense=dense)
    text = whole.render()
    check_program(whole, settings)
    check_program(parse_program(text, str(output or name)), settings)  # what `robot send` will read
    if output is not None:
        files[output] = text
    step_files: list[str] = []
    if per_step is not None:
        start = done.start_q
        for k, record in enumerate(done.steps, start=1):
            part = build_program(
                f"{name}_step{k}",
                [record],
                settings,
                start,
                dense=dense,
                first_step=k,
                total_steps=len(done.steps),
            )
            part_text = part.render()
            check_program(parse_program(part_text, f"step {k}"), settings)
            path = per_step / f"{k:02d}-{record.action}.script"
            files[path] = part_text
            step_files.append(str(path))
            start = _end_of(record, start)
        try:
            per_step.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputError(
                f"cannot make {per_step}: {exc.strerror or exc}", "give a folder you can write", "M142"
            ) from None
    atomic_write_files(files)
    doc = _report(name, spec.name, seed, settings, done, whole, output, step_files)
    if explain is not None:
        for line in _explanation(doc):
            explain(line)
    return doc


def _end_of(record: Any, start: Any) -> Any:
    from robot.rehearsal import Motion

    motions = [e for e in record.events if isinstance(e, Motion) and len(e.trajectory)]
    return motions[-1].trajectory.q[-1] if motions else start


def _report(
    name: str,
    task: str,
    seed: int,
    settings: Any,
    done: Any,
    program: Any,
    output: Path | None,
    step_files: list[str],
) -> dict[str, Any]:
    from robot.rehearsal import Grip, Motion, Wait

    steps = []
    seconds_total = 0.0
    for k, record in enumerate(done.steps, start=1):
        ops = [c.op for c in program.commands if c.where.step.startswith(f"{k}/")]
        motion_s = sum(e.trajectory.duration for e in record.events if isinstance(e, Motion))
        wait_s = sum(e.seconds for e in record.events if isinstance(e, Wait))
        seconds = motion_s / settings.speed_scale + wait_s
        seconds_total += seconds
        steps.append(
            {
                "step": record.label,
                "motions": [e.what for e in record.events if isinstance(e, Motion)],
                "commands": {
                    op: ops.count(op) for op in ("movej", "movel", "servoj", "rg_grip", "sleep") if op in ops
                },
                "grips_mm": [round(e.width * 1000.0, 1) for e in record.events if isinstance(e, Grip)],
                "measured_mm": [round(e.measured * 1000.0, 1) for e in record.events if isinstance(e, Grip)],
                "seconds": round(seconds, 2),
            }
        )
    return {
        "name": name,
        "task": task,
        "seed": seed,
        "program": None if output is None else str(output),
        "per_step": step_files,
        "settings": settings.source,
        "controller": settings.controller,
        "speed_scale": settings.speed_scale,
        "gripper": settings.gripper.interface,
        "lines": len(program.render().splitlines()),
        "motions": sum(len(s["motions"]) for s in steps),
        "seconds": round(seconds_total, 2),
        "sim_seconds": round(done.sim_seconds, 2),
        "checks": done.checks,
        "start_q": [round(float(v), 6) for v in done.start_q],
        "steps": steps,
    }


def _explanation(doc: dict[str, Any]) -> list[str]:
    lines = [
        f"{doc['name']} for a {doc['controller']} controller, speed scale {doc['speed_scale']} "
        f"(the simulated timing slowed {1 / doc['speed_scale']:.1f}x), gripper via {doc['gripper']}",
        f"the arm must stand at {doc['start_q']} rad (mimic robot send checks it before sending)",
    ]
    for k, step in enumerate(doc["steps"], start=1):
        cmds = ", ".join(f"{n} {op}" for op, n in step["commands"].items())
        lines.append(f"step {k} {step['step']}: {cmds}; {step['seconds']} s")
        for m in step["motions"]:
            lines.append(f"  - {m}")
        if step["grips_mm"]:
            pairs = ", ".join(
                f"{w} mm (sim stopped at {m})"
                for w, m in zip(step["grips_mm"], step["measured_mm"], strict=True)
            )
            lines.append(f"  gripper: {pairs}")
    lines.append(f"the simulated rehearsal succeeded: {'; '.join(doc['checks'])}")
    return lines


# -- mimic robot ... ---------------------------------------------------------------------------------
HOST = typer.Option(..., "--host", help="The controller's address (IP or name).")
TIMEOUT = typer.Option(3.0, "--timeout", help="Seconds to connect and to wait for each answer.")
DASHBOARD_PORT = typer.Option(29999, "--dashboard-port", help="The dashboard server's port.")
REALTIME_PORT = typer.Option(30003, "--realtime-port", help="The real-time interface's port (joints).")
PROGRAM_FILE = typer.Argument(..., help="A program from `mimic urscript`, or a --per-step folder (in order).")


def _endpoint(host: str, port: int, dashboard: int, realtime: int, timeout: float) -> Any:
    from kb.errors import InputError
    from robot.ur_link import Endpoint

    for name, value in (("--port", port), ("--dashboard-port", dashboard), ("--realtime-port", realtime)):
        if not 0 < value < 65536:
            raise InputError(f"{name} must be a TCP port (1-65535), got {value}", None, "M143")
    if not 0 < timeout <= 120:
        raise InputError(f"--timeout must be in (0, 120] s, got {timeout}", None, "M143")
    if not host or any(c.isspace() for c in host):
        raise InputError(f"--host {host!r} is not a host name or address", None, "M143")
    return Endpoint(host, port, dashboard, realtime, timeout)


@robot_app.command("send")
def send(
    program: Path = PROGRAM_FILE,
    host: str = typer.Option(None, "--host", help="The controller's address; without it, only check."),
    port: int = typer.Option(30002, "--port", help="The secondary interface's port."),
    dry_run: bool = typer.Option(False, "--dry-run", help="Check everything, ask the arm, send nothing."),
    wait: float = typer.Option(600.0, "--wait", help="Seconds to watch the program run before returning."),
    dashboard_port: int = DASHBOARD_PORT,
    realtime_port: int = REALTIME_PORT,
    timeout: float = TIMEOUT,
    settings_file: Path = SETTINGS,
    as_json: bool = JSON,
) -> None:
    """Check a program and send it to the UR5 (exit 1: refused or dropped; 2: bad or unsafe program)."""
    from kb.errors import InputError
    from robot.ur_link import send_file
    from robot.ur_settings import load_settings

    settings = load_settings(settings_file)
    endpoint = None if host is None else _endpoint(host, port, dashboard_port, realtime_port, timeout)
    files = sorted(program.glob("*.script")) if program.is_dir() else [program]
    if not files:
        raise InputError(
            f"{program} holds no .script files", "give a folder from `mimic urscript --per-step`", "M144"
        )
    texts = [(path, _read_program(path)) for path in files]
    if len(texts) > 1:  # every program checked before the first one leaves
        from robot.urscript_safety import check_program, parse_program

        for path, text in texts:
            check_program(parse_program(text, str(path)), settings)
    reports = []
    for path, text in texts:
        # Each step's program is checked against where the arm stands now (read back from the
        # real-time port) before it is sent: the closed loop's state readback.
        report = send_file(text, str(path), endpoint, settings, dry_run=dry_run, wait=wait, progress=message)
        reports.append(report)
        if endpoint is None:
            message(
                f"{path}: {report.program} passed the safety check ({report.bytes} bytes);"
                " no --host: not sent"
            )
        elif not report.sent:
            message(
                f"{path}: checked; the arm stands {report.start_deviation} rad from its start:"
                " not sent (--dry-run)"
            )
        else:
            done = "it ran to its end" if report.finished else f"still running after {wait:g} s"
            message(f"sent {report.program} to {host}:{port}: {done}")
        if dry_run and len(texts) > 1:
            break  # the next program starts where this one ends: the arm is not there yet
    if as_json:
        emit_json(
            reports[0].to_json() if not program.is_dir() else {"programs": [r.to_json() for r in reports]}
        )


def _read_program(path: Path) -> str:
    from kb.errors import InputError

    try:
        data = path.read_bytes()
    except OSError as exc:
        raise InputError(
            f"cannot read {path}: {exc.strerror or exc}", "give a file from `mimic urscript`", "M144"
        ) from None
    if len(data) > 32 * 1024 * 1024:
        raise InputError(f"{path}: {len(data)} bytes is too large for a program", None, "M144")
    return data.decode("utf-8", "replace")


@robot_app.command("status")
def status_cmd(
    host: str = HOST,
    dashboard_port: int = DASHBOARD_PORT,
    timeout: float = TIMEOUT,
    as_json: bool = JSON,
) -> None:
    """Robot mode, safety mode, program state and remote control, from the dashboard server."""
    from robot.ur_link import status

    state = status(_endpoint(host, 30002, dashboard_port, 30003, timeout))
    if as_json:
        emit_json(state.to_json())
        return
    remote = {True: "remote", False: "LOCAL", None: "n/a (CB3)"}[state.remote_control]
    message(
        f"robot mode {state.robot_mode}; safety {state.safety_mode}; program {state.program_state};"
        f" control {remote}"
    )


def _dashboard(line: str, expect: str, host: str, dashboard_port: int, timeout: float, as_json: bool) -> None:
    from robot.ur_link import command

    answer = command(_endpoint(host, 30002, dashboard_port, 30003, timeout), line, expect)
    if as_json:
        emit_json({"command": line, "answer": answer})
    else:
        message(answer)


@robot_app.command("stop")
def stop_cmd(
    host: str = HOST,
    port: int = typer.Option(30002, "--port", help="The secondary interface's port (for stopj)."),
    dashboard_port: int = DASHBOARD_PORT,
    timeout: float = TIMEOUT,
    as_json: bool = JSON,
) -> None:
    """Stop the arm: `stopj` on the secondary interface, then the dashboard's `stop`."""
    from robot.ur_link import stop

    stop(_endpoint(host, port, dashboard_port, 30003, timeout))
    _dashboard("stop", "Stopped", host, dashboard_port, timeout, as_json)


@robot_app.command("play")
def play_cmd(
    host: str = HOST, dashboard_port: int = DASHBOARD_PORT, timeout: float = TIMEOUT, as_json: bool = JSON
) -> None:
    """Play the program loaded on the pendant (dashboard `play`)."""
    _dashboard("play", "Starting program", host, dashboard_port, timeout, as_json)


@robot_app.command("power")
def power_cmd(
    state: str = typer.Argument(..., help="on or off"),
    host: str = HOST,
    dashboard_port: int = DASHBOARD_PORT,
    timeout: float = TIMEOUT,
    as_json: bool = JSON,
) -> None:
    """Power the arm on or off (dashboard `power on|off`)."""
    from kb.errors import InputError

    if state not in ("on", "off"):
        raise InputError(f"power takes on or off, got {state!r}", None, "M145")
    _dashboard(f"power {state}", f"Powering {state}", host, dashboard_port, timeout, as_json)


@robot_app.command("brake-release")
def brake_cmd(
    host: str = HOST, dashboard_port: int = DASHBOARD_PORT, timeout: float = TIMEOUT, as_json: bool = JSON
) -> None:
    """Release the brakes (dashboard `brake release`)."""
    _dashboard("brake release", "Brake releasing", host, dashboard_port, timeout, as_json)


@robot_app.command("unlock")
def unlock_cmd(
    host: str = HOST, dashboard_port: int = DASHBOARD_PORT, timeout: float = TIMEOUT, as_json: bool = JSON
) -> None:
    """Clear a protective stop once its cause is gone (dashboard `unlock protective stop`)."""
    _dashboard("unlock protective stop", "Protective stop releasing", host, dashboard_port, timeout, as_json)
