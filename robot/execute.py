"""Play a planned trajectory on the simulated arm: position control at the physics rate.

Each physics step commands the next trajectory sample (position and velocity feed-forward) with the
UR5's joint torques, then steps. A trajectory sampled at another rate is resampled to 240 Hz first.
After the last sample the arm is held there for a short settle. The result says how well the arm
tracked (the largest joint error seen) so that a skill can tell "the arm was blocked" from "done".
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from enum import Enum

import numpy as np
import pybullet as p

from robot.arm import (
    FINGER_GROUP,
    FINGER_MASK,
    GRIPPER_FORCE,
    command_gripper,
    get_arm_config,
    gripper_opening,
)
from robot.timing import Trajectory
from robot.world import PHYSICS_HZ, World

# pybullet's position-control gains: Kp on the position error, Kd on the velocity error (tuned so
# the arm tracks TOPP-RA trajectories within TRACKING_LIMIT while holding a bottle).
POSITION_GAIN = 0.3
VELOCITY_GAIN = 1.0
ARM_TORQUES = [150.0, 150.0, 150.0, 28.0, 28.0, 28.0]  # N*m, UR5 joint limits (example-robot-data)
TRACKING_LIMIT = 0.15  # rad: more than this and something blocks the arm
StepHook = Callable[[World], None]


class ExecStatus(Enum):
    OK = "ok"
    BLOCKED = "blocked"  # the arm could not follow: it hit something the plan did not know of


@dataclass
class ExecResult:
    status: ExecStatus
    sim_seconds: float
    max_error: float  # rad, largest joint tracking error
    cause: str = ""


def resample(t: np.ndarray, q: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Positions and velocities at a fixed `dt` (linear interpolation of q, finite differences)."""
    if len(t) < 2:
        return q.copy(), np.zeros_like(q)
    tt = np.arange(0.0, float(t[-1]) + 1e-12, dt)
    if tt[-1] < t[-1] - 1e-9:
        tt = np.append(tt, t[-1])
    qq = np.stack([np.interp(tt, t, q[:, j]) for j in range(q.shape[1])], axis=1)
    qd = np.gradient(qq, dt, axis=0) if len(tt) > 1 else np.zeros_like(qq)
    return qq, qd


def play(
    world: World,
    traj: Trajectory,
    *,
    settle: float = 0.15,
    hook: StepHook | None = None,
) -> ExecResult:
    """Execute a `robot.timing.Trajectory` (t, q, qd) on `world`'s arm."""
    arm = world.arm
    t = np.asarray(traj.t, dtype=np.float64)
    q = np.asarray(traj.q, dtype=np.float64)
    qd = np.asarray(traj.qd, dtype=np.float64)
    dt = 1.0 / PHYSICS_HZ
    if len(t) > 1 and abs((t[1] - t[0]) - dt) > 1e-6:
        q, qd = resample(t, q, dt)
    start = world.sim_seconds
    worst = 0.0
    for i in range(len(q)):
        _command_arm(world, q[i], qd[i])
        world.step()
        if hook is not None:
            hook(world)
        if i % 8 == 0 or i == len(q) - 1:
            worst = max(worst, float(np.max(np.abs(get_arm_config(arm) - q[i]))))
    final = q[-1] if len(q) else get_arm_config(arm)
    _command_arm(world, final)  # hold the last point (target velocity 0)
    wait(world, settle, hook)
    worst = max(worst, float(np.max(np.abs(get_arm_config(arm) - final))))
    status = ExecStatus.OK if worst <= TRACKING_LIMIT else ExecStatus.BLOCKED
    cause = "" if status is ExecStatus.OK else f"the arm lagged its trajectory by {worst:.2f} rad (blocked)"
    return ExecResult(status, world.sim_seconds - start, worst, cause)


def _command_arm(world: World, q: np.ndarray, qd: np.ndarray | None = None) -> None:
    """One position-control command to the six arm motors."""
    arm = world.arm
    p.setJointMotorControlArray(
        arm.body,
        arm.arm_joints,
        p.POSITION_CONTROL,
        targetPositions=list(q),
        targetVelocities=list(qd) if qd is not None else [0.0] * len(arm.arm_joints),
        forces=ARM_TORQUES,
        positionGains=[POSITION_GAIN] * len(arm.arm_joints),
        velocityGains=[VELOCITY_GAIN] * len(arm.arm_joints),
        physicsClientId=world.client,
    )


def wait(world: World, seconds: float, hook: StepHook | None = None) -> None:
    """Step the world for `seconds` with every motor holding its present target."""
    for _ in range(int(round(seconds * PHYSICS_HZ))):
        world.step()
        if hook is not None:
            hook(world)


def actuate_gripper(
    world: World,
    opening: float,
    *,
    force: float | None = None,
    timeout: float = 1.2,
    hook: StepHook | None = None,
) -> float:
    """Drive the fingers to `opening` (m) and step until they stop moving; returns the final opening.

    Closing on an object, the fingers stop where the object blocks them and keep squeezing with
    the gripper's force: a friction grasp, nothing glued.
    """
    if opening > gripper_opening(world.arm):
        fresh_finger_contacts(world)
    command_gripper(world.arm, opening, GRIPPER_FORCE if force is None else force)
    last = gripper_opening(world.arm)
    still = 0
    for i in range(int(timeout * PHYSICS_HZ)):
        world.step()
        if hook is not None:
            hook(world)
        if i % 6 == 5:
            now = gripper_opening(world.arm)
            still = still + 1 if abs(now - last) < 2e-4 else 0
            last = now
            if still >= 3:
                break
    return gripper_opening(world.arm)


def fresh_finger_contacts(world: World) -> None:
    """Drop the contact points cached between the fingers and what they touch, so that the next
    step finds them afresh from the shapes as they are. Bullet keeps a pair's points from step to
    step with the normals they were found with; after a long squeeze through a pour, some pointed
    up out of a finger's edge, and an opened hand carried the bottle off on them (pour-water seeds
    7, 8, 15, 16 ...: it hung on one finger, its foot in the air). A link given its collision group
    and mask is filed anew in the broad phase, which forgets its pairs; nothing else changes. (A
    pair filter switched off and on would do it too, but it then overrides the masks for good: a
    cap link made to vanish would still meet the fingers.)"""
    arm = world.arm
    for finger in arm.finger_links:
        p.setCollisionFilterGroupMask(
            arm.body, finger, FINGER_GROUP, FINGER_MASK, physicsClientId=world.client
        )
