"""The five simple tasks, each rehearsed on a random scene: the program passes the safety check and
every joint waypoint in it is the simulated trajectory sample it came from (to 1e-6 rad).

pick-place and push-away run by default (a few seconds each); the others are slow (pybullet).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mimic.simulate import draw_scene, ground, object_specs, quiet_imports
from mimic.tasks import load_task
from robot.rehearsal import Motion, Rehearsal, rehearse
from robot.success import Check
from robot.ur_settings import load_settings
from robot.urscript import build_program, program_name
from robot.urscript_safety import check_program, check_rehearsal, parse_program

REPO = Path(__file__).resolve().parents[2]
DOMAINS = REPO / "domains"
SETTINGS = load_settings(DOMAINS / "robot.yaml")


def _rehearse(task: str, seed: int) -> Rehearsal:
    quiet_imports()
    spec = load_task(task, DOMAINS)
    specs = object_specs(spec.workspace_objects, DOMAINS)
    steps = ground(spec, spec.workspace_objects, DOMAINS)
    scene = draw_scene(spec, seed, specs, steps)
    checks = [Check(s.predicate, dict(s.params)) for s in spec.success]
    return rehearse(specs, scene, [(s.action, tuple(s.args)) for s in steps], checks)


def _matches_samples(task: str, seed: int, dense: str) -> int:
    done = _rehearse(task, seed)
    check_rehearsal(done.steps, SETTINGS)
    program = build_program(program_name(task), done.steps, SETTINGS, done.start_q, dense=dense)
    parsed = parse_program(program.render())  # the waypoints as a controller would read them
    check_program(parsed, SETTINGS)
    matched = 0
    for built, read in zip(program.commands, parsed.commands, strict=True):
        assert built.op == read.op
        if read.op in ("movej", "servoj") and built.source is not None:
            s, e, i = built.source
            event = done.steps[s].events[e]
            assert isinstance(event, Motion)
            assert np.max(np.abs(np.subtract(read.q, event.trajectory.q[i]))) < 1e-6, (built.where, i)
            matched += 1
    first = next(c for c in parsed.commands if c.op == "movej")
    assert np.max(np.abs(np.subtract(first.q, done.start_q))) < 1e-6  # the program starts where the arm stood
    return matched


@pytest.mark.parametrize(
    "task",
    [
        "pick-place",
        "push-away",
        pytest.param("open-bottle", marks=pytest.mark.slow),
        pytest.param("pour-water", marks=pytest.mark.slow),
        pytest.param("deliver-object", marks=pytest.mark.slow),
    ],
)
def test_each_simple_task_gives_a_safe_program_of_its_simulated_samples(task: str) -> None:
    assert _matches_samples(task, 17, "movel") >= 1


def test_servoj_streams_of_a_task_are_its_simulated_samples() -> None:
    assert _matches_samples("pick-place", 4, "servoj") > 100


def mimic(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "mimic", *args], capture_output=True, text=True, timeout=300, cwd=REPO
    )


def test_urscript_cli_writes_whole_and_per_step_programs(tmp_path: Path) -> None:
    out, steps = tmp_path / "pp.script", tmp_path / "steps"
    result = mimic(
        "urscript", "--task", "pick-place", "--seed", "3", "-o", str(out), "--per-step", str(steps), "--json"
    )
    assert result.returncode == 0, result.stderr
    doc = json.loads(result.stdout)
    assert doc["name"] == "mimic_pick_place" and doc["program"] == str(out)
    assert [s["step"] for s in doc["steps"]] == ["pick(banana)", "place(banana, plastic-box)"]
    assert doc["speed_scale"] == 0.25 and doc["seconds"] > doc["sim_seconds"]
    text = out.read_text()
    assert text.startswith("def mimic_pick_place():\n") and text.endswith("\nend\n")
    assert sorted(p.name for p in steps.iterdir()) == ["01-pick.script", "02-place.script"]
    assert (steps / "02-place.script").read_text().startswith("def mimic_pick_place_step2():\n")


def test_urscript_cli_refuses_an_unsafe_speed_and_writes_nothing(tmp_path: Path) -> None:
    out = tmp_path / "fast.script"
    result = mimic(
        "urscript", "--task", "push-away", "--seed", "3", "-o", str(out), "--speed", "1.0", "--json"
    )
    assert result.returncode == 2
    assert "unsafe program refused: step 1/1 push(croissant, table), motion 1" in result.stderr
    assert "over the cap 1.047" in result.stderr and "Traceback" not in result.stderr
    assert json.loads(result.stdout)["error"]["code"] == "R201"
    assert not out.exists()


def test_urscript_cli_names_the_line_of_a_bad_settings_file(tmp_path: Path) -> None:
    bad = tmp_path / "robot.yaml"
    bad.write_text("controller: cb3\ngripper:\n  force: 100\n")
    result = mimic("urscript", "--task", "pick-place", "-o", str(tmp_path / "x.script"), "--robot", str(bad))
    assert result.returncode == 2
    assert f"{bad}:3:10: error[R102]: gripper.force = 100.0 N is out of range" in result.stderr
    assert "hint: give a value in [3.0, 40.0] N" in result.stderr
    nothing = mimic("urscript", "--task", "pick-place")
    assert nothing.returncode == 2 and "nothing to write" in nothing.stderr


def test_urscript_cli_exits_1_when_the_rehearsal_fails_and_writes_nothing(tmp_path: Path) -> None:
    out = tmp_path / "x.script"
    result = mimic("urscript", "--task", "pick-place", "-o", str(out), "--time-limit", "0.000001", "--json")
    assert result.returncode == 1
    assert "error[R110]: the simulated rehearsal failed at pick(banana): timeout" in result.stderr
    assert json.loads(result.stdout)["error"]["code"] == "R110" and not out.exists()
    assert "pybullet build time" not in result.stderr
    missing = mimic("urscript", "--task", "pick-place", "-o", str(tmp_path / "no" / "x.script"))
    assert missing.returncode == 2 and "no folder" in missing.stderr


@pytest.mark.parametrize("limit", ["0", "-1", "nan", "inf"])
def test_urscript_cli_refuses_a_bad_time_limit_as_sim_run_does(tmp_path: Path, limit: str) -> None:
    out = tmp_path / "x.script"
    result = mimic("urscript", "--task", "pick-place", "-o", str(out), "--time-limit", limit)
    sim = mimic("sim", "run", "--task", "pick-place", "--time-limit", limit)
    assert result.returncode == sim.returncode == 2
    assert "--time-limit must be a positive number of seconds" in result.stderr
    assert not out.exists()
