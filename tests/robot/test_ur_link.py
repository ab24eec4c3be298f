"""The controller link against a stand-in controller on 127.0.0.1: every case ends in its error, fast."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from ur_standin import StandIn, closed_port

from robot.errors import LinkError, SafetyError
from robot.rehearsal import Grip, Motion, StepRecord
from robot.timing import time_parameterize
from robot.ur_link import Endpoint, read_joints, send_file, send_program, status
from robot.ur_settings import URSettings
from robot.urscript import build_program

REPO = Path(__file__).resolve().parents[2]
SETTINGS = URSettings()
Q0 = np.array([2.897, -1.689, 1.674, -1.555, -1.571, -1.816])


def stopj_arrives(controller: StandIn, within: float = 5.0) -> bool:
    """The stand-in records a program from its own thread: on a busy machine that takes a while."""
    deadline = time.monotonic() + within
    while time.monotonic() < deadline:
        if controller.programs and "stopj(2.0)" in controller.programs[-1]:
            return True
        time.sleep(0.05)
    return False


def _program(q0: np.ndarray = Q0) -> str:
    q1 = q0 + np.array([0.3, 0.1, -0.1, 0.0, 0.0, 0.2])
    step = StepRecord("move", (), [Motion("over", time_parameterize(np.array([q0, q1]))), Grip(0.05, 0.05)])
    return build_program("mimic_test", [step], SETTINGS, q0).render()


def _endpoint(c: StandIn, timeout: float = 1.0) -> Endpoint:
    return Endpoint("127.0.0.1", c.secondary, c.dashboard, c.realtime, timeout)


@pytest.fixture
def controller(request: pytest.FixtureRequest) -> Iterator[StandIn]:
    c = StandIn(getattr(request, "param", "ok"))
    yield c
    c.close()


def _fails(c: StandIn, code: str, words: str, *, timeout: float = 1.0) -> LinkError:
    t0 = time.monotonic()
    with pytest.raises(LinkError) as err:
        send_file(_program(), "p.script", _endpoint(c, timeout), SETTINGS, wait=5.0)
    assert time.monotonic() - t0 < 5.0  # nothing hangs
    assert err.value.code == code and err.value.exit_code == 1, err.value.render()
    assert words in err.value.render()
    return err.value


def test_a_program_is_sent_as_text_and_watched_to_its_end(controller: StandIn) -> None:
    text = _program()
    report = send_file(text, "p.script", _endpoint(controller), SETTINGS, wait=5.0)
    assert report.sent and report.finished and report.status is not None
    assert controller.programs == [text]  # byte for byte, \n line ends
    assert report.start_deviation is not None and report.start_deviation < 1e-3
    assert {"robotmode", "safetystatus", "programState", "is in remote control"} <= set(controller.commands)


def test_the_joints_come_from_the_real_time_port(controller: StandIn) -> None:
    assert np.allclose(read_joints(_endpoint(controller)), controller.q)


def test_nothing_answering_is_a_clear_error() -> None:
    port = closed_port()
    t0 = time.monotonic()
    with pytest.raises(
        LinkError, match=f"nothing answers at 127.0.0.1:{port} \\(dashboard\\): connection refused"
    ):
        status(Endpoint("127.0.0.1", port, port, port, 1.0))
    assert time.monotonic() - t0 < 2.0


@pytest.mark.parametrize("controller", ["drop"], indirect=True)
def test_a_connection_dropped_mid_send_ends_in_an_error_and_a_stopj(controller: StandIn) -> None:
    text = _program() + "\n" * 2_000_000  # larger than the socket buffers: the drop meets the send
    with pytest.raises(LinkError) as err:
        send_program(text, _endpoint(controller))
    assert err.value.code == "R303" and ("dropped" in str(err.value) or "closed" in str(err.value))
    assert stopj_arrives(controller)
    assert controller.programs[0].startswith("<dropped>")


@pytest.mark.parametrize("controller", ["slow"], indirect=True)
def test_a_slow_controller_times_out(controller: StandIn) -> None:
    _fails(
        controller, "R302", "said nothing within 0.5 s (waiting for the answer to 'robotmode')", timeout=0.5
    )


@pytest.mark.parametrize("controller", ["silent"], indirect=True)
def test_a_controller_that_never_answers_times_out(controller: StandIn) -> None:
    _fails(controller, "R302", "said nothing within 0.5 s (waiting for the greeting)", timeout=0.5)
    with pytest.raises(LinkError, match="stopped answering"):
        read_joints(_endpoint(controller, 0.5))


@pytest.mark.parametrize("controller", ["protective"], indirect=True)
def test_a_protective_stop_refuses_before_sending(controller: StandIn) -> None:
    _fails(controller, "R306", "the arm is in PROTECTIVE_STOP (safety): nothing was sent")
    assert controller.programs == []


@pytest.mark.parametrize("controller", ["stop-while-running"], indirect=True)
def test_a_protective_stop_while_running_is_an_error_and_sends_stopj(controller: StandIn) -> None:
    _fails(controller, "R306", "went into a protective stop while running the program")
    assert stopj_arrives(controller)


@pytest.mark.parametrize("controller", ["local"], indirect=True)
def test_local_control_refuses(controller: StandIn) -> None:
    _fails(controller, "R307", "in local control")
    assert controller.programs == []


@pytest.mark.parametrize("controller", ["exception"], indirect=True)
def test_a_runtime_exception_names_line_and_text(controller: StandIn) -> None:
    _fails(controller, "R309", "line 5, column 3: compile_error: name 'rg_grip' is not defined")
    assert stopj_arrives(controller)


@pytest.mark.parametrize("controller", ["ignore"], indirect=True)
def test_a_program_that_never_starts_is_an_error(controller: StandIn) -> None:
    _fails(controller, "R310", "did not start the program within 1 s")


@pytest.mark.parametrize("controller", ["cb3"], indirect=True)
def test_a_cb3_without_remote_control_queries_still_sends(controller: StandIn) -> None:
    report = send_file(_program(), "p.script", _endpoint(controller), SETTINGS, wait=5.0)
    assert report.sent and report.status is not None and report.status.remote_control is None
    assert report.status.safety_mode == "NORMAL"  # from `safetymode`, the older query


def test_a_program_far_from_where_the_arm_stands_is_refused(controller: StandIn) -> None:
    controller.q = Q0 + np.array([0.0, 0.0, 0.3, 0.0, 0.0, 0.0])
    _fails(controller, "R305", "the arm stands 0.300 rad from the program's first waypoint on joint 3")
    assert controller.programs == []


def test_ctrl_c_while_running_sends_stopj(controller: StandIn) -> None:
    controller.run_seconds = 10.0

    def interrupt(line: str) -> None:
        if "running" in line:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        send_program(_program(), _endpoint(controller), progress=interrupt)
    assert stopj_arrives(controller)


def test_an_unsafe_file_is_refused_before_any_connection(controller: StandIn) -> None:
    text = _program().replace("rg_grip(50.0, 40.0)", "rg_grip(50.0, 100.0)")
    with pytest.raises(SafetyError, match="gripper force 100 N"):
        send_file(text, "p.script", _endpoint(controller), SETTINGS)
    assert controller.commands == [] and controller.programs == []


def mimic(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "mimic", *args], capture_output=True, text=True, timeout=60, cwd=REPO
    )


def test_robot_cli_send_status_and_dashboard_commands(controller: StandIn, tmp_path: Path) -> None:
    prog = tmp_path / "p.script"
    prog.write_text(_program())
    ports = ["--dashboard-port", str(controller.dashboard), "--timeout", "1"]
    sent = mimic(
        "robot", "send", str(prog), "--host", "127.0.0.1", "--port", str(controller.secondary),
        "--realtime-port", str(controller.realtime), *ports, "--json",
    )  # fmt: skip
    assert sent.returncode == 0, sent.stderr
    doc = json.loads(sent.stdout)
    assert doc["sent"] and doc["finished"] and doc["program"] == "mimic_test"
    assert not np.allclose(controller.q, Q0)  # it went to the program's last waypoint
    controller.q = Q0  # jogged back to the start
    dry = mimic(
        "robot", "send", str(prog), "--host", "127.0.0.1", "--port", str(controller.secondary),
        "--realtime-port", str(controller.realtime), *ports, "--dry-run",
    )  # fmt: skip
    assert dry.returncode == 0 and "not sent (--dry-run)" in dry.stderr and len(controller.programs) == 1
    state = mimic("robot", "status", "--host", "127.0.0.1", *ports, "--json")
    assert json.loads(state.stdout) == {
        "robot_mode": "RUNNING",
        "safety_mode": "NORMAL",
        "program_state": "STOPPED <unnamed>",
        "remote_control": True,
    }
    for args, answer in ((["play"], "Starting program"), (["power", "on"], "Powering on")):
        out = mimic("robot", *args, "--host", "127.0.0.1", *ports)
        assert out.returncode == 0 and answer in out.stderr
    stopped = mimic("robot", "stop", "--host", "127.0.0.1", "--port", str(controller.secondary), *ports)
    assert stopped.returncode == 0 and "stopj(2.0)" in controller.programs[-1]


def test_robot_cli_errors_exit_1_or_2_without_a_traceback(tmp_path: Path) -> None:
    port = str(closed_port())
    down = mimic("robot", "status", "--host", "127.0.0.1", "--dashboard-port", port, "--timeout", "1")
    assert (
        down.returncode == 1
        and "error[R301]: nothing answers" in down.stderr
        and "Traceback" not in down.stderr
    )
    prog = tmp_path / "bad.script"
    prog.write_text(_program().replace("rg_grip(50.0, 40.0)", "rg_grip(50.0, 100.0)"))
    unsafe = mimic("robot", "send", str(prog), "--host", "127.0.0.1", "--port", port, "--json")
    assert unsafe.returncode == 2 and json.loads(unsafe.stdout)["error"]["code"] == "R201"
    checked = mimic("robot", "send", str(tmp_path / "missing.script"))
    assert checked.returncode == 2 and "cannot read" in checked.stderr


def test_robot_cli_sends_a_per_step_folder_in_order_reading_the_arm_back(
    controller: StandIn, tmp_path: Path
) -> None:
    q1 = Q0 + np.array([0.3, 0.1, -0.1, 0.0, 0.0, 0.2])  # where the first program ends
    folder = tmp_path / "steps"
    folder.mkdir()
    (folder / "01-move.script").write_text(_program(Q0))
    (folder / "02-move.script").write_text(_program(q1))
    ports = ["--dashboard-port", str(controller.dashboard), "--realtime-port", str(controller.realtime)]
    args = ["robot", "send", str(folder), "--host", "127.0.0.1", "--port", str(controller.secondary), *ports]
    sent = mimic(*args, "--timeout", "1", "--json")
    assert sent.returncode == 0, sent.stderr
    assert [p["sent"] for p in json.loads(sent.stdout)["programs"]] == [True, True]
    assert len(controller.programs) == 2
    controller.q = Q0  # back at the start: the second program's start is now far from the arm
    (folder / "01-move.script").unlink()
    refused = mimic(*args, "--timeout", "1")
    assert (
        refused.returncode == 1
        and "the arm stands 0.300 rad from the program's first waypoint" in refused.stderr
    )
    assert len(controller.programs) == 2
