"""The motion helpers every skill shares: plan against the cell model, play through the executor.

`Motions` holds what lasts between skills (what the hand holds) and the planner settings. Planning
uses the world as a model (bodies for the collision checker); acting and sensing go through the
executor and the pose source only, so the same skills drive the simulated arm or the real one.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from robot.arm import GRIPPER_STROKE, HOME_Q
from robot.collision import Attached, CollisionChecker
from robot.kinematics import MAX_JOINT_ACCEL, MAX_JOINT_SPEED, branch, within_limits
from robot.motion import MotionPlanner, MotionResult, MotionStatus
from robot.objects import SimObject
from robot.rehearsal import Load
from robot.scenes import ObjectPose, top_grasp_tcp
from robot.skills.executor import Executor, PlayStatus, PoseSource
from robot.skills.grasps import Held
from robot.skills.result import FROM_MOTION, SkillFailed, SkillStatus, Tally
from robot.timing import Trajectory, time_parameterize
from robot.world import World

MAX_SEARCHES = 4  # planner searches per free motion (poses refused at once do not count)
HOME_BRANCH = branch(HOME_Q)
_REFUSED_AT_ONCE = (MotionStatus.GOAL_IN_COLLISION, MotionStatus.UNREACHABLE, MotionStatus.START_IN_COLLISION)


class Motions:
    """Planned motions on one cell: the model `world`, an `executor` that moves, a `poses` source."""

    def __init__(
        self,
        world: World,
        executor: Executor,
        poses: PoseSource,
        planner: str = "RRTConnect",
        time_limit: float = 2.0,
        seed: int | None = None,
        margin: float = 0.01,
    ) -> None:
        self.world = world
        self.arm = world.arm
        self.executor = executor
        self.poses = poses
        self.planner_name = planner
        self.time_limit = time_limit
        self.seed = seed
        self.margin = margin
        self._held: Held | None = None
        self.tally = Tally()
        # True when `world` is the robot's model of a cell that is elsewhere (robot.sensed_cell):
        # a skill may then set the model right from what it did; the cell itself is never touched.
        self.world_is_model = False

    # -- what the hand holds --------------------------------------------------------------------------
    @property
    def held(self) -> Held | None:
        return self._held

    @held.setter
    def held(self, held: Held | None) -> None:
        """Take or forget what the hand holds; the executor is told its load (a real arm's payload)."""
        if held is not self._held:
            self.executor.carry(self.load(held))
        self._held = held

    def load(self, held: Held | None) -> Load:
        """The mass the hand holds (the object, what rides in it, a bottle's content, from the model's
        bodies) and its centre of mass in the TCP frame, as it is taken (a pour does not lighten it)."""
        import pybullet as p

        if held is None:
            return Load()
        cid = self.world.client
        parts = [(held.body, held.tcp_to_object), *held.riders]
        obj = self.world.objects.get(held.name)
        if obj is not None and obj.content:
            to_tcp = np.linalg.inv(self.executor.tcp())
            parts += [(b, to_tcp @ self.body_matrix(b)) for b in obj.content]
        masses, centres = [], []
        for body, in_tcp in parts:
            links = range(-1, p.getNumJoints(body, physicsClientId=cid))
            masses.append(sum(float(p.getDynamicsInfo(body, k, physicsClientId=cid)[0]) for k in links))
            centres.append(np.asarray(in_tcp)[:3, 3])
        total = float(sum(masses))
        if total <= 0.0:
            return Load()
        c = np.average(np.array(centres), axis=0, weights=masses)
        return Load(total, (float(c[0]), float(c[1]), float(c[2])))

    # -- sensing ------------------------------------------------------------------------------------
    def pose(self, name: str) -> ObjectPose:
        """The object's pose as the camera would see it: centre and long-axis angle."""
        return self.poses.pose(name)

    def object(self, name: str) -> SimObject:
        if name not in self.world.objects:
            known = ", ".join(sorted(self.world.objects)) or "none"
            raise SkillFailed(SkillStatus.BAD_REQUEST, f"no object {name!r} in the scene (have: {known})")
        return self.world.objects[name]

    def holding(self, name: str) -> Held:
        if self.held is None or self.held.name != name:
            now = self.held.name if self.held else "nothing"
            raise SkillFailed(
                SkillStatus.BAD_REQUEST, f"the hand must hold {name}, it holds {now}; pick it first"
            )
        return self.held

    def object_matrix(self, obj: SimObject) -> np.ndarray:
        return self.poses.matrix(obj.name)

    def body_matrix(self, body: int) -> np.ndarray:
        """The model's pose of a body no scene object names (a cap that came off)."""
        import pybullet as p

        from robot.arm import pose_matrix

        pos, quat = p.getBasePositionAndOrientation(body, physicsClientId=self.world.client)
        return pose_matrix(pos, quat)

    def body_box(self, body: int) -> tuple[np.ndarray, np.ndarray]:
        """The model's axis-aligned bounds of a body, every link: (min xyz, max xyz)."""
        import pybullet as p

        cid = self.world.client
        parts = [
            p.getAABB(body, link, physicsClientId=cid)
            for link in range(-1, p.getNumJoints(body, physicsClientId=cid))
        ]
        return np.min([a for a, _ in parts], axis=0), np.max([b for _, b in parts], axis=0)

    def check_in_hand(self, held: Held, what: str) -> None:
        """The object is still where the grasp put it relative to the TCP (within 3 cm)."""
        expect = self.executor.tcp() @ held.tcp_to_object
        now = self.poses.matrix(held.name)
        if np.linalg.norm(expect[:3, 3] - now[:3, 3]) > 0.03 or self.executor.opening() < 0.003:
            self.held = None
            raise SkillFailed(SkillStatus.GRASP_LOST, f"{held.name} was lost from the hand while {what}")

    def contents(self, box: SimObject, held: str) -> list[int]:
        """Bodies lying in a container now (their centres over its footprint): the objects, and a
        cap that came off and fell in (it rides with the box like the rest)."""
        pos, yaw = self.world.pose(box.name)
        c, s = math.cos(yaw), math.sin(yaw)
        out = []
        for name, obj in self.world.objects.items():
            if name in (box.name, held) or obj.spec.shape == "zone":
                continue
            bodies = [obj.body] + ([obj.cap_body] if obj.cap_body is not None else [])
            for body in bodies:
                p_obj = self.body_matrix(body)[:3, 3]
                d = p_obj[:2] - pos[:2]
                lx, ly = c * d[0] + s * d[1], -s * d[0] + c * d[1]
                over = abs(lx) <= box.spec.size[0] / 2 and abs(ly) <= box.spec.size[1] / 2
                if over and p_obj[2] < pos[2] + 0.15:
                    out.append(body)
        return out

    def balance_point(self, box: SimObject) -> float:
        """Where along its length (m from its centre, in its frame) a container and what lies in it
        balance: their centre of mass, from the model's bodies and masses."""
        import pybullet as p

        pos, yaw = self.world.pose(box.name)
        c, s = math.cos(yaw), math.sin(yaw)
        total, moment = float(box.spec.mass), 0.0
        for body in self.contents(box, ""):
            mass = float(p.getDynamicsInfo(body, -1, physicsClientId=self.world.client)[0])
            d = self.body_matrix(body)[:2, 3] - pos[:2]
            total += mass
            moment += mass * (c * d[0] + s * d[1])
        return moment / total if total > 0 else 0.0

    def contents_top(self, box: SimObject, held: str) -> float:
        """Height above the container's base of the highest thing lying in it (0 when empty)."""
        import pybullet as p

        base = float(self.world.pose(box.name)[0][2])
        top = 0.0
        for body in self.contents(box, held):
            for link in range(-1, p.getNumJoints(body, physicsClientId=self.world.client)):
                hi = p.getAABB(body, link, physicsClientId=self.world.client)[1]
                top = max(top, float(hi[2]) - base)
        return top

    # -- acting ---------------------------------------------------------------------------------------
    def grip(self, opening: float, force: float | None = None) -> float:
        return self.executor.grip(opening, force)

    def wait(self, seconds: float) -> None:
        self.executor.wait(seconds)

    def let_go(self, held: Held, margin: float) -> None:
        """Open to the held object's width + `margin` (within the stroke), forget it, let it settle."""
        self.grip(min(GRIPPER_STROKE, held.width + margin))
        self.held = None
        self.wait(0.2)

    def joints(self) -> np.ndarray:
        return self.executor.joints()

    def tcp(self) -> np.ndarray:
        return self.executor.tcp()

    # -- motions --------------------------------------------------------------------------------------
    def planner(self, checker: CollisionChecker) -> MotionPlanner:
        return MotionPlanner(self.arm, checker, self.planner_name, self.time_limit, self.seed)

    def checker(
        self,
        attached: Held | None = None,
        allowed: set[tuple[int, int]] | None = None,
        margin: float | None = None,
    ) -> CollisionChecker:
        held = attached.body if attached else (self.held.body if self.held else None)
        att = Attached(attached.body, attached.tcp_to_object, attached.riders) if attached else None
        allowed = set(allowed or set())
        for obj in self.world.objects.values():  # a bottle leaves and re-enters its own holder
            if obj.holder is not None and obj.body == held:
                allowed.add((obj.body, obj.holder))
        obstacles = [b for b in self.world.obstacles() if b != held]
        names = {obj.body: name for name, obj in self.world.objects.items()}
        names[self.world.table] = "table"
        return CollisionChecker(
            self.arm, obstacles, self.margin if margin is None else margin, att, allowed, names=names
        )

    def record(self, result: MotionResult, what: str) -> None:
        self.tally.planning_ms += result.planning_ms
        if not result.ok:
            raise SkillFailed(FROM_MOTION.get(result.status, SkillStatus.NO_PATH), f"{what}: {result.cause}")

    def execute(self, traj: Trajectory, what: str) -> None:
        self.tally.motions += 1
        res = self.executor.play(traj, what)
        if res.status is PlayStatus.BLOCKED:
            raise SkillFailed(SkillStatus.BLOCKED, f"{what}: {res.cause}")

    def go_to(self, poses: Sequence[np.ndarray], checker: CollisionChecker, what: str) -> np.ndarray:
        """Plan and play a free motion to the first reachable of `poses` (nearest in joint space first).

        An empty hand goes to the arm's home branch (shoulder in front, elbow up, wrist unflipped)
        where it can, though another be nearer: what it picks is carried on the branch it was taken
        on, and a branch reached by chance took a box to the person's palm elbow down, its upper
        arm on the table (complex-2 seeds 35, 44); moving between branches while holding swings
        the load through every tilt."""
        q0 = self.joints()
        planner = self.planner(checker)
        prefer = HOME_BRANCH if self.held is None else None
        ranked = []
        for i, T in enumerate(poses):
            sols = planner.goals(T, q0, prefer)
            if sols:
                ranked.append(
                    (prefer is not None and branch(sols[0]) != prefer, float(np.linalg.norm(sols[0] - q0)), i)
                )
        if not ranked:
            x, y, z = poses[0][:3, 3]
            raise SkillFailed(
                SkillStatus.UNREACHABLE,
                f"{what}: no IK solution puts the TCP at "
                f"({x:.3f}, {y:.3f}, {z:.3f}) m in any of {len(poses)} orientations",
            )
        last: MotionResult | None = None
        searched = 0
        for *_, i in sorted(ranked):
            result = planner.plan_to_pose(q0, poses[i], prefer)
            self.tally.planning_ms += result.planning_ms
            if result.ok:
                assert result.trajectory is not None
                self.execute(result.trajectory, what)
                return poses[i]
            if last is None or (last.status in _REFUSED_AT_ONCE and result.status not in _REFUSED_AT_ONCE):
                last = result  # the nearest pose's failure, or the first that took a search
            # A goal whose every IK solution collides is refused in milliseconds: try every pose
            # (from an arm folded away to look, the nearest poses may all be such); searches cost
            # up to the time limit each, so at most MAX_SEARCHES of them.
            if result.status not in _REFUSED_AT_ONCE:
                searched += 1
                if searched >= MAX_SEARCHES:
                    break
        assert last is not None
        self.record(last, what)
        return poses[0]

    def go_above(
        self,
        x: float,
        y: float,
        z: float,
        yaws: Sequence[float],
        checker: CollisionChecker,
        what: str,
    ) -> float:
        """A free motion to the top-down TCP pose at (x, y, z); returns the yaw that reached it."""
        poses = [top_grasp_tcp(x, y, z, yaw) for yaw in yaws]
        T = self.go_to(poses, checker, what)
        return yaws[next(i for i, P in enumerate(poses) if P is T)]

    def line(self, T: np.ndarray, checker: CollisionChecker, what: str, speed: float = 1.0) -> None:
        """A straight TCP line to `T` (a Cartesian stroke: descend, lift, push)."""
        result = self.planner(checker).cartesian(self.joints(), T, velocity_scale=speed)
        self.record(result, what)
        assert result.trajectory is not None
        self.execute(result.trajectory, what)

    def joint_move(self, q_goal: np.ndarray, checker: CollisionChecker, what: str) -> None:
        if float(np.max(np.abs(self.joints() - q_goal))) < 1e-3:
            return  # already there
        result = self.planner(checker).plan(self.joints(), q_goal)
        self.record(result, what)
        assert result.trajectory is not None
        self.execute(result.trajectory, what)

    def play_path(self, path: np.ndarray, what: str, speed: float = 1.0) -> None:
        traj = time_parameterize(
            path, MAX_JOINT_SPEED * speed, MAX_JOINT_ACCEL * speed, self.executor.dt, smooth=True
        )
        self.execute(traj, what)

    def turn_free(self, q: np.ndarray, delta: float, checker: CollisionChecker, steps: int = 12) -> bool:
        """Would turning wrist_3 by `delta` from `q` stay free of collisions (checked, not moved)?"""
        with checker.preserved():
            for k in range(steps + 1):
                qk = q.copy()
                qk[5] += delta * k / steps
                if not checker.is_valid(qk):
                    return False
        return True

    def wrist_turn(
        self,
        q: np.ndarray,
        delta: float,
        what: str,
        checker: CollisionChecker | None = None,
        speed: float = 0.5,
    ) -> None:
        """Turn wrist_3 alone by `delta` (rad): what the fingers hold turns with it (a cap, a bottle)."""
        goal = q.copy()
        goal[5] += delta
        if not within_limits(goal):
            raise SkillFailed(SkillStatus.UNREACHABLE, f"{what}: wrist_3 would leave its range")
        path = np.array([q + (goal - q) * k / 12 for k in range(13)])
        if checker is not None:
            with checker.preserved():
                for k, qk in enumerate(path[1:], start=1):
                    contact = checker.first_contact(qk)
                    if contact is not None:
                        raise SkillFailed(
                            SkillStatus.NO_PATH, f"{what}: blocked at {k}/12 of the turn: {contact}"
                        )
        self.play_path(np.array([q, goal]), what, speed=speed)
