"""The command line as a user meets it: help for every group, exit codes for bad usage."""

from __future__ import annotations

import subprocess
import sys

import pytest

GROUPS = ["kb", "domain", "sim"]


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "mimic", *args], capture_output=True, text=True, timeout=120)


def test_top_level_help_lists_every_group() -> None:
    result = run("--help")
    assert result.returncode == 0
    for group in [*GROUPS, "plan"]:
        assert group in result.stdout


@pytest.mark.parametrize("group", GROUPS)
def test_group_help(group: str) -> None:
    result = run(group, "--help")
    assert result.returncode == 0
    assert "Usage" in result.stdout


def test_unknown_command_is_bad_input() -> None:
    result = run("frobnicate")
    assert result.returncode == 2
    assert "frobnicate" in result.stderr
    assert result.stdout == ""
