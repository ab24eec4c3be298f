"""What a skill returns: a status from a fixed set and the cause in words."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

from robot.motion import MotionStatus


class SkillStatus(Enum):
    OK = "ok"
    BAD_REQUEST = "bad request"  # unknown object, nothing held, wrong kind of object
    UNREACHABLE = "unreachable"
    COLLISION = "in collision"
    NO_PATH = "no path"
    TIMEOUT = "timeout"
    GRASP_FAILED = "grasp failed"
    GRASP_LOST = "grasp lost"
    BLOCKED = "blocked"


FROM_MOTION = {
    MotionStatus.UNREACHABLE: SkillStatus.UNREACHABLE,
    MotionStatus.START_IN_COLLISION: SkillStatus.COLLISION,
    MotionStatus.GOAL_IN_COLLISION: SkillStatus.COLLISION,
    MotionStatus.NO_PATH: SkillStatus.NO_PATH,
    MotionStatus.TIMEOUT: SkillStatus.TIMEOUT,
}


@dataclass
class SkillResult:
    action: str
    args: tuple[str, ...]
    status: SkillStatus
    cause: str = ""
    planning_ms: float = 0.0
    sim_seconds: float = 0.0
    motions: int = 0

    @property
    def ok(self) -> bool:
        return self.status is SkillStatus.OK

    def __str__(self) -> str:
        head = f"{self.action}({', '.join(self.args)})"
        return head if self.ok else f"{head}: {self.status.value}: {self.cause}"


class SkillFailed(Exception):
    """Raised inside a skill to stop it; `Skills.run` turns it into a `SkillResult`."""

    def __init__(self, status: SkillStatus, cause: str) -> None:
        super().__init__(cause)
        self.status = status
        self.cause = cause


@dataclass
class Tally:
    """What one skill spent: planning time and motions played."""

    planning_ms: float = 0.0
    motions: int = 0
    extra: list[str] = field(default_factory=list)
