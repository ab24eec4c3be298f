"""One trial: build the cell for a scene, run the grounded steps as skills, judge success from physics.

Plain values in, a `TrialResult` out; the robot knows no task files. A bottle that a `poured` check
names holds content. It starts capped when a step unscrews it first (complex-2), and then stands
in its holder (a fixture: robot.objects), as does any bottle a step turns; a bottle poured from
without being opened starts open (the pour task begins with an opened bottle). Every other
bottle has its cap on. The person's hand zone holds the person's hand, palm up (robot.receiving_hand).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path

from robot.objects import ObjectSpec
from robot.scenes import Scene
from robot.skills import SkillResult, Skills
from robot.success import Check, CheckError, CheckResult, evaluate, snapshot
from robot.world import SIDE_CAMERA, TOP_CAMERA, make_world

CONTENT_PIECES = 24  # the least for a pour that means something
SETTLE = 1.0  # s of physics after the last step, before judging


class TrialStatus(Enum):
    SUCCESS = "success"
    CHECK_FAILED = "check failed"  # every step ran, the physics says the goal was not reached
    SKILL_FAILED = "skill failed"  # a step could not be done (unreachable, no path, grasp lost, ...)


@dataclass(frozen=True)
class StepRequest:
    """A grounded step: `pick banana` is StepRequest("pick", ("banana",))."""

    action: str
    args: tuple[str, ...]


@dataclass
class TrialResult:
    seed: int | None
    status: TrialStatus
    reason: str
    planning_ms: float
    sim_seconds: float
    wall_seconds: float
    skills: list[SkillResult] = field(default_factory=list)
    checks: list[CheckResult] = field(default_factory=list)

    @property
    def success(self) -> bool:
        return self.status is TrialStatus.SUCCESS


def spawn_options(
    specs: Sequence[ObjectSpec], checks: Sequence[Check], steps: Sequence[StepRequest] = ()
) -> dict[str, dict[str, object]]:
    poured = {str(c.params.get("object")) for c in checks if c.predicate == "poured"}
    turned = {s.args[0] for s in steps if s.action == "rotate" and s.args}
    out: dict[str, dict[str, object]] = {}
    for spec in specs:
        if spec.shape == "zone":  # the person is there: a hand held out palm up, not a painted patch
            out[spec.name] = {"receiving_hand": True}
            continue
        if spec.shape != "bottle":
            continue
        options: dict[str, object] = {}
        if spec.name in poured:
            options["content"] = CONTENT_PIECES
            options["open_bottle"] = spec.name not in turned
        if spec.name in turned:
            options["holder"] = True
        if options:
            out[spec.name] = options
    return out


def run_trial(
    specs: Sequence[ObjectSpec],
    scene: Scene,
    steps: Sequence[StepRequest],
    checks: Sequence[Check],
    *,
    planner: str = "RRTConnect",
    time_limit: float = 2.0,
    gui: bool = False,
    record: Path | None = None,
    camera: str = "side",
) -> TrialResult:
    """Run one trial in a fresh world; the seed of the scene seeds the planner too."""
    t0 = time.perf_counter()
    by_name = {s.name: s for s in specs}
    for pose in scene.objects:
        if pose.cls not in by_name:
            raise CheckError(f"the scene places {pose.cls!r} but no object spec names it")
    world = make_world(gui=gui)
    recorder = None
    try:
        options = spawn_options(specs, checks, steps)
        for pose in scene.objects:
            world.spawn(by_name[pose.cls], pose.x, pose.y, pose.theta, **options.get(pose.cls, {}))
        world.settle(0.3)
        if record is not None:
            from robot.record import Recorder

            recorder = Recorder(TOP_CAMERA if camera == "top" else SIDE_CAMERA)
            recorder.capture(world)
        start = snapshot(world)
        skills = Skills(
            world,
            planner=planner,
            time_limit=time_limit,
            seed=scene.seed,
            hook=recorder.hook if recorder else None,
        )
        done: list[SkillResult] = []
        failed: SkillResult | None = None
        for step in steps:
            result = skills.run(step.action, step.args)
            done.append(result)
            if not result.ok:
                failed = result
                break
        skills.run("idle")
        world.settle(SETTLE)
        if recorder is not None:
            recorder.capture(world)
            recorder.save(record)  # type: ignore[arg-type]
        planning = sum(r.planning_ms for r in done)
        if failed is not None:
            return TrialResult(
                scene.seed,
                TrialStatus.SKILL_FAILED,
                str(failed),
                planning,
                world.sim_seconds,
                time.perf_counter() - t0,
                done,
                [],
            )
        results = [evaluate(world, c, start) for c in checks]
        bad = [r for r in results if not r.ok]
        status = TrialStatus.CHECK_FAILED if bad else TrialStatus.SUCCESS
        reason = "; ".join(r.reason for r in (bad or results))
        return TrialResult(
            scene.seed, status, reason, planning, world.sim_seconds, time.perf_counter() - t0, done, results
        )
    finally:
        world.close()
