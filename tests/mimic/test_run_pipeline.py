"""The whole pipeline in simulation (mimic.run): the robot acts on what its camera sees, the closed
loop recovers from faults the open loop does not, failures are charged to the stage that failed."""

from __future__ import annotations

import dataclasses
from typing import Any

import pytest

from mimic.config import BUNDLED_DOMAINS
from mimic.run import checks_from_plan, run_pipeline
from mimic.sense import SenseResult, make_sensor
from mimic.tasks import GroundStep, load_task
from mimic.workspace import random_workspace


def truth_doc(task_name: str) -> dict[str, Any]:
    """A perceive document that shows the task's demonstration exactly (perception taken as right)."""
    demo = load_task(task_name, BUNDLED_DOMAINS).demonstration()
    assert demo is not None
    segments = [
        {
            "primitive": a,
            "start": i,
            "end": i + 1,
            "object": (args or (None,))[0],
            "target": args[1] if len(args) > 1 else None,
        }
        for i, (a, args) in enumerate(demo.steps)
    ]
    return {"key_primitives": [s["primitive"] for s in segments], "segments": segments}


class AcrossSensor:
    """The learned sensor, but `name` is reported 5 cm across its long axis from where it is seen."""

    def __init__(self, name: str) -> None:
        self.inner = make_sensor("learned")
        self.name = name

    def sense_array(self, image: Any, where: str = "<image>") -> SenseResult:
        import math

        result = self.inner.sense_array(image, where)
        for o in result.objects:
            if o.cls == self.name and o.theta is not None:
                o.x -= 0.05 * math.sin(o.theta)
                o.y += 0.05 * math.cos(o.theta)
        return result


class BlindSensor:
    def __init__(self) -> None:
        self.inner = make_sensor("learned")

    def sense_array(self, image: Any, where: str = "<image>") -> SenseResult:
        return dataclasses.replace(self.inner.sense_array(image, where), objects=[])


def test_pick_place_done_through_the_camera() -> None:
    task = load_task("pick-place", BUNDLED_DOMAINS)
    result = run_pipeline(truth_doc("pick-place"), task=task, seed=0)
    assert result.success, result.reason
    assert result.cause is None
    seen = {o["class"] for o in result.sensed["objects"]}
    assert seen == {"banana", "plastic-box"}
    assert [(s.action, s.args) for s in result.steps] == [
        ("pick", ("banana",)),
        ("place", ("banana", "plastic-box")),
    ]
    assert result.stages["sensing"] > 0 and result.stages["execution"] > 0
    doc = result.to_json()
    assert set(doc) >= {"demo", "sensed", "plan", "steps", "success", "reason"}
    assert doc["checks"][0]["predicate"] == "inside" and doc["checks"][0]["ok"]


def test_the_robot_grasps_where_the_camera_says_not_where_the_object_is() -> None:
    # The camera reports the banana 5 cm off across its axis (seed 0 lies it along y): the open loop
    # closes the fingers on nothing there, which it could not if it read the simulator's poses.
    task = load_task("pick-place", BUNDLED_DOMAINS)
    shifted = run_pipeline(
        truth_doc("pick-place"),
        task=task,
        seed=0,
        closed_loop=False,
        sensor=AcrossSensor("banana"),  # type: ignore[arg-type]
    )
    assert not shifted.success
    assert shifted.cause == "grasp"
    assert "closed on nothing" in shifted.reason


def test_nothing_seen_is_a_detection_failure() -> None:
    task = load_task("pick-place", BUNDLED_DOMAINS)
    result = run_pipeline(truth_doc("pick-place"), task=task, seed=0, sensor=BlindSensor())  # type: ignore[arg-type]
    assert not result.success
    assert result.cause == "detection"
    assert result.steps == []


def test_wrong_primitives_are_charged_to_recognition() -> None:
    task = load_task("pick-place", BUNDLED_DOMAINS)
    doc = {"key_primitives": ["idle", "move", "push"], "segments": []}
    result = run_pipeline(doc, task=task, seed=0)
    assert not result.success
    assert result.cause == "recognition"


def test_a_bad_fault_name_is_refused() -> None:
    from kb.errors import InputError

    with pytest.raises(InputError, match="unknown fault"):
        run_pipeline(truth_doc("pick-place"), task=load_task("pick-place", BUNDLED_DOMAINS), fault="quake")


@pytest.mark.slow
@pytest.mark.parametrize("fault", ["nudge", "slip"])
def test_the_closed_loop_recovers_where_the_open_loop_fails(fault: str) -> None:
    task = load_task("pick-place", BUNDLED_DOMAINS)
    opened = run_pipeline(truth_doc("pick-place"), task=task, seed=0, fault=fault, closed_loop=False)
    closed = run_pipeline(truth_doc("pick-place"), task=task, seed=0, fault=fault, closed_loop=True)
    assert not opened.success
    assert opened.cause == "grasp"
    assert closed.success, closed.reason
    assert sum(s.replans for s in closed.steps) >= 1
    assert any(e.startswith("replan") for e in closed.events)


def test_checks_follow_from_the_plan_without_a_task() -> None:
    from mimic.simulate import object_specs

    specs = object_specs(["tomato", "paper-box", "human-hand", "blue-bottle"])
    steps = [
        GroundStep("rotate", ("blue-bottle",)),
        GroundStep("pick", ("tomato",)),
        GroundStep("place", ("tomato", "paper-box")),
        GroundStep("pick", ("paper-box",)),
        GroundStep("place", ("paper-box", "human-hand")),
    ]
    got = [(c.predicate, dict(c.params)) for c in checks_from_plan(steps, specs)]
    assert ("cap-off", {"object": "blue-bottle", "min_distance": 0.03}) in got
    assert ("inside", {"object": "tomato", "container": "paper-box"}) in got
    assert ("resting-on", {"object": "paper-box", "support": "human-hand"}) in got


def test_a_random_workspace_shows_none_of_the_demonstrations_objects() -> None:
    doc = truth_doc("pick-place")  # an apple onto a plate
    seen = set()
    for seed in range(12):
        objs = random_workspace(doc, seed)
        assert len(objs) == 2
        assert not {"apple", "plate"} & set(objs)
        seen.add(tuple(objs))
        assert random_workspace(doc, seed) == objs  # the seed decides
    assert len(seen) > 3


def test_a_random_workspace_without_roles_follows_the_primitives() -> None:
    from kb.catalog import load_catalog

    catalog = load_catalog(BUNDLED_DOMAINS / "objects.yaml")
    objs = random_workspace({"key_primitives": ["idle", "move", "pick", "move", "tilt"], "segments": []}, 3)
    kinds = {catalog.classes[o].pourable for o in objs}
    assert kinds == {True, False}  # a bottle and something to pour into


class PhantomSensor:
    """The learned sensor plus a confident grape far off the table (a false detection at the edge)."""

    def __init__(self) -> None:
        self.inner = make_sensor("learned")

    def sense_array(self, image: Any, where: str = "<image>") -> SenseResult:
        import numpy as np

        from mimic.sense import SensedObject

        result = self.inner.sense_array(image, where)
        mask = np.zeros((2, 2), bool)
        result.objects.append(SensedObject("grape", "grape", 0.40, -1.29, None, 0.93, (5.0, 590.0), mask))
        return result


def test_a_detection_off_the_table_is_ignored_and_said() -> None:
    task = load_task("pick-place", BUNDLED_DOMAINS)
    result = run_pipeline(truth_doc("pick-place"), task=task, seed=0, sensor=PhantomSensor())  # type: ignore[arg-type]
    assert result.success, result.reason
    said = [e for e in result.events if e.startswith("ignored a grape detection")]
    assert said and "off the table" in said[0]
    assert all("grape" not in " ".join(s.args) for s in result.steps)


def test_the_real_run_refuses_a_plan_that_leaves_out_what_the_person_did() -> None:
    # Without the video's roles (the paper's grounding), a workspace of a banana alone plans to
    # pick(banana) and drop the place: it would "succeed" by doing half the demonstration. It is
    # refused before the arm is touched.
    import numpy as np

    from mimic.run import run_real
    from mimic.sense import SensedObject

    class BananaOnly:
        def sense_array(self, image: Any, where: str = "<image>") -> SenseResult:
            mask = np.zeros((2, 2), bool)
            banana = SensedObject("banana", "banana", 0.45, 0.1, 0.3, 0.95, (300.0, 300.0), mask)
            return SenseResult(where, "test", [banana])

    class Untouchable:
        def __getattr__(self, name: str) -> Any:
            raise AssertionError(f"the arm was used ({name}) for a refused plan")

    image = np.zeros((600, 600, 3), np.uint8)
    doc = {"key_primitives": truth_doc("pick-place")["key_primitives"], "segments": []}
    result = run_real(doc, image, Untouchable(), sensor=BananaOnly())  # type: ignore[arg-type]
    assert not result.success
    assert result.cause == "grounding"
    assert "what the demonstration showed" in result.reason and result.steps == []
