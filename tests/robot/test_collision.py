"""Collision checking in the physics client: clearance, self-collision, held objects, no side effects."""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest

from robot.arm import HOME_Q, get_arm_config, load_arm, set_arm_config, tcp_pose
from robot.collision import Attached, CollisionChecker
from robot.kinematics import fk, ik_closest


def _box(
    cid: int, half: tuple[float, float, float], xyz: tuple[float, float, float], mass: float = 0.0
) -> int:
    shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=cid)
    return p.createMultiBody(mass, shape, basePosition=xyz, physicsClientId=cid)


@pytest.fixture(scope="module")
def cell():
    cid = p.connect(p.DIRECT)
    arm = load_arm(cid)
    table = _box(cid, (0.6, 0.8, 0.02), (0.4, 0.0, -0.02))
    box = _box(cid, (0.03, 0.03, 0.08), (0.5, 0.0, 0.08))
    yield cid, arm, table, box
    p.disconnect(cid)


def _tcp_down(x: float, y: float, z: float) -> np.ndarray:
    """Flange pose that puts the TCP (0.135 m below the flange) at (x, y, z), pointing down."""
    T = fk(HOME_Q)
    T[:3, 3] = [x, y, z + 0.135]
    return T


def test_home_is_free_and_the_table_counts(cell) -> None:
    _, arm, table, box = cell
    checker = CollisionChecker(arm, [table, box], names={table: "table", box: "box"})
    assert checker.is_valid(HOME_Q)
    assert checker.first_contact(HOME_Q) is None
    low = ik_closest(_tcp_down(0.4, 0.2, -0.01), HOME_Q)  # fingertips below the table top
    assert low is not None
    cause = checker.first_contact(low)
    assert cause is not None and "'table'" in cause
    assert not checker.is_valid(low)


def test_margin_is_respected(cell) -> None:
    _, arm, table, box = cell
    # Fingertips (15 mm below the TCP) 5 mm above the table top: inside 10 mm, outside 2 mm.
    q = ik_closest(_tcp_down(0.4, 0.2, 0.015 + 0.005), HOME_Q)
    assert q is not None
    assert not CollisionChecker(arm, [table, box], margin=0.01).is_valid(q)
    assert CollisionChecker(arm, [table, box], margin=0.002).is_valid(q)


def test_allowed_pairs_are_ignored(cell) -> None:
    _, arm, table, box = cell
    q = ik_closest(_tcp_down(0.5, 0.0, 0.10), HOME_Q)  # the gripper straddles the box
    assert q is not None
    assert not CollisionChecker(arm, [table, box]).is_valid(q)
    assert CollisionChecker(arm, [table, box], allowed={(arm.body, box)}).is_valid(q)


def test_self_collision_is_found(cell) -> None:
    _, arm, table, _ = cell
    folded = np.array([0.0, -1.57, 3.1, 0.0, 0.0, 0.0])  # elbow folded onto the upper arm
    cause = CollisionChecker(arm, [table]).first_contact(folded)
    assert cause is not None and "self-collision" in cause


def test_joint_limits_are_checked(cell) -> None:
    _, arm, table, _ = cell
    q = HOME_Q.copy()
    q[2] = 3.5
    cause = CollisionChecker(arm, [table]).first_contact(q)
    assert cause is not None and "joint 3" in cause and "outside its range" in cause


def test_checks_leave_the_physics_state_untouched(cell) -> None:
    cid, arm, table, box = cell
    q0 = np.array([0.1, -1.6, 1.6, -1.5, -1.57, 0.2])
    set_arm_config(arm, q0)
    p.resetJointState(arm.body, arm.arm_joints[0], q0[0], 0.3, physicsClientId=cid)
    checker = CollisionChecker(arm, [table, box])
    for q in np.random.default_rng(0).uniform(-2, 2, (20, 6)):
        checker.is_valid(q)
    checker.first_contact(np.zeros(6))
    np.testing.assert_allclose(get_arm_config(arm), q0, atol=1e-12)
    assert p.getJointState(arm.body, arm.arm_joints[0], physicsClientId=cid)[1] == pytest.approx(0.3)
    set_arm_config(arm, HOME_Q)


def test_held_object_moves_with_the_tcp_and_is_checked(cell) -> None:
    cid, arm, table, box = cell
    held = _box(cid, (0.02, 0.02, 0.06), (0.3, -0.3, 0.3), mass=0.1)
    rest = p.getBasePositionAndOrientation(held, physicsClientId=cid)
    attached = Attached(held, np.eye(4))  # the object's centre at the TCP
    checker = CollisionChecker(arm, [table, box, held], attached=attached, names={box: "box", held: "held"})
    q_free = ik_closest(_tcp_down(0.4, -0.2, 0.25), HOME_Q)
    assert q_free is not None and checker.is_valid(q_free)
    pose = checker.held_object_pose(q_free)
    assert pose is not None
    set_arm_config(arm, q_free)
    np.testing.assert_allclose(pose[:3, 3], tcp_pose(arm)[:3, 3], atol=1e-6)
    set_arm_config(arm, HOME_Q)
    # TCP 5 cm above the box top: the gripper is clear but the 12 cm object hangs into the box.
    q_hit = ik_closest(_tcp_down(0.5, 0.0, 0.16 + 0.05), HOME_Q)
    assert q_hit is not None
    assert CollisionChecker(arm, [table, box]).is_valid(q_hit)
    cause = checker.first_contact(q_hit)
    assert cause is not None and "held object 'held'" in cause and "'box'" in cause
    # The object is back where the physics left it.
    assert p.getBasePositionAndOrientation(held, physicsClientId=cid)[0] == pytest.approx(rest[0])
    p.removeBody(held, physicsClientId=cid)


def test_negative_margin_is_refused(cell) -> None:
    _, arm, table, _ = cell
    with pytest.raises(ValueError, match="margin"):
        CollisionChecker(arm, [table], margin=-0.01)


def test_every_link_of_an_obstacle_counts(cell) -> None:
    # A bottle-like body: a short cylinder as base, a wide cap as a link on a revolute joint 20 cm up.
    # A gripper at the cap's height must see the cap, not only the base's box.
    cid, arm, table, _ = cell
    base = p.createCollisionShape(p.GEOM_CYLINDER, radius=0.03, height=0.05, physicsClientId=cid)
    cap = p.createCollisionShape(p.GEOM_CYLINDER, radius=0.08, height=0.03, physicsClientId=cid)
    bottle = p.createMultiBody(
        0.0, base, basePosition=(0.35, -0.2, 0.025),
        linkMasses=[0.0], linkCollisionShapeIndices=[cap], linkVisualShapeIndices=[-1],
        linkPositions=[(0.0, 0.0, 0.2)], linkOrientations=[(0, 0, 0, 1)],
        linkInertialFramePositions=[(0, 0, 0)], linkInertialFrameOrientations=[(0, 0, 0, 1)],
        linkParentIndices=[0], linkJointTypes=[p.JOINT_REVOLUTE], linkJointAxis=[(0, 0, 1)],
        physicsClientId=cid,
    )  # fmt: skip
    try:
        # Fingertips 5 mm above the (wide) cap's top at z = 0.24, far above the base's box.
        q = ik_closest(_tcp_down(0.35, -0.2, 0.24 + 0.005 + 0.015), HOME_Q)
        assert q is not None
        cause = CollisionChecker(arm, [table, bottle], names={bottle: "bottle"}).first_contact(q)
        assert cause is not None and "'bottle'" in cause
        assert CollisionChecker(arm, [table, bottle], margin=0.002).is_valid(q)
    finally:
        p.removeBody(bottle, physicsClientId=cid)
