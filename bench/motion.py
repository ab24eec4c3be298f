"""Motion benchmarks: OMPL planning time on tabletop pick/place queries, collision checks, IK.

`python -m bench motion [--queries N]` prints three tables, each with its baseline from the same run:
- planning per query (median, p95): `MotionPlanner.plan` (straight-line try, RRTConnect, shortcutting,
  TOPP-RA) next to plain OMPL (the same RRTConnect and validity checker, no simplification);
- collision checks per second through pybullet: our checker (box broad phase, one joint reset call)
  next to the plain way (six resetJointState calls, getClosestPoints on every pair);
- IK time per call: ur-analytic-ik raw, our `ik` / `ik_closest` on top of it, pybullet's numeric
  calculateInverseKinematics (one solution, with its position error).
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

SEED = 11


@dataclass
class _Scene:
    cid: int
    arm: object
    table: int
    objects: list[tuple[int, float, float, float]]  # body, x, y, top z


def _box(p, cid: int, half, xyz) -> int:  # noqa: ANN001
    shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=list(half), physicsClientId=cid)
    return p.createMultiBody(0.0, shape, basePosition=list(xyz), physicsClientId=cid)


def _cylinder(p, cid: int, r: float, h: float, xy) -> int:  # noqa: ANN001
    shape = p.createCollisionShape(p.GEOM_CYLINDER, radius=r, height=h, physicsClientId=cid)
    return p.createMultiBody(0.0, shape, basePosition=[xy[0], xy[1], h / 2], physicsClientId=cid)


def _scene(rng: np.random.Generator, n_objects: int = 6) -> _Scene:
    """A table with bottles and boxes at random, non-overlapping spots of the work area."""
    import pybullet as p

    from robot.arm import load_arm

    cid = p.connect(p.DIRECT)
    arm = load_arm(cid)
    table = _box(p, cid, (0.5, 0.6, 0.02), (0.45, 0.0, -0.02))
    objects: list[tuple[int, float, float, float]] = []
    spots: list[np.ndarray] = []
    while len(objects) < n_objects:
        xy = rng.uniform([0.3, -0.3], [0.7, 0.3])
        if any(np.linalg.norm(xy - s) < 0.12 for s in spots):
            continue
        spots.append(xy)
        if rng.random() < 0.5:
            h = float(rng.uniform(0.15, 0.25))  # a bottle
            body = _cylinder(p, cid, 0.035, h, xy)
        else:
            h = float(rng.uniform(0.04, 0.10))  # a box or a fruit
            body = _box(p, cid, (0.04, 0.03, h / 2), (xy[0], xy[1], h / 2))
        objects.append((body, float(xy[0]), float(xy[1]), h))
    return _Scene(cid, arm, table, objects)


def _tcp_down(x: float, y: float, z: float, yaw: float) -> np.ndarray:
    from robot.arm import HOME_Q, TCP_IN_TOOL0
    from robot.kinematics import fk

    T = fk(HOME_Q)
    T[:3, 3] += T[:3, 2] * TCP_IN_TOOL0
    c, s = np.cos(yaw), np.sin(yaw)
    Rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    T[:3, :3] = Rz @ T[:3, :3]
    T[:3, 3] = [x, y, z]
    return T


def _queries(scene: _Scene, rng: np.random.Generator, n: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """Joint-space (start, goal) pairs as pick and place make them: home -> above an object ->
    above a place spot -> above the next object ..., every goal a valid IK solution nearest the start."""
    from robot.arm import HOME_Q
    from robot.collision import CollisionChecker
    from robot.kinematics import ik_all_closest

    checker = CollisionChecker(scene.arm, [scene.table] + [o[0] for o in scene.objects])  # type: ignore[arg-type]
    out: list[tuple[np.ndarray, np.ndarray]] = []
    q = HOME_Q.copy()
    tries = 0
    while len(out) < n and tries < 50 * n:
        tries += 1
        if len(out) % 2 == 0:  # above an object (pre-grasp), 10 cm over its top
            _, x, y, top = scene.objects[int(rng.integers(len(scene.objects)))]
            T = _tcp_down(x, y, top + 0.10, float(rng.uniform(-1.5, 1.5)))
        else:  # above a place spot, low enough that bottles may stand in the way
            x, y = rng.uniform([0.3, -0.3], [0.7, 0.3])
            T = _tcp_down(float(x), float(y), float(rng.uniform(0.12, 0.30)), float(rng.uniform(-1.5, 1.5)))
        with checker.preserved():
            goal = next((g for g in ik_all_closest(_flange(T), q) if checker.is_valid(g)), None)
        if goal is None or np.allclose(goal, q):
            continue
        out.append((q, goal))
        q = goal
    return out


def _flange(T_tcp: np.ndarray) -> np.ndarray:
    from robot.arm import TCP_IN_TOOL0

    offset = np.eye(4)
    offset[2, 3] = TCP_IN_TOOL0
    return T_tcp @ np.linalg.inv(offset)


def _raw_ompl(checker, qs: np.ndarray, qg: np.ndarray, time_limit: float, seed: int) -> tuple[float, bool]:  # noqa: ANN001
    """Plain OMPL: the same space, RRTConnect and validity callable; no straight-line try, no simplifier."""
    import ompl.geometric as og
    import ompl.util as ou

    from robot.motion import joint_space

    t0 = time.perf_counter()
    ou.RNG.setSeed(seed)
    space = joint_space()  # the very space MotionPlanner searches
    ss = og.SimpleSetup(space)
    ss.setStateValidityChecker(lambda s: checker.is_valid((s[0], s[1], s[2], s[3], s[4], s[5])))
    ss.getSpaceInformation().setStateValidityCheckingResolution(0.04 / space.getMaximumExtent())
    start, goal = space.allocState(), space.allocState()
    for i in range(6):
        start[i], goal[i] = float(qs[i]), float(qg[i])
    ss.setStartAndGoalStates(start, goal)
    ss.setPlanner(og.RRTConnect(ss.getSpaceInformation()))
    with checker.preserved():
        solved = ss.solve(time_limit)
    return (time.perf_counter() - t0) * 1000.0, bool(solved) and ss.haveExactSolutionPath()


def _stats(values: list[float]) -> str:
    if not values:
        return f"{'-':>8} {'-':>8}"
    return f"{np.median(values):8.1f} {np.percentile(values, 95):8.1f}"


def bench_planning(n_queries: int) -> None:
    from robot.collision import CollisionChecker
    from robot.motion import MotionPlanner

    rng = np.random.default_rng(SEED)
    ours_total: list[float] = []
    ours_plan: list[float] = []
    raw: list[float] = []
    blocked_ours: list[float] = []
    blocked_raw: list[float] = []
    fails = {"ours": 0, "raw": 0}
    # Collision checks per query: a figure that does not depend on the machine's load.
    n_ours: list[float] = []
    n_raw: list[float] = []
    nb_ours: list[float] = []
    nb_raw: list[float] = []
    durations: list[float] = []
    scenes = 4
    for k in range(scenes):
        scene = _scene(rng)
        obstacles = [scene.table] + [o[0] for o in scene.objects]
        checker = CollisionChecker(scene.arm, obstacles)  # type: ignore[arg-type]
        planner = MotionPlanner(scene.arm, checker, time_limit=2.0, seed=SEED + k)  # type: ignore[arg-type]
        queries = _queries(scene, rng, n_queries // scenes)
        # Plus queries that OMPL must really solve: those whose straight joint line is blocked.
        with checker.preserved():
            hard = [
                qq for qq in _queries(scene, rng, 6 * n_queries // scenes) if not planner._segment_free(*qq)
            ]
        for i, (qs, qg) in enumerate(queries + hard[: n_queries // scenes // 2]):
            result = planner.plan(qs, qg)
            checks0 = checker.checks
            ms_raw, ok_raw = _raw_ompl(checker, qs, qg, 2.0, SEED + 100 * k + i + 1)
            checks_raw = checker.checks - checks0
            fails["ours"] += not result.ok
            fails["raw"] += not ok_raw
            ours_total.append(result.planning_ms)
            ours_plan.append(result.planning_ms - result.timing_ms)
            raw.append(ms_raw)
            n_ours.append(result.checks)
            n_raw.append(checks_raw)
            if result.trajectory is not None:
                durations.append(result.trajectory.duration)
            if result.path is not None and len(result.path) > 2:  # the straight line was blocked
                blocked_ours.append(result.planning_ms - result.timing_ms)
                blocked_raw.append(ms_raw)
                nb_ours.append(result.checks)
                nb_raw.append(checks_raw)
        import pybullet as p

        p.disconnect(scene.cid)
    print(
        f"\nPlanning per query ({len(raw)} tabletop pick/place queries, {scenes} random scenes, seed {SEED};"
        " time limit 2 s)"
    )
    print(f"{'':44} {'median':>8} {'p95':>8}   ms  {'checks (median)':>15}")
    print(f"{'MotionPlanner.plan, total (incl. TOPP-RA)':44} {_stats(ours_total)}")
    print(f"{'MotionPlanner.plan, planning only':44} {_stats(ours_plan)}  {np.median(n_ours):15.0f}")
    print(f"{'plain OMPL RRTConnect (no simplification)':44} {_stats(raw)}  {np.median(n_raw):15.0f}")
    print(f"{'  only queries whose straight line is blocked':44}   n = {len(blocked_ours)}")
    print(f"{'  MotionPlanner.plan, planning only':44} {_stats(blocked_ours)}  {np.median(nb_ours):15.0f}")
    print(f"{'  plain OMPL RRTConnect':44} {_stats(blocked_raw)}  {np.median(nb_raw):15.0f}")
    print(
        f"failures: ours {fails['ours']}, plain OMPL {fails['raw']};"
        f" median trajectory {np.median(durations):.2f} s"
    )


def bench_collision(n: int = 3000) -> None:
    import pybullet as p

    from robot.collision import CollisionChecker

    rng = np.random.default_rng(SEED)
    scene = _scene(rng)
    arm = scene.arm
    obstacles = [scene.table] + [o[0] for o in scene.objects]
    checker = CollisionChecker(arm, obstacles)  # type: ignore[arg-type]
    lo, hi = np.array([-np.pi, -np.pi, -np.pi, -np.pi, -np.pi, -np.pi]), -np.array([-np.pi] * 6)
    Q = [tuple(q) for q in rng.uniform(lo, hi, (n, 6))]
    with checker.preserved():
        valid = [q for q in Q if checker.is_valid(q)]
    topo = checker.topology
    cid, body = arm.client, arm.body  # type: ignore[attr-defined]

    def plain(q) -> bool:  # noqa: ANN001
        for j, v in zip(arm.arm_joints, q, strict=True):  # type: ignore[attr-defined]
            p.resetJointState(body, j, v, physicsClientId=cid)
        for obs in obstacles:
            for link in topo.moving_links:
                if p.getClosestPoints(body, obs, checker.margin, linkIndexA=link, physicsClientId=cid):
                    return False
        for a, b in topo.self_pairs:
            if p.getClosestPoints(body, body, 0.0, linkIndexA=a, linkIndexB=b, physicsClientId=cid):
                return False
        return True

    def rate(f: Callable[[tuple[float, ...]], bool], qs: list) -> float:  # noqa: ANN001
        with checker.preserved():
            t0 = time.perf_counter()
            for q in qs:
                f(q)
            return len(qs) / (time.perf_counter() - t0)

    with checker.preserved():
        agree = all(plain(q) == checker.is_valid(q) for q in Q[:500])
    print(
        f"\nCollision checks per second ({len(obstacles)} obstacles, {len(topo.self_pairs)} self pairs;"
        f" {len(valid)}/{n} random configurations free; verdicts agree: {agree})"
    )
    print(f"{'':44} {'random q':>10} {'free q':>10}")
    print(
        f"{'CollisionChecker.is_valid':44} {rate(checker.is_valid, Q):10.0f}"
        f" {rate(checker.is_valid, valid):10.0f}"
    )
    print(f"{'plain pybullet (no broad phase)':44} {rate(plain, Q):10.0f} {rate(plain, valid):10.0f}")
    p.disconnect(scene.cid)


def bench_ik(n: int = 2000) -> None:
    import pybullet as p
    import ur_analytic_ik

    from robot.arm import load_arm, set_arm_config
    from robot.kinematics import fk, ik, ik_closest

    rng = np.random.default_rng(SEED)
    qs = rng.uniform(-np.pi, np.pi, (n, 6))
    poses = [fk(q) for q in qs]

    def per_call(f: Callable[[int], object], count: int) -> float:
        t0 = time.perf_counter()
        for i in range(count):
            f(i)
        return (time.perf_counter() - t0) / count * 1e6

    raw_us = per_call(lambda i: ur_analytic_ik.ur5.inverse_kinematics(poses[i]), n)
    ik_us = per_call(lambda i: ik(poses[i]), n)
    closest_us = per_call(lambda i: ik_closest(poses[i], qs[i]), n)
    fk_us = per_call(lambda i: fk(qs[i]), n)
    cid = p.connect(p.DIRECT)
    arm = load_arm(cid)
    m = n // 4
    errors = []

    def numeric(i: int) -> None:
        T = poses[i]
        from robot.collision import _matrix_to_pose

        pos, orn = _matrix_to_pose(T)
        sol = p.calculateInverseKinematics(
            arm.body,
            arm.flange_link,
            pos,
            orn,
            maxNumIterations=100,
            residualThreshold=1e-6,
            physicsClientId=cid,
        )
        errors.append((i, np.array(sol[:6])))

    pb_us = per_call(numeric, m)
    err = []
    for i, q in errors:
        set_arm_config(arm, q)
        err.append(float(np.linalg.norm(fk(q)[:3, 3] - poses[i][:3, 3])))
    p.disconnect(cid)
    print(f"\nIK per call ({n} random reachable poses)")
    print(f"{'':44} {'us/call':>10}  solutions")
    print(f"{'ur-analytic-ik (raw C++ call)':44} {raw_us:10.1f}  up to 8")
    print(f"{'robot.kinematics.ik (wrap, limits, check)':44} {ik_us:10.1f}  up to 8")
    print(f"{'robot.kinematics.ik_closest':44} {closest_us:10.1f}  1")
    print(
        f"{'pybullet.calculateInverseKinematics':44} {pb_us:10.1f}  1, median position error"
        f" {np.median(err) * 1000:.1f} mm"
    )
    print(f"{'robot.kinematics.fk (numpy DH)':44} {fk_us:10.1f}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench motion")
    parser.add_argument("--queries", type=int, default=80)
    args, _ = parser.parse_known_args(argv or [])
    from robot.quiet import quiet_ompl

    quiet_ompl()
    bench_planning(args.queries)
    bench_collision()
    bench_ik()
    return 0


if __name__ == "__main__":
    import sys

    from robot.quiet import exit_quietly

    code = main(sys.argv[1:])
    exit_quietly(code)
