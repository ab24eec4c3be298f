"""`mimic plan` and `mimic domain check` as a user meets them: JSON shape, exit codes, messages."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from kb.api import KnowledgeBase
from mimic.cli import main

ROOT = Path(__file__).resolve().parents[2]
DOMAINS = ROOT / "domains"


@pytest.fixture(autouse=True)
def _cache(kb_cache: Path, kb: KnowledgeBase, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("MIMIC_CACHE_DIR", str(kb_cache))  # built once by the kb fixture
    monkeypatch.chdir(ROOT)


def run(capsys, *argv: str) -> tuple[int, str, str]:
    with pytest.raises(SystemExit) as info:
        main(list(argv))
    out, err = capsys.readouterr()
    return int(info.value.code or 0), out, err


def test_plan_json_has_the_design_shape(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(
        capsys,
        "plan",
        "--primitives",
        "idle,move,pick,move,place",
        "--objects",
        "plastic-box,banana",
        "--json",
    )
    assert code == 0
    doc = json.loads(out)
    assert {"valid", "errors", "steps"} <= set(doc)
    assert doc["valid"] is True and doc["errors"] == []
    assert [(s["action"], s["args"]) for s in doc["steps"]] == [
        ("pick", ["banana"]),
        ("place", ["banana", "plastic-box"]),
    ]
    for step in doc["steps"]:
        assert {"action", "args", "preconditions", "effects", "why"} <= set(step)
        assert all(isinstance(x, str) for x in step["preconditions"] + step["effects"])
        assert "P(" in step["why"]
    assert "(in banana plastic-box)" in doc["goal"]


def test_plan_task_by_name_explains(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(capsys, "plan", "--task", "pick-place", "--explain")
    assert code == 0 and err == ""
    assert "pick(banana)" in out and "why:" in out and "holds:" in out and "goal:" in out


def test_plan_task_by_path(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "plan", "--task", "domains/tasks/complex-2.yaml", "--json")
    assert code == 0
    assert [s["action"] for s in json.loads(out)["steps"]] == [
        "rotate",
        "pick",
        "tilt",
        "place",
        "pick",
        "place",
    ]


def test_plan_writes_pddl(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code, _, err = run(capsys, "plan", "--task", "pour-water", "--pddl-out", str(tmp_path / "out"))
    assert code == 0
    names = sorted(p.name for p in (tmp_path / "out").iterdir())
    assert names == ["domain.pddl", "plan.pddl", "problem.pddl"]
    assert "(tilt blue-bottle paper-box)" in (tmp_path / "out" / "plan.pddl").read_text()
    code, _, err = run(capsys, "domain", "check", str(tmp_path / "out" / "problem.pddl"))
    assert code == 0 and "ok: problem" in err


def test_no_valid_plan_is_exit_1_with_json(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(
        capsys, "plan", "--primitives", "rotate", "--objects", "banana,plastic-box", "--json"
    )
    assert code == 1
    doc = json.loads(out)
    assert doc["valid"] is False and doc["steps"] == [] and "pourable" in doc["errors"][0]
    assert "no valid plan" in err


def test_no_repair_flag_refuses(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(
        capsys, "plan", "--primitives", "idle,move,place", "--objects", "plastic-box,banana", "--no-repair"
    )
    assert code == 1 and "(holding" in out and "no valid plan" in err


def test_no_generalize_flag(capsys: pytest.CaptureFixture[str]) -> None:
    prims = ",".join(["pick", "place"] * 4)
    objs = "plastic-box,apple,toy-train,corn,pear,human-hand"
    _, out, _ = run(capsys, "plan", "--primitives", prims, "--objects", objs, "--json")
    _, out2, _ = run(capsys, "plan", "--primitives", prims, "--objects", objs, "--json", "--no-generalize")
    assert len(json.loads(out)["steps"]) == 10 and json.loads(out)["generalized"]
    assert len(json.loads(out2)["steps"]) == 8 and not json.loads(out2)["generalized"]


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["plan", "--objects", "banana"], "no primitives"),
        (["plan", "--primitives", "pick"], "no objects"),
        (["plan", "--primitives", "", "--objects", "banana"], "sequence is empty"),
        (["plan", "--primitives", "pick,jump", "--objects", "banana"], "unknown primitive 'jump'"),
        (["plan", "--primitives", "pick", "--objects", ","], "no objects detected"),
        (["plan", "--task", "no-such-task"], "no task named"),
        (["plan", "--task", "pick-place", "--domain", "nope.pddl"], "nope.pddl: error[E001]: file not found"),
    ],
)
def test_bad_input_is_exit_2(capsys: pytest.CaptureFixture[str], argv: list[str], fragment: str) -> None:
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == ""
    assert fragment in err and "Traceback" not in err


def test_domain_check_ok_and_json(capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = run(capsys, "domain", "check", "domains/manipulation.pddl")
    assert code == 0 and "ok: domain manipulation" in err
    code, out, _ = run(capsys, "domain", "check", "domains/manipulation.pddl", "--json")
    doc = json.loads(out)
    assert code == 0 and doc["ok"] is True and doc["kind"] == "domain" and "tilt" in doc["actions"]


def test_domain_check_bad_file_is_located(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    bad = tmp_path / "bad.pddl"
    bad.write_text(
        (DOMAINS / "manipulation.pddl")
        .read_text()
        .replace("(ontable ?o) (reachable ?o))\n", "(on-table ?o) (reachable ?o))\n", 1)
    )
    code, out, err = run(capsys, "domain", "check", str(bad))
    assert code == 2 and out == ""
    assert f"{bad}:" in err and "undeclared predicate 'on-table'" in err and "hint:" in err


def test_plan_imports_neither_torch_nor_pybullet(kb_cache: Path) -> None:
    code = (
        "import sys\nfrom mimic.cli import main\ntry:\n    main(['plan', '--task', 'pick-place', '--json'])\n"
        "except SystemExit:\n    pass\n"
        "heavy = [m for m in ('torch', 'pybullet', 'ompl', 'spacy', 'cv2') if m in sys.modules]\n"
        "print('heavy:', heavy, file=sys.stderr)\n"
    )
    env = {**os.environ, "MIMIC_CACHE_DIR": str(kb_cache)}
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, env=env, timeout=120
    )
    assert json.loads(result.stdout)["valid"] is True
    assert "heavy: []" in result.stderr, result.stderr


@pytest.mark.parametrize(
    ("old", "new", "fragment"),
    [
        ("(:action rotate", "(:action rotate2", "no action 'rotate'"),
        ("(:action tilt", "(:action tilt2", "rename action 'tilt2' to 'tilt'"),
    ],
)
def test_domain_without_an_acting_action_is_refused_by_check_and_plan(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, old: str, new: str, fragment: str
) -> None:
    copy = tmp_path / "copy.pddl"
    copy.write_text((DOMAINS / "manipulation.pddl").read_text().replace(old, new, 1))
    code, out, err = run(capsys, "domain", "check", str(copy))
    assert code == 2 and out == "" and f"{copy}:12:9: error[P127]" in err and fragment in err
    argv = ["plan", "--primitives", "rotate", "--objects", "blue-bottle", "--domain", str(copy), "--json"]
    code, out, err = run(capsys, *argv)
    assert code == 2 and fragment in err and "Traceback" not in err and "KeyError" not in err
    assert json.loads(out)["error"]["code"] == "P127"  # under --json the error is a document on stdout
