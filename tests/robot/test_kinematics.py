"""UR5 kinematics against pybullet's forward kinematics of the loaded URDF."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
import pytest

from robot import kinematics as kin
from robot.arm import HOME_Q, link_pose, load_arm, set_arm_config


@pytest.fixture(scope="module")
def arm():
    cid = p.connect(p.DIRECT)
    yield load_arm(cid)
    p.disconnect(cid)


def _random_configs(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(JOINT_LO, JOINT_HI, size=(n, 6))


JOINT_LO = np.maximum(kin.JOINT_LIMITS[:, 0], -math.pi)
JOINT_HI = np.minimum(kin.JOINT_LIMITS[:, 1], math.pi)


def test_fk_matches_pybullet_flange(arm) -> None:
    for q in _random_configs(50, seed=1):
        set_arm_config(arm, q)
        np.testing.assert_allclose(kin.fk(q), link_pose(arm, arm.flange_link), atol=1e-6)


def test_fk_at_zero_is_the_stretched_arm() -> None:
    # UR DH table at q = 0: the arm lies along -x; the flange at x = a2 + a3, y = -(d4 + d6), z = d1 - d5.
    T = kin.fk(np.zeros(6))
    np.testing.assert_allclose(T[:3, 3], [-0.81725, -0.19145, -0.005491], atol=1e-6)


def test_ik_solutions_reach_the_pose_in_pybullet(arm) -> None:
    for q in _random_configs(20, seed=2):
        T = kin.fk(q)
        sols = kin.ik(T)
        assert sols, f"no IK for a pose fk produced from {q}"
        for s in sols:
            assert kin.within_limits(s)
            set_arm_config(arm, s)
            np.testing.assert_allclose(link_pose(arm, arm.flange_link), T, atol=1e-6)


def test_ik_gives_all_eight_branches_for_a_generic_pose() -> None:
    q = np.array([0.3, -1.2, 1.4, -1.7, -1.57, 0.4])
    sols = kin.ik(kin.fk(q))
    assert len(sols) == 8
    # Eight distinct configurations: shoulder left/right x elbow up/down x wrist flip.
    assert len({tuple(np.round(s, 4)) for s in sols}) == 8
    assert any(np.allclose(s, q, atol=1e-7) for s in sols)


def test_each_of_the_eight_solutions_lies_on_a_branch_of_its_own() -> None:
    for q in _random_configs(20, seed=6):
        sols = kin.ik(kin.fk(q))
        if len(sols) == 8:
            assert len({kin.branch(s) for s in sols}) == 8
    assert kin.branch(HOME_Q) == (True, True, True)  # shoulder in front, elbow up, wrist unflipped


def test_branch_reads_the_elbow_above_or_below_as_pybullet_places_the_links(arm) -> None:
    """Elbow up: the elbow joint lies above the straight line from the shoulder to the wrist."""
    shoulder, elbow, wrist = arm.arm_joints[1], arm.arm_joints[2], arm.arm_joints[3]
    axis_in_link = np.array(p.getJointInfo(arm.body, shoulder, physicsClientId=arm.client)[13])
    checked = 0
    for q in _random_configs(200, seed=7):
        set_arm_config(arm, q)
        # the links' origins in the arm's plane: the shoulder_lift axis (its normal) taken out
        n = link_pose(arm, shoulder)[:3, :3] @ axis_in_link
        s, e, w = (v - np.dot(v, n) * n for v in (link_pose(arm, k)[:3, 3] for k in (shoulder, elbow, wrist)))
        ahead = w - s
        ahead[2] = 0.0
        if np.linalg.norm(ahead) < 0.05:
            continue  # wrist_1 above the shoulder: above or below the line means little
        t = float(np.dot(e - s, ahead) / np.dot(ahead, ahead))
        line_z = s[2] + t * (w[2] - s[2])
        if abs(e[2] - line_z) < 0.01:
            continue
        assert kin.branch(q)[1] == (e[2] > line_z), q
        checked += 1
    assert checked > 100


def test_ik_closest_returns_the_reference_when_it_is_a_solution() -> None:
    for q in _random_configs(20, seed=3):
        got = kin.ik_closest(kin.fk(q), q)
        assert got is not None
        np.testing.assert_allclose(got, q, atol=1e-7)


def test_ik_closest_is_the_nearest_of_all_solutions() -> None:
    rng = np.random.default_rng(4)
    for q in _random_configs(10, seed=5):
        ref = q + rng.normal(0.0, 0.3, 6)
        T = kin.fk(q)
        best = kin.ik_closest(T, ref)
        assert best is not None
        for s in kin.ik(T):
            assert np.linalg.norm(best - ref) <= np.linalg.norm(kin.nearest_equivalent(s, ref) - ref) + 1e-12


def test_ik_closest_uses_whole_turns_within_limits() -> None:
    # The wrist may turn +-2 pi: from 5.5 rad the nearest way to "wrist_3 = -0.6" is 2 pi - 0.6.
    q = np.array([0.2, -1.3, 1.5, -1.8, -1.57, -0.6])
    ref = q.copy()
    ref[5] = 5.5
    got = kin.ik_closest(kin.fk(q), ref)
    assert got is not None
    assert got[5] == pytest.approx(2 * math.pi - 0.6, abs=1e-7)
    assert kin.within_limits(got)


def test_out_of_reach_pose_has_no_solution() -> None:
    T = kin.fk(HOME_Q)
    T[:3, 3] = [1.5, 0.0, 0.3]
    assert kin.ik(T) == []
    assert kin.ik_closest(T, HOME_Q) is None


def test_ik_rejects_a_malformed_pose() -> None:
    with pytest.raises(ValueError, match="4x4"):
        kin.ik(np.eye(3))
    bad = np.eye(4)
    bad[0, 3] = np.nan
    with pytest.raises(ValueError, match="finite"):
        kin.ik(bad)


def test_limits_and_constants_have_ur5_values() -> None:
    assert kin.JOINT_LIMITS.shape == (6, 2)
    assert np.all(kin.MAX_JOINT_SPEED == pytest.approx(math.pi))
    assert np.all(kin.MAX_JOINT_ACCEL > 0)
    assert not kin.within_limits(np.array([0, 0, 3.5, 0, 0, 0]))
