"""UR5 kinematics: forward kinematics from the DH table, analytic inverse kinematics (all 8 branches).

Pure numpy plus `ur-analytic-ik` (a maintained C++ closed-form solver, nanobind bindings); no pybullet.
Frames: `fk(q)` maps the UR controller's `base` frame (DH frame 0; in our cell the world frame, see
`robot/arm.py`) to `tool0`, the tool flange. Angles are in rad, lengths in m.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

# Universal Robots, "DH parameters for calculations of kinematics and dynamics" (UR5 / CB3):
# https://www.universal-robots.com/articles/ur/application-installation/dh-parameters-for-calculations-of-kinematics-and-dynamics/
DH_D = np.array([0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823])  # m
DH_A = np.array([0.0, -0.425, -0.39225, 0.0, 0.0, 0.0])  # m
DH_ALPHA = np.array([math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0])  # rad

_COS_ALPHA = [math.cos(a) for a in DH_ALPHA]
_SIN_ALPHA = [math.sin(a) for a in DH_ALPHA]
_A = [float(v) for v in DH_A]
_D = [float(v) for v in DH_D]

# Joint ranges: the UR5 data sheet gives +-360 deg for every joint; the elbow is held to +-180 deg
# as in example-robot-data's ur5_robot.urdf (beyond that the forearm folds through the upper arm).
JOINT_LIMITS = np.array(
    [
        [-2 * math.pi, 2 * math.pi],
        [-2 * math.pi, 2 * math.pi],
        [-math.pi, math.pi],
        [-2 * math.pi, 2 * math.pi],
        [-2 * math.pi, 2 * math.pi],
        [-2 * math.pi, 2 * math.pi],
    ]
)  # rad, (6, 2)
# UR5 (CB3) data sheet: 180 deg/s on every joint.
MAX_JOINT_SPEED = np.full(6, math.pi)  # rad/s
# The data sheet gives no joint acceleration; URScript's movej defaults to 1.4 rad/s^2 and the
# controller allows far more. 3 rad/s^2 keeps motions brisk yet gentle on a friction grasp.
MAX_JOINT_ACCEL = np.full(6, 3.0)  # rad/s^2


def fk(q: Sequence[float] | np.ndarray) -> np.ndarray:
    """The 4x4 pose of tool0 (flange) in the base frame for joint angles `q` (6,)."""
    T = np.eye(4)
    for i in range(6):
        theta = float(q[i])
        ct, st = math.cos(theta), math.sin(theta)
        ca, sa = _COS_ALPHA[i], _SIN_ALPHA[i]
        a, d = _A[i], _D[i]
        # One DH link: Rz(theta) Tz(d) Tx(a) Rx(alpha), written out (numpy matmuls of tiny arrays are slow).
        A = np.array(
            [
                [ct, -st * ca, st * sa, a * ct],
                [st, ct * ca, -ct * sa, a * st],
                [0.0, sa, ca, d],
                [0.0, 0.0, 0.0, 1.0],
            ]
        )
        T = T @ A
    return T


_TURN = 2 * math.pi
_LO = [float(v) for v in JOINT_LIMITS[:, 0]]
_HI = [float(v) for v in JOINT_LIMITS[:, 1]]


def within_limits(q: Sequence[float] | np.ndarray, tol: float = 1e-9) -> bool:
    return all(_LO[i] - tol <= float(q[i]) <= _HI[i] + tol for i in range(6))


def _check_pose(T: np.ndarray) -> np.ndarray:
    T = np.asarray(T, dtype=float)
    if T.shape != (4, 4) or not np.all(np.isfinite(T)):
        raise ValueError(f"a pose must be a finite 4x4 matrix, got shape {T.shape}")
    return T


def ik(T: np.ndarray) -> list[np.ndarray]:
    """All analytic solutions (at most 8) reaching flange pose `T`, each within JOINT_LIMITS.

    Angles come wrapped to (-pi, pi]; every one of them is within limits (the elbow's +-pi too).
    A pose out of reach gives an empty list. Near singular branches the solver may return
    duplicates; those are merged.
    """
    import ur_analytic_ik

    T = _check_pose(T)
    solver = ur_analytic_ik.ur5
    raw = solver.inverse_kinematics(T)
    if not raw:
        return []
    qs = np.asarray(raw, dtype=float).reshape(-1, 6)  # one numpy pass: tiny-array calls are slow
    qs = qs[np.all(np.isfinite(qs), axis=1)]
    qs = (qs + math.pi) % (2 * math.pi) - math.pi
    qs = qs[np.all((qs >= JOINT_LIMITS[:, 0] - 1e-9) & (qs <= JOINT_LIMITS[:, 1] + 1e-9), axis=1)]
    out: list[np.ndarray] = []
    for q in qs:
        ql = q.tolist()
        # The solver works in floating point; keep only solutions that really reach T (its own
        # C++ fk, 2 us; tests hold both against pybullet).
        if float(np.max(np.abs(np.asarray(solver.forward_kinematics(*ql)) - T))) > 1e-5:
            continue
        if any(max(abs(a - b) for a, b in zip(ql, o.tolist(), strict=True)) < 1e-7 for o in out):
            continue
        out.append(q)
    return out


def nearest_equivalent(q: np.ndarray, q_ref: np.ndarray) -> np.ndarray:
    """`q` with each joint shifted by whole turns to be closest to `q_ref`, staying within limits."""
    out = [float(v) for v in q]
    ref = [float(v) for v in q_ref]
    for i in range(6):
        best = out[i]
        for k in (-2, -1, 1, 2):
            cand = out[i] + _TURN * k
            if _LO[i] - 1e-9 <= cand <= _HI[i] + 1e-9 and abs(cand - ref[i]) < abs(best - ref[i]):
                best = cand
        out[i] = best
    return np.array(out)


def ik_all_closest(T: np.ndarray, q_ref: Sequence[float] | np.ndarray) -> list[np.ndarray]:
    """Every IK solution, each turned to its equivalent nearest `q_ref`, sorted closest first."""
    ref = np.asarray(q_ref, dtype=float).reshape(6)
    sols = [nearest_equivalent(q, ref) for q in ik(T)]
    return sorted(sols, key=lambda q: float(np.linalg.norm(q - ref)))


def branch(q: Sequence[float] | np.ndarray) -> tuple[bool, bool, bool]:
    """Which of the eight IK branches `q` lies on: (shoulder in front, elbow up, wrist unflipped).

    Read from the arm's shape, not from angle signs that change meaning between branches. The
    shoulder is in front when the arm's plane points toward the wrist's centre (wrist_2's joint,
    which the flange pose fixes for every branch; the upper arm points along -x1 at shoulder_lift 0,
    DH a2 < 0); the elbow is up when, in that plane, it lies above the line from the shoulder to
    wrist_1; the wrist is unflipped when sin(wrist_2) < 0, as at home.
    """
    T = fk(q)
    centre = T[:3, 3] - _D[5] * T[:3, 2]
    c1, s1 = math.cos(float(q[0])), math.sin(float(q[0]))
    front = c1 * float(centre[0]) + s1 * float(centre[1]) < 0
    s2, c2 = math.sin(float(q[1])), math.cos(float(q[1]))
    s23, c23 = math.sin(float(q[1] + q[2])), math.cos(float(q[1] + q[2]))
    er, ez = _A[1] * c2, _A[1] * s2  # the elbow, from the shoulder: along x1 and up
    wr, wz = er + _A[2] * c23, ez + _A[2] * s23  # wrist_1
    if wr < 0:  # look from the side where wrist_1 lies ahead
        er, wr = -er, -wr
    return front, wr * ez - wz * er > 0, math.sin(float(q[4])) < 0


def ik_closest(T: np.ndarray, q_ref: Sequence[float] | np.ndarray) -> np.ndarray | None:
    """The IK solution closest to `q_ref` (joint-space distance, whole turns allowed), or None."""
    sols = ik_all_closest(T, q_ref)
    return sols[0] if sols else None
