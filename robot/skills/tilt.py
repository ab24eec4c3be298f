"""tilt: the bottle held from the side is carried beside the container and turned with wrist_3
alone (about the horizontal tool axis): to 110 deg (the content slides to the shoulder), slowly to
145 deg (it runs out of the mouth over the container), 165 deg (jams come loose), back upright."""

from __future__ import annotations

import math

import numpy as np

from robot.kinematics import ik_closest, within_limits
from robot.objects import bottle_geometry
from robot.scenes import push_direction
from robot.skills.grasps import around, side_grasp_tcp
from robot.skills.motions import Motions
from robot.skills.result import SkillFailed, SkillStatus

TILT_ANGLE = math.radians(145.0)  # past 125 deg the content runs over the shoulder (robot.objects)
PRE_TILT = math.radians(110.0)  # content against the shoulder, none out yet
POUR_LEAD = 0.03  # m: aim the mouth short of the centre; the content leaves it moving forward
SHAKE_TILT = math.radians(165.0)  # then steeper, to free pieces jammed in the neck
POUR_WAIT = 1.5  # s with the bottle turned over


def tilt(m: Motions, name: str, dest: str) -> None:
    held = m.holding(name)
    obj = m.object(name)
    box = m.object(dest)
    target = m.pose(dest)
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
    q0 = m.joints()
    planner = m.planner(m.checker(attached=held))
    pour = m.checker(attached=held, allowed={(held.body, box.body)}, margin=0.0)
    options = []
    for a in around(push_direction(target.x, target.y)):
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
            if within_limits(turned) and m.turn_free(sol, delta * SHAKE_TILT / TILT_ANGLE, pour):
                options.append((float(np.linalg.norm(sol - q0)), T, delta))
    if not options:
        raise SkillFailed(SkillStatus.UNREACHABLE, f"tilt {name} over {dest}: no pouring pose is reachable")
    options.sort(key=lambda o: o[0])
    T = m.go_to([o[1] for o in options], m.checker(attached=held), f"carry {name} beside {dest}")
    delta = next(o[2] for o in options if o[1] is T)
    m.check_in_hand(held, f"carrying {name} beside {dest}")
    # Tip it until the content lies against the shoulder, then on slowly: it runs out gently,
    # instead of shooting from the bottom of the bottle across the container.
    q0 = m.joints()
    first = delta * PRE_TILT / TILT_ANGLE
    m.wrist_turn(q0, first, f"tip {name} over {dest}", pour, speed=0.3)
    m.wait(0.4)
    m.wrist_turn(m.joints(), delta - first, f"pour {name} into {dest}", pour, speed=0.06)
    m.wait(POUR_WAIT / 2)
    # Steeper still: pieces that jammed in the neck (two abreast) come loose and run out.
    m.wrist_turn(
        m.joints(), delta * (SHAKE_TILT - TILT_ANGLE) / TILT_ANGLE, f"shake out {name}", pour, speed=0.3
    )
    m.wait(POUR_WAIT / 2)
    m.wrist_turn(m.joints(), q0[5] - m.joints()[5], f"turn {name} upright", pour, speed=0.4)
    m.check_in_hand(held, f"pouring {name}")
