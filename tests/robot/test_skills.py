"""Skills on the simulated cell: each primitive does its job, each failure names its cause."""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np
import pybullet as p
import pytest
from cell_specs import BANANA, BOTTLE, BOX, CROISSANT, HAND, PAPER_BOX

from robot.objects import CAP_FREE_TURNS, ObjectSpec, cap_angle
from robot.scenes import ObjectPose
from robot.skills import Skills, SkillStatus
from robot.world import World, make_world


@pytest.fixture
def world() -> Iterator[World]:
    w = make_world()
    yield w
    w.close()


def _skills(world: World, *placed: tuple[ObjectSpec, float, float, float], **kw: object) -> Skills:
    for spec, x, y, theta in placed:
        world.spawn(spec, x, y, theta, **kw.get(spec.name, {}))  # type: ignore[arg-type]
    world.settle(0.2)
    return Skills(world, seed=0)


def test_pick_then_place_puts_the_banana_in_the_box(world: World) -> None:
    skills = _skills(world, (BOX, 0.55, 0.12, 0.4), (BANANA, 0.42, -0.12, -0.8))
    pick = skills.run("pick", ["banana"])
    assert pick.ok, str(pick)
    assert skills.held is not None and skills.held.name == "banana"
    assert world.pose("banana")[0][2] > 0.08  # lifted, held by friction only
    place = skills.run("place", ["banana", "plastic-box"])
    assert place.ok, str(place)
    world.settle(0.5)
    pos, yaw = world.pose("banana")
    assert math.hypot(pos[0] - 0.55, pos[1] - 0.12) < 0.03
    assert abs(math.sin(yaw - 0.4)) < 0.2  # the long axis turned along the box
    assert place.planning_ms > 0 and place.sim_seconds > 1


def test_an_empty_hand_goes_back_to_the_home_branch(world: World) -> None:
    # From a wrist flipped over, the nearest solution above the banana keeps the flip; an empty hand
    # takes the home branch instead, so that what it picks is carried on that branch.
    from robot.arm import HOME_Q, set_arm_config
    from robot.kinematics import branch, fk, ik
    from robot.scenes import top_grasp_tcp

    skills = _skills(world, (BANANA, 0.45, 0.1, 0.3))
    home = branch(HOME_Q)
    flipped = next(q for q in ik(fk(HOME_Q)) if branch(q) == (home[0], home[1], not home[2]))
    set_arm_config(world.arm, flipped)
    above = top_grasp_tcp(0.45, 0.1, 0.2, 0.3)
    assert branch(skills.planner(skills.checker()).goals(above, flipped)[0]) != home  # nearest: flipped
    skills.go_to([above], skills.checker(), "above the banana")
    assert branch(skills.joints()) == home
    np.testing.assert_allclose(skills.tcp()[:3, 3], above[:3, 3], atol=0.002)


def test_opening_the_hand_finds_its_contacts_afresh(world: World) -> None:
    # Bullet keeps a pair's contact points, normals and all, from step to step: kept from a pour,
    # some held a let-go bottle up on one finger (pour-water). Opening drops the fingers' cache;
    # the next step finds the contacts again from the shapes, so the grasp itself is untouched.
    from robot.execute import fresh_finger_contacts

    skills = _skills(world, (BANANA, 0.45, 0.1, 0.3))
    assert skills.run("pick", ["banana"]).ok
    banana = world.objects["banana"].body

    def touching() -> int:
        return sum(
            len(
                p.getContactPoints(
                    bodyA=world.arm.body, bodyB=banana, linkIndexA=f, physicsClientId=world.client
                )
            )
            for f in world.arm.finger_links
        )

    assert touching() > 0
    fresh_finger_contacts(world)
    assert touching() == 0  # the cache is gone
    world.step(2)
    assert touching() > 0  # found again: the fingers still collide as before
    z = world.pose("banana")[0][2]
    world.step(60)
    assert abs(world.pose("banana")[0][2] - z) < 0.002  # and still hold it


def test_push_moves_the_croissant_away_from_the_robot(world: World) -> None:
    skills = _skills(world, (CROISSANT, 0.45, 0.10, 0.3))
    before = world.pose("croissant")[0]
    result = skills.run("push", ["croissant", "table"])
    assert result.ok, str(result)
    world.settle(0.5)
    after = world.pose("croissant")[0]
    away = np.array([0.45, 0.10]) / np.linalg.norm([0.45, 0.10])
    assert float((after - before)[:2] @ away) > 0.08


def test_rotate_unscrews_the_cap_lifts_it_off_and_sets_it_down(world: World) -> None:
    skills = _skills(world, (BOTTLE, 0.5, -0.1, 0.0), **{"blue-bottle": {"holder": True}})
    result = skills.run("rotate", ["blue-bottle"])
    assert result.ok, str(result)
    bottle = world.objects["blue-bottle"]
    assert math.degrees(cap_angle(world.client, bottle)) >= 360 * CAP_FREE_TURNS
    assert bottle.cap_body is not None  # the thread let go
    world.settle(0.5)
    from robot.success import Check, evaluate, snapshot

    off = evaluate(world, Check("cap-off", {"object": "blue-bottle"}), snapshot(world))
    assert off.ok, off.reason
    pos, yaw = world.pose("blue-bottle")
    assert pos[2] < 0.005 and abs(math.degrees(yaw)) < 15  # upright, kept from spinning by its holder


def test_rotate_tried_again_lifts_a_freed_cap_off_the_neck_or_finds_it_gone(
    world: World, monkeypatch: pytest.MonkeyPatch
) -> None:
    # Through the camera a lift lost the freed cap (open-bottle seeds 16, 29) and the closed loop
    # tried rotate again, which refused: the thread had let go. Now the fingers close round the
    # neck: on the cap they lift it off and set it down; on nothing, the cap is off.
    from robot.skills import rotate as rotate_module
    from robot.skills.result import SkillFailed
    from robot.success import Check, evaluate, snapshot

    set_down, lost = rotate_module._set_cap_down, []

    def lose_it_once(*a: object) -> None:
        if not lost:
            lost.append(True)
            raise SkillFailed(SkillStatus.GRASP_LOST, "the cap stayed on the neck while lifting")
        set_down(*a)  # type: ignore[arg-type]

    monkeypatch.setattr(rotate_module, "_set_cap_down", lose_it_once)
    skills = _skills(world, (BOTTLE, 0.5, -0.1, 0.0), **{"blue-bottle": {"holder": True}})
    first = skills.run("rotate", ["blue-bottle"])
    assert first.status is SkillStatus.GRASP_LOST
    bottle = world.objects["blue-bottle"]
    assert bottle.cap_body is not None  # freed, and still on the neck
    skills.grip(0.11)
    up = skills.tcp()
    up[2, 3] += 0.08
    skills.line(
        up, skills.checker(allowed={(world.arm.body, bottle.body), (world.arm.body, bottle.cap_body)}), "up"
    )
    again = skills.run("rotate", ["blue-bottle"])
    assert again.ok, str(again)
    world.settle(0.5)
    off = evaluate(world, Check("cap-off", {"object": "blue-bottle"}), snapshot(world))
    assert off.ok, off.reason
    # And once more, the cap now lying beside the bottle: nothing on the neck, nothing to do.
    said: list[str] = []
    line = type(skills).line

    def heard(self: Skills, goal: np.ndarray, checker: object, what: str, **kw: object) -> None:
        said.append(what)
        line(self, goal, checker, what, **kw)  # type: ignore[arg-type]

    monkeypatch.setattr(type(skills), "line", heard)
    assert skills.run("rotate", ["blue-bottle"]).ok
    assert "back off from blue-bottle's neck" in said and "lift the cap of blue-bottle off" not in said


@pytest.mark.parametrize("model", [False, True])
def test_through_the_robots_model_the_cap_is_turned_on_past_the_give(
    world: World, monkeypatch: pytest.MonkeyPatch, model: bool
) -> None:
    # The model's thread is not the real one: the real cap stood 2.5 degrees short of free when the
    # model's let go, and lifting it drew the bottle out of its holder (complex-2 seed 2, camera
    # path). Where the world is the robot's model the hand turns on a half stroke in the same grasp.
    from robot.skills.motions import Motions

    turns, said = Motions.wrist_turn, []

    def heard(self: Motions, q: np.ndarray, delta: float, what: str, *a: object, **kw: object) -> None:
        said.append((what, delta, world.objects["blue-bottle"].cap_body is not None))
        turns(self, q, delta, what, *a, **kw)  # type: ignore[arg-type]

    monkeypatch.setattr(Motions, "wrist_turn", heard)
    skills = _skills(world, (BOTTLE, 0.5, -0.1, 0.0), **{"blue-bottle": {"holder": True}})
    skills.world_is_model = model
    assert skills.run("rotate", ["blue-bottle"]).ok
    past = [(delta, freed) for what, delta, freed in said if what == "turn on past the give"]
    if model:
        assert past == [(pytest.approx(-math.radians(50)), True)]  # once the thread had let go
        assert said[-1][0] == "turn on past the give"  # the last turn: the lift comes next
    else:
        assert past == []  # the world itself says when its thread lets go


@pytest.mark.parametrize("model", [False, True])
def test_a_bottle_the_robot_knows_from_its_camera_is_stood_beside_its_holder(
    world: World, model: bool
) -> None:
    # Back in its holder a bottle's fins must meet the slots within 2-3 mm; after a pour the real
    # bottle had slid up to 11 mm and tipped 5 degrees in the pads, where no camera sees it, and 3
    # of 10 camera trials of complex-2 leant on the ring. Through its model the robot stands it on
    # the table beside the holder, clear of the cap; with the world itself to go by, in the holder.
    from robot.objects import bottle_geometry, holder_radius
    from robot.success import Check, evaluate, snapshot

    skills = _skills(world, (BOTTLE, 0.5, -0.1, 0.4), **{"blue-bottle": {"holder": True}})
    skills.world_is_model = model
    assert skills.run("rotate", ["blue-bottle"]).ok
    assert skills.run("pick", ["blue-bottle"]).ok
    assert skills.run("place", ["blue-bottle", "table"]).ok
    world.settle(1.0)
    standing = evaluate(world, Check("standing", {"object": "blue-bottle"}), snapshot(world))
    assert standing.ok, standing.reason
    pos, _ = world.pose("blue-bottle")
    off = math.hypot(pos[0] - 0.5, pos[1] + 0.1)  # from the holder
    if model:
        bottle = world.objects["blue-bottle"]
        assert off > holder_radius(bottle_geometry(bottle.spec)) + 0.03, off
        cap = p.getBasePositionAndOrientation(bottle.cap_body, physicsClientId=world.client)[0]
        assert math.hypot(cap[0] - pos[0], cap[1] - pos[1]) > 0.05  # clear of the cap set down
    else:
        assert off < 0.004 and "in its holder" in standing.reason


@pytest.mark.parametrize("x, y, yaw", [(0.5, -0.1, 0.0), (0.34, 0.1, 1.34), (0.45, 0.25, -0.7)])
def test_a_bottle_put_back_stands_keyed_in_its_holder(
    world: World, monkeypatch: pytest.MonkeyPatch, x: float, y: float, yaw: float
) -> None:
    # Let fall into the ring from a centimetre up, tipped by the opening fingers, a bottle can jam
    # on the ring's edge (complex-2, seed 40): it is let go standing all but on the table.
    from robot.skills.motions import Motions

    let_go, heights = Motions.let_go, []

    def measured(self: Motions, *a: object, **kw: object) -> None:
        heights.append(world.pose("blue-bottle")[0][2])
        let_go(self, *a, **kw)  # type: ignore[arg-type]

    skills = _skills(world, (BOTTLE, x, y, yaw), **{"blue-bottle": {"holder": True}})
    assert skills.run("pick", ["blue-bottle"]).ok
    monkeypatch.setattr(Motions, "let_go", measured)
    result = skills.run("place", ["blue-bottle", "table"])
    assert heights and heights[0] < 0.004
    assert result.ok, str(result)
    world.settle(1.0)
    pos, quat = p.getBasePositionAndOrientation(
        world.objects["blue-bottle"].body, physicsClientId=world.client
    )
    roll, pitch, now = p.getEulerFromQuaternion(quat)
    assert math.hypot(pos[0] - x, pos[1] - y) < 0.004 and pos[2] < 0.003  # down in the ring, on the table
    assert max(abs(roll), abs(pitch)) < math.radians(3)  # upright, not jammed on the ring's edge
    assert abs(math.sin(now - yaw)) < math.sin(math.radians(10))  # fins in the slots


def test_a_bottle_that_turned_in_the_hand_lands_back_where_it_was_picked() -> None:
    # Poured, a bottle turns between the pads about its axis and slides a little (complex-2 seed 7:
    # fins 4 degrees off the holder's slots sat it on the ring and it fell over): the set-down pose
    # turns with it, so that the bottle, not the hand, comes back to where it stood.
    from types import SimpleNamespace

    from robot.arm import pose_matrix
    from robot.skills.grasps import Held
    from robot.skills.place import _undo_slip

    def yawed(yaw: float, xyz: tuple[float, float, float]) -> np.ndarray:
        return pose_matrix(xyz, p.getQuaternionFromEuler((0.0, 0.0, yaw)))

    side = pose_matrix((0.0, 0.0, 0.0), p.getQuaternionFromEuler((math.pi / 2, 0.0, 0.3)))
    grasp = yawed(0.0, (0.45, -0.1, 0.10)) @ side  # tool z horizontal, as a side grasp holds it
    stood = yawed(1.2, (0.48, -0.09, 0.025))
    picked = ObjectPose("blue-bottle", 0.48, -0.09, 1.2)
    held = Held("blue-bottle", 0, np.linalg.inv(grasp) @ stood, 0.07, picked, 0.0, 0.0, True, grasp)
    # carried elsewhere, the bottle turned 8 degrees and slid 5 mm in the hand
    tcp_now = yawed(0.7, (0.30, 0.20, 0.30)) @ side
    obj_now = tcp_now @ held.tcp_to_object @ yawed(math.radians(8), (0.004, -0.003, 0.0))
    m = SimpleNamespace(tcp=lambda: tcp_now, poses=SimpleNamespace(matrix=lambda name: obj_now))
    goal = _undo_slip(m, held, grasp)  # type: ignore[arg-type]
    lands = goal @ np.linalg.inv(tcp_now) @ obj_now
    assert np.allclose(lands[:3, 3], stood[:3, 3], atol=1e-9)
    assert math.atan2(lands[1, 0], lands[0, 0]) == pytest.approx(1.2)
    assert goal[2, 3] == pytest.approx(grasp[2, 3])  # only turned and moved on the table


def test_a_bottle_goes_back_to_the_middle_of_its_holders_slots() -> None:
    # Turned by the cap's torque, a bottle is picked with its fins leaning on one side of their
    # slots (3.6 degrees off, complex-2 seed 3): put back as it stood, it sat on the ring. Given the
    # holder's frame, it lands there, by the half turn nearer to how it stood (two fins, two slots).
    from types import SimpleNamespace

    from robot.arm import pose_matrix
    from robot.skills.grasps import Held
    from robot.skills.place import _seats, _undo_slip

    def yawed(yaw: float, xyz: tuple[float, float, float]) -> np.ndarray:
        return pose_matrix(xyz, p.getQuaternionFromEuler((0.0, 0.0, yaw)))

    side = pose_matrix((0.0, 0.0, 0.0), p.getQuaternionFromEuler((math.pi / 2, 0.0, 0.3)))
    grasp = yawed(0.0, (0.45, -0.1, 0.10)) @ side
    seat = yawed(1.2 - math.pi, (0.481, -0.092, 0.0))  # the holder's frame, a half turn round
    stood = yawed(1.2 + math.radians(3.6), (0.48, -0.09, 0.0))
    picked = ObjectPose("blue-bottle", 0.48, -0.09, 1.2)
    held = Held("blue-bottle", 0, np.linalg.inv(grasp) @ stood, 0.07, picked, 0.0, 0.0, True, grasp)
    tcp_now = yawed(0.7, (0.30, 0.20, 0.30)) @ side
    obj_now = tcp_now @ held.tcp_to_object
    m = SimpleNamespace(tcp=lambda: tcp_now, poses=SimpleNamespace(matrix=lambda name: obj_now))
    best, other, as_picked = _seats(held, seat)
    goal = _undo_slip(m, held, grasp, best)  # type: ignore[arg-type]
    lands = goal @ np.linalg.inv(tcp_now) @ obj_now
    assert np.allclose(lands[:2, 3], seat[:2, 3], atol=1e-9)
    assert math.atan2(lands[1, 0], lands[0, 0]) == pytest.approx(1.2)  # not the seat's yaw - pi
    assert math.atan2(other[1, 0], other[0, 0]) == pytest.approx(1.2 - math.pi)
    assert np.allclose(as_picked, stood)  # the last resort: as it stood


@pytest.mark.parametrize("measures", [True, False])
def test_whether_the_lift_took_the_cap_is_read_from_the_gripper_not_the_model(
    world: World, monkeypatch: pytest.MonkeyPatch, measures: bool
) -> None:
    # Through the camera the model's cap can squirt out of the model's fingers while the real cap
    # comes up in the real ones (open-bottle seed 20): opening the hand over the bottle on the
    # model's word dropped the real cap on the mouth. Here the "model" loses its cap on the lift
    # while the gripper still measures the cap's width between its fingers.
    import pybullet as pb

    from robot.skills.motions import Motions
    from robot.skills.sim import SimExecutor

    class Measured(SimExecutor):
        measures_gripper = measures
        width: float | None = None

        def opening(self) -> float:
            return self.width if self.width is not None else super().opening()

    for spec, x, y, theta in [(BOTTLE, 0.5, -0.1, 0.0)]:
        world.spawn(spec, x, y, theta, holder=True)
    world.settle(0.2)
    executor = Measured(world)
    skills = Skills(world, seed=0, executor=executor)
    skills.world_is_model = True  # as through the camera (robot.sensed_cell)
    line, said = Motions.line, []

    def squirt(self: Motions, goal: np.ndarray, checker: object, what: str, **kw: object) -> None:
        said.append(what)
        line(self, goal, checker, what, **kw)  # type: ignore[arg-type]
        if what.startswith("lift the cap") and executor.width is None:
            executor.width = SimExecutor.opening(executor)  # the real fingers hold it
            cap = world.objects["blue-bottle"].cap_body
            pb.resetBasePositionAndOrientation(
                cap, (0.4, -0.2, 0.01), (0, 0, 0, 1), physicsClientId=world.client
            )

    monkeypatch.setattr(Motions, "line", squirt)
    skills.run("rotate", ["blue-bottle"])
    if measures:  # the hand has it: carried aside and set down, never let fall over the bottle
        assert "set the cap of blue-bottle down" in said and "back off from the cap of blue-bottle" in said
        assert said.index("set the cap of blue-bottle down") < said.index(
            "back off from the cap of blue-bottle"
        )
    else:  # only the model to go by: it fell off the bottle, so the hand lets go where it is
        assert (
            "set the cap of blue-bottle down" not in said and "back off from the cap of blue-bottle" in said
        )


def test_a_cap_freed_with_the_pads_off_its_side_is_gripped_afresh_before_the_lift(world: World) -> None:
    # open-bottle seed 34: the thread let go with the fingers 13 mm apart, on the cap's rim rather
    # than across it; lifted so, the cap tipped out and lay on its side on the mouth.
    from robot.skills.sim import SimExecutor

    events: list[str] = []

    class Slipped(SimExecutor):
        slipped = False

        def grip(self, opening: float, force: float | None = None) -> float:
            events.append(f"grip {opening:.3f}")
            return super().grip(opening, force)

        def play(self, trajectory, what):  # type: ignore[no-untyped-def]
            events.append(what)
            return super().play(trajectory, what)

        def opening(self) -> float:
            if world.objects["blue-bottle"].cap_body is not None and not self.slipped:
                self.slipped = True  # the first reading once the thread has let go
                events.append("freed, read 13 mm")
                return 0.013
            return super().opening()

    world.spawn(BOTTLE, 0.5, -0.1, 0.0, holder=True)
    world.settle(0.2)
    skills = Skills(world, seed=0, executor=Slipped(world))
    result = skills.run("rotate", ["blue-bottle"])
    assert result.ok, str(result)
    freed = events.index("freed, read 13 mm")
    lift = events.index("lift the cap of blue-bottle off")
    between = events[freed + 1 : lift]
    assert between[0].startswith("grip ") and float(between[0].split()[1]) > 0.03  # opened round the cap
    assert between[1] == "grip 0.000"  # and closed on it again


def test_a_freed_cap_that_cannot_be_set_down_is_let_fall_beside_the_bottle(
    world: World, monkeypatch: pytest.MonkeyPatch
) -> None:
    # Off its thread and carried away from the neck, the cap is off, which is what rotate is for:
    # when every way down to the table is refused, the hand opens where it is.
    from robot.skills.motions import Motions
    from robot.skills.result import SkillFailed
    from robot.success import Check, evaluate, snapshot

    line = Motions.line

    def no_set_down(self: Motions, goal: np.ndarray, checker: object, what: str, **kw: object) -> None:
        if what.startswith("set the cap"):
            raise SkillFailed(SkillStatus.NO_PATH, "straight line blocked (refused by the test)")
        line(self, goal, checker, what, **kw)  # type: ignore[arg-type]

    monkeypatch.setattr(Motions, "line", no_set_down)
    skills = _skills(world, (BOTTLE, 0.5, -0.1, 0.0), **{"blue-bottle": {"holder": True}})
    result = skills.run("rotate", ["blue-bottle"])
    assert result.ok, str(result)
    assert skills.held is None
    world.settle(1.0)
    off = evaluate(world, Check("cap-off", {"object": "blue-bottle"}), snapshot(world))
    assert off.ok, off.reason


def test_a_thread_too_tight_for_the_pads_keeps_its_cap(world: World, monkeypatch: pytest.MonkeyPatch) -> None:
    # An RG2 at 40 N can turn about 1.4-2 N*m on a 35 mm cap; at 5 N*m the pads slip, as they would.
    import robot.objects as objects
    import robot.skills.rotate as rotate

    monkeypatch.setattr(objects, "CAP_THREAD_TORQUE", 5.0)
    monkeypatch.setattr(rotate, "CAP_STROKES", 2)
    skills = _skills(world, (BOTTLE, 0.5, -0.1, 0.0), **{"blue-bottle": {"holder": True}})
    result = skills.run("rotate", ["blue-bottle"])
    assert result.status is SkillStatus.GRASP_FAILED and "still on its thread" in result.cause
    bottle = world.objects["blue-bottle"]
    assert bottle.cap_body is None
    assert math.degrees(cap_angle(world.client, bottle)) < 150  # two 100 deg strokes, mostly slipping


def test_a_free_standing_bottle_spins_instead_of_opening(world: World) -> None:
    # No holder and one hand: the cap's torque turns the whole bottle on the table.
    skills = _skills(world, (BOTTLE, 0.5, -0.1, 0.0))
    result = skills.run("rotate", ["blue-bottle"])
    assert not result.ok
    assert world.objects["blue-bottle"].cap_body is None


def test_pick_tilt_place_pours_the_content_into_the_box(world: World) -> None:
    skills = _skills(
        world,
        (BOTTLE, 0.40, 0.15, 0.0),
        (PAPER_BOX, 0.55, -0.12, 0.3),
        **{"blue-bottle": {"open_bottle": True, "content": 24}},
    )
    for action, args in (
        ("pick", ["blue-bottle"]),
        ("tilt", ["blue-bottle", "paper-box"]),
        ("place", ["blue-bottle", "table"]),
    ):
        result = skills.run(action, args)
        assert result.ok, str(result)
    from robot.success import Check, evaluate, snapshot

    check = evaluate(
        world, Check("poured", {"object": "blue-bottle", "container": "paper-box"}), snapshot(world)
    )
    assert check.ok, check.reason


def test_deliver_lays_the_object_on_the_persons_palm(world: World) -> None:
    grape = ObjectSpec("grape", "ellipsoid", (0.05, 0.04, 0.035), (0.45, 0.1, 0.45), 0.05)
    skills = _skills(
        world, (HAND, 0.42, -0.45, 0.0), (grape, 0.5, 0.1, 1.0), **{"human-hand": {"receiving_hand": True}}
    )
    assert skills.run("pick", ["grape"]).ok
    result = skills.run("place", ["grape", "human-hand"])
    assert result.ok, str(result)
    skills.run("move")
    world.settle(0.5)
    from robot.success import Check, evaluate, snapshot

    on = evaluate(world, Check("resting-on", {"object": "grape", "support": "human-hand"}), snapshot(world))
    assert on.ok, on.reason
    assert world.pose("grape")[0][2] > 0.06  # on the palm, well above the table


def test_idle_and_move_above_an_object_and_home(world: World) -> None:
    skills = _skills(world, (BANANA, 0.5, 0.1, 0.0))
    assert skills.run("idle").ok
    assert skills.run("move").ok  # already home: nothing to do
    above = skills.run("move", ["banana"])
    assert above.ok, str(above)
    from robot.arm import tcp_pose

    tcp = tcp_pose(world.arm)
    assert math.hypot(tcp[0, 3] - 0.5, tcp[1, 3] - 0.1) < 0.01 and tcp[2, 3] > 0.12
    assert skills.run("move").ok


@pytest.mark.parametrize(
    ("action", "args", "status", "words"),
    [
        ("fly", [], SkillStatus.BAD_REQUEST, "unknown primitive"),
        ("pick", ["unicorn"], SkillStatus.BAD_REQUEST, "no object 'unicorn'"),
        ("pick", ["banana", "plastic-box"], SkillStatus.BAD_REQUEST, "takes 1 object"),
        ("place", ["banana", "plastic-box"], SkillStatus.BAD_REQUEST, "pick it first"),
        ("tilt", ["banana", "plastic-box"], SkillStatus.BAD_REQUEST, "pick it first"),
        ("rotate", ["banana"], SkillStatus.BAD_REQUEST, "no cap"),
        ("pick", ["plastic-box"], SkillStatus.BAD_REQUEST, "short side"),
    ],
)
def test_bad_requests_name_the_problem(
    world: World, action: str, args: list[str], status: SkillStatus, words: str
) -> None:
    wide = ObjectSpec("plastic-box", "open-box", (0.22, 0.14, 0.06), (1, 1, 1), 0.2, {"wall": 0.006})
    skills = _skills(world, (wide, 0.55, 0.12, 0.0), (BANANA, 0.42, -0.12, 0.0))
    result = skills.run(action, args)
    assert result.status is status
    assert words in result.cause


def test_an_object_out_of_reach_is_unreachable(world: World) -> None:
    skills = _skills(world, (BANANA, 0.95, 0.55, 0.0))  # on the table, beyond the arm
    result = skills.run("pick", ["banana"])
    assert result.status is SkillStatus.UNREACHABLE
    assert "no IK solution" in result.cause and "approach banana" in result.cause


def test_a_blocked_object_fails_with_the_blocker_named(world: World) -> None:
    # A heavy crate stands over the banana: every approach pose collides with it.
    crate = ObjectSpec("crate", "box", (0.30, 0.30, 0.40), (0.3, 0.3, 0.3), 50.0)
    skills = _skills(world, (BANANA, 0.5, 0.0, 0.0))
    world.spawn(crate, 0.5, 0.0, 0.0, z=0.1)
    world.settle(0.05)
    result = skills.run("pick", ["banana"])
    assert result.status in (SkillStatus.COLLISION, SkillStatus.TIMEOUT, SkillStatus.NO_PATH)
    assert "crate" in result.cause


def test_closing_on_nothing_is_a_failed_grasp(world: World) -> None:
    needle = ObjectSpec("needle", "box", (0.06, 0.002, 0.03), (0.5, 0.5, 0.5), 0.01)
    skills = _skills(world, (needle, 0.5, 0.0, 0.0))
    result = skills.run("pick", ["needle"])
    assert result.status is SkillStatus.GRASP_FAILED
    assert "closed on nothing" in result.cause
    assert skills.held is None


def test_a_second_object_is_set_down_beside_what_the_box_already_holds(world: World) -> None:
    apple = ObjectSpec("apple", "sphere", (0.07, 0.07, 0.07), (0.8, 0.1, 0.1), 0.15)
    grape = ObjectSpec("grape", "ellipsoid", (0.05, 0.04, 0.035), (0.45, 0.1, 0.45), 0.05)
    skills = _skills(world, (BOX, 0.58, 0.15, 0.4), (apple, 0.40, -0.15, 0.0), (grape, 0.45, -0.02, 1.2))
    for action, args in (
        ("pick", ["apple"]),
        ("place", ["apple", "plastic-box"]),
        ("pick", ["grape"]),
        ("place", ["grape", "plastic-box"]),
    ):
        result = skills.run(action, args)
        assert result.ok, str(result)
    world.settle(1.0)
    from robot.success import Check, evaluate, snapshot

    for name in ("apple", "grape"):
        check = evaluate(
            world, Check("inside", {"object": name, "container": "plastic-box"}), snapshot(world)
        )
        assert check.ok, check.reason
    # On the floor beside it, not on top of it (the old skill lowered both onto the box's centre).
    apart = world.pose("apple")[0] - world.pose("grape")[0]
    assert float(np.hypot(apart[0], apart[1])) > 0.05 and world.pose("grape")[0][2] < 0.01


@pytest.mark.parametrize("refused_below", [0.0, 0.03])
def test_no_way_down_beside_what_the_box_holds_lets_the_item_fall_from_above_the_rim(
    world: World, monkeypatch: pytest.MonkeyPatch, refused_below: float
) -> None:
    # The packing's room for the fingers is a model: where the real fingers would brush the block
    # on the way down to the floor (a grasp off the grape's centre did, complex-1 seed 3), the
    # grape is let fall from just above the rim at the same spot instead of the place failing; and
    # where even that brushes it (seed 23: a finger 3 mm from the block), from 2 cm higher.
    from robot.skills.motions import Motions
    from robot.skills.result import SkillFailed
    from robot.success import Check, evaluate, snapshot

    block = ObjectSpec("green-block", "box", (0.05, 0.05, 0.05), (0.1, 0.7, 0.2), 0.08)
    grape = ObjectSpec("grape", "ellipsoid", (0.05, 0.04, 0.035), (0.45, 0.1, 0.45), 0.05)
    skills = _skills(world, (BOX, 0.58, 0.15, 0.4), (block, 0.40, -0.15, 0.0), (grape, 0.45, -0.02, 1.2))
    for action, args in (
        ("pick", ["green-block"]),
        ("place", ["green-block", "plastic-box"]),
        ("pick", ["grape"]),
    ):
        result = skills.run(action, args)
        assert result.ok, str(result)
    line, rim = Motions.line, BOX.size[2]
    lowered_to: list[float] = []

    def below_the_rim_refused(self: Motions, goal: np.ndarray, *args: object, **kw: object) -> None:
        what = str(args[1]) if len(args) > 1 else str(kw.get("what", ""))
        if what.startswith("lower grape"):
            lowered_to.append(float(goal[2, 3]))
            if goal[2, 3] < rim + refused_below:
                raise SkillFailed(SkillStatus.NO_PATH, "a finger comes within 1 mm of 'green-block'")
        line(self, goal, *args, **kw)  # type: ignore[arg-type]

    monkeypatch.setattr(Motions, "line", below_the_rim_refused)
    result = skills.run("place", ["grape", "plastic-box"])
    assert result.ok, str(result)
    assert (
        len(lowered_to) >= 2 and lowered_to[0] < rim + refused_below < lowered_to[-1]
    )  # refused, then higher
    world.settle(1.0)
    for name in ("green-block", "grape"):
        check = evaluate(
            world, Check("inside", {"object": name, "container": "plastic-box"}), snapshot(world)
        )
        assert check.ok, check.reason


def test_an_object_3_cm_beside_another_can_be_picked(world: World) -> None:
    # Fingers opened to the full 110 mm would land on the block; to the banana's width + margin they fit.
    block = ObjectSpec("red-block", "box", (0.05, 0.05, 0.05), (0.8, 0.1, 0.1), 0.08)
    gap = 0.03
    skills = _skills(world, (BANANA, 0.5, 0.0, 0.0), (block, 0.5, BANANA.size[1] / 2 + gap + 0.025, 0.0))
    before = world.pose("red-block")[0]
    result = skills.run("pick", ["banana"])
    assert result.ok, str(result)
    assert np.linalg.norm(world.pose("red-block")[0] - before) < 0.005  # the neighbour was not touched


def test_a_block_beside_a_box_is_taken_across_its_other_faces(world: World) -> None:
    # Across the faces facing the box a finger would go down 1.5 cm from its wall; a cube is as
    # well taken across the other two.
    block = ObjectSpec("green-block", "box", (0.05, 0.05, 0.05), (0.2, 0.7, 0.2), 0.08)
    skills = _skills(world, (block, 0.5, 0.0, 0.0), (BOX, 0.5, 0.025 + 0.015 + 0.05, 0.0))
    before = world.pose("plastic-box")[0]
    result = skills.run("pick", ["green-block"])
    assert result.ok, str(result)
    tcp = skills.tcp()
    assert abs(tcp[1, 1]) < 0.2, tcp[:3, :3]  # the fingers close along x, not towards the box
    assert np.linalg.norm(world.pose("plastic-box")[0] - before) < 0.003


def test_a_filled_box_is_carried_to_the_palm_with_its_contents_inside(world: World) -> None:
    # Two items packed on the floor, the box taken across its width (10 cm, a 110 mm stroke) with
    # its contents riding in the collision model, and laid on the person's palm.
    apple = ObjectSpec("apple", "sphere", (0.07, 0.07, 0.07), (0.8, 0.1, 0.1), 0.15)
    grape = ObjectSpec("grape", "ellipsoid", (0.05, 0.04, 0.035), (0.45, 0.1, 0.45), 0.05)
    skills = _skills(
        world,
        (BOX, 0.58, 0.12, 0.3),
        (apple, 0.40, -0.15, 0.0),
        (grape, 0.45, -0.02, 1.2),
        (HAND, 0.42, -0.45, 0.0),
        **{"human-hand": {"receiving_hand": True}},
    )
    steps = [
        ("pick", ["apple"]),
        ("place", ["apple", "plastic-box"]),
        ("pick", ["grape"]),
        ("place", ["grape", "plastic-box"]),
        ("pick", ["plastic-box"]),
        ("place", ["plastic-box", "human-hand"]),
        ("move", []),
    ]
    for action, args in steps:
        result = skills.run(action, args)
        assert result.ok, str(result)
        if action == "pick" and args == ["plastic-box"]:
            # The apple lies at the box's -x end (packing order): the fingers close nearer it, where
            # box and contents balance, not at the box's middle.
            assert skills.held is not None
            tcp_in_box = np.linalg.inv(skills.held.tcp_to_object)[:3, 3]
            assert tcp_in_box[0] < -0.01, tcp_in_box
    world.settle(1.0)
    # Laid across the palm (the fingers point along +y): along it, the forearm would tip it off.
    yaw = world.pose("plastic-box")[1]
    assert abs(math.sin(yaw)) < math.sin(math.radians(15)), math.degrees(yaw)
    from robot.success import Check, evaluate, snapshot

    start = snapshot(world)
    checks = [Check("resting-on", {"object": "plastic-box", "support": "human-hand"})]
    checks += [Check("inside", {"object": n, "container": "plastic-box"}) for n in ("apple", "grape")]
    for check in checks:
        r = evaluate(world, check, start)
        assert r.ok, r.reason


def test_a_free_motion_looks_past_near_poses_whose_every_ik_solution_collides() -> None:
    # Five poses with the fingertips in the table lie nearest in joint space; the one reachable pose
    # lies a quarter turn away. The arm must get there (an arm folded away to look met this: its
    # four nearest side approaches to a bottle all collided, and the pick failed).
    from robot.skills.result import SkillFailed

    w = make_world()
    try:
        skills = Skills(w, seed=0)
        T0 = skills.tcp()
        low = []
        for dx, dy in [(0, 0), (0.01, 0), (-0.01, 0), (0, 0.01), (0.01, 0.01)]:
            T = T0.copy()
            T[0, 3] += dx
            T[1, 3] += dy
            T[2, 3] = 0.0
            low.append(T)
        far = T0.copy()
        far[0, 3], far[1, 3] = 0.05, 0.45
        reached = skills.go_to([*low, far], skills.checker(), "test")
        assert np.allclose(reached[:3, 3], far[:3, 3])
        with pytest.raises(SkillFailed, match="IK solutions of the goal collide"):
            skills.go_to(low, skills.checker(), "test")
    finally:
        w.close()


def test_a_cap_that_fell_into_the_box_rides_with_it_to_the_palm(world: World) -> None:
    # complex-2 seed 14: the freed cap dropped into the paper box; it is not a scene object, and
    # the carry refused to start because the box touched it. It lies in the box: it rides with it.
    import pybullet as p

    skills = _skills(
        world,
        (BOTTLE, 0.5, -0.1, 0.0),
        (PAPER_BOX, 0.6, 0.15, 0.2),
        (HAND, 0.42, -0.45, 0.0),
        **{"blue-bottle": {"holder": True}, "human-hand": {"receiving_hand": True}},
    )
    assert skills.run("rotate", ["blue-bottle"]).ok
    cap = world.objects["blue-bottle"].cap_body
    assert cap is not None
    box_at, _ = world.pose("paper-box")
    p.resetBasePositionAndOrientation(
        cap, [box_at[0] + 0.04, box_at[1], 0.03], [0, 0, 0, 1], physicsClientId=world.client
    )
    world.settle(0.5)
    for action, args in (("pick", ["paper-box"]), ("place", ["paper-box", "human-hand"])):
        result = skills.run(action, args)
        assert result.ok, str(result)
    world.settle(0.5)
    cap_at = p.getBasePositionAndOrientation(cap, physicsClientId=world.client)[0]
    box_at, _ = world.pose("paper-box")
    assert np.hypot(cap_at[0] - box_at[0], cap_at[1] - box_at[1]) < 0.09 and cap_at[2] > box_at[2]
