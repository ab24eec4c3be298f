"""The person's hand that takes what the robot hands over: held out palm up at the hand zone.

It is the demonstrating person's hand model (robot.person.build_hand), turned palm up with the
fingers pointing into the cell (+y, away from the person at the table's -y side), the fingers
slightly curled so that the hand cups a little, then frozen into one rigid body of the same
shapes (it only holds still, and eleven jointed links cost most of a resting step's physics),
held in place by a fixed constraint of finite force (a relaxed arm: what is too heavy pushes it
down). Objects lie on it by contact and friction; `robot.success.resting_on` reads that from the
contacts.
"""

from __future__ import annotations

import math

import numpy as np
import pybullet as p

from robot.objects import ObjectSpec, SimObject
from robot.person import HandLook, build_hand

PALM_HEIGHT = 0.10  # m: the palm's centre above the table, the back of the hand 8.6 cm clear of it
HOLD_FORCE = 60.0  # N: how hard the person's arm holds the hand where it is (lifts ~6 kg)
CUP = 0.12  # finger closure (0 flat, 1 a fist): a flat hand curls a little
SHOULDER = np.array([0.0, -0.75, 0.45])  # m from the palm: the person stands at the table's -y side


def spawn_receiving_hand(client: int, spec: ObjectSpec, x: float, y: float) -> SimObject:
    """The hand with its palm centred over (x, y); its `surface_z` is the palm's top."""
    hand = build_hand(client, HandLook(), at=(x, y, PALM_HEIGHT))
    # Palm frame: x wrist -> fingertips, z out of the back of the hand. Fingers along +y, palm up.
    quat = p.getQuaternionFromEuler((math.pi, 0.0, math.pi / 2))
    # Palm 5 cm behind the zone's centre: the fingertips end 8 cm short of the work area (y -0.3).
    pos = (x, y - 0.05, PALM_HEIGHT)
    hand.drive(np.array(pos), np.array(quat))
    hand.close(CUP, snap=True)
    hand.freeze()  # it only holds still: one rigid body, not eleven jointed links
    hold = p.createConstraint(
        hand.body,
        -1,
        -1,
        -1,
        p.JOINT_FIXED,
        (0, 0, 0),
        (0, 0, 0),
        pos,
        childFrameOrientation=quat,
        physicsClientId=client,
    )
    p.changeConstraint(hold, maxForce=HOLD_FORCE, physicsClientId=client)
    hand.place_upper_arm(np.array(pos) + SHOULDER)
    obj = SimObject(spec, hand.body, surface_z=PALM_HEIGHT + hand.palm[2] / 2)
    return obj
