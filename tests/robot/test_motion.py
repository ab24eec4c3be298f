"""The motion planning facade: OMPL plans, pose goals via IK, Cartesian strokes, failures with causes."""

from __future__ import annotations

import time

import numpy as np
import pybullet as p
import pytest

from robot.arm import HOME_Q, TCP_IN_TOOL0, get_arm_config, load_arm, set_arm_config
from robot.collision import CollisionChecker
from robot.kinematics import MAX_JOINT_ACCEL, MAX_JOINT_SPEED, branch, fk, ik
from robot.motion import PLANNERS, MotionPlanner, MotionStatus

TCP_OFFSET = np.eye(4)
TCP_OFFSET[2, 3] = TCP_IN_TOOL0


def _box(cid: int, lo, hi) -> int:
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=list((hi - lo) / 2), physicsClientId=cid)
    return p.createMultiBody(0.0, shape, basePosition=list((hi + lo) / 2), physicsClientId=cid)


@pytest.fixture(scope="module")
def cell():
    cid = p.connect(p.DIRECT)
    arm = load_arm(cid)
    table = _box(cid, (-0.2, -0.8, -0.04), (1.0, 0.8, 0.0))
    post = _box(cid, (0.38, -0.03, 0.0), (0.62, 0.03, 0.16))  # a low wall across the work area
    checker = CollisionChecker(arm, [table, post], names={table: "table", post: "post"})
    yield cid, arm, checker, table, post
    p.disconnect(cid)


def _down(x: float, y: float, z: float) -> np.ndarray:
    """TCP pose at (x, y, z), gripper pointing down as at HOME_Q."""
    T = fk(HOME_Q) @ TCP_OFFSET
    T[:3, 3] = [x, y, z]
    return T


def _assert_follows_limits_and_is_free(result, checker) -> None:
    traj = result.trajectory
    assert traj is not None
    assert np.all(np.abs(traj.qd) <= MAX_JOINT_SPEED * (1 + 1e-6))
    assert np.all(np.abs(np.diff(traj.qd, axis=0) / traj.dt) <= MAX_JOINT_ACCEL * (1 + 1e-6))
    # The planner checks every `resolution` rad with the full margin; between those checks, every
    # sample must keep at least half of it (the margin is there to cover the gaps).
    half = CollisionChecker(
        checker.arm, checker.obstacles, margin=checker.margin / 2, attached=checker.attached
    )
    with half.preserved():
        bad = [(i, half.first_contact(q)) for i, q in enumerate(traj.q) if not half.is_valid(q)]
    assert not bad, bad[:3]


def test_free_query_goes_straight(cell) -> None:
    _, arm, checker, _, _ = cell
    planner = MotionPlanner(arm, checker, seed=1)
    goal = HOME_Q + np.array([0.4, 0.1, -0.1, 0.0, 0.0, 0.5])
    result = planner.plan(HOME_Q, goal)
    assert result.status is MotionStatus.OK, result.cause
    assert len(result.path) == 2
    np.testing.assert_allclose(result.trajectory.q[0], HOME_Q)
    np.testing.assert_allclose(result.trajectory.q[-1], goal)
    assert result.planning_ms > 0 and result.checks > 0
    _assert_follows_limits_and_is_free(result, checker)


def _around_the_post(planner):
    a = planner.plan_to_pose(HOME_Q, _down(0.5, 0.22, 0.10))
    assert a.ok, a.cause
    return a.path[-1], _down(0.5, -0.22, 0.10)


def test_plan_around_an_obstacle_with_ompl(cell) -> None:
    _, arm, checker, _, _ = cell
    planner = MotionPlanner(arm, checker, seed=2)
    q_a, T_b = _around_the_post(planner)
    q_b = planner.plan_to_pose(HOME_Q, T_b).path[-1]
    assert not planner._segment_free(q_a, q_b)  # the straight line hits the post
    result = planner.plan(q_a, q_b)
    assert result.status is MotionStatus.OK, result.cause
    assert len(result.path) >= 3
    np.testing.assert_allclose(result.trajectory.q[-1], q_b)
    _assert_follows_limits_and_is_free(result, checker)


def test_same_seed_same_path(cell) -> None:
    _, arm, checker, _, _ = cell
    paths = []
    for _ in range(2):
        planner = MotionPlanner(arm, checker, seed=7)
        q_a, T_b = _around_the_post(planner)
        paths.append(planner.plan_to_pose(q_a, T_b).path)
    np.testing.assert_allclose(paths[0], paths[1])


def test_plan_to_pose_reaches_the_tcp_pose_with_the_nearest_solution(cell) -> None:
    _, arm, checker, _, _ = cell
    planner = MotionPlanner(arm, checker, seed=3)
    T = _down(0.35, 0.15, 0.2)
    result = planner.plan_to_pose(HOME_Q, T)
    assert result.ok, result.cause
    q_end = result.trajectory.q[-1]
    np.testing.assert_allclose(planner.tcp_pose(q_end), T, atol=1e-6)
    set_arm_config(arm, q_end)
    from robot.arm import tcp_pose

    np.testing.assert_allclose(tcp_pose(arm), T, atol=1e-5)  # pybullet agrees on the TCP
    set_arm_config(arm, HOME_Q)
    assert np.linalg.norm(q_end - HOME_Q) < 1.5  # the same arm branch, not a flip


def test_plan_to_pose_goes_to_the_preferred_branch_though_another_is_nearer(cell) -> None:
    _, arm, checker, _, _ = cell
    planner = MotionPlanner(arm, checker, time_limit=10.0, seed=3)  # the search ends at its first path
    home = branch(HOME_Q)
    flipped = next(  # the home pose with the wrist flipped over
        q for q in ik(fk(HOME_Q)) if branch(q) == (home[0], home[1], not home[2])
    )
    T = _down(0.35, 0.15, 0.2)
    nearest = planner.plan_to_pose(flipped, T)
    preferred = planner.plan_to_pose(flipped, T, prefer=home)
    assert nearest.ok and preferred.ok, (nearest.cause, preferred.cause)
    assert branch(nearest.path[-1]) != home  # nearest first: the start's own branch
    assert branch(preferred.path[-1]) == home
    np.testing.assert_allclose(planner.tcp_pose(preferred.path[-1]), T, atol=1e-6)


def test_unreachable_pose_is_reported(cell) -> None:
    _, arm, checker, _, _ = cell
    result = MotionPlanner(arm, checker).plan_to_pose(HOME_Q, _down(1.6, 0.0, 0.2))
    assert result.status is MotionStatus.UNREACHABLE
    assert "no IK solution" in result.cause and "(1.600, 0.000" in result.cause
    assert result.trajectory is None


def test_goal_in_collision_names_the_obstacle(cell) -> None:
    _, arm, checker, _, _ = cell
    result = MotionPlanner(arm, checker).plan_to_pose(HOME_Q, _down(0.5, 0.0, 0.08))
    assert result.status is MotionStatus.GOAL_IN_COLLISION
    assert "'post'" in result.cause


def test_start_in_collision_is_reported(cell) -> None:
    _, arm, checker, _, _ = cell
    planner = MotionPlanner(arm, checker)
    inside = planner.plan_to_pose(HOME_Q, _down(0.3, 0.2, 0.1)).path[-1].copy()
    inside[1] += 0.6  # shoulder down into the table
    result = planner.plan(inside, HOME_Q)
    assert result.status is MotionStatus.START_IN_COLLISION
    assert "'table'" in result.cause


def test_goal_outside_joint_limits_is_unreachable(cell) -> None:
    _, arm, checker, _, _ = cell
    goal = HOME_Q.copy()
    goal[2] = 4.0
    result = MotionPlanner(arm, checker).plan(HOME_Q, goal)
    assert result.status is MotionStatus.UNREACHABLE and "joint 3" in result.cause


def _trap(cid: int, arm) -> list[int]:
    """A closed box around the gripper at HOME_Q; the roof's hole fits the wrist, not the gripper."""
    set_arm_config(arm, HOME_Q)

    def aabb(links):
        boxes = [p.getAABB(arm.body, link, physicsClientId=cid) for link in links]
        return np.min([b[0] for b in boxes], axis=0), np.max([b[1] for b in boxes], axis=0)

    glo, ghi = aabb([link for link in arm.gripper_links if link != arm.tcp_link])
    wlo, whi = aabb([arm.arm_joints[5]])
    lo, hi = np.minimum(glo, wlo) - 0.02, np.maximum(ghi, whi) + 0.02
    lo[2] = glo[2] - 0.02
    z, t = ghi[2] + 0.012, 0.01
    hlo, hhi = wlo - 0.012, whi + 0.012
    parts = [
        ([lo[0] - t, lo[1] - t, lo[2] - t], [hi[0] + t, hi[1] + t, lo[2]]),
        ([lo[0] - t, lo[1] - t, lo[2]], [lo[0], hi[1] + t, z]),
        ([hi[0], lo[1] - t, lo[2]], [hi[0] + t, hi[1] + t, z]),
        ([lo[0], lo[1] - t, lo[2]], [hi[0], lo[1], z]),
        ([lo[0], hi[1], lo[2]], [hi[0], hi[1] + t, z]),
        ([lo[0] - t, lo[1] - t, z], [hlo[0], hi[1] + t, z + t]),
        ([hhi[0], lo[1] - t, z], [hi[0] + t, hi[1] + t, z + t]),
        ([hlo[0], lo[1] - t, z], [hhi[0], hlo[1], z + t]),
        ([hlo[0], hhi[1], z], [hhi[0], hi[1] + t, z + t]),
    ]
    return [_box(cid, a, b) for a, b in parts]


def test_blocked_path_times_out_with_the_cause_never_hangs() -> None:
    cid = p.connect(p.DIRECT)
    try:
        arm = load_arm(cid)
        walls = _trap(cid, arm)
        checker = CollisionChecker(arm, walls)
        goal = HOME_Q.copy()
        goal[0] = 1.0
        assert checker.is_valid(HOME_Q) and checker.is_valid(goal)
        started = time.perf_counter()
        result = MotionPlanner(arm, checker, time_limit=0.3, seed=0).plan(HOME_Q, goal)
        assert time.perf_counter() - started < 1.5
        assert result.status is MotionStatus.TIMEOUT
        assert (
            "by RRTConnect within the 0.30 s time limit" in result.cause
            and "straight way is blocked" in result.cause
        )
        np.testing.assert_allclose(get_arm_config(arm), HOME_Q)  # the physics state is back
    finally:
        p.disconnect(cid)


@pytest.mark.parametrize("name", ["RRTConnect", "RRT", "RRTstar", "KPIECE1", "PRM", "BITstar"])
def test_planners_by_name(cell, name: str) -> None:
    _, arm, checker, _, _ = cell
    assert name in PLANNERS
    # A generous limit: it only matters on a slow machine (each planner's search is seeded).
    optimal = name in ("RRTstar", "BITstar")
    limit = 20.0 if optimal else 3.0
    planner = MotionPlanner(arm, checker, planner=name, time_limit=limit, seed=4)
    q_a, T_b = _around_the_post(planner)
    result = planner.plan_to_pose(q_a, T_b)
    assert result.ok, f"{name}: {result.cause}"
    _assert_follows_limits_and_is_free(result, checker)
    if optimal:
        # Asymptotically optimal planners stop at their first path unless asked to optimise, rather
        # than refine it until the time limit (a behaviour, not a speed target: bench/motion.py times them).
        assert result.planning_ms < 0.5 * limit * 1000.0


def test_unknown_planner_lists_the_choices(cell) -> None:
    _, arm, checker, _, _ = cell
    with pytest.raises(ValueError, match="unknown OMPL planner 'Magic'.*RRTConnect"):
        MotionPlanner(arm, checker, planner="Magic")


def test_cartesian_descent_is_a_straight_tcp_line(cell) -> None:
    _, arm, checker, _, _ = cell
    planner = MotionPlanner(arm, checker, seed=5)
    q_above = planner.plan_to_pose(HOME_Q, _down(0.35, -0.2, 0.2)).path[-1]
    result = planner.cartesian(q_above, _down(0.35, -0.2, 0.05))
    assert result.ok, result.cause
    xyz = np.array([planner.tcp_pose(q)[:3, 3] for q in result.trajectory.q])
    np.testing.assert_allclose(xyz[:, :2], [[0.35, -0.2]] * len(xyz), atol=1e-3)
    assert xyz[0, 2] == pytest.approx(0.2, abs=1e-6) and xyz[-1, 2] == pytest.approx(0.05, abs=1e-6)
    assert np.all(np.diff(xyz[:, 2]) <= 1e-4)  # always downwards
    _assert_follows_limits_and_is_free(result, checker)


def test_cartesian_blocked_and_unreachable(cell) -> None:
    _, arm, checker, _, _ = cell
    planner = MotionPlanner(arm, checker)
    q_a = planner.plan_to_pose(HOME_Q, _down(0.5, 0.22, 0.10)).path[-1]
    blocked = planner.cartesian(q_a, _down(0.5, -0.22, 0.10))
    assert blocked.status is MotionStatus.NO_PATH and "'post'" in blocked.cause
    far = planner.cartesian(HOME_Q, _down(1.3, 0.0, 0.3))
    assert far.status is MotionStatus.UNREACHABLE and "reach" in far.cause


def test_bad_arguments_are_refused(cell) -> None:
    _, arm, checker, _, _ = cell
    with pytest.raises(ValueError, match="time_limit"):
        MotionPlanner(arm, checker, time_limit=0)
    planner = MotionPlanner(arm, checker)
    with pytest.raises(ValueError, match="6 finite joint angles"):
        planner.plan(HOME_Q[:5], HOME_Q)
    with pytest.raises(ValueError, match="4x4"):
        planner.plan_to_pose(HOME_Q, np.eye(3))


def test_planning_prints_nothing(cell, capfd) -> None:
    _, arm, checker, _, _ = cell
    capfd.readouterr()
    for seed in (1, 2):  # the second reseed is the one OMPL would complain about
        planner = MotionPlanner(arm, checker, seed=seed)
        q_a, T_b = _around_the_post(planner)
        assert planner.plan_to_pose(q_a, T_b).ok
    out, err = capfd.readouterr()
    assert out == "" and err == ""


class _Failing(CollisionChecker):
    """A checker whose pybullet 'goes away' after a number of checks."""

    def __init__(self, *args, after: int, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.after = after

    def is_valid(self, q) -> bool:
        if self.checks >= self.after:
            raise RuntimeError("physics server went away")
        return super().is_valid(q)


def test_an_error_inside_the_validity_checker_surfaces_cleanly(cell) -> None:
    _, arm, checker, table, post = cell
    q_a, T_b = _around_the_post(MotionPlanner(arm, checker, seed=1))
    q_b = MotionPlanner(arm, checker).plan_to_pose(HOME_Q, T_b).path[-1]
    failing = _Failing(arm, [table, post], after=60)  # past the end checks and the straight-line try
    started = time.perf_counter()
    with pytest.raises(RuntimeError, match="went away"):
        MotionPlanner(arm, failing, seed=1, time_limit=0.3).plan(q_a, q_b)
    assert time.perf_counter() - started < 1.5
    assert failing.checks >= 60  # it did reach OMPL's search
    np.testing.assert_allclose(get_arm_config(arm), HOME_Q)


def test_a_held_object_is_carried_over_the_wall(cell) -> None:
    cid, arm, _, table, post = cell
    from robot.collision import Attached

    planner = MotionPlanner(arm, CollisionChecker(arm, [table, post]), seed=6)
    q_a = planner.plan_to_pose(HOME_Q, _down(0.5, 0.22, 0.16)).path[-1]
    q_b = planner.plan_to_pose(HOME_Q, _down(0.5, -0.22, 0.16)).path[-1]
    held = _box(cid, (0.2, 0.2, 0.3), (0.24, 0.24, 0.42))  # 12 cm tall, parked out of the way
    try:
        hanging = np.eye(4)
        hanging[2, 3] = 0.05  # its centre 5 cm below the TCP (the TCP's z points down)
        checker = CollisionChecker(arm, [table, post, held], attached=Attached(held, hanging))
        assert checker.is_valid(q_a) and checker.is_valid(q_b)
        result = MotionPlanner(arm, checker, seed=6).plan(q_a, q_b)
        assert result.ok, result.cause
        _assert_follows_limits_and_is_free(result, checker)
        lowest = min(checker.held_object_pose(q)[2, 3] for q in result.trajectory.q[::8])
        assert lowest < 0.16 + 0.06 + 0.05  # it started beside the wall, below its top ...
        top = max(checker.held_object_pose(q)[2, 3] for q in result.trajectory.q[::8])
        assert top > 0.16 + 0.06  # ... and went over it
    finally:
        p.removeBody(held, physicsClientId=cid)


def test_cartesian_velocity_scale_slows_the_stroke(cell) -> None:
    _, arm, checker, _, _ = cell
    planner = MotionPlanner(arm, checker)
    q_above = planner.plan_to_pose(HOME_Q, _down(0.35, -0.2, 0.2)).path[-1]
    fast = planner.cartesian(q_above, _down(0.35, -0.2, 0.05))
    slow = planner.cartesian(q_above, _down(0.35, -0.2, 0.05), velocity_scale=0.25)
    assert fast.ok and slow.ok
    assert slow.trajectory.duration > 1.5 * fast.trajectory.duration
    assert np.abs(slow.trajectory.qd).max() <= 0.25 * MAX_JOINT_SPEED[0] * (1 + 1e-6)


def test_start_equal_to_goal_is_a_hold(cell) -> None:
    _, arm, checker, _, _ = cell
    result = MotionPlanner(arm, checker).plan(HOME_Q, HOME_Q.copy())
    assert result.ok and len(result.trajectory) == 1
    np.testing.assert_allclose(result.trajectory.q[0], HOME_Q)
