"""Whole trials: the paper's five simple tasks, random scenes, success read from the physics state.

The 20-trial runs of the simple tasks, 10 of complex-2 and 5 of complex-1 are slow (CI runs them:
`make test-slow`); one fast trial checks the wiring.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from mimic.simulate import simulate
from robot.objects import ObjectSpec
from robot.scenes import random_scene
from robot.skills import SkillStatus
from robot.success import Check
from robot.trial import StepRequest, TrialStatus, run_trial

REPO = Path(__file__).resolve().parents[2]
BOX = ObjectSpec("plastic-box", "open-box", (0.22, 0.10, 0.06), (0.6, 0.85, 0.95), 0.2, {"wall": 0.006})
BANANA = ObjectSpec("banana", "capsule", (0.16, 0.035, 0.035), (0.95, 0.85, 0.2), 0.12)
STEPS = [StepRequest("pick", ("banana",)), StepRequest("place", ("banana", "plastic-box"))]
CHECKS = [Check("inside", {"object": "banana", "container": "plastic-box"})]


def test_one_trial_reports_steps_checks_and_times() -> None:
    result = run_trial([BOX, BANANA], random_scene([BOX, BANANA], 7), STEPS, CHECKS)
    assert result.status is TrialStatus.SUCCESS, result.reason
    assert [s.action for s in result.skills] == ["pick", "place"]
    assert all(c.ok for c in result.checks)
    assert result.planning_ms > 0 and result.sim_seconds > 3 and result.wall_seconds > 0


def test_a_trial_is_reproducible_from_its_seed() -> None:
    scene = random_scene([BOX, BANANA], 11)
    first = run_trial([BOX, BANANA], scene, STEPS, CHECKS)
    second = run_trial([BOX, BANANA], scene, STEPS, CHECKS)
    assert first.reason == second.reason and first.sim_seconds == second.sim_seconds


def test_a_failing_step_stops_the_trial_with_its_cause() -> None:
    steps = [StepRequest("place", ("banana", "plastic-box"))]  # nothing picked
    result = run_trial([BOX, BANANA], random_scene([BOX, BANANA], 7), steps, CHECKS)
    assert result.status is TrialStatus.SKILL_FAILED
    assert result.skills[0].status is SkillStatus.BAD_REQUEST
    assert "place(banana, plastic-box)" in result.reason and "pick it first" in result.reason


@pytest.mark.slow
@pytest.mark.parametrize("task", ["pick-place", "push-away", "open-bottle", "pour-water", "deliver-object"])
def test_twenty_random_trials_of_each_simple_task_all_succeed(task: str) -> None:
    # 20, not the 50, to keep CI's slow suite near 15 minutes on two cores; the 50-trial
    # figures come from `python -m bench physics --trials=50` (bench/README.md).
    report = simulate(task, trials=20, seed=1000, domains=REPO / "domains")
    failures = [f"seed {t.seed}: {t.reason}" for t in report.trials if not t.success]
    assert not failures, failures


@pytest.mark.slow
def test_a_poured_bottle_put_back_is_let_go_and_stands() -> None:
    # Seeds 7 and 8 of pour-water: the opening hand carried the bottle off on contact points Bullet
    # had kept from the pour, with normals out of a finger's edge (robot.execute.fresh_finger_contacts).
    report = simulate("pour-water", trials=2, seed=7, domains=REPO / "domains")
    for trial in report.trials:
        assert trial.success, f"seed {trial.seed}: {trial.reason}"
        assert "stands upright on the table" in trial.reason


@pytest.mark.slow
def test_complex_2_opens_pours_and_delivers_in_ten_random_trials() -> None:
    # Ten trials (about 20 s each): a guard against regressions, not the bar (98% over 50,
    # measured by bench/physics.py; 48/50 before fcd348d). After it these seeds give 8/10 in two
    # runs (seed 1006: the side approach to the bottle grazes a body by 1 mm); 7 of 10 is the floor.
    report = simulate("complex-2", trials=10, seed=1000, domains=REPO / "domains")
    failures = [f"seed {t.seed}: {t.reason}" for t in report.trials if not t.success]
    assert report.success_rate >= 0.7, failures


@pytest.mark.slow
@pytest.mark.parametrize("seed", [35, 44])
def test_the_box_is_carried_to_the_palm_on_the_arms_home_branch(seed: int) -> None:
    # complex-2 seeds 35 and 44: the box was picked with the wrist flipped (the branch nearest the
    # arm after the bottle went back), carried to the palm elbow down, and the way down ran the upper
    # arm into the table. An empty hand now goes to the home branch (robot.skills.motions.go_to).
    report = simulate("complex-2", trials=1, seed=seed, domains=REPO / "domains")
    assert report.trials[0].success, report.trials[0].reason


@pytest.mark.slow
def test_complex_1_puts_three_items_in_the_box_and_delivers_it() -> None:
    # Five trials (about 10 s each) guard the packing and the carried box; the bar (98% over
    # 50) is measured by bench/physics.py (50/50 on seeds 0-49).
    report = simulate("complex-1", trials=5, seed=1000, domains=REPO / "domains")
    failures = [f"seed {t.seed}: {t.reason}" for t in report.trials if not t.success]
    assert report.success_rate >= 0.8, failures
