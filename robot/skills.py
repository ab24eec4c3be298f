"""One skill per primitive, built from planned motions and played on the simulated arm.

A skill reads the objects' poses `{class, x, y, theta}` from the world (what the camera would
report), plans each motion with `robot.motion.MotionPlanner` against the scene as it is now, plays
it (`robot.execute`), and goes on to the next motion; a motion that fails stops the skill with a
`SkillResult` whose status and cause say why (unreachable, no path within the time limit, a grasp
that closed on nothing, an object lost on the way).

- move:   the TCP to 12 cm above an object (a pre-grasp or hand-over pose), or home.
- pick:   approach from above with the fingers across the object's long axis theta, descend,
          close (friction only: the fingers squeeze with the RG2's 40 N), lift. Bottles are taken
          from the side instead (tool axis horizontal, palm towards the robot), so that they can pour.
- place:  above the destination (a container's centre, on top of what it already holds; the hand
          zone; or back where it was picked for `table`), lower, open, retreat. An elongated
          object's long axis is turned along the container's, a round one's fingers go lengthwise.
- push:   two fingertips down behind the object, a slow straight Cartesian stroke away from the
          robot (or towards a named target), retreat.
- tilt:   the bottle held from the side is carried beside the container and turned with wrist_3
          alone (about the horizontal tool axis): to 110 deg (the content slides to the shoulder),
          slowly to 145 deg (it runs out of the mouth over the container), 165 deg (jams come
          loose), back upright.
- rotate: grip the cap from above and turn wrist_3 in three regrasp strokes of 90 deg (unscrewing).
- idle:   wait.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from enum import Enum

import numpy as np

from robot.arm import GRIPPER_STROKE, HOME_Q, get_arm_config, gripper_opening, tcp_pose
from robot.collision import Attached, CollisionChecker
from robot.execute import ExecStatus, StepHook, actuate_gripper, play, wait
from robot.kinematics import ik_closest, within_limits
from robot.motion import MotionPlanner, MotionResult, MotionStatus
from robot.objects import SimObject, bottle_geometry
from robot.scenes import ObjectPose, push_direction, top_grasp_tcp
from robot.timing import Trajectory, time_parameterize
from robot.world import World, wrap_angle

APPROACH = 0.12  # m above the grasp / release height
MIN_GRASP_Z = 0.02  # m: TCP height for flat objects (fingertips 5 mm above the table)
PUSH_DISTANCE = 0.13  # m the fingers travel once they touch ("push away": 10-15 cm)
PUSH_GAP = 0.02  # m between the fingers and the object before the stroke
FINGER_HALF_THICKNESS = 0.012  # m
TILT_ANGLE = math.radians(145.0)  # past 125 deg the content runs over the shoulder (robot.objects)
PRE_TILT = math.radians(110.0)  # content against the shoulder, none out yet
POUR_LEAD = 0.03  # m: aim the mouth short of the centre; the content leaves it moving forward
CAP_STROKE = math.radians(90.0)
CAP_STROKES = 3
SHAKE_TILT = math.radians(165.0)  # then steeper, to free pieces jammed in the neck
POUR_WAIT = 1.5  # s with the bottle turned over
ROUND_SHAPES = ("sphere", "cylinder", "bottle", "bowl", "plate")
CONTAINER_SHAPES = ("open-box", "bowl", "plate")


class SkillStatus(Enum):
    OK = "ok"
    BAD_REQUEST = "bad request"  # unknown object, nothing held, wrong kind of object
    UNREACHABLE = "unreachable"
    COLLISION = "in collision"
    NO_PATH = "no path"
    TIMEOUT = "timeout"
    GRASP_FAILED = "grasp failed"
    GRASP_LOST = "grasp lost"
    BLOCKED = "blocked"


_FROM_MOTION = {
    MotionStatus.UNREACHABLE: SkillStatus.UNREACHABLE,
    MotionStatus.START_IN_COLLISION: SkillStatus.COLLISION,
    MotionStatus.GOAL_IN_COLLISION: SkillStatus.COLLISION,
    MotionStatus.NO_PATH: SkillStatus.NO_PATH,
    MotionStatus.TIMEOUT: SkillStatus.TIMEOUT,
}


@dataclass
class SkillResult:
    action: str
    args: tuple[str, ...]
    status: SkillStatus
    cause: str = ""
    planning_ms: float = 0.0
    sim_seconds: float = 0.0
    motions: int = 0

    @property
    def ok(self) -> bool:
        return self.status is SkillStatus.OK

    def __str__(self) -> str:
        head = f"{self.action}({', '.join(self.args)})"
        return head if self.ok else f"{head}: {self.status.value}: {self.cause}"


@dataclass
class Held:
    name: str
    body: int
    tcp_to_object: np.ndarray  # 4x4
    width: float  # gripper opening on it (m)
    picked_from: ObjectPose
    z_offset: float  # TCP height above the object's frame origin (m)
    yaw_offset: float  # object yaw - tool yaw (rad)
    side: bool = False  # held from the side (tool z horizontal), not from above
    grasp_tcp: np.ndarray | None = None  # the TCP pose of the grasp (4x4), for putting it back


class SkillFailed(Exception):
    def __init__(self, status: SkillStatus, cause: str) -> None:
        super().__init__(cause)
        self.status = status
        self.cause = cause


@dataclass
class _Tally:
    planning_ms: float = 0.0
    motions: int = 0
    extra: list[str] = field(default_factory=list)


class Skills:
    """Runs primitives on one world, keeping what the hand holds between them."""

    def __init__(
        self,
        world: World,
        planner: str = "RRTConnect",
        time_limit: float = 2.0,
        seed: int | None = None,
        margin: float = 0.01,
        hook: StepHook | None = None,
    ) -> None:
        self.world = world
        self.arm = world.arm
        self.planner_name = planner
        self.time_limit = time_limit
        self.seed = seed
        self.margin = margin
        self.hook = hook
        self.held: Held | None = None
        self._tally = _Tally()

    # -- public -------------------------------------------------------------------------------------
    def run(self, action: str, args: Sequence[str] = ()) -> SkillResult:
        """Run one primitive; never raises for a failure the robot can meet, returns it."""
        args = tuple(args)
        handlers: dict[str, tuple[Callable[..., None], int | None]] = {
            "idle": (self._idle, 0),
            "move": (self._move, None),
            "pick": (self._pick, 1),
            "place": (self._place, 2),
            "push": (self._push, 2),
            "tilt": (self._tilt, 2),
            "rotate": (self._rotate, 1),
        }
        self._tally = _Tally()
        start = self.world.sim_seconds
        if action not in handlers:
            return SkillResult(
                action,
                args,
                SkillStatus.BAD_REQUEST,
                f"unknown primitive {action!r}; use one of {', '.join(handlers)}",
            )
        fn, arity = handlers[action]
        if arity is not None and len(args) != arity:
            return SkillResult(
                action, args, SkillStatus.BAD_REQUEST, f"{action} takes {arity} object(s), got {len(args)}"
            )
        try:
            fn(*args)
            status, cause = SkillStatus.OK, ""
        except SkillFailed as exc:
            status, cause = exc.status, exc.cause
        return SkillResult(
            action,
            args,
            status,
            cause,
            self._tally.planning_ms,
            self.world.sim_seconds - start,
            self._tally.motions,
        )

    def pose(self, name: str) -> ObjectPose:
        """The object's pose as the camera would see it: centre and long-axis angle."""
        pos, yaw = self.world.pose(name)
        return ObjectPose(name, float(pos[0]), float(pos[1]), float(yaw))

    # -- primitives ---------------------------------------------------------------------------------
    def _idle(self) -> None:
        wait(self.world, 0.5, self.hook)

    def _move(self, *args: str) -> None:
        if not args:
            self._joint_move(HOME_Q, self._checker(), "move home")
            return
        obj = self._object(args[0])
        pose = self.pose(obj.name)
        z = obj.spec.height + APPROACH + (self.held.z_offset if self.held else 0.0)
        self._go_above(
            pose.x, pose.y, z, self._yaw_choices(obj, pose), self._checker(), f"move above {obj.name}"
        )

    def _pick(self, name: str) -> None:
        if self.held is not None:
            raise SkillFailed(
                SkillStatus.BAD_REQUEST, f"the hand already holds {self.held.name}; place it first"
            )
        obj = self._object(name)
        if obj.spec.shape == "zone":
            raise SkillFailed(SkillStatus.BAD_REQUEST, f"{name} is a zone on the table; it cannot be picked")
        width = self._grip_width(obj)
        if width > GRIPPER_STROKE - 0.01:
            raise SkillFailed(
                SkillStatus.BAD_REQUEST,
                f"{name} is {width * 1000:.0f} mm across its short side; "
                f"the gripper opens {GRIPPER_STROKE * 1000:.0f} mm",
            )
        pose = self.pose(name)
        if obj.spec.shape == "bottle":
            self._pick_side(obj, pose)
            return
        z = self._grasp_z(obj)
        actuate_gripper(self.world, GRIPPER_STROKE, hook=self.hook)
        yaw = self._go_above(
            pose.x, pose.y, z + APPROACH, self._yaw_choices(obj, pose), self._checker(), f"approach {name}"
        )
        near = self._checker(
            allowed={(self.arm.body, obj.body), (self.arm.body, self.world.table)}, margin=0.003
        )
        self._line(top_grasp_tcp(pose.x, pose.y, z, yaw), near, f"descend to {name}", speed=0.4)
        T_tcp, T_obj = self._close_on(obj, pose, wrap_angle(pose.theta - yaw), side=False)
        lift = self._checker(
            allowed={(obj.body, self.world.table), (self.arm.body, self.world.table)}, margin=0.003
        )
        z0 = float(T_obj[2, 3])
        self._line(
            top_grasp_tcp(T_tcp[0, 3], T_tcp[1, 3], z + APPROACH, yaw), lift, f"lift {name}", speed=0.4
        )
        if float(self._object_matrix(obj)[2, 3]) < z0 + 0.5 * APPROACH:
            self.held = None
            raise SkillFailed(SkillStatus.GRASP_LOST, f"{name} slipped out of the fingers while lifting")

    def _close_on(
        self, obj: SimObject, pose: ObjectPose, yaw_offset: float, side: bool
    ) -> tuple[np.ndarray, np.ndarray]:
        """Close the fingers on `obj` and hold it, as measured; the TCP and object poses at the grasp."""
        opening = actuate_gripper(self.world, 0.0, hook=self.hook)
        if opening < 0.004:
            raise SkillFailed(
                SkillStatus.GRASP_FAILED,
                f"the fingers closed on nothing at {obj.name} ({pose.x:.3f}, {pose.y:.3f})",
            )
        T_tcp = tcp_pose(self.arm)
        T_obj = self._object_matrix(obj)
        z_offset = float(T_tcp[2, 3] - T_obj[2, 3])
        self.held = Held(
            obj.name, obj.body, np.linalg.inv(T_tcp) @ T_obj, opening, pose, z_offset, yaw_offset, side, T_tcp
        )
        return T_tcp, T_obj

    def _pick_side(self, obj: SimObject, pose: ObjectPose) -> None:
        """Tall things (bottles) are taken from the side: the palm towards the robot, fingers across."""
        name = obj.name
        z = self._grasp_z(obj)
        actuate_gripper(self.world, GRIPPER_STROKE, hook=self.hook)
        centre = np.array([pose.x, pose.y, z])
        candidates = []
        for a in _around(push_direction(pose.x, pose.y)):
            a3 = np.array([a[0], a[1], 0.0])
            for up in (True, False):
                candidates.append(side_grasp_tcp(centre - APPROACH * a3, a3, up))
        T_pre = self._go_to(candidates, self._checker(), f"approach {name} from the side")
        near = self._checker(allowed={(self.arm.body, obj.body)}, margin=0.003)
        T_grasp = T_pre.copy()
        T_grasp[:3, 3] = centre
        self._line(T_grasp, near, f"reach around {name}", speed=0.4)
        T_tcp, T_obj = self._close_on(obj, pose, 0.0, side=True)
        lift = self._checker(allowed={(obj.body, self.world.table), (self.arm.body, obj.body)}, margin=0.003)
        T_up = T_tcp.copy()
        T_up[2, 3] += APPROACH * 0.8
        z0 = float(T_obj[2, 3])
        self._line(T_up, lift, f"lift {name}", speed=0.4)
        if float(self._object_matrix(obj)[2, 3]) < z0 + 0.4 * APPROACH:
            self.held = None
            raise SkillFailed(SkillStatus.GRASP_LOST, f"{name} slipped out of the fingers while lifting")

    def _place(self, name: str, dest: str) -> None:
        held = self._holding(name)
        obj = self._object(name)
        if dest == "table":
            target = held.picked_from
            floor, yaw_goal = 0.0, None
        else:
            box = self._object(dest)
            target = self.pose(dest)
            if box.spec.shape == "zone":
                floor, yaw_goal = 0.0, None
            elif box.spec.shape in CONTAINER_SHAPES:
                # Drop it on whatever the container already holds (a pile is still inside).
                floor = max(float(box.spec.extra.get("wall", 0.006)), self._contents_top(box, held.name))
                yaw_goal = target.theta
            else:  # on top of another object
                floor, yaw_goal = box.spec.height, None
        release_z = floor + 0.012 + held.z_offset
        if held.side:
            self._place_side(held, obj, dest, target, release_z)
            return
        tool_yaws = self._place_yaws(held, yaw_goal)
        carry = self._checker(attached=held)
        yaw = self._go_above(
            target.x, target.y, release_z + APPROACH, tool_yaws, carry, f"carry {name} to {dest}"
        )
        self._check_in_hand(held, f"carrying {name} to {dest}")
        allowed = {(held.body, self.world.table)}
        if dest != "table":
            allowed.add((held.body, self._object(dest).body))
            allowed |= {(held.body, b) for b in self._contents(self._object(dest), held.name)}
        lower = self._checker(attached=held, allowed=allowed, margin=0.004)
        self._line(
            top_grasp_tcp(target.x, target.y, release_z, yaw), lower, f"lower {name} into {dest}", speed=0.4
        )
        # Open just enough to let go: inside a box the fingers must stay clear of its walls.
        actuate_gripper(self.world, min(GRIPPER_STROKE, held.width + 0.016), hook=self.hook)
        self.held = None
        wait(self.world, 0.2, self.hook)
        T = tcp_pose(self.arm)
        allowed = {(self.arm.body, obj.body), (self.arm.body, self.world.table)}
        if dest != "table":
            allowed.add((self.arm.body, self._object(dest).body))
        away = self._checker(allowed=allowed, margin=0.003)
        self._line(
            top_grasp_tcp(T[0, 3], T[1, 3], release_z + APPROACH, yaw),
            away,
            f"retreat from {dest}",
            speed=0.5,
        )

    def _place_side(
        self, held: Held, obj: SimObject, dest: str, target: ObjectPose, release_z: float
    ) -> None:
        """Set an object held from the side down upright at the target, let go, back off."""
        name = held.name
        if dest == "table" and held.grasp_tcp is not None:
            candidates = [held.grasp_tcp.copy()]
            candidates[0][2, 3] = release_z + APPROACH * 0.8
        else:
            candidates = []
            up = bool(held.grasp_tcp is not None and held.grasp_tcp[2, 0] > 0)
            for a in _around(push_direction(target.x, target.y)):
                a3 = np.array([a[0], a[1], 0.0])
                candidates.append(
                    side_grasp_tcp(np.array([target.x, target.y, release_z + APPROACH * 0.8]), a3, up)
                )
        T = self._go_to(candidates, self._checker(attached=held), f"carry {name} to {dest}")
        self._check_in_hand(held, f"carrying {name} to {dest}")
        allowed = {(held.body, self.world.table)}
        if dest != "table":
            allowed.add((held.body, self._object(dest).body))
        T_down = T.copy()
        T_down[2, 3] = release_z
        self._line(
            T_down, self._checker(attached=held, allowed=allowed, margin=0.004), f"set {name} down", speed=0.4
        )
        actuate_gripper(self.world, min(GRIPPER_STROKE, held.width + 0.03), hook=self.hook)
        self.held = None
        wait(self.world, 0.2, self.hook)
        T_back = tcp_pose(self.arm)
        T_back[:3, 3] += -APPROACH * T_back[:3, 2] + np.array([0.0, 0.0, 0.05])
        away = self._checker(
            allowed={(self.arm.body, obj.body), (self.arm.body, self.world.table)}, margin=0.003
        )
        self._line(T_back, away, f"back off from {name}", speed=0.5)

    def _push(self, name: str, dest: str) -> None:
        if self.held is not None:
            raise SkillFailed(
                SkillStatus.BAD_REQUEST, f"the hand holds {self.held.name}; place it before pushing"
            )
        obj = self._object(name)
        pose = self.pose(name)
        if dest == "table":
            d = push_direction(pose.x, pose.y)
        else:
            goal = self.pose(self._object(dest).name)
            d = np.array([goal.x - pose.x, goal.y - pose.y])
            d = d / max(float(np.linalg.norm(d)), 1e-9)
        phi = math.atan2(d[1], d[0])
        sx, sy = obj.spec.size[0], obj.spec.size[1]
        rel = pose.theta - phi
        ext_along = abs(math.cos(rel)) * sx / 2 + abs(math.sin(rel)) * sy / 2
        ext_across = abs(math.sin(rel)) * sx / 2 + abs(math.cos(rel)) * sy / 2
        back = ext_along + PUSH_GAP + FINGER_HALF_THICKNESS
        z = max(MIN_GRASP_Z, min(obj.spec.height * 0.5, 0.04))
        start = np.array([pose.x, pose.y]) - back * d
        end = start + (PUSH_DISTANCE + PUSH_GAP) * d
        # Two fingertips a little narrower than the object: a stable two-point push.
        actuate_gripper(self.world, float(np.clip(1.2 * ext_across, 0.0, 0.06)), hook=self.hook)
        yaws = [phi, phi + math.pi]  # tool x along the stroke, the fingers side by side across it
        yaw = self._go_above(start[0], start[1], z + APPROACH, yaws, self._checker(), f"go behind {name}")
        near = self._checker(allowed={(self.arm.body, self.world.table)}, margin=0.003)
        self._line(
            top_grasp_tcp(start[0], start[1], z, yaw), near, f"lower the fingers behind {name}", speed=0.4
        )
        stroke = self._checker(
            allowed={(self.arm.body, self.world.table), (self.arm.body, obj.body)}, margin=0.003
        )
        self._line(top_grasp_tcp(end[0], end[1], z, yaw), stroke, f"push {name}", speed=0.12)
        wait(self.world, 0.3, self.hook)
        self._line(
            top_grasp_tcp(end[0] - 0.02 * d[0], end[1] - 0.02 * d[1], z + APPROACH, yaw),
            self._checker(allowed={(self.arm.body, self.world.table), (self.arm.body, obj.body)}, margin=0.0),
            f"retreat from {name}",
            speed=0.5,
        )

    def _tilt(self, name: str, dest: str) -> None:
        held = self._holding(name)
        obj = self._object(name)
        box = self._object(dest)
        target = self.pose(dest)
        if obj.spec.shape != "bottle" or not held.side:
            raise SkillFailed(
                SkillStatus.BAD_REQUEST, f"{name} is not a bottle held from the side; only those pour"
            )
        g = bottle_geometry(obj.spec)
        mouth = g.neck_top if obj.cap_joint is None else g.height
        lever = mouth - held.z_offset  # TCP to mouth along the bottle's axis
        up = bool(held.grasp_tcp is not None and held.grasp_tcp[2, 0] > 0)
        z = box.spec.height + held.z_offset + 0.025  # the upright bottle's bottom clears the rim
        centre = np.array([target.x, target.y])
        # Turning wrist_3 tilts the bottle in the plane across the approach: its mouth swings sideways
        # by lever * sin(angle); start that far to the side, so the mouth ends over the centre.
        q0 = get_arm_config(self.arm)
        planner = self._planner(self._checker(attached=held))
        pour = self._checker(attached=held, allowed={(held.body, box.body)}, margin=0.0)
        options = []
        for a in _around(push_direction(target.x, target.y)):
            a3 = np.array([a[0], a[1], 0.0])
            for side in (1.0, -1.0):
                t = side * np.cross(a3, [0.0, 0.0, 1.0])
                tcp = np.array([*(centre - (lever * math.sin(TILT_ANGLE) + POUR_LEAD) * t[:2]), z])
                T = side_grasp_tcp(tcp, a3, up)
                u = np.array([0.0, 0.0, 1.0])
                delta = TILT_ANGLE if float(np.cross(a3, u) @ t) > 0 else -TILT_ANGLE
                sol = ik_closest(planner.flange_goal(T), q0)
                if sol is None:
                    continue
                turned = sol.copy()
                turned[5] += delta * SHAKE_TILT / TILT_ANGLE
                if within_limits(turned) and self._turn_free(sol, delta * SHAKE_TILT / TILT_ANGLE, pour):
                    options.append((float(np.linalg.norm(sol - q0)), T, delta))
        if not options:
            raise SkillFailed(
                SkillStatus.UNREACHABLE, f"tilt {name} over {dest}: no pouring pose is reachable"
            )
        options.sort(key=lambda o: o[0])
        T = self._go_to([o[1] for o in options], self._checker(attached=held), f"carry {name} beside {dest}")
        delta = next(o[2] for o in options if o[1] is T)
        self._check_in_hand(held, f"carrying {name} beside {dest}")
        # Tip it until the content lies against the shoulder, then on slowly: it runs out gently,
        # instead of shooting from the bottom of the bottle across the container.
        q0 = get_arm_config(self.arm)
        first = delta * PRE_TILT / TILT_ANGLE
        self._wrist_turn(q0, first, f"tip {name} over {dest}", pour, speed=0.3)
        wait(self.world, 0.4, self.hook)
        self._wrist_turn(
            get_arm_config(self.arm), delta - first, f"pour {name} into {dest}", pour, speed=0.06
        )
        wait(self.world, POUR_WAIT / 2, self.hook)
        # Steeper still: pieces that jammed in the neck (two abreast) come loose and run out.
        self._wrist_turn(
            get_arm_config(self.arm),
            delta * (SHAKE_TILT - TILT_ANGLE) / TILT_ANGLE,
            f"shake out {name}",
            pour,
            speed=0.3,
        )
        wait(self.world, POUR_WAIT / 2, self.hook)
        self._wrist_turn(
            get_arm_config(self.arm),
            q0[5] - get_arm_config(self.arm)[5],
            f"turn {name} upright",
            pour,
            speed=0.4,
        )
        self._check_in_hand(held, f"pouring {name}")

    def _rotate(self, name: str) -> None:
        if self.held is not None:
            raise SkillFailed(
                SkillStatus.BAD_REQUEST, f"the hand holds {self.held.name}; place it before turning a cap"
            )
        obj = self._object(name)
        if obj.cap_joint is None:
            raise SkillFailed(SkillStatus.BAD_REQUEST, f"{name} has no cap to turn")
        g = bottle_geometry(obj.spec)
        pose = self.pose(name)
        z = g.neck_top + 0.017  # fingertips 2 mm above the cap's lower edge
        opening = min(GRIPPER_STROKE, 2 * g.neck_radius + 0.03)
        actuate_gripper(self.world, opening, hook=self.hook)
        yaws = self._yaw_choices(obj, pose)
        yaw = self._go_above(
            pose.x, pose.y, z + APPROACH, yaws, self._checker(), f"approach the cap of {name}"
        )
        near = self._checker(allowed={(self.arm.body, obj.body)}, margin=0.002)
        self._line(top_grasp_tcp(pose.x, pose.y, z, yaw), near, f"descend onto the cap of {name}", speed=0.3)
        for k in range(CAP_STROKES):
            closed = actuate_gripper(self.world, 0.0, hook=self.hook)
            if closed < 2 * g.neck_radius - 0.01:
                raise SkillFailed(
                    SkillStatus.GRASP_FAILED, f"stroke {k + 1}: the fingers missed the cap of {name}"
                )
            q = get_arm_config(self.arm)
            # Tool z points down, so turning wrist_3 negatively turns the cap anticlockwise seen from above.
            self._wrist_turn(q, -CAP_STROKE, f"unscrew stroke {k + 1}")
            actuate_gripper(self.world, opening, hook=self.hook)
            self._wrist_turn(get_arm_config(self.arm), CAP_STROKE, f"regrasp {k + 1}")
        T = tcp_pose(self.arm)
        self._line(
            top_grasp_tcp(T[0, 3], T[1, 3], z + APPROACH, yaw),
            self._checker(allowed={(self.arm.body, obj.body)}, margin=0.0),
            f"retreat from {name}",
            speed=0.5,
        )

    # -- motions --------------------------------------------------------------------------------------
    def _planner(self, checker: CollisionChecker) -> MotionPlanner:
        return MotionPlanner(self.arm, checker, self.planner_name, self.time_limit, self.seed)

    def _checker(
        self,
        attached: Held | None = None,
        allowed: set[tuple[int, int]] | None = None,
        margin: float | None = None,
    ) -> CollisionChecker:
        held = attached.body if attached else (self.held.body if self.held else None)
        att = Attached(attached.body, attached.tcp_to_object) if attached else None
        obstacles = [b for b in self.world.obstacles() if b != held]
        names = {obj.body: name for name, obj in self.world.objects.items()}
        names[self.world.table] = "table"
        return CollisionChecker(
            self.arm, obstacles, self.margin if margin is None else margin, att, allowed or set(), names=names
        )

    def _record(self, result: MotionResult, what: str) -> None:
        self._tally.planning_ms += result.planning_ms
        if not result.ok:
            raise SkillFailed(_FROM_MOTION.get(result.status, SkillStatus.NO_PATH), f"{what}: {result.cause}")

    def _execute(self, traj: Trajectory, what: str) -> None:
        self._tally.motions += 1
        res = play(self.world, traj, hook=self.hook)
        if res.status is ExecStatus.BLOCKED:
            raise SkillFailed(SkillStatus.BLOCKED, f"{what}: {res.cause}")

    def _go_to(self, poses: Sequence[np.ndarray], checker: CollisionChecker, what: str) -> np.ndarray:
        """Plan and play a free motion to the first reachable of `poses` (nearest in joint space first)."""
        q0 = get_arm_config(self.arm)
        planner = self._planner(checker)
        ranked = []
        for i, T in enumerate(poses):
            sol = ik_closest(planner.flange_goal(T), q0)
            if sol is not None:
                ranked.append((float(np.linalg.norm(sol - q0)), i))
        if not ranked:
            x, y, z = poses[0][:3, 3]
            raise SkillFailed(
                SkillStatus.UNREACHABLE,
                f"{what}: no IK solution puts the TCP at "
                f"({x:.3f}, {y:.3f}, {z:.3f}) m in any of {len(poses)} orientations",
            )
        last: MotionResult | None = None
        for _, i in sorted(ranked)[:4]:
            result = planner.plan_to_pose(q0, poses[i])
            self._tally.planning_ms += result.planning_ms
            if result.ok:
                assert result.trajectory is not None
                self._execute(result.trajectory, what)
                return poses[i]
            last = result
        assert last is not None
        self._record(last, what)
        return poses[0]

    def _go_above(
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
        T = self._go_to(poses, checker, what)
        return yaws[next(i for i, P in enumerate(poses) if P is T)]

    def _line(self, T: np.ndarray, checker: CollisionChecker, what: str, speed: float = 1.0) -> None:
        result = self._planner(checker).cartesian(get_arm_config(self.arm), T, velocity_scale=speed)
        self._record(result, what)
        assert result.trajectory is not None
        self._execute(result.trajectory, what)

    def _joint_move(self, q_goal: np.ndarray, checker: CollisionChecker, what: str) -> None:
        if float(np.max(np.abs(get_arm_config(self.arm) - q_goal))) < 1e-3:
            return  # already there
        result = self._planner(checker).plan(get_arm_config(self.arm), q_goal)
        self._record(result, what)
        assert result.trajectory is not None
        self._execute(result.trajectory, what)

    def _play_path(self, path: np.ndarray, what: str, speed: float = 1.0) -> None:
        from robot.kinematics import MAX_JOINT_ACCEL, MAX_JOINT_SPEED

        traj = time_parameterize(
            path, MAX_JOINT_SPEED * speed, MAX_JOINT_ACCEL * speed, self.world.dt, smooth=True
        )
        self._execute(traj, what)

    def _turn_free(self, q: np.ndarray, delta: float, checker: CollisionChecker, steps: int = 12) -> bool:
        """Would turning wrist_3 by `delta` from `q` stay free of collisions (checked, not moved)?"""
        with checker.preserved():
            for k in range(steps + 1):
                qk = q.copy()
                qk[5] += delta * k / steps
                if not checker.is_valid(qk):
                    return False
        return True

    def _wrist_turn(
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
        self._play_path(np.array([q, goal]), what, speed=speed)

    # -- helpers --------------------------------------------------------------------------------------
    def _object(self, name: str) -> SimObject:
        if name not in self.world.objects:
            known = ", ".join(sorted(self.world.objects)) or "none"
            raise SkillFailed(SkillStatus.BAD_REQUEST, f"no object {name!r} in the scene (have: {known})")
        return self.world.objects[name]

    def _holding(self, name: str) -> Held:
        if self.held is None or self.held.name != name:
            now = self.held.name if self.held else "nothing"
            raise SkillFailed(
                SkillStatus.BAD_REQUEST, f"the hand must hold {name}, it holds {now}; pick it first"
            )
        return self.held

    def _object_matrix(self, obj: SimObject) -> np.ndarray:
        import pybullet as p

        from robot.arm import pose_matrix

        pos, quat = p.getBasePositionAndOrientation(obj.body, physicsClientId=self.world.client)
        return pose_matrix(pos, quat)

    def _check_in_hand(self, held: Held, what: str) -> None:
        """The object is still where the grasp put it relative to the TCP (within 3 cm)."""
        expect = tcp_pose(self.arm) @ held.tcp_to_object
        now = self._object_matrix(self.world.objects[held.name])
        if np.linalg.norm(expect[:3, 3] - now[:3, 3]) > 0.03 or gripper_opening(self.arm) < 0.003:
            self.held = None
            raise SkillFailed(SkillStatus.GRASP_LOST, f"{held.name} was lost from the hand while {what}")

    def _contents(self, box: SimObject, held: str) -> list[int]:
        """Bodies of the objects lying in a container now (their centres over its footprint)."""
        pos, yaw = self.world.pose(box.name)
        c, s = math.cos(yaw), math.sin(yaw)
        out = []
        for name, obj in self.world.objects.items():
            if name in (box.name, held) or obj.spec.shape == "zone":
                continue
            p_obj, _ = self.world.pose(name)
            d = p_obj[:2] - pos[:2]
            lx, ly = c * d[0] + s * d[1], -s * d[0] + c * d[1]
            over = abs(lx) <= box.spec.size[0] / 2 and abs(ly) <= box.spec.size[1] / 2
            if over and p_obj[2] < pos[2] + 0.15:
                out.append(obj.body)
        return out

    def _contents_top(self, box: SimObject, held: str) -> float:
        """Height above the container's base of the highest thing lying in it (0 when empty)."""
        import pybullet as p

        base = float(self.world.pose(box.name)[0][2])
        top = 0.0
        for body in self._contents(box, held):
            for link in range(-1, p.getNumJoints(body, physicsClientId=self.world.client)):
                hi = p.getAABB(body, link, physicsClientId=self.world.client)[1]
                top = max(top, float(hi[2]) - base)
        return top

    def _grip_width(self, obj: SimObject) -> float:
        if obj.spec.shape in ROUND_SHAPES:
            return float(min(obj.spec.size[0], obj.spec.size[1]))
        return float(obj.spec.size[1])

    def _grasp_z(self, obj: SimObject) -> float:
        h = obj.spec.height
        if obj.spec.shape == "bottle":  # from the side, above the middle
            return min(0.11, bottle_geometry(obj.spec).shoulder_z - 0.02)
        return max(MIN_GRASP_Z, min(h / 2, h - 0.015))

    def _yaw_choices(self, obj: SimObject, pose: ObjectPose) -> list[float]:
        """Tool yaws for a top-down grasp: across the long axis; any quarter turn for round things."""
        if obj.spec.shape in ROUND_SHAPES:
            return [pose.theta + k * math.pi / 2 for k in range(4)]
        return [pose.theta, pose.theta + math.pi]

    def _place_yaws(self, held: Held, yaw_goal: float | None) -> list[float]:
        if yaw_goal is None:  # keep the wrist as it is
            T = tcp_pose(self.arm)
            now = math.atan2(T[1, 0], T[0, 0])
            return [now, now + math.pi]
        if self.world.objects[held.name].spec.shape in ROUND_SHAPES:
            # A round thing has no long axis to align; the fingers go along the container's length,
            # where there is room for them.
            return [yaw_goal + math.pi / 2, yaw_goal - math.pi / 2]
        base = yaw_goal - held.yaw_offset
        return [base, base + math.pi]


def side_grasp_tcp(position: np.ndarray, approach: np.ndarray, up: bool) -> np.ndarray:
    """TCP pose with tool z along the horizontal `approach`, tool x vertical (up or down), fingers across."""
    z = np.asarray(approach, dtype=float)
    z = z / np.linalg.norm(z)
    x = np.array([0.0, 0.0, 1.0 if up else -1.0])
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2] = x, np.cross(z, x), z
    T[:3, 3] = position
    return T


def _around(direction: np.ndarray) -> list[np.ndarray]:
    """The direction, then turned by +-30 and +-60 deg: approach directions to try, best first."""
    base = math.atan2(direction[1], direction[0])
    return [np.array([math.cos(base + d), math.sin(base + d)]) for d in (0.0, 0.5, -0.5, 1.0, -1.0)]
