"""`mimic plan --pddl-out DIR` writes its three files all or none (kb.yamlio.atomic_write_files)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from kb.errors import InputError
from kb.yamlio import atomic_write_files

OLD = {"domain.pddl": "old domain\n", "problem.pddl": "old problem\n", "plan.pddl": "old plan\n"}


def _folder(tmp_path: Path) -> Path:
    out = tmp_path / "out"
    out.mkdir()
    for name, text in OLD.items():
        (out / name).write_text(text, encoding="utf-8")
    return out


def _state(out: Path) -> dict[str, str]:
    return {p.name: p.read_text(encoding="utf-8") for p in sorted(out.iterdir())}


def test_a_file_that_cannot_be_created_writes_none(tmp_path: Path) -> None:
    out = _folder(tmp_path)
    files = {out / "domain.pddl": "new", out / "problem.pddl": "new", out / "gone" / "plan.pddl": "new"}
    with pytest.raises(InputError) as err:
        atomic_write_files(files)
    assert "E407" in err.value.render()
    assert _state(out) == OLD  # nothing replaced, no temporary file left


def test_a_rename_that_fails_part_way_puts_the_old_files_back(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    out = _folder(tmp_path)
    real = os.replace
    calls = []

    def third_fails(src: str, dst: str) -> None:
        calls.append(dst)
        if len(calls) == 3:
            raise OSError(28, "No space left on device")
        real(src, dst)

    monkeypatch.setattr(os, "replace", third_fails)
    files = {out / name: "new\n" for name in OLD}
    with pytest.raises(InputError) as err:
        atomic_write_files(files)
    assert "No space left" in err.value.render()
    assert _state(out) == OLD


def test_a_rename_that_fails_removes_new_files_it_made(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    out = tmp_path / "fresh"
    out.mkdir()
    real = os.replace
    calls = []

    def second_fails(src: str, dst: str) -> None:
        calls.append(dst)
        if len(calls) == 2:
            raise OSError(5, "Input/output error")
        real(src, dst)

    monkeypatch.setattr(os, "replace", second_fails)
    with pytest.raises(InputError):
        atomic_write_files({out / "a.pddl": "a", out / "b.pddl": "b"})
    assert list(out.iterdir()) == []


def test_plan_pddl_out_with_one_file_blocked_writes_none(cli, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    out = _folder(tmp_path)
    (out / "plan.pddl").unlink()
    (out / "plan.pddl").mkdir()  # plan.pddl cannot be written
    code, _, err = cli(
        "plan", "--primitives", "idle,move,pick,move,place", "--objects", "plastic-box,banana",
        "--pddl-out", str(out),
    )  # fmt: skip
    assert code == 2 and "E407" in err and "plan.pddl" in err
    assert (out / "problem.pddl").read_text(encoding="utf-8") == OLD["problem.pddl"]
    assert (out / "domain.pddl").read_text(encoding="utf-8") == OLD["domain.pddl"]
    assert sorted(p.name for p in out.iterdir()) == ["domain.pddl", "plan.pddl", "problem.pddl"]


def test_plan_pddl_out_replaces_all_three(cli, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    out = _folder(tmp_path)
    code, _, err = cli(
        "plan", "--primitives", "idle,move,pick,move,place", "--objects", "plastic-box,banana",
        "--pddl-out", str(out),
    )  # fmt: skip
    assert code == 0, err
    state = _state(out)
    assert all(state[name] != OLD[name] for name in OLD) and "(pick banana)" in state["plan.pddl"]
