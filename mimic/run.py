"""The whole pipeline in simulation: a demonstration video in, the task done (or not, and why) out.

    perceive the video → key primitives (and the objects they acted on, where perception can tell)
    look: fold the arm away, take the top camera's image of the real cell, sense it (the learned
          segmenter, PCA pose, the calibration): objects seen with classes and poses
    ground the demonstration on the objects seen (by its roles where the video gives them, else the
          paper's P(o|a)), a plan with preconditions
    act: build the robot's model of the cell from what it saw (robot.sensed_cell), then step by step
          plan and play the motions; closed loop: after a step whose effect a camera can see, look
          again, update the model, and check the effect in the image; when a step fails or its
          effect does not hold, recover (release, look, retry the grasp) a bounded number of times
    judge: success is read from the real cell's physics by the task's checks (or, without a task,
          by checks that follow from the plan's effects)

The robot never reads the real cell's poses: only the camera image crosses from it to the robot.
The person's hand is part of the cell, as the table is: its place is known, not sensed.

`run_pipeline` returns a `RunResult` whose `to_json()` is DESIGN.md's `mimic run` document; its
`cause` names the stage that failed in the paper's terms (FAILURE_CAUSES), `stages` the seconds
each stage took, `events` the explanation, in order.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from mimic.config import BUNDLED_DOMAINS
from mimic.simulate import class_of, object_specs, quiet_imports

if TYPE_CHECKING:
    import numpy as np

    from mimic.perceive import PerceiveResult
    from mimic.sense import SenseResult, Sensor
    from mimic.tasks import GroundStep, Task
    from planner.plan import Plan
    from robot.objects import ObjectSpec
    from robot.scenes import ObjectPose, Scene
    from robot.sensed_cell import SensedCell
    from robot.skills import SkillResult
    from robot.success import Check

FAILURE_CAUSES = ("recognition", "detection", "grounding", "motion", "grasp", "pour", "other")
STAGES = ("perception", "sensing", "grounding", "planning", "execution")
FAULTS = ("nudge", "slip")
MIN_SCORE = 0.4  # a detection below this is not an object (the segmenter's false ones score 0.3-0.4)
NUDGE = 0.045  # m the `nudge` fault slides the first object picked across its axis, after sensing
MAX_REPLANS = 3  # recoveries per run
PUSHED_AT_LEAST = 0.05  # m a pushed object must be seen to have moved

# What a failed skill says about the stage that failed.
_SKILL_CAUSE = {
    "unreachable": "motion",
    "in collision": "motion",
    "no path": "motion",
    "timeout": "motion",
    "blocked": "motion",
    "grasp failed": "grasp",
    "grasp lost": "grasp",
    "bad request": "other",
}


@dataclass
class StepOutcome:
    action: str
    args: tuple[str, ...]
    ok: bool = False
    reason: str = ""
    replans: int = 0
    planning_ms: float = 0.0
    sim_seconds: float = 0.0

    def to_json(self) -> dict[str, Any]:
        return {
            "action": self.action,
            "args": list(self.args),
            "ok": self.ok,
            "reason": self.reason,
            "replans": self.replans,
        }

    @property
    def label(self) -> str:
        return f"{self.action}({', '.join(self.args)})"


@dataclass
class RunResult:
    demo: dict[str, Any]
    sensed: dict[str, Any] = field(default_factory=dict)
    plan: dict[str, Any] = field(default_factory=dict)
    steps: list[StepOutcome] = field(default_factory=list)
    success: bool = False
    reason: str = ""
    cause: str | None = None
    stages: dict[str, float] = field(default_factory=lambda: dict.fromkeys(STAGES, 0.0))
    events: list[str] = field(default_factory=list)
    checks: list[dict[str, Any]] = field(default_factory=list)
    sim_seconds: float = 0.0
    seed: int | None = None
    workspace: list[str] = field(default_factory=list)
    # For the report's figure: the first image the robot sensed and what it saw in it.
    image: np.ndarray | None = field(default=None, repr=False)
    seen: SenseResult | None = field(default=None, repr=False)

    def to_json(self) -> dict[str, Any]:
        return {
            "demo": self.demo,
            "sensed": self.sensed,
            "plan": self.plan,
            "steps": [s.to_json() for s in self.steps],
            "success": self.success,
            "reason": self.reason,
            "cause": self.cause,
            "checks": self.checks,
            "stages": {k: round(v, 3) for k, v in self.stages.items()},
            "sim_seconds": round(self.sim_seconds, 2),
            "seed": self.seed,
            "workspace": self.workspace,
            "events": self.events,
        }

    def fail(self, cause: str, reason: str) -> RunResult:
        self.success, self.cause, self.reason = False, cause, reason
        self.events.append(f"stopped: {reason} (cause: {cause})")
        return self


# --- perception ----------------------------------------------------------------------------------------


def perceive_demo(video: Path, model: Path | None = None) -> PerceiveResult:
    """The demonstration's key primitives (and roles, where perception tells them) from a video."""
    from mimic.perceive import perceive

    return perceive(Path(video), model)


def demonstration_of(demo_doc: dict[str, Any]) -> Any:
    """The role demonstration a perceive document shows, or None when some acting step's objects
    are unknown (then the paper's grounding of the key primitives)."""
    from mimic.pipeline import demonstration_from_segments

    return demonstration_from_segments(demo_doc.get("segments", []))


# --- the workspace -------------------------------------------------------------------------------------


def setup_options(
    specs: Sequence[ObjectSpec], checks: Sequence[Check], steps: Sequence[tuple[str, tuple[str, ...]]]
) -> dict[str, dict[str, object]]:
    """How the real cell is set up for the task (a bottle to unscrew stands capped in its holder,
    one to pour from holds content): robot.trial's rules, from the task's own steps."""
    from robot.trial import StepRequest, spawn_options

    return spawn_options(specs, checks, [StepRequest(a, tuple(args)) for a, args in steps])


def checks_from_plan(steps: Sequence[GroundStep], specs: Sequence[ObjectSpec]) -> list[Check]:
    """Without a task file, success is what the plan's acting steps set out to do."""
    from robot.success import Check

    shapes = {s.name: s.shape for s in specs}
    checks: list[Check] = []
    last: dict[str, Check] = {}
    for step in steps:
        a, args = step.action, step.args
        if a == "place" and args[1] != "table":
            dest = args[1]
            pred = "resting-on" if shapes.get(dest) == "zone" else "inside"
            key = "support" if pred == "resting-on" else "container"
            last[args[0]] = Check(pred, {"object": args[0], key: dest})
        elif a == "push":
            last[args[0]] = Check("pushed", {"object": args[0], "min_distance": 0.08})
        elif a == "tilt":
            checks.append(Check("poured", {"object": args[0], "container": args[1], "min_fraction": 0.75}))
        elif a == "rotate":
            checks.append(Check("cap-off", {"object": args[0], "min_distance": 0.03}))
    return checks + list(last.values())


# --- sensing -------------------------------------------------------------------------------------------


def seen_objects(result: SenseResult) -> list[Any]:
    """The detections the robot takes for objects: scored high enough, their centre on the table."""
    return [o for o in result.objects if not _doubt(o)]


def ignored_objects(result: SenseResult) -> list[tuple[Any, str]]:
    """The detections left out, each with why (for the explanation)."""
    return [(o, why) for o in result.objects if (why := _doubt(o))]


def _log_ignored(result: SenseResult, log: Callable[[str], None]) -> None:
    for o, why in ignored_objects(result):
        log(f"ignored a {o.cls} detection: {why}")


def _doubt(o: Any) -> str:
    from robot.world import TABLE_CENTRE, TABLE_SIZE

    if class_of(o.cls) == "human-hand":
        return "the person's hand is a fixture of the cell: its place is known (fixtures)"
    if o.score < MIN_SCORE:
        return f"score {o.score:.2f} below {MIN_SCORE}"
    # A centre off the table top is no object the arm could act on: a false detection at the image's
    # edge, or a perspective correction gone wrong.
    if abs(o.x - TABLE_CENTRE[0]) > TABLE_SIZE[0] / 2 or abs(o.y - TABLE_CENTRE[1]) > TABLE_SIZE[1] / 2:
        return f"at ({o.x:.3f}, {o.y:.3f}) m, off the table"
    return ""


def fixtures(workspace: Sequence[str]) -> list[ObjectPose]:
    """The parts of the cell the robot knows without looking: the person's hand at its place."""
    from robot.scenes import HAND_ZONE_CENTRE, ObjectPose

    return [ObjectPose(n, *HAND_ZONE_CENTRE, 0.0) for n in workspace if class_of(n) == "human-hand"]


def poses_of(result: SenseResult) -> list[ObjectPose]:
    from robot.scenes import ObjectPose

    return [ObjectPose(o.instance, o.x, o.y, o.yaw) for o in seen_objects(result)]


# --- the run -------------------------------------------------------------------------------------------


@dataclass
class _Run:
    """One run's state: the cell, the sensor, the result being written."""

    cell: SensedCell
    sensor: Sensor
    result: RunResult
    seen: dict[str, ObjectPose] = field(default_factory=dict)
    note: Callable[[str], None] | None = None
    # What went wrong upstream, known only with a task (the truth it carries): a failure downstream
    # is charged to the first stage that was already wrong.
    recognised: bool = True
    detected: bool = True
    grounded: bool = True

    def blame(self, cause: str) -> str:
        if not self.recognised:
            return "recognition"
        if not self.detected:
            return "detection"
        if not self.grounded:
            return "grounding"
        return cause

    def log(self, text: str) -> None:
        self.result.events.append(text)
        if self.note is not None:
            self.note(text)

    def look(self, why: str) -> bool:
        """Fold the arm away, sense, update the model; False when the arm could not look."""
        if self.cell.skills is not None:
            folded = self.cell.look()
            if folded is None:
                return False
            if not folded.ok:
                self.log(f"look ({why}): could not fold the arm out of view: {folded.cause}")
                return False
        t0 = time.perf_counter()
        sensed = self.sensor.sense_array(self.cell.image(), "top camera")
        self.result.stages["sensing"] += time.perf_counter() - t0
        poses = poses_of(sensed)
        self.seen = {p.cls: p for p in poses}
        if self.result.image is None:
            self.result.image, self.result.seen = self.cell.image(), sensed
        if self.cell.model is not None:
            for line in self.cell.update_model(poses):
                self.log(f"look ({why}): {line}")
        return True


def _effect_seen(
    run: _Run, step: GroundStep, before: dict[str, ObjectPose], specs: dict[str, Any]
) -> tuple[str, str]:
    """(what the camera shows instead of the step's effect, '' when it shows the effect; a note)."""
    a, args = step.action, step.args
    obj = run.seen.get(args[0]) if args else None
    if a == "place":
        dest = args[1]
        if dest == "table" or class_of(dest) == "human-hand":
            # on the table it is seen where it was set; on the hand the final check reads the physics
            return ("", "") if obj is not None or dest != "table" else (f"{args[0]} is not seen", "")
        box = run.seen.get(dest)
        if box is None:
            return f"{dest} is not seen", ""
        if obj is None:  # not on the table anywhere: inside, below the walls the camera looks over
            return "", f"{args[0]} is not seen on the table: inside {dest}, below its walls"
        c, s = math.cos(box.theta), math.sin(box.theta)
        dx, dy = obj.x - box.x, obj.y - box.y
        lx, ly = c * dx + s * dy, -s * dx + c * dy
        size = specs[dest].size
        if abs(lx) > size[0] / 2 or abs(ly) > size[1] / 2:
            return f"{args[0]} at ({obj.x:.3f}, {obj.y:.3f}), outside {dest}", ""
        return "", f"{args[0]} is seen inside {dest}"
    if a == "push":
        was = before.get(args[0])
        if obj is None or was is None:
            return f"{args[0]} is not seen", ""
        moved = math.hypot(obj.x - was.x, obj.y - was.y)
        if moved < PUSHED_AT_LEAST:
            return f"{args[0]} moved only {moved * 100:.1f} cm", ""
        return "", f"{args[0]} is seen {moved * 100:.1f} cm from where it was"
    return "", ""


def _cause_of_skill(result: SkillResult) -> str:
    return _SKILL_CAUSE.get(result.status.value, "other")


def run_pipeline(
    demo: PerceiveResult | dict[str, Any],
    *,
    task: Task | None = None,
    workspace: Sequence[str] | None = None,
    scene: Scene | None = None,
    seed: int = 0,
    closed_loop: bool = True,
    max_replans: int = MAX_REPLANS,
    fault: str | None = None,
    record: Path | None = None,
    detector: str = "learned",
    sensor: Sensor | None = None,
    planner: str = "RRTConnect",
    time_limit: float = 2.0,
    domains: Path = BUNDLED_DOMAINS,
    cache_dir: Path | None = None,
    progress: Callable[[str], None] | None = None,
) -> RunResult:
    """Run a perceived demonstration on a workspace in simulation, through sensing, closed loop."""
    quiet_imports()
    from kb.errors import InputError
    from mimic.sense import make_sensor
    from robot.scenes import random_scene
    from robot.sensed_cell import SensedCell
    from robot.success import Check

    if fault is not None and fault not in FAULTS:
        raise InputError(f"unknown fault {fault!r}", f"use one of: {', '.join(FAULTS)}", "R101")
    doc = demo if isinstance(demo, dict) else demo.to_json()
    primitives = list(doc.get("key_primitives", []))
    result = RunResult(doc, seed=seed)
    # The workspace: the task's objects, or the scene's, or those given.
    if workspace is None:
        if task is not None:
            workspace = task.workspace_objects
        elif scene is not None:
            workspace = scene.names
        else:
            raise InputError("no workspace: give a task, a scene or the objects", None, "R102")
    workspace = list(workspace)
    result.workspace = workspace
    specs = object_specs(workspace, domains)
    if scene is None:
        sweeps = {s.name: 0.16 for s in specs} if "push" in primitives else {}
        scene = random_scene(specs, seed, sweeps=sweeps)
    # The real cell's setup follows the task (its checks and its expected steps); without a task,
    # the demonstration's primitives say what the bottles are for.
    if task is not None:
        truth_checks = [Check(s.predicate, dict(s.params)) for s in task.success]
        setup_steps = [(s.action, tuple(s.args)) for s in task.expected]
    else:
        bottles = [s.name for s in specs if s.shape == "bottle"]
        truth_checks = [Check("poured", {"object": b}) for b in bottles if "tilt" in primitives]
        setup_steps = [("rotate", (b,)) for b in bottles if "rotate" in primitives]
    options = setup_options(specs, truth_checks, setup_steps)
    cell = SensedCell(specs, scene, options, planner=planner, time_limit=time_limit, record=record)
    run = _Run(cell, sensor or make_sensor(detector, domains=domains), result, note=progress)
    try:
        return _execute(
            run,
            task,
            workspace,
            specs,
            options,
            primitives,
            truth_checks,
            closed_loop,
            max_replans,
            fault,
            domains,
            cache_dir,
        )
    finally:
        result.sim_seconds = cell.sim_seconds
        cell.close()


def _execute(
    run: _Run,
    task: Task | None,
    workspace: list[str],
    specs: list[ObjectSpec],
    options: dict[str, dict[str, object]],
    primitives: list[str],
    truth_checks: list[Check],
    closed_loop: bool,
    max_replans: int,
    fault: str | None,
    domains: Path,
    cache_dir: Path | None,
) -> RunResult:
    result, cell = run.result, run.cell
    run.recognised = recognised = task is None or primitives == task.primitives
    if not recognised:
        expected = ", ".join(task.primitives)  # type: ignore[union-attr]
        run.log(f"perception: key primitives {', '.join(primitives)} differ from the task's {expected}")
    # Look at the workspace.
    run.look("the workspace")
    assert run.result.seen is not None
    result.sensed = run.result.seen.to_json()
    seen = list(run.seen.values())
    for o in seen_objects(run.result.seen):
        theta = "no axis" if o.theta is None else f"θ {o.theta:+.2f} rad"
        run.log(f"sensed {o.instance} at ({o.x:.3f}, {o.y:.3f}) m, {theta}, score {o.score:.2f}")
    _log_ignored(run.result.seen, run.log)
    known = fixtures(workspace)
    objects = [p.cls for p in seen] + [p.cls for p in known]
    want = sorted(class_of(n) for n in workspace)
    got = sorted(class_of(n) for n in objects)
    run.detected = detected = want == got
    if not detected:
        run.log(f"sensing: saw {', '.join(got) or 'nothing'}; the workspace holds {', '.join(want)}")
    if not seen:
        return result.fail("detection", "nothing was seen on the table")
    # Ground the demonstration on what was seen.
    steps = ground_seen(result, objects, domains, cache_dir, run.blame, run.log)
    if steps is None:
        return result
    if task is not None and not _matches_expected(steps, task):
        run.grounded = False
        run.log(
            "grounding: the plan differs from what the task expects: "
            + ", ".join(str(s) for s in task.expected)
        )
    checks = truth_checks if task is not None else checks_from_plan(steps, specs)
    # The robot's model of the cell, from what it saw.
    seen_specs = object_specs([p.cls for p in seen] + [p.cls for p in known], domains)
    by_class = {class_of(n): opts for n, opts in options.items()}
    model_options = {s.name: by_class.get(class_of(s.name), {}) for s in seen_specs}
    cell.build_model(seen_specs, seen + known, model_options)
    spec_of = {s.name: s for s in seen_specs}
    replans = 0
    queue = list(steps)
    picked_once = False
    dropped = False
    i = 0
    while i < len(queue):
        step = queue[i]
        outcome = StepOutcome(step.action, tuple(step.args))
        # Faults, in the real cell only.
        if fault == "nudge" and step.action == "pick" and not picked_once:
            cell.nudge(class_of(step.args[0]), NUDGE)
            run.log(f"fault: {step.args[0]} nudged {NUDGE * 100:.1f} cm after it was seen")
        if fault == "slip" and not dropped and step.action in ("place", "tilt") and cell.holding():
            cell.drop_held(class_of(step.args[0]))
            dropped = True
            run.log(f"fault: {step.args[0]} slipped out of the fingers")
        picked_once = picked_once or step.action == "pick"
        before = dict(run.seen)
        t0 = time.perf_counter()
        done = cell.run(step.action, step.args)
        result.stages["execution"] += time.perf_counter() - t0 - done.planning_ms / 1000.0
        outcome.planning_ms, outcome.sim_seconds = done.planning_ms, done.sim_seconds
        result.stages["planning"] += done.planning_ms / 1000.0
        failure = "" if done.ok else str(done)
        cause = "" if done.ok else _cause_of_skill(done)
        if done.ok and closed_loop and cell.holding() is None and step.action in ("place", "push", "rotate"):
            if run.look(f"after {outcome.label}"):
                missing, note = _effect_seen(run, step, before, spec_of)
                if missing:
                    failure, cause = f"{outcome.label} done, but the camera shows {missing}", "grasp"
                else:
                    run.log(f"look after {outcome.label}: {note or 'as planned'}")
        run.log(
            f"{outcome.label}: {'ok' if not failure else failure} "
            f"({done.motions} motions, planning {done.planning_ms:.0f} ms, {done.sim_seconds:.1f} s)"
        )
        if not failure:
            outcome.ok, outcome.reason = True, "ok"
            result.steps.append(outcome)
            i += 1
            continue
        outcome.reason = failure
        retry = _recovery(step, done, cell.holding()) if closed_loop and replans < max_replans else None
        if retry is None:
            result.steps.append(outcome)
            return _judge(run, checks, result.fail(run.blame(cause), failure), False)
        replans += 1
        outcome.replans = replans
        result.steps.append(outcome)
        if cell.holding() is None or done.status.value in ("grasp failed", "grasp lost"):
            cell.release()
        run.look(f"replan {replans} after {outcome.label}")
        run.log(
            f"replan {replans}/{max_replans}: " + ", ".join(f"{s.action}({', '.join(s.args)})" for s in retry)
        )
        queue[i : i + 1] = retry
    return _judge(run, checks, result, True)


def _recovery(step: GroundStep, done: SkillResult, holding: str | None) -> list[GroundStep] | None:
    """The steps that try `step` again from what the camera will show: a lost object is picked
    again before its place; a failed grasp or motion is tried once more."""
    from mimic.tasks import GroundStep

    status = done.status.value
    if status == "bad request":
        return None
    obj = step.args[0] if step.args else None
    if step.action in ("place", "tilt") and status in ("grasp lost", "grasp failed") and obj:
        return [GroundStep("pick", (obj,)), step]
    if step.action in ("place", "push") and done.ok and obj:  # done, but not where it should be
        return [GroundStep("pick", (obj,)), step] if step.action == "place" else [step]
    return [step]


def _judge(run: _Run, checks: list[Check], result: RunResult, ran_all: bool) -> RunResult:
    """The real cell's physics says whether the task was done."""
    results = run.cell.finish(checks)
    result.checks = [
        {"predicate": r.check.predicate, "params": dict(r.check.params), "ok": r.ok, "reason": r.reason}
        for r in results
    ]
    for r in results:
        run.log(f"check {r.check.predicate}: {'ok' if r.ok else 'FAILED'}: {r.reason}")
    if not ran_all:
        return result
    bad = [r for r in results if not r.ok]
    if not bad:
        result.success, result.cause = True, None
        result.reason = "; ".join(r.reason for r in results) or "every step done"
        run.log("success: every check holds in the physics")
        return result
    cause = "pour" if any(r.check.predicate == "poured" for r in bad) else "grasp"
    return result.fail(run.blame(cause), "; ".join(r.reason for r in bad))


def _matches_expected(steps: Sequence[GroundStep], task: Task) -> bool:
    def classes(seq: Sequence[GroundStep]) -> list[tuple[str, tuple[str, ...]]]:
        return [(s.action, tuple(class_of(a) for a in s.args)) for s in seq]

    return sorted(classes(steps)) == sorted(classes(task.expected))


def ground_seen(
    result: RunResult,
    objects: list[str],
    domains: Path,
    cache_dir: Path | None,
    blame: Callable[[str], str],
    log: Callable[[str], None],
) -> list[GroundStep] | None:
    """Ground the demonstration (result.demo) on the objects seen: the steps to run, or None with
    the failure written into `result`. A plan that leaves out what the person did is refused: it
    would succeed by doing less than the demonstration showed."""
    from mimic.pipeline import executable_steps
    from planner.explain import plan_json

    t0 = time.perf_counter()
    try:
        plan = plan_demonstration(result.demo, objects, domains, cache_dir)
    except Exception as exc:  # an input error of the planner is a grounding failure of this run
        result.fail(blame("grounding"), f"no plan: {exc}")
        return None
    finally:
        result.stages["grounding"] += time.perf_counter() - t0
    result.plan = plan_json(plan)
    log(
        f"grounding ({result.plan.get('grounding', 'paper')}): "
        + ", ".join(
            f"{s.action}({', '.join(s.args)})" for s in plan.steps if s.action not in ("idle", "move")
        )
    )
    if not plan.valid:
        result.fail(blame("grounding"), "no valid plan: " + "; ".join(plan.errors))
        return None
    left_out = [
        r
        for r in plan.repairs
        if r.startswith("dropped") and not r.startswith(("dropped idle", "dropped move"))
    ]
    if left_out:
        result.fail(
            blame("grounding"),
            f"no plan does what the demonstration showed on {', '.join(objects)}: " + "; ".join(left_out),
        )
        return None
    return executable_steps(plan)


def plan_demonstration(
    demo_doc: dict[str, Any], objects: list[str], domains: Path, cache_dir: Path | None
) -> Plan:
    """Ground a perceive document by its roles where the video gives them, else its key primitives
    by P(o|a)."""
    from kb.api import KnowledgeBase
    from mimic.pipeline import plan_primitives
    from planner.domain import load_domain
    from planner.role_plan import make_role_plan

    demonstration = demonstration_of(demo_doc)
    if demonstration is None:
        primitives = list(demo_doc.get("key_primitives", []))
        return plan_primitives(primitives, objects, domains, cache_dir=cache_dir)
    domain = load_domain(Path(domains) / "manipulation.pddl")
    kb = KnowledgeBase.load(Path(domains), None, cache_dir)
    return make_role_plan(demonstration, objects, kb, domain)


# --- the real arm --------------------------------------------------------------------------------------


def run_real(
    demo: PerceiveResult | dict[str, Any],
    image: np.ndarray,
    executor: Any,
    *,
    image_name: str = "<image>",
    sensor: Sensor | None = None,
    confirm: Callable[[str], bool] | None = None,
    planner: str = "RRTConnect",
    time_limit: float = 2.0,
    domains: Path = BUNDLED_DOMAINS,
    cache_dir: Path | None = None,
    progress: Callable[[str], None] | None = None,
) -> RunResult:
    """The same pipeline on the real UR5 (`executor`, a robot.skills.ur_executor.URExecutor): the
    workspace sensed in one camera image, the model built from it, every motion planned in the model
    and sent to the arm as a checked program. With one image there is no second look: the run is
    open loop and says so; `confirm(step)` (from --confirm) may stop it before any step."""
    quiet_imports()
    from mimic.sense import make_sensor
    from robot.sensed_cell import RealCell

    doc = demo if isinstance(demo, dict) else demo.to_json()
    result = RunResult(doc)
    note = progress or (lambda _line: None)

    def log(text: str) -> None:
        result.events.append(text)
        note(text)

    t0 = time.perf_counter()
    sensed = (sensor or make_sensor("learned", domains=domains)).sense_array(image, image_name)
    result.stages["sensing"] = time.perf_counter() - t0
    result.sensed, result.image, result.seen = sensed.to_json(), image, sensed
    seen = poses_of(sensed)
    for o in seen_objects(sensed):
        log(f"sensed {o.instance} at ({o.x:.3f}, {o.y:.3f}) m, score {o.score:.2f}")
    _log_ignored(sensed, log)
    if not seen:
        return result.fail("detection", f"nothing was seen in {image_name}")
    named = {n for seg in doc.get("segments", []) for n in (seg.get("object"), seg.get("target"))}
    known = fixtures(["human-hand"] if "human-hand" in named else [])
    objects = [p.cls for p in seen] + [p.cls for p in known]
    steps = ground_seen(result, objects, domains, cache_dir, lambda cause: cause, log)
    if steps is None:
        return result
    cell = RealCell(executor, planner, time_limit, 0)
    try:
        cell.build_model(object_specs(objects, domains), seen + known, {})
        log("one image: open loop (a second look needs a camera the robot can read, e.g. a RealSense)")
        for step in steps:
            outcome = StepOutcome(step.action, tuple(step.args))
            if confirm is not None and not confirm(outcome.label):
                outcome.reason = "not confirmed"
                result.steps.append(outcome)
                return result.fail("other", f"stopped before {outcome.label}: not confirmed")
            t0 = time.perf_counter()
            done = cell.run(step.action, step.args)
            result.stages["planning"] += done.planning_ms / 1000.0
            result.stages["execution"] += time.perf_counter() - t0 - done.planning_ms / 1000.0
            outcome.ok, outcome.reason = done.ok, "ok" if done.ok else str(done)
            result.steps.append(outcome)
            log(f"{outcome.label}: {outcome.reason} ({done.motions} motions sent)")
            if not done.ok:
                return result.fail(_cause_of_skill(done), str(done))
    finally:
        cell.close()
    result.success = True
    result.reason = "every step ran on the arm; with one image the effects are for the person to check"
    return result
