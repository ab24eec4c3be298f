"""Wiring for `mimic sim`: task -> object specs -> scene -> grounded steps -> trials -> report.

The catalog (kb) gives each workspace object's size, shape, colour and mass; the robot receives
them as plain `ObjectSpec` values. Trial i of `simulate(task, trials=N, seed=S)` draws its scene
from seed S + i (or uses the scene file for all trials, the planner seeded by S + i).
`ground(task, objects)` is the one place where a plan is chosen: the planner grounds the task's
demonstration on the workspace's objects (by its roles where it gives steps).
"""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from kb.errors import InputError
from mimic.config import BUNDLED_DOMAINS

if TYPE_CHECKING:
    from mimic.tasks import GroundStep, Task
    from robot.objects import ObjectSpec
    from robot.scenes import Scene
    from robot.success import Check
    from robot.trial import TrialResult

PUSH_SWEEP = 0.16  # m of free table a pushed object needs ahead of it (robot.skills pushes ~13 cm)


@dataclass
class SimReport:
    task: str
    trials: list[TrialResult] = field(default_factory=list)

    @property
    def success_rate(self) -> float:
        return sum(t.success for t in self.trials) / len(self.trials) if self.trials else 0.0

    def to_json(self) -> dict[str, Any]:
        return {
            "task": self.task,
            "trials": [
                {
                    "seed": t.seed,
                    "success": t.success,
                    "reason": t.reason,
                    "planning_ms": round(t.planning_ms, 1),
                    "sim_seconds": round(t.sim_seconds, 2),
                }
                for t in self.trials
            ],
            "success_rate": round(self.success_rate, 4),
        }


def class_of(instance: str) -> str:
    """`apple#2` is an apple."""
    return instance.split("#", 1)[0]


def object_specs(names: Sequence[str], domains: Path = BUNDLED_DOMAINS) -> list[ObjectSpec]:
    """A spec per workspace object from the catalog (`table` is the cell's own, not an object)."""
    from kb.catalog import load_catalog
    from robot.objects import ObjectSpec

    catalog = load_catalog(Path(domains) / "objects.yaml")
    specs = []
    for name in names:
        if name == "table":
            continue
        cls = catalog.classes.get(class_of(name))
        if cls is None:
            raise InputError(
                f"object {name!r} is not in the catalog {Path(domains) / 'objects.yaml'}",
                "add the class to domains/objects.yaml or use a known one",
                "M101",
            )
        specs.append(
            ObjectSpec(
                name,
                cls.shape,
                (float(cls.size[0]), float(cls.size[1]), float(cls.size[2])),
                (float(cls.colour[0]), float(cls.colour[1]), float(cls.colour[2])),
                cls.mass,
                dict(cls.extra),
            )
        )
    return specs


def ground(
    task: Task, objects: Sequence[str], domains: Path, cache_dir: Path | None = None
) -> list[GroundStep]:
    """The steps the robot runs: the planner grounds the task's demonstration on these objects, by
    the roles its steps show (the paper's P(o|a) grounding where it gives only primitives).

    Grounding reads object classes only, never positions, so one plan serves every trial of a
    workspace; a sequence that cannot become a valid plan raises NoPlanError (exit 1).
    """
    from mimic.pipeline import executable_steps, plan_task

    return executable_steps(plan_task(task, objects, domains, cache_dir=cache_dir))


def push_sweeps(steps: Sequence[GroundStep]) -> dict[str, float]:
    return {step.args[0]: PUSH_SWEEP for step in steps if step.action == "push"}


def check_seed(seed: int) -> None:
    if seed < 0:  # numpy's and OMPL's generators take unsigned seeds
        raise InputError(f"--seed must be 0 or more, got {seed}", "give a whole number >= 0", "M105")


def trial_seeds(seed: int, trials: int) -> list[int]:
    return [seed + i for i in range(trials)]


def draw_scene(
    task: Task, seed: int, specs: Sequence[ObjectSpec], steps: Sequence[GroundStep] | None = None
) -> Scene:
    """A random scene of the task's workspace (`specs`, from `object_specs`); objects that `steps`
    push get free table ahead."""
    from robot.scenes import PlacementError, random_scene

    check_seed(seed)
    sweeps = push_sweeps(steps if steps is not None else task.expected)
    try:
        return random_scene(specs, seed, sweeps=sweeps)
    except PlacementError as exc:
        raise InputError(f"task {task.name!r}: {exc}", None, "M103") from None


def check_scene_objects(task: Task, scene: Scene, where: str) -> None:
    want = {n for n in task.workspace_objects if n != "table"}
    have = set(scene.names)
    if want != have:
        missing, extra = sorted(want - have), sorted(have - want)
        parts = ([f"missing {', '.join(missing)}"] if missing else []) + (
            [f"extra {', '.join(extra)}"] if extra else []
        )
        raise InputError(
            f"{where}: the scene does not fit task {task.name!r}: {'; '.join(parts)}",
            f"place exactly: {', '.join(sorted(want))}",
            "M104",
        )


def quiet_imports() -> None:
    """Import pybullet with its build-time banner swallowed, OMPL with its logging off, and TOPP-RA
    up front (its import takes a second, which must not count as the first trial's planning time)."""
    from mimic.render import quiet_pybullet

    quiet_pybullet()
    import toppra  # noqa: F401

    from robot.quiet import quiet_ompl

    quiet_ompl()


@dataclass
class PreparedTask:
    """A task ready to run: loaded, its scene file (if any) read and checked, grounded on its objects."""

    task: Task
    specs: list[ObjectSpec]
    fixed: Scene | None  # the scene file's placement, or None: a random scene per seed
    grounded: list[GroundStep]
    checks: list[Check]

    def scene(self, seed: int) -> Scene:
        from robot.scenes import Scene

        if self.fixed is not None:
            return Scene(self.fixed.objects, seed)  # the same placement, the seed's own planner seed
        return draw_scene(self.task, seed, self.specs, self.grounded)


def prepare_task(
    task_ref: str | Path,
    scene_file: Path | None = None,
    *,
    planner: str = "RRTConnect",
    time_limit: float = 2.0,
    domains: Path = BUNDLED_DOMAINS,
    cache_dir: Path | None = None,
) -> PreparedTask:
    """What `mimic sim run` and `mimic urscript` do before any simulation: the planner options
    checked, the task loaded, its scene file read, its checks built, its steps grounded."""
    quiet_imports()
    from mimic.scenes import read_scene
    from mimic.tasks import load_task
    from robot.motion import PLANNERS
    from robot.success import PREDICATES, Check

    if not (time_limit > 0 and math.isfinite(time_limit)):
        raise InputError(f"--time-limit must be a positive number of seconds, got {time_limit}", None, "M105")
    if planner not in PLANNERS:
        raise InputError(
            f"unknown planner {planner!r}", f"choose one of: {', '.join(PLANNERS.keys())}", "M106"
        )
    task = load_task(task_ref, domains)
    for spec in task.success:
        if spec.predicate not in PREDICATES:
            raise InputError(
                f"{task.path}: unknown success predicate {spec.predicate!r}",
                f"use one of: {', '.join(PREDICATES)}",
                "M108",
            )
    specs = object_specs(task.workspace_objects, domains)
    fixed = None
    if scene_file is not None:
        fixed, _ = read_scene(scene_file, domains)  # classes and layout checked at their lines
        check_scene_objects(task, fixed, str(scene_file))
    checks = [Check(s.predicate, dict(s.params)) for s in task.success]
    objects = [o.cls for o in fixed.objects] if fixed is not None else task.workspace_objects
    grounded = ground(task, objects, domains, cache_dir)
    return PreparedTask(task, specs, fixed, grounded, checks)


def simulate(
    task_ref: str | Path,
    trials: int = 1,
    seed: int = 0,
    *,
    scene_file: Path | None = None,
    record: Path | None = None,
    camera: str = "side",
    gui: bool = False,
    planner: str = "RRTConnect",
    time_limit: float = 2.0,
    domains: Path = BUNDLED_DOMAINS,
    cache_dir: Path | None = None,
    progress: Any = None,
    progress_plan: Any = None,
) -> SimReport:
    """Run `trials` trials of a task and collect their results."""
    quiet_imports()
    from robot.record import RecordError, check_output
    from robot.trial import StepRequest, run_trial

    if trials < 1:
        raise InputError(f"--trials must be at least 1, got {trials}", None, "M105")
    check_seed(seed)
    if camera not in ("top", "side"):
        raise InputError(f"unknown camera {camera!r}", "use top or side", "M106")
    if record is not None:
        try:
            check_output(record)
        except RecordError as exc:
            raise InputError(str(exc), None, "M107") from None
    if gui and sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
        raise InputError(
            "--gui needs a display, and DISPLAY is not set", "run without --gui, or --record a video", "M109"
        )
    prep = prepare_task(
        task_ref, scene_file, planner=planner, time_limit=time_limit, domains=domains, cache_dir=cache_dir
    )
    task, specs, checks, grounded = prep.task, prep.specs, prep.checks, prep.grounded
    steps = [StepRequest(s.action, tuple(s.args)) for s in grounded]
    if progress_plan is not None:
        progress_plan(grounded)
    report = SimReport(task.name)
    for i, trial_seed in enumerate(trial_seeds(seed, trials)):
        scene = prep.scene(trial_seed)
        result = run_trial(
            specs,
            scene,
            steps,
            checks,
            planner=planner,
            time_limit=time_limit,
            gui=gui,
            record=record if i == 0 else None,
            camera=camera,
        )
        report.trials.append(result)
        if progress is not None:
            progress(i, result)
    return report
