"""Time parameterisation: a joint-space path becomes a trajectory sampled at a fixed rate.

TOPP-RA (`toppra`, Pham & Pham 2018) finds the time-optimal speed along the path under joint
velocity and acceleration limits. The geometric path is a cubic spline through the waypoints; the
waypoints are first densified along the straight segments (`max_segment`), so the spline hugs the
polyline that the planner checked for collisions instead of swinging wide at the corners.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robot.errors import RobotError
from robot.kinematics import MAX_JOINT_ACCEL, MAX_JOINT_SPEED

PHYSICS_DT = 1.0 / 240.0  # s, pybullet's default step


@dataclass
class Trajectory:
    """Joint positions `q` (N, 6) and velocities `qd` (N, 6) at times `t` (N,), spaced `dt` apart."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray

    @property
    def duration(self) -> float:
        return float(self.t[-1]) if len(self.t) else 0.0

    @property
    def dt(self) -> float:
        return float(self.t[1] - self.t[0]) if len(self.t) > 1 else PHYSICS_DT

    def __len__(self) -> int:
        return len(self.t)


class TimingError(RobotError, ValueError):
    """The path cannot be time-parameterised (bad shape, non-finite values, solver failure)."""


def _dedupe(path: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    keep = [0]
    for i in range(1, len(path)):
        if np.max(np.abs(path[i] - path[keep[-1]])) > tol:
            keep.append(i)
    return path[keep]


def hold(q: np.ndarray, dt: float = PHYSICS_DT) -> Trajectory:
    """A one-sample trajectory that stays at `q`."""
    q = np.asarray(q, dtype=float).reshape(1, -1)
    return Trajectory(t=np.zeros(1), q=q.copy(), qd=np.zeros_like(q))


def _limits(dof: int, vmax: np.ndarray | float, amax: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    v = np.broadcast_to(np.asarray(vmax, dtype=float), (dof,))
    a = np.broadcast_to(np.asarray(amax, dtype=float), (dof,))
    if np.any(~np.isfinite(v)) or np.any(~np.isfinite(a)) or np.any(v <= 0) or np.any(a <= 0):
        raise TimingError("velocity and acceleration limits must be finite and > 0")
    return v, a


def _toppra(waypoints: np.ndarray, v: np.ndarray, a: np.ndarray, n_grid: int, bc_type: str):  # noqa: ANN202
    """TOPP-RA along a cubic spline through `waypoints`, at rest at both ends (toppra's trajectory)."""
    import toppra
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(waypoints, axis=0), axis=1))])
    s /= s[-1]
    spline = toppra.SplineInterpolator(s, waypoints, bc_type=bc_type)
    cons = [
        constraint.JointVelocityConstraint(np.stack([-v, v], axis=1)),
        constraint.JointAccelerationConstraint(np.stack([-a, a], axis=1)),
    ]
    grid = np.linspace(0.0, 1.0, n_grid + 1)
    traj = algo.TOPPRA(
        cons, spline, gridpoints=grid, parametrizer="ParametrizeConstAccel"
    ).compute_trajectory(0.0, 0.0)
    if traj is None:
        raise TimingError("TOPP-RA found no feasible speed profile along the path")
    return traj


def time_parameterize(
    path: np.ndarray,
    vmax: np.ndarray | float = MAX_JOINT_SPEED,
    amax: np.ndarray | float = MAX_JOINT_ACCEL,
    dt: float = PHYSICS_DT,
    smooth: bool = False,
) -> Trajectory:
    """Time-optimal trajectory along `path` (M, dof), at rest at both ends, sampled every `dt` s.

    `vmax` (rad/s) and `amax` (rad/s^2) are per joint or one value for all; every sample keeps them.
    Default: the path is followed exactly, segment by straight segment, coming to rest at each
    interior waypoint (what a planner checked is what the arm sweeps; on a straight segment
    TOPP-RA's constant-acceleration pieces meet the limits exactly). `smooth=True` runs one
    TOPP-RA pass over a cubic spline through all waypoints, without stops: for dense paths such as
    Cartesian strokes, where the spline stays within a hair of the waypoints.
    """
    path = np.asarray(path, dtype=float)
    if path.ndim != 2 or path.shape[0] < 1 or not np.all(np.isfinite(path)):
        raise TimingError(f"a path must be a finite (M, dof) array with M >= 1, got shape {path.shape}")
    if not dt > 0:
        raise TimingError(f"dt must be > 0 s, got {dt}")
    v, a = _limits(path.shape[1], vmax, amax)
    path = _dedupe(path)
    if len(path) == 1:
        return hold(path[0], dt)
    if smooth and len(path) > 2:
        return _smooth(path, v, a, dt)
    return _segments(path, v, a, dt)


def _segments(path: np.ndarray, v: np.ndarray, a: np.ndarray, dt: float) -> Trajectory:
    pieces = [_toppra(path[i : i + 2], v, a, 32, "natural") for i in range(len(path) - 1)]
    ends = np.cumsum([float(p.duration) for p in pieces])
    starts = np.concatenate([[0.0], ends[:-1]])
    n = int(np.ceil(ends[-1] / dt))
    t = np.arange(n + 1) * dt  # the last sample may lie a fraction of dt past the end: it holds there
    q = np.empty((len(t), path.shape[1]))
    qd = np.zeros_like(q)
    which = np.minimum(np.searchsorted(ends, t, side="right"), len(pieces) - 1)
    for i, piece in enumerate(pieces):
        sel = which == i
        if sel.any():
            tau = np.clip(t[sel] - starts[i], 0.0, float(piece.duration))
            q[sel] = piece(tau)
            qd[sel] = piece(tau, 1)
    q[0], q[-1] = path[0], path[-1]
    qd[0], qd[-1] = 0.0, 0.0
    return Trajectory(t=t, q=q, qd=qd)


def _smooth(path: np.ndarray, v: np.ndarray, a: np.ndarray, dt: float) -> Trajectory:
    traj = _toppra(path, v, a, int(min(1500, max(100, 2 * len(path)))), "not-a-knot")
    duration = float(traj.duration)
    # TOPP-RA meets the limits at its grid points; between them the spline's curvature can push a
    # joint past them. Slowing time by k divides speeds by k and accelerations by k^2, so one
    # uniform stretch, measured on a fine probe of the profile, brings every sample inside.
    probe = np.linspace(0.0, duration, max(3, int(np.ceil(duration / dt)) * 2 + 1))
    qd_probe = np.asarray(traj(probe, 1))
    qdd_probe = np.diff(qd_probe, axis=0) / (probe[1] - probe[0])
    k = max(
        1.0,
        float(np.max(np.abs(qd_probe) / v)),
        float(np.sqrt(np.max(np.abs(qdd_probe) / a))),
        float(np.sqrt(np.max(np.abs(np.asarray(traj(probe, 2))) / a))),
    )
    if k > 1.0:
        k *= 1.01
    n = int(np.ceil(duration * k / dt))
    t = np.arange(n + 1) * dt
    tau = np.minimum(t / k, duration)
    q = np.asarray(traj(tau))
    qd = np.asarray(traj(tau, 1)) / k
    q[0], q[-1] = path[0], path[-1]
    qd[0], qd[-1] = 0.0, 0.0
    return Trajectory(t=t, q=q, qd=qd)
