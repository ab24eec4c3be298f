"""TOPP-RA time parameterisation keeps the UR5's joint speed and acceleration limits."""

from __future__ import annotations

import numpy as np
import pytest

from robot.kinematics import MAX_JOINT_ACCEL, MAX_JOINT_SPEED
from robot.timing import PHYSICS_DT, TimingError, time_parameterize

TOL = 1e-6  # relative


def _check_limits(traj, vmax=MAX_JOINT_SPEED, amax=MAX_JOINT_ACCEL) -> None:
    assert np.all(np.abs(traj.qd) <= vmax * (1 + TOL))
    qdd = np.diff(traj.qd, axis=0) / traj.dt
    assert np.all(np.abs(qdd) <= amax * (1 + TOL))
    # The positions agree with the velocities (finite differences keep the limits too).
    qd_fd = np.diff(traj.q, axis=0) / traj.dt
    assert np.all(np.abs(qd_fd) <= vmax * (1 + 1e-3))


@pytest.mark.parametrize("n_waypoints", [2, 3, 6])
def test_random_paths_keep_the_limits_and_the_ends(n_waypoints: int) -> None:
    path = np.random.default_rng(n_waypoints).uniform(-2.0, 2.0, (n_waypoints, 6))
    traj = time_parameterize(path)
    _check_limits(traj)
    np.testing.assert_allclose(traj.q[0], path[0])
    np.testing.assert_allclose(traj.q[-1], path[-1])
    assert np.all(traj.qd[0] == 0) and np.all(traj.qd[-1] == 0)
    np.testing.assert_allclose(np.diff(traj.t), PHYSICS_DT)


def test_a_straight_move_is_time_optimal() -> None:
    # One joint, 2 rad, vmax pi, amax 3: accelerate to pi (1.047 s, 1.645 rad) ... trapezoid of 2.22 s.
    path = np.zeros((2, 6))
    path[1, 0] = 2.0
    traj = time_parameterize(path)
    v, a, d = MAX_JOINT_SPEED[0], MAX_JOINT_ACCEL[0], 2.0
    optimum = 2 * np.sqrt(d / a) if d < v * v / a else d / v + v / a
    assert traj.duration == pytest.approx(optimum, abs=3 * PHYSICS_DT)
    _check_limits(traj)


def test_default_mode_follows_the_polyline_exactly() -> None:
    path = np.array([[0.0] * 6, [1.0, 0, 0, 0, 0, 0], [1.0, 1.0, 0, 0, 0, 0]])
    traj = time_parameterize(path)
    # Every sample lies on one of the two segments: while joint 1 moves, joint 0 stays at 1.
    moving_second = traj.q[:, 1] > 1e-9
    np.testing.assert_allclose(traj.q[moving_second, 0], 1.0, atol=1e-9)
    assert np.all(traj.q[:, 2:] == 0)


def test_smooth_mode_on_a_dense_path_keeps_limits() -> None:
    s = np.linspace(0.0, 1.0, 80)[:, None]
    path = 0.4 * np.hstack([np.sin(2 * s + k) for k in range(6)])
    traj = time_parameterize(path, smooth=True)
    _check_limits(traj)
    # It does not stop at waypoints: far shorter than a stop-and-go profile.
    assert traj.duration < 0.5 * time_parameterize(path).duration


def test_custom_limits_are_used() -> None:
    path = np.array([[0.0] * 6, [1.0] * 6])
    slow = time_parameterize(path, vmax=0.5, amax=1.0)
    _check_limits(slow, vmax=np.full(6, 0.5), amax=np.full(6, 1.0))
    assert slow.duration > time_parameterize(path).duration


def test_a_single_point_is_a_hold() -> None:
    traj = time_parameterize(np.ones((3, 6)))
    assert len(traj) == 1 and traj.duration == 0.0


@pytest.mark.parametrize(
    ("path", "kwargs", "match"),
    [
        (np.zeros((0, 6)), {}, "M >= 1"),
        (np.array([[0.0] * 6, [np.nan] * 6]), {}, "finite"),
        (np.zeros((2, 6)), {"vmax": 0.0}, "limits"),
        (np.zeros((2, 6)), {"dt": 0.0}, "dt"),
    ],
)
def test_bad_input_is_refused(path, kwargs, match) -> None:
    with pytest.raises(TimingError, match=match):
        time_parameterize(path, **kwargs)
