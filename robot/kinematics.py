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


def _dh(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    ct, st = math.cos(theta), math.sin(theta)
    ca, sa = math.cos(alpha), math.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def fk(q: Sequence[float] | np.ndarray) -> np.ndarray:
    """The 4x4 pose of tool0 (flange) in the base frame for joint angles `q` (6,)."""
    T = np.eye(4)
    for i in range(6):
        T = T @ _dh(float(q[i]), DH_D[i], DH_A[i], DH_ALPHA[i])
    return T


def within_limits(q: np.ndarray, tol: float = 1e-9) -> bool:
    return bool(np.all(q >= JOINT_LIMITS[:, 0] - tol) and np.all(q <= JOINT_LIMITS[:, 1] + tol))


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
    raw = ur_analytic_ik.ur5.inverse_kinematics(T)
    out: list[np.ndarray] = []
    for sol in raw:
        q = np.asarray(sol, dtype=float).reshape(6)
        if not np.all(np.isfinite(q)):
            continue
        q = (q + math.pi) % (2 * math.pi) - math.pi
        if not within_limits(q):
            continue
        # The solver works in floating point; keep only solutions that really reach T.
        if not np.allclose(fk(q), T, atol=1e-5):
            continue
        if any(np.allclose(q, o, atol=1e-7) for o in out):
            continue
        out.append(q)
    return out


def nearest_equivalent(q: np.ndarray, q_ref: np.ndarray) -> np.ndarray:
    """`q` with each joint shifted by whole turns to be closest to `q_ref`, staying within limits."""
    out = np.array(q, dtype=float)
    for i in range(6):
        lo, hi = JOINT_LIMITS[i]
        best = out[i]
        for k in (-2, -1, 0, 1, 2):
            cand = q[i] + 2 * math.pi * k
            if lo - 1e-9 <= cand <= hi + 1e-9 and abs(cand - q_ref[i]) < abs(best - q_ref[i]):
                best = cand
        out[i] = best
    return out


def ik_all_closest(T: np.ndarray, q_ref: Sequence[float] | np.ndarray) -> list[np.ndarray]:
    """Every IK solution, each turned to its equivalent nearest `q_ref`, sorted closest first."""
    ref = np.asarray(q_ref, dtype=float).reshape(6)
    sols = [nearest_equivalent(q, ref) for q in ik(T)]
    return sorted(sols, key=lambda q: float(np.linalg.norm(q - ref)))


def ik_closest(T: np.ndarray, q_ref: Sequence[float] | np.ndarray) -> np.ndarray | None:
    """The IK solution closest to `q_ref` (joint-space distance, whole turns allowed), or None."""
    sols = ik_all_closest(T, q_ref)
    return sols[0] if sols else None
