"""idle: wait, the hand where it is."""

from __future__ import annotations

from robot.skills.motions import Motions

IDLE_SECONDS = 0.5


def idle(m: Motions) -> None:
    m.wait(IDLE_SECONDS)
