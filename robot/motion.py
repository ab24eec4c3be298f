"""The motion planning facade: joint-space OMPL plans, pose goals through IK, straight Cartesian strokes.

`MotionPlanner.plan(q_start, q_goal)` checks both ends, tries the straight joint-space line, else
asks an OMPL geometric planner (RRTConnect by default, any of PLANNERS by name) with a hard time
limit, shortcuts the path (OMPL's rope shortcut + vertex reduction), and times it with TOPP-RA
(`robot.timing`): joint-space paths are followed exactly, at rest at each waypoint; Cartesian
strokes are dense and get one smooth profile. `plan_to_pose` tries the IK solution nearest the
start first, then the others; `cartesian` walks the TCP along a straight line, IK step by step.
Collisions come from a `CollisionChecker` (same pybullet client as the physics; see collision.py),
checked every `resolution` rad along each motion. Every outcome is a `MotionResult` whose status
says what happened and whose cause says why; only programming errors (bad shapes) raise.

OMPL's random numbers come from one process-wide generator; with `seed` set, it is reseeded before
every query, so the same query on the same scene gives the same path.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from enum import Enum
from typing import TYPE_CHECKING, Any

import numpy as np

from robot.collision import CollisionChecker
from robot.kinematics import (
    JOINT_LIMITS,
    MAX_JOINT_ACCEL,
    MAX_JOINT_SPEED,
    branch,
    fk,
    ik_all_closest,
    within_limits,
)
from robot.timing import PHYSICS_DT, TimingError, Trajectory, hold, time_parameterize

if TYPE_CHECKING:
    from robot.arm import Arm


class MotionStatus(Enum):
    OK = "ok"
    UNREACHABLE = "unreachable"  # no IK solution, a joint out of range, a singular Cartesian line
    START_IN_COLLISION = "start in collision"
    GOAL_IN_COLLISION = "goal in collision"  # every IK solution of the goal collides, too
    NO_PATH = "no path"  # a straight Cartesian line is blocked; the planner gave up early
    TIMEOUT = "timeout"  # no collision-free path within the time limit: blocked or too narrow a way


@dataclass
class MotionResult:
    status: MotionStatus
    trajectory: Trajectory | None = None
    cause: str = ""
    planning_ms: float = 0.0  # planning incl. IK, simplification and timing
    path: np.ndarray | None = None  # the waypoints the trajectory follows (M, 6)
    checks: int = 0  # collision checks spent
    timing_ms: float = 0.0  # of planning_ms, the part spent in time parameterisation

    @property
    def ok(self) -> bool:
        return self.status is MotionStatus.OK


# OMPL geometric planners offered by name (the CLI can list these without importing ompl).
PLANNER_NAMES = (
    "RRTConnect", "RRT", "RRTstar", "InformedRRTstar", "SORRTstar", "AORRTC", "BITstar", "PRM",
    "PRMstar", "FMT", "BFMT", "KPIECE1", "BKPIECE1", "LBKPIECE1",
)  # fmt: skip


class _Planners(Mapping[str, Callable[[Any], Any]]):
    """Name -> OMPL planner class (called with a SpaceInformation); ompl is imported on first use."""

    def __getitem__(self, name: str) -> Callable[[Any], Any]:
        if name not in PLANNER_NAMES:
            raise KeyError(name)
        import ompl.geometric as og

        return getattr(og, name)  # type: ignore[no-any-return]

    def __contains__(self, name: object) -> bool:
        return name in PLANNER_NAMES

    def __iter__(self) -> Iterator[str]:
        return iter(PLANNER_NAMES)

    def __len__(self) -> int:
        return len(PLANNER_NAMES)


PLANNERS: Mapping[str, Callable[[Any], Any]] = _Planners()


def _pose_matrix(xyz: Any, quat: Any) -> np.ndarray:
    x, y, z, w = (float(v) for v in quat)
    R = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = [float(v) for v in xyz]
    return T


def _rotvec(R: np.ndarray) -> np.ndarray:
    """Axis * angle of a rotation matrix."""
    c = float(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0))
    angle = math.acos(c)
    if angle < 1e-9:
        return np.zeros(3)
    if math.pi - angle < 1e-6:  # half turn: axis from the diagonal
        axis = np.sqrt(np.maximum((np.diag(R) + 1.0) / 2.0, 0.0))
        i = int(np.argmax(axis))
        for j in range(3):
            if j != i:
                axis[j] = math.copysign(axis[j], R[i, j] + R[j, i])
        return axis / np.linalg.norm(axis) * angle
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]) / (2.0 * math.sin(angle))
    return w * angle


def _rotation(rv: np.ndarray) -> np.ndarray:
    angle = float(np.linalg.norm(rv))
    if angle < 1e-12:
        return np.eye(3)
    k = rv / angle
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * (K @ K)


def _fmt_xyz(T: np.ndarray) -> str:
    x, y, z = T[:3, 3]
    return f"({x:.3f}, {y:.3f}, {z:.3f}) m"


@dataclass
class _Budget:
    limit: float
    start: float = field(default_factory=time.perf_counter)

    def left(self) -> float:
        return self.limit - (time.perf_counter() - self.start)


def joint_space() -> Any:
    """The UR5's 6-D joint space for OMPL, bounded by its joint limits (rad)."""
    import ompl.base as ob

    space = ob.RealVectorStateSpace(6)
    bounds = ob.RealVectorBounds(6)
    for i, (lo, hi) in enumerate(JOINT_LIMITS):
        bounds.setLow(i, float(lo))
        bounds.setHigh(i, float(hi))
    space.setBounds(bounds)
    return space


class MotionPlanner:
    """Plans collision-free, time-parameterised motions of `arm` under `checker`."""

    def __init__(
        self,
        arm: Arm,
        checker: CollisionChecker,
        planner: str = "RRTConnect",
        time_limit: float = 2.0,
        seed: int | None = None,
        resolution: float = 0.04,
        simplify: bool = True,
        velocity_scale: float = 1.0,
        acceleration_scale: float = 1.0,
        dt: float = PHYSICS_DT,
        planner_range: float | None = 0.7,
        optimize: bool = False,
    ) -> None:
        if planner not in PLANNERS:
            raise ValueError(f"unknown OMPL planner {planner!r}; choose one of: {', '.join(PLANNER_NAMES)}")
        if not time_limit > 0:
            raise ValueError(f"time_limit must be > 0 s, got {time_limit}")
        if not resolution > 0:
            raise ValueError(f"resolution must be > 0 rad, got {resolution}")
        if planner_range is not None and not planner_range > 0:
            raise ValueError(f"planner_range must be > 0 rad (or None: OMPL's default), got {planner_range}")
        for name, scale in (("velocity_scale", velocity_scale), ("acceleration_scale", acceleration_scale)):
            if not 0 < scale <= 1:
                raise ValueError(f"{name} must be in (0, 1], got {scale}")
        self.arm = arm
        self.checker = checker
        self.planner = planner
        self.time_limit = float(time_limit)
        self.seed = seed
        self.resolution = float(resolution)  # rad between collision checks along a motion
        self.simplify = simplify
        # Longest tree edge (rad). OMPL's default, a fifth of the space's extent, is 6 rad for the
        # UR5's +-2 pi joints: edges that long mostly fail and wander. 0.7 rad: fewest checks in bench.
        self.planner_range = None if planner_range is None else float(planner_range)
        # Asymptotically optimal planners (RRTstar, BITstar, PRMstar, ...) would use the whole time
        # limit; unless asked to optimise, the first path ends the search (shortcutting follows).
        self.optimize = optimize
        self.vmax = MAX_JOINT_SPEED * velocity_scale
        self.amax = MAX_JOINT_ACCEL * acceleration_scale
        self.dt = dt
        self._base = _pose_matrix(*arm.base_pose)
        self._base_inv = np.linalg.inv(self._base)
        self._tcp_inv = np.linalg.inv(np.asarray(arm.tcp_offset, dtype=float))

    # -- frames ---------------------------------------------------------------------------------
    def tcp_pose(self, q: np.ndarray) -> np.ndarray:
        """World pose of the TCP at `q`, from the DH model (no pybullet)."""
        return self._base @ fk(q) @ np.asarray(self.arm.tcp_offset, dtype=float)

    def flange_goal(self, T_tcp: np.ndarray) -> np.ndarray:
        """The flange pose in the arm's base frame that puts the TCP at world pose `T_tcp`."""
        return self._base_inv @ np.asarray(T_tcp, dtype=float) @ self._tcp_inv

    # -- public queries -------------------------------------------------------------------------
    def plan(self, q_start: np.ndarray, q_goal: np.ndarray) -> MotionResult:
        """A collision-free joint-space motion from `q_start` to `q_goal`."""
        budget = _Budget(self.time_limit)
        qs, qg = self._config(q_start, "q_start"), self._config(q_goal, "q_goal")
        checks0 = self.checker.checks
        with self.checker.preserved():
            result = self._ends(qs, [qg])
            if result is None:
                result = self._search(qs, [qg], budget)
        return self._finish(result, budget, checks0)

    def plan_to_pose(
        self,
        q_start: np.ndarray,
        T_tcp_goal: np.ndarray,
        prefer: tuple[bool, bool, bool] | None = None,
    ) -> MotionResult:
        """A motion that ends with the TCP at world pose `T_tcp_goal`; IK solutions closest first,
        those on branch `prefer` (robot.kinematics.branch) before the rest when it is given."""
        budget = _Budget(self.time_limit)
        qs = self._config(q_start, "q_start")
        T = self._pose(T_tcp_goal)
        checks0 = self.checker.checks
        goals = self.goals(T, qs, prefer)
        if not goals:
            return self._finish(
                MotionResult(MotionStatus.UNREACHABLE, cause=self._why_unreachable(T)), budget, checks0
            )
        with self.checker.preserved():
            result = self._ends(qs, goals, direct=False)
            if result is None:
                free = [g for g in goals if self.checker.is_valid(g)]
                # The nearest free solution alone first (the natural motion), then any of the others.
                if self._segment_free(qs, free[0]):
                    result = MotionResult(MotionStatus.OK, path=np.array([qs, free[0]]))
                else:
                    share = budget.left() / (2 if len(free) > 1 else 1)
                    result = self._search(qs, free[:1], _Budget(share))
                    if not result.ok and len(free) > 1 and budget.left() > 0:
                        second = self._search(qs, free[1:], _Budget(budget.left()))
                        if second.ok:
                            result = second
        return self._finish(result, budget, checks0)

    def goals(
        self, T_tcp: np.ndarray, q_ref: np.ndarray, prefer: tuple[bool, bool, bool] | None = None
    ) -> list[np.ndarray]:
        """The IK solutions putting the TCP at `T_tcp`, nearest `q_ref` first; on branch `prefer` first."""
        goals = ik_all_closest(self.flange_goal(T_tcp), q_ref)
        if prefer is not None:
            goals.sort(key=lambda g: branch(g) != prefer)  # stable: nearest first within each
        return goals

    def cartesian(
        self, q_start: np.ndarray, T_tcp_goal: np.ndarray, step: float = 0.005, velocity_scale: float = 1.0
    ) -> MotionResult:
        """A straight-line TCP motion (position lerp, orientation slerp) to world pose `T_tcp_goal`.

        Each `step` (m; or 0.05 rad of turn) gets the IK solution nearest the previous one; a jump
        larger than 0.5 rad on any joint means the line crosses a singularity or leaves the reach.
        `velocity_scale` (0, 1] scales the joint speed and acceleration limits for this stroke
        (a gentle push or descent).
        """
        budget = _Budget(self.time_limit)
        if not step > 0:
            raise ValueError(f"step must be > 0 m, got {step}")
        if not 0 < velocity_scale <= 1:
            raise ValueError(f"velocity_scale must be in (0, 1], got {velocity_scale}")
        qs = self._config(q_start, "q_start")
        T1 = self._pose(T_tcp_goal)
        checks0 = self.checker.checks
        T0 = self.tcp_pose(qs)
        dp = T1[:3, 3] - T0[:3, 3]
        rv = _rotvec(T0[:3, :3].T @ T1[:3, :3])
        n = max(1, int(math.ceil(max(np.linalg.norm(dp) / step, np.linalg.norm(rv) / 0.05))))
        path = [qs]
        with self.checker.preserved():
            contact = self.checker.first_contact(qs)
            if contact is not None:
                return self._finish(
                    MotionResult(MotionStatus.START_IN_COLLISION, cause=f"start: {contact}"), budget, checks0
                )
            q = qs
            for k in range(1, n + 1):
                if budget.left() <= 0:
                    return self._finish(
                        MotionResult(
                            MotionStatus.TIMEOUT,
                            cause=f"Cartesian line not done within {self.time_limit:.2f} s",
                        ),
                        budget,
                        checks0,
                    )
                s = k / n
                Tk = np.eye(4)
                Tk[:3, :3] = T0[:3, :3] @ _rotation(rv * s)
                Tk[:3, 3] = T0[:3, 3] + dp * s
                sols = ik_all_closest(self.flange_goal(Tk), q)
                if not sols:
                    cause = f"the line leaves the reach at step {k}/{n}: {self._why_unreachable(Tk)}"
                    return self._finish(MotionResult(MotionStatus.UNREACHABLE, cause=cause), budget, checks0)
                q_next = sols[0]
                jump = np.abs(q_next - q)
                if jump.max() > 0.5:
                    j = int(np.argmax(jump))
                    cause = (
                        f"the line passes a singularity near TCP {_fmt_xyz(Tk)}: joint {j + 1} would turn"
                        f" {jump[j]:.2f} rad in one {step * 1000:.0f} mm step"
                    )
                    return self._finish(MotionResult(MotionStatus.UNREACHABLE, cause=cause), budget, checks0)
                contact = self.checker.first_contact(q_next)
                if contact is not None:
                    status = MotionStatus.GOAL_IN_COLLISION if k == n else MotionStatus.NO_PATH
                    where = "at the goal" if k == n else f"blocked at {_fmt_xyz(Tk)} (step {k}/{n})"
                    return self._finish(
                        MotionResult(status, cause=f"straight line {where}: {contact}"), budget, checks0
                    )
                path.append(q_next)
                q = q_next
        result = MotionResult(MotionStatus.OK, path=np.array(path))
        return self._finish(result, budget, checks0, smooth=True, velocity_scale=velocity_scale)

    # -- steps --------------------------------------------------------------------------------------
    def _config(self, q: Any, name: str) -> np.ndarray:
        qa = np.asarray(q, dtype=float)
        if qa.shape != (6,) or not np.all(np.isfinite(qa)):
            raise ValueError(f"{name} must be 6 finite joint angles (rad), got {q!r}")
        return qa

    def _pose(self, T: Any) -> np.ndarray:
        Ta = np.asarray(T, dtype=float)
        if Ta.shape != (4, 4) or not np.all(np.isfinite(Ta)):
            raise ValueError(f"a TCP pose must be a finite 4x4 matrix, got shape {Ta.shape}")
        return Ta

    def _why_unreachable(self, T: np.ndarray) -> str:
        shoulder = self._base @ np.array([0.0, 0.0, 0.089159, 1.0])
        d = float(np.linalg.norm(T[:3, 3] - shoulder[:3]))
        return (
            f"no IK solution puts the TCP at {_fmt_xyz(T)} with that orientation"
            f" ({d:.3f} m from the shoulder; the UR5 reaches about 0.85 m at the flange)"
        )

    def _ends(self, qs: np.ndarray, goals: list[np.ndarray], direct: bool = True) -> MotionResult | None:
        """Check start and goals; a free straight line gives the answer at once. None: search."""
        for name, q in (("start", qs), *(("goal", g) for g in goals)):
            if not within_limits(q):
                i = int(np.argmax((q < JOINT_LIMITS[:, 0]) | (q > JOINT_LIMITS[:, 1])))
                lo, hi = JOINT_LIMITS[i]
                cause = (
                    f"{name}: joint {i + 1} at {q[i]:.3f} rad is outside its range [{lo:.3f}, {hi:.3f}] rad"
                )
                return MotionResult(MotionStatus.UNREACHABLE, cause=cause)
        contact = self.checker.first_contact(qs)
        if contact is not None:
            return MotionResult(MotionStatus.START_IN_COLLISION, cause=f"start: {contact}")
        contacts = [self.checker.first_contact(g) for g in goals]
        if all(c is not None for c in contacts):
            lead = (
                "goal"
                if len(goals) == 1
                else f"all {len(goals)} IK solutions of the goal collide; the nearest"
            )
            return MotionResult(MotionStatus.GOAL_IN_COLLISION, cause=f"{lead}: {contacts[0]}")
        for g, c in zip(goals, contacts, strict=True):
            if direct and c is None and self._segment_free(qs, g):
                return MotionResult(MotionStatus.OK, path=np.array([qs, g]))
        return None

    def _segment_free(self, a: np.ndarray, b: np.ndarray) -> bool:
        n = max(1, int(math.ceil(np.linalg.norm(b - a) / self.resolution)))
        return all(self.checker.is_valid(a + (b - a) * (k / n)) for k in range(1, n))

    def _blocker(self, a: np.ndarray, b: np.ndarray) -> str | None:
        n = max(1, int(math.ceil(np.linalg.norm(b - a) / self.resolution)))
        for k in range(1, n):
            c = self.checker.first_contact(a + (b - a) * (k / n))
            if c is not None:
                return c
        return None

    def _search(self, qs: np.ndarray, goals: list[np.ndarray], budget: _Budget) -> MotionResult:
        """OMPL from `qs` to any of `goals` (all valid) within `budget`, simplified."""
        if not goals:
            return MotionResult(MotionStatus.GOAL_IN_COLLISION, cause="no collision-free goal configuration")
        import ompl.base as ob
        import ompl.geometric as og
        import ompl.util as ou

        from robot.quiet import quiet_ompl

        quiet_ompl()
        if self.seed is not None:
            ou.RNG.setSeed(int(self.seed) % (2**31 - 2) + 1)  # OMPL ignores 0
        space = joint_space()
        ss = og.SimpleSetup(space)
        checker = self.checker
        failure: list[BaseException] = []

        def valid(s: Any) -> bool:
            # An exception must not unwind through OMPL's C++: keep it, refuse every state, raise it after.
            if failure:
                return False
            try:
                return checker.is_valid((s[0], s[1], s[2], s[3], s[4], s[5]))
            except BaseException as exc:  # noqa: BLE001 - re-raised below, outside OMPL
                failure.append(exc)
                return False

        ss.setStateValidityChecker(valid)
        si = ss.getSpaceInformation()
        si.setStateValidityCheckingResolution(self.resolution / space.getMaximumExtent())

        def state(q: np.ndarray) -> Any:
            st = space.allocState()
            for i in range(6):
                st[i] = float(q[i])
            return st

        start = state(qs)
        if len(goals) == 1:
            ss.setStartAndGoalStates(start, state(goals[0]))
        else:
            goal = ob.GoalStates(si)
            for g in goals:
                goal.addState(state(g))
            ss.setStartState(start)
            ss.setGoal(goal)
        planner = PLANNERS[self.planner](si)
        if self.planner_range is not None and hasattr(planner, "setRange"):
            planner.setRange(self.planner_range)
        ss.setPlanner(planner)
        if not self.optimize:
            objective = ob.PathLengthOptimizationObjective(si)
            objective.setCostThreshold(ob.Cost(math.inf))  # any path is good enough
            ss.setOptimizationObjective(objective)
        limit = max(budget.left(), 1e-3)
        # A plain time limit, not a Python termination callback: planners that grow their roadmap in
        # a second thread (PRM) deadlock on a Python callback. After a failure every state reads as
        # invalid, so the search ends at the time limit at the latest.
        solved = ss.solve(limit)
        if failure:
            raise failure[0]
        if not (solved and ss.haveExactSolutionPath()):
            code = solved.getStatus()
            blocker = self._blocker(qs, goals[0])
            why = f"; the straight way is blocked: {blocker}" if blocker else ""
            if code == ob.PlannerStatus.INFEASIBLE:
                return MotionResult(
                    MotionStatus.NO_PATH, cause=f"{self.planner} proved the goal unreachable{why}"
                )
            return MotionResult(
                MotionStatus.TIMEOUT,
                cause=f"no collision-free path found by {self.planner}"
                f" within the {self.time_limit:.2f} s time limit{why}",
            )
        path = ss.getSolutionPath()
        if self.simplify:
            # Rope shortcutting then vertex reduction. On the tests' over-the-wall query this gave a
            # 2.2 rad path with ~740 checks, where OMPL's full simplify() gave 5.7 rad with ~1780.
            simplifier = ss.getPathSimplifier()
            simplifier.ropeShortcutPath(path)
            simplifier.reduceVertices(path)
        states = path.getStates()
        waypoints = np.array([[s[i] for i in range(6)] for s in states])
        return MotionResult(MotionStatus.OK, path=waypoints)

    def _finish(
        self,
        result: MotionResult,
        budget: _Budget,
        checks0: int,
        smooth: bool = False,
        velocity_scale: float = 1.0,
    ) -> MotionResult:
        if result.ok and result.path is not None:
            timed = time.perf_counter()
            try:
                if len(result.path) == 1:
                    result.trajectory = hold(result.path[0], self.dt)
                else:
                    result.trajectory = time_parameterize(
                        result.path,
                        self.vmax * velocity_scale,
                        self.amax * velocity_scale,
                        self.dt,
                        smooth=smooth,
                    )
            except TimingError as exc:
                result = MotionResult(
                    MotionStatus.NO_PATH, cause=f"the path cannot be timed: {exc}", path=result.path
                )
            result.timing_ms = (time.perf_counter() - timed) * 1000.0
        result.planning_ms = (time.perf_counter() - budget.start) * 1000.0
        result.checks = self.checker.checks - checks0
        return result
