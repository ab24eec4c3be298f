"""What scripts rely on when things go wrong: one JSON error document under --json, --version,
Ctrl-C that says so (and keeps finished trials), outputs checked before the work starts."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOMAINS = ROOT / "domains"
ERROR_KEYS = ["code", "message", "file", "line", "col", "hint"]


def mimic(
    *args: str, timeout: float = 120, env: dict[str, str] | None = None
) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "mimic", *args],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=timeout,
        env=env,
    )


def test_version() -> None:
    from importlib.metadata import version

    run = mimic("--version")
    assert run.returncode == 0 and run.stdout.strip() == f"mimic {version('mimic')}"


def _broken_domains(tmp_path: Path) -> Path:
    domains = tmp_path / "domains"
    shutil.copytree(DOMAINS, domains)
    catalog = domains / "objects.yaml"
    catalog.write_text(
        catalog.read_text(encoding="utf-8").replace("mass: 0.15", "mass: .nan", 1), encoding="utf-8"
    )
    return domains


def test_a_file_error_under_json_is_one_error_document_with_its_place(tmp_path: Path) -> None:
    domains = _broken_domains(tmp_path)
    run = mimic("kb", "stats", "--domains", str(domains), "--cache-dir", str(tmp_path / "c"), "--json")
    assert run.returncode == 2
    doc = json.loads(run.stdout)
    assert list(doc) == ["error"] and list(doc["error"]) == ERROR_KEYS
    error = doc["error"]
    assert error["code"] == "E104" and error["file"] == str(domains / "objects.yaml")
    assert isinstance(error["line"], int) and isinstance(error["col"], int) and error["hint"]
    assert f"{error['file']}:{error['line']}:{error['col']}: error[E104]" in run.stderr  # the text too


def test_the_same_error_without_json_leaves_stdout_empty(tmp_path: Path) -> None:
    run = mimic(
        "kb", "stats", "--domains", str(_broken_domains(tmp_path)), "--cache-dir", str(tmp_path / "c")
    )
    assert run.returncode == 2 and run.stdout == "" and "E104" in run.stderr


def test_an_error_without_a_place_has_null_file_line_col() -> None:
    run = mimic("kb", "query", "fly", "--objects", "banana", "--json")
    assert run.returncode == 2
    error = json.loads(run.stdout)["error"]
    assert error["code"] == "E401" and (error["file"], error["line"], error["col"]) == (None, None, None)


def test_a_usage_error_under_json_is_an_error_document() -> None:
    run = mimic("kb", "query", "--json")
    assert run.returncode == 2
    error = json.loads(run.stdout)["error"]
    assert error["code"] == "usage" and "Missing argument" in error["message"]


def test_json_after_double_dash_is_an_argument_not_the_option() -> None:
    from mimic.output import wants_json

    assert wants_json(["kb", "parse", "--json"]) and not wants_json(["kb", "parse", "--", "--json"])


def test_a_result_document_that_failed_has_no_error_key() -> None:
    run = mimic("plan", "--primitives", "rotate", "--objects", "banana,plastic-box", "--json")
    assert run.returncode == 1
    doc = json.loads(run.stdout)
    assert "error" not in doc and doc["valid"] is False


@pytest.mark.parametrize("target", ["/proc/self/video.mp4", "DIR"])
def test_record_to_an_unwritable_path_is_refused_before_any_trial(tmp_path: Path, target: str) -> None:
    if target == "DIR":
        target = str(tmp_path / "out.mp4")
        Path(target).mkdir()
    start = time.perf_counter()
    run = mimic("sim", "run", "--task", "pick-place", "--record", target, "--json")
    assert run.returncode == 2, run.stderr
    assert "cannot record to" in run.stderr and "trial" not in run.stderr
    assert "pybullet" not in run.stderr  # checked before pybullet is even imported
    assert json.loads(run.stdout)["error"]["code"] == "M107"
    assert time.perf_counter() - start < 30  # refused before pybullet, OMPL and the plan


def _ctrl_c_as_at_a_terminal() -> None:
    # A test runner's worker may ignore SIGINT, and a child inherits that: Python then never turns
    # Ctrl-C into KeyboardInterrupt. Restore what a shell gives a command.
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_ctrl_c_says_it_was_interrupted(tmp_path: Path) -> None:
    corpus = tmp_path / "big.txt"
    corpus.write_text("Pick up the banana and put it into the plastic box.\n" * 30_000, encoding="utf-8")
    env = {**os.environ, "MIMIC_CACHE_DIR": str(tmp_path / "c")}
    proc = subprocess.Popen(
        [sys.executable, "-m", "mimic", "kb", "build", "--corpus", str(corpus), "--json"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT, env=env,
        preexec_fn=_ctrl_c_as_at_a_terminal,
    )  # fmt: skip
    time.sleep(6)  # spaCy loaded, parsing 30,000 sentences: far from done
    assert proc.poll() is None, "the build finished before it could be interrupted"
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130
    assert "interrupted" in err and "Traceback" not in err
    assert json.loads(out)["error"]["code"] == "interrupted"


@pytest.mark.slow
def test_ctrl_c_during_sim_run_keeps_the_finished_trials() -> None:
    proc = subprocess.Popen(
        [sys.executable, "-m", "mimic", "sim", "run", "--task", "pick-place", "--trials", "40", "--json"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT,
        preexec_fn=_ctrl_c_as_at_a_terminal,
    )  # fmt: skip
    assert proc.stderr is not None
    deadline = time.monotonic() + 300
    for line in proc.stderr:  # wait for the first finished trial
        if line.startswith("trial 1/40") or time.monotonic() > deadline:
            break
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130
    doc = json.loads(out)
    assert doc["interrupted"] is True and doc["trials_asked"] == 40 and 1 <= len(doc["trials"]) < 40
    assert "interrupted after" in err
