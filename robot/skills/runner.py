"""`Skills`: run a primitive by name on one cell, keeping what the hand holds between primitives."""

from __future__ import annotations

from collections.abc import Callable, Sequence

from robot.execute import StepHook
from robot.skills.executor import Executor, PoseSource
from robot.skills.idle import idle
from robot.skills.motions import Motions
from robot.skills.move import move
from robot.skills.pick import pick
from robot.skills.place import place
from robot.skills.push import push
from robot.skills.result import SkillFailed, SkillResult, SkillStatus, Tally
from robot.skills.rotate import rotate
from robot.skills.sim import SimExecutor, WorldPoses
from robot.skills.tilt import tilt
from robot.world import World

# Each primitive with the number of objects it takes (None: any, move takes 0 or 1).
PRIMITIVES: dict[str, tuple[Callable[..., None], int | None]] = {
    "idle": (idle, 0),
    "move": (move, None),
    "pick": (pick, 1),
    "place": (place, 2),
    "push": (push, 2),
    "tilt": (tilt, 2),
    "rotate": (rotate, 1),
}


class Skills(Motions):
    """Runs primitives on one world; by default the world's own arm acts and its physics tells poses."""

    def __init__(
        self,
        world: World,
        planner: str = "RRTConnect",
        time_limit: float = 2.0,
        seed: int | None = None,
        margin: float = 0.01,
        hook: StepHook | None = None,
        *,
        executor: Executor | None = None,
        poses: PoseSource | None = None,
    ) -> None:
        super().__init__(
            world,
            executor if executor is not None else SimExecutor(world, hook),
            poses if poses is not None else WorldPoses(world),
            planner,
            time_limit,
            seed,
            margin,
        )
        self.hook = hook

    def run(self, action: str, args: Sequence[str] = ()) -> SkillResult:
        """Run one primitive; never raises for a failure the robot can meet, returns it."""
        args = tuple(args)
        self.tally = Tally()
        start = self.executor.clock()
        if action not in PRIMITIVES:
            return SkillResult(
                action,
                args,
                SkillStatus.BAD_REQUEST,
                f"unknown primitive {action!r}; use one of {', '.join(PRIMITIVES)}",
            )
        fn, arity = PRIMITIVES[action]
        if arity is not None and len(args) != arity:
            return SkillResult(
                action, args, SkillStatus.BAD_REQUEST, f"{action} takes {arity} object(s), got {len(args)}"
            )
        try:
            fn(self, *args)
            status, cause = SkillStatus.OK, ""
        except SkillFailed as exc:
            status, cause = exc.status, exc.cause
        return SkillResult(
            action,
            args,
            status,
            cause,
            self.tally.planning_ms,
            self.executor.clock() - start,
            self.tally.motions,
        )
