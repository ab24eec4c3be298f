"""rotate: grip the cap from above and unscrew it in regrasp strokes of wrist_3 until the thread lets
go, then lift the freed cap off and set it down on the table beside the bottle (the paper's
primitive list has no pick and place of its own for the cap). A cap carried off the neck that
cannot be set down is let fall where it is: off is what the turning was for."""

from __future__ import annotations

import math

import numpy as np

from robot.arm import GRIPPER_STROKE
from robot.objects import CAP_FREE_TURNS, BottleGeometry, SimObject, bottle_geometry, teleport
from robot.scenes import WORK_AREA, ObjectPose, top_grasp_tcp
from robot.skills.grasps import APPROACH, Held, yaw_choices
from robot.skills.motions import Motions
from robot.skills.result import SkillFailed, SkillStatus
from robot.skills.spots import clear_spots

CAP_STROKE = math.radians(100.0)
# Enough strokes for the thread's turns, and two to spare for strokes in which the pads slip.
CAP_STROKES = math.ceil(2 * math.pi * CAP_FREE_TURNS / CAP_STROKE) + 2
PAST_THE_GIVE = CAP_STROKE / 2  # rad turned on once the model's thread let go (robot's own model)
FINGERTIP_BELOW_TCP = 0.015  # m (robot.arm: the TCP sits 15 mm above the tips)
CAP_LIFT = 0.05  # m above the neck before carrying the cap aside
HOLDS_SOMETHING = 0.003  # m: fingers this far apart have something between them (a cap may tilt)
CAP_SET_DOWN = 0.13  # m from the bottle's axis to where the cap is set down
CAP_CLEARANCE = 0.03
# Where a cap may be set down: the work area and a little more table round it (not the person's side).
CAP_AREA = (
    (WORK_AREA[0][0] - 0.05, WORK_AREA[0][1] + 0.05),
    (WORK_AREA[1][0] - 0.02, WORK_AREA[1][1] + 0.08),
)  # m between the set-down cap and anything else's footprint


def rotate(m: Motions, name: str) -> None:
    if m.held is not None:
        raise SkillFailed(
            SkillStatus.BAD_REQUEST, f"the hand holds {m.held.name}; place it before turning a cap"
        )
    obj = m.object(name)
    if obj.cap_joint is None:
        raise SkillFailed(SkillStatus.BAD_REQUEST, f"{name} has no cap to turn")
    # Tried again after a lift that lost the freed cap: the fingers close round the neck. On the cap,
    # they lift it off (no strokes; through the model, the turn past the give); on nothing, the cap
    # is off, wherever it went (open-bottle seeds 16, 29 through the camera: flung 0.4 m).
    freed = obj.cap_body is not None
    g = bottle_geometry(obj.spec)
    pose = m.pose(name)
    z = g.neck_top + 0.017  # fingertips 2 mm above the cap's lower edge
    opening = min(GRIPPER_STROKE, 2 * g.neck_radius + 0.03)
    across = 2 * g.neck_radius - 0.01  # fingers closed at least this wide stand across the cap
    touch = {(m.arm.body, obj.body)}
    if obj.cap_body is not None:  # freed: the fingers may brush the loose cap on their way down
        touch.add((m.arm.body, obj.cap_body))
    m.grip(opening)
    yaws = yaw_choices(obj, pose)
    yaw = m.go_above(pose.x, pose.y, z + APPROACH, yaws, m.checker(), f"approach the cap of {name}")
    near = m.checker(allowed=touch, margin=0.002)
    m.line(top_grasp_tcp(pose.x, pose.y, z, yaw), near, f"descend onto the cap of {name}", speed=0.3)
    for k in range(CAP_STROKES):
        closed = m.grip(0.0)
        if closed < across and freed:
            m.grip(opening)
            m.line(top_grasp_tcp(pose.x, pose.y, z + APPROACH, yaw), near, f"back off from {name}'s neck")
            cap = obj.cap_body
            assert cap is not None
            if m.world_is_model and _on_the_neck(m, obj, cap):  # the model's copy: off, somewhere clear
                spots = clear_spots(m, pose.x, pose.y, CAP_SET_DOWN, CAP_CLEARANCE, CAP_AREA, skip=[name])
                if spots:
                    teleport(m.world.client, cap, (*spots[0], g.cap_height / 2), (0, 0, 0, 1))
            return
        if closed < across:
            raise SkillFailed(
                SkillStatus.GRASP_FAILED, f"stroke {k + 1}: the fingers missed the cap of {name}"
            )
        if obj.cap_body is not None:
            break
        # Tool z points down, so turning wrist_3 negatively turns the cap anticlockwise seen from above.
        m.wrist_turn(m.joints(), -CAP_STROKE, f"unscrew stroke {k + 1}")
        if obj.cap_body is not None:  # the thread let go in this stroke: the fingers hold the cap
            break
        m.grip(opening)
        m.wrist_turn(m.joints(), CAP_STROKE, f"regrasp {k + 1}")
    else:
        raise SkillFailed(
            SkillStatus.GRASP_FAILED,
            f"the cap of {name} is still on its thread after {CAP_STROKES} strokes (the pads slipped)",
        )
    if m.world_is_model:
        # The model's thread let go; the real one is its own: 2.5 degrees short of free when the
        # model's came off (its pads slip otherwise), lifting it drew the bottle out of its holder
        # (complex-2 seed 2, camera path). As a hand turns on past the give: half a stroke more,
        # in the same grasp (a fresh grasp of the loose cap let it slip out as it was lifted).
        m.wrist_turn(m.joints(), -PAST_THE_GIVE, "turn on past the give")
    if m.executor.opening() < across:
        # The thread let go as the pads slid off the cap's side (they stand closer than its width):
        # a fresh grasp of the free cap where it sits on the neck, before lifting it by an edge.
        m.grip(opening)
        m.wait(0.3)
        m.grip(0.0)
    try:
        _set_cap_down(m, obj, pose, yaw)
    except SkillFailed:
        cap = obj.cap_body
        if m.held is None or cap is None or _on_the_neck(m, obj, cap):
            raise
        # Off its thread and off the neck: only setting it aside failed. Open, and let it fall.
        _let_fall(m, m.held, f"let the cap of {name} fall", obj)


def _set_cap_down(m: Motions, bottle: SimObject, pose: ObjectPose, yaw: float) -> None:
    """Lift the free cap off the neck, carry it to a clear spot beside the bottle, put it down."""
    cap = bottle.cap_body
    assert cap is not None
    name = f"the cap of {bottle.name}"
    T_tcp, T_cap = m.tcp(), m.body_matrix(cap)
    on_the_neck = T_cap.copy()
    g = bottle_geometry(bottle.spec)
    held = Held(name, cap, np.linalg.inv(T_tcp) @ T_cap, m.executor.opening(), pose, 0.0, 0.0)
    m.held = held
    lift = m.checker(attached=held, allowed={(cap, bottle.body), (m.arm.body, bottle.body)}, margin=0.0)
    up = T_tcp.copy()
    up[2, 3] += CAP_LIFT
    m.line(up, lift, f"lift {name} off", speed=0.3)
    if not _lifted(m, held, T_cap):
        if not _on_the_neck(m, bottle, cap):
            # It slipped out and fell off the bottle: off, which is what the turning was for.
            _let_fall(m, held, f"back off from {name}", bottle)
            return
        # The pads slid up the cap: down again, a fresh grip, one more lift.
        m.grip(held.width + 0.02)
        m.line(
            T_tcp,
            m.checker(allowed={(m.arm.body, bottle.body), (m.arm.body, cap)}, margin=0.0),
            f"regrip {name}",
        )
        m.grip(0.0)
        T_tcp, T_cap = m.tcp(), m.body_matrix(cap)
        held = Held(name, cap, np.linalg.inv(T_tcp) @ T_cap, m.executor.opening(), pose, 0.0, 0.0)
        m.held = held
        up = T_tcp.copy()
        up[2, 3] += CAP_LIFT
        m.line(
            up,
            m.checker(
                attached=held,
                allowed={(cap, bottle.body), (m.arm.body, bottle.body), (cap, m.world.table)},
                margin=0.0,
            ),
            f"lift {name} off again",
            speed=0.3,
        )
        if not _lifted(m, held, T_cap):
            m.held = None
            if m.world_is_model:
                # The gripper says so, whatever the model's fingers did with its copy (up with them,
                # it fell where the hand opened): back on the neck it goes, where the step tried
                # again looks for it.
                teleport(m.world.client, cap, tuple(float(v) for v in on_the_neck[:3, 3]), (0, 0, 0, 1))
            raise SkillFailed(SkillStatus.GRASP_LOST, f"{name} stayed on the neck while lifting")
    # The TCP height that puts the cap's lower face 4 mm above the table: it drops flat, and does not roll.
    # Read after the lift: the cap may have slid in the pads. The fingertips stay 2 mm up at least.
    offset = float(m.tcp()[2, 3] - m.body_matrix(cap)[2, 3])
    low = max(offset + g.cap_height / 2 + 0.004, FINGERTIP_BELOW_TCP + 0.002)
    spots = clear_spots(m, pose.x, pose.y, CAP_SET_DOWN, CAP_CLEARANCE, CAP_AREA, skip=[bottle.name])
    if not spots:
        raise SkillFailed(
            SkillStatus.UNREACHABLE, f"no clear spot on the table beside {bottle.name} for its cap"
        )
    carry = m.checker(attached=held)
    down = m.checker(attached=held, allowed={(cap, m.world.table), (m.arm.body, m.world.table)}, margin=0.001)
    yaws = [yaw + k * math.pi / 2 for k in range(4)]  # a round cap: any quarter turn of the hand
    last: SkillFailed | None = None
    for x, y in spots[:8]:
        try:
            m.go_above(x, y, low + APPROACH, yaws, carry, f"carry {name} aside")
            T = m.tcp()
            m.line(
                top_grasp_tcp(x, y, low, math.atan2(T[1, 0], T[0, 0])), down, f"set {name} down", speed=0.3
            )
            break
        except SkillFailed as exc:  # that spot's way down is blocked: the next one
            last = exc
    else:
        assert last is not None
        raise last
    # Wide open: a cap that turned on its edge between the pads must fall out, not ride up with them.
    m.let_go(held, 0.05)
    T = m.tcp()
    if m.world_is_model:
        _where_it_was_put(m, cap, T @ held.tcp_to_object, g)
    away = m.checker(allowed={(m.arm.body, cap), (m.arm.body, m.world.table)}, margin=0.002)
    m.line(
        top_grasp_tcp(T[0, 3], T[1, 3], low + APPROACH, math.atan2(T[1, 0], T[0, 0])),
        away,
        f"back off from {name}",
        speed=0.5,
    )
    if float(m.body_matrix(cap)[2, 3]) > low:  # it came up with the fingers: open all the way
        m.grip(GRIPPER_STROKE)
        m.wait(0.5)


def _lifted(m: Motions, held: Held, T_cap: np.ndarray) -> bool:
    """Whether the lift took the cap with it. Where the world is the robot's model, the gripper's
    measured width says so (fingers that lost the cap close on nothing), not the model: its cap may have
    squirted out of its fingers (it stood a few mm off) while the real one came up, and opening the
    hand over the bottle on the model's word drops the real cap back on the mouth."""
    if m.world_is_model and m.executor.measures_gripper:
        return m.executor.opening() > HOLDS_SOMETHING
    return float(m.body_matrix(held.body)[2, 3]) >= float(T_cap[2, 3]) + 0.5 * CAP_LIFT


def _where_it_was_put(m: Motions, cap: int, T_release: np.ndarray, g: BottleGeometry) -> None:
    """The model's cap where the hand set it down, upright on the table, unless the model's own cap
    lies there already: the robot knows where it put it, whatever the model's physics made of its
    copy (one that squirted out of the fingers lies where it fell in the model only)."""
    x, y = float(T_release[0, 3]), float(T_release[1, 3])
    now = m.body_matrix(cap)[:3, 3]
    if math.hypot(now[0] - x, now[1] - y) > 0.02:
        teleport(m.world.client, cap, (x, y, g.cap_height / 2), (0, 0, 0, 1))


def _on_the_neck(m: Motions, bottle: SimObject, cap: int) -> bool:
    """Whether the freed cap still sits on the bottle's neck (its centre over the mouth, at the top)."""
    g = bottle_geometry(bottle.spec)
    B, C = m.object_matrix(bottle), m.body_matrix(cap)
    off_axis = float(np.hypot(C[0, 3] - B[0, 3], C[1, 3] - B[1, 3]))
    return off_axis < g.neck_radius + 0.01 and float(C[2, 3] - B[2, 3]) > g.neck_top - 0.01


def _let_fall(m: Motions, held: Held, what: str, bottle: SimObject) -> None:
    """Open wide and draw the hand straight up: whatever it held drops where it is."""
    m.let_go(held, GRIPPER_STROKE)
    T = m.tcp()
    up = top_grasp_tcp(T[0, 3], T[1, 3], T[2, 3] + APPROACH, math.atan2(T[1, 0], T[0, 0]))
    # The fingers may stand on the table (a set-down that went wrong) or touch the neck (the cap
    # slipped out and fell, open-bottle seed 27): drawing straight up from them is fine.
    allowed = {(m.arm.body, held.body), (m.arm.body, m.world.table), (m.arm.body, bottle.body)}
    m.line(up, m.checker(allowed=allowed, margin=0.0), what, speed=0.5)
