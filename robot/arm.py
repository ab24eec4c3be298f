"""The UR5 with its RG2-like gripper as one pybullet body.

`load_arm(client)` writes one URDF: the UR5 of `example-robot-data` (its `package://` mesh paths
resolved to absolute files, so no ROS is needed) with the gripper of `robot/assets/rg2_gripper.urdf.xml`
attached to `tool0`. The URDF's root is rotated by pi about z so that the UR controller's `base`
frame (the DH frame 0 that `robot.kinematics.fk` uses) coincides with the world frame: the arm
faces +x, towards the work area. Thus `fk(q)` of kinematics equals the pose of `flange_link` here.

Self-collision is on; parent-child pairs are excluded by pybullet, and the pairs that touch by
construction (wrist_3 / gripper base, the two fingers) are switched off and listed in
`Arm.excluded_pairs` so that a collision checker using getClosestPoints can skip them too.
"""

from __future__ import annotations

import hashlib
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pybullet as p

ASSETS = Path(__file__).resolve().parent / "assets"
GRIPPER_FRAGMENT = ASSETS / "rg2_gripper.urdf.xml"

ARM_JOINT_NAMES = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
)
FINGER_JOINT_NAMES = ("rg2_finger_left_joint", "rg2_finger_right_joint")

# OnRobot RG2 data sheet: stroke 0-110 mm, grip force 3-40 N, closing speed 38-127 mm/s.
GRIPPER_STROKE = 0.110  # m, full opening
GRIPPER_FORCE = 40.0  # N per finger motor
# The fingers' collision group and mask: Bullet's own for a moving link (DefaultFilter, AllFilter),
# set explicitly so that robot.execute can file them anew (and so forget their cached contacts).
FINGER_GROUP, FINGER_MASK = 1, -1
GRIPPER_SPEED = 0.10  # m/s per finger
# Where the TCP sits in tool0 (see the fragment): between the pads, 15 mm above the tips.
TCP_IN_TOOL0 = 0.135
FINGER_LENGTH = 0.080
# "Ready": the tool points down 30 cm above (0.45, 0, 0), fingers closing along world y.
HOME_Q = np.array([2.897, -1.689, 1.674, -1.555, -1.571, -1.816])
# Folded back behind the base: out of the top camera's view of the work area (for workspace images).
CAMERA_CLEAR_Q = np.array([0.0, -1.4, 1.625, -3.0, -1.571, 0.0])


@dataclass
class Arm:
    """Handles into one pybullet body; joint indices are pybullet joint (= link) indices."""

    client: int
    body: int
    arm_joints: tuple[int, ...]
    finger_joints: tuple[int, ...]
    tcp_link: int
    base_pose: tuple[tuple[float, float, float], tuple[float, float, float, float]]
    tcp_offset: np.ndarray  # 4x4, tool0 (flange) -> TCP
    flange_link: int = -1  # tool0
    finger_links: tuple[int, ...] = ()
    excluded_pairs: frozenset[tuple[int, int]] = field(default_factory=frozenset)
    link_names: dict[int, str] = field(default_factory=dict)

    @property
    def gripper_links(self) -> tuple[int, ...]:
        """Links of the gripper (base and fingers): allowed to touch a held object."""
        return tuple(i for i, n in self.link_names.items() if n.startswith("rg2_"))


def _find_share() -> Path:
    """The folder holding `robots/ur_description` (example-robot-data's data, installed by cmeel)."""
    import site
    import sys

    candidates = [Path(sp) for sp in site.getsitepackages()] + [Path(x) for x in sys.path if x]
    for sp in candidates:
        cand = sp / "cmeel.prefix" / "share" / "example-robot-data"
        if (cand / "robots" / "ur_description").exists():
            return cand
    raise FileNotFoundError("example-robot-data's UR5 description not found; run `make setup`")


def build_urdf() -> Path:
    """Write the combined UR5 + gripper URDF (cached by content) and return its path."""
    share = _find_share()
    source = share / "robots" / "ur_description" / "urdf" / "ur5_robot.urdf"
    text = source.read_text(encoding="utf-8")
    text = text.replace("package://example-robot-data/", str(share) + "/")
    fragment = GRIPPER_FRAGMENT.read_text(encoding="utf-8")
    digest = hashlib.sha1((text + fragment).encode()).hexdigest()[:12]
    out = Path(tempfile.gettempdir()) / "mimic-robot" / f"ur5_rg2_{digest}.urdf"
    if out.exists():
        return out
    robot = ET.fromstring(text)
    for tag in ("gazebo", "transmission"):
        for el in robot.findall(tag):
            robot.remove(el)
    for link in robot.findall("link"):
        if link.get("name") == "ee_link":  # a 1 cm box that overlaps wrist_3: drop its collision
            for col in link.findall("collision"):
                link.remove(col)
    for joint in robot.findall("joint"):
        if joint.get("name") == "world_joint":
            # UR `base` = world: base_link is the ROS frame, turned by pi about z from the DH base.
            origin = joint.find("origin")
            assert origin is not None
            origin.set("rpy", "0 0 3.14159265359")
    frag = ET.fromstring(fragment)
    for el in list(frag):
        robot.append(el)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(f".{digest}.tmp")
    tmp.write_text(ET.tostring(robot, encoding="unicode"), encoding="utf-8")
    tmp.replace(out)
    return out


def load_arm(client: int, base_xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> Arm:
    """Load the UR5 + gripper into `client`, fixed base, self-collision on, at HOME_Q, gripper open."""
    path = build_urdf()
    flags = p.URDF_USE_SELF_COLLISION | p.URDF_USE_SELF_COLLISION_EXCLUDE_PARENT
    flags |= p.URDF_USE_INERTIA_FROM_FILE
    body = p.loadURDF(
        str(path), basePosition=base_xyz, useFixedBase=True, flags=flags, physicsClientId=client
    )
    names: dict[str, int] = {}
    link_names: dict[int, str] = {}
    for j in range(p.getNumJoints(body, physicsClientId=client)):
        info = p.getJointInfo(body, j, physicsClientId=client)
        names[info[1].decode()] = j
        link_names[j] = info[12].decode()
    link_index = {n: i for i, n in link_names.items()}
    arm_joints = tuple(names[n] for n in ARM_JOINT_NAMES)
    finger_joints = tuple(names[n] for n in FINGER_JOINT_NAMES)
    finger_links = finger_joints  # a joint's child link has the same index
    excluded = {
        (link_index["wrist_3_link"], link_index["rg2_base"]),
        (finger_links[0], finger_links[1]),
        (link_index["wrist_2_link"], link_index["rg2_base"]),
    }
    for a, b in excluded:
        p.setCollisionFilterPair(body, body, a, b, 0, physicsClientId=client)
    # The RG2's fingers are linked (one motor, a linkage): a gear constraint keeps them symmetric,
    # so a grasp centres the object on the TCP instead of letting both fingers drift aside.
    gear = p.createConstraint(
        body,
        finger_joints[0],
        body,
        finger_joints[1],
        p.JOINT_GEAR,
        (0, 1, 0),
        (0, 0, 0),
        (0, 0, 0),
        physicsClientId=client,
    )
    p.changeConstraint(gear, gearRatio=-1, erp=0.2, maxForce=200, physicsClientId=client)
    tcp_offset = np.eye(4)
    tcp_offset[2, 3] = TCP_IN_TOOL0
    # Friction grasp: grippy pads, a little spinning friction so a held object does not swivel.
    for link in finger_links:
        p.changeDynamics(
            body,
            link,
            lateralFriction=1.5,
            spinningFriction=0.01,
            frictionAnchor=True,
            physicsClientId=client,
        )
        p.setCollisionFilterGroupMask(body, link, FINGER_GROUP, FINGER_MASK, physicsClientId=client)
    arm = Arm(
        client=client,
        body=body,
        arm_joints=arm_joints,
        finger_joints=finger_joints,
        tcp_link=link_index["rg2_tcp"],
        base_pose=(tuple(float(v) for v in base_xyz), (0.0, 0.0, 0.0, 1.0)),  # type: ignore[arg-type]
        tcp_offset=tcp_offset,
        flange_link=link_index["tool0"],
        finger_links=finger_links,
        excluded_pairs=frozenset(tuple(sorted(pair)) for pair in excluded),  # type: ignore[misc]
        link_names=link_names,
    )
    set_arm_config(arm, HOME_Q)
    set_gripper_opening(arm, GRIPPER_STROKE)
    return arm


def set_arm_config(arm: Arm, q: np.ndarray | list[float] | tuple[float, ...]) -> None:
    """Teleport the six arm joints to `q` (rad), zero velocity; the motors hold there."""
    for j, v in zip(arm.arm_joints, q, strict=True):
        p.resetJointState(arm.body, j, float(v), 0.0, physicsClientId=arm.client)


def get_arm_config(arm: Arm) -> np.ndarray:
    states = p.getJointStates(arm.body, arm.arm_joints, physicsClientId=arm.client)
    return np.array([s[0] for s in states])


def hold_arm(arm: Arm, q: np.ndarray | None = None) -> None:
    """Command the arm motors to hold `q` (default: where it is) under position control."""
    target = get_arm_config(arm) if q is None else np.asarray(q, dtype=float)
    p.setJointMotorControlArray(
        arm.body,
        arm.arm_joints,
        p.POSITION_CONTROL,
        targetPositions=list(target),
        forces=[150.0, 150.0, 150.0, 28.0, 28.0, 28.0],
        physicsClientId=arm.client,
    )


def set_gripper_opening(arm: Arm, opening: float) -> None:
    """Teleport the fingers to an opening (m, 0..0.110) and command them to hold it."""
    half = float(np.clip(opening, 0.0, GRIPPER_STROKE)) / 2.0
    for j in arm.finger_joints:
        p.resetJointState(arm.body, j, half, 0.0, physicsClientId=arm.client)
    command_gripper(arm, opening)


def command_gripper(arm: Arm, opening: float, force: float = GRIPPER_FORCE) -> None:
    """Drive both fingers towards an opening (m) with the RG2's force and speed (not a teleport)."""
    half = float(np.clip(opening, 0.0, GRIPPER_STROKE)) / 2.0
    for j in arm.finger_joints:
        p.setJointMotorControl2(
            arm.body,
            j,
            p.POSITION_CONTROL,
            targetPosition=half,
            force=force,
            maxVelocity=GRIPPER_SPEED,
            physicsClientId=arm.client,
        )


def gripper_opening(arm: Arm) -> float:
    """The present opening between the pads (m)."""
    states = p.getJointStates(arm.body, arm.finger_joints, physicsClientId=arm.client)
    return float(sum(s[0] for s in states))


def link_pose(arm: Arm, link: int) -> np.ndarray:
    """World pose of a link frame as a 4x4 matrix."""
    state = p.getLinkState(arm.body, link, computeForwardKinematics=True, physicsClientId=arm.client)
    return pose_matrix(state[4], state[5])


def tcp_pose(arm: Arm) -> np.ndarray:
    return link_pose(arm, arm.tcp_link)


def pose_matrix(xyz: tuple[float, ...] | np.ndarray, quat: tuple[float, ...] | np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = np.array(p.getMatrixFromQuaternion(list(quat))).reshape(3, 3)
    T[:3, 3] = xyz
    return T
