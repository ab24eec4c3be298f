"""The sphere checker (robot/spheres.py) against pybullet: verdicts and collision checks per second.

`python -m bench motion_spheres [--n=N]`: the bench/motion scene (a table, six bottles and boxes),
N random configurations (default 3000), each judged by pybullet (getClosestPoints of every moving
link against every obstacle, margin 0: the arm-vs-obstacle part of robot.collision) and by the
spheres. A sphere "free" where pybullet sees contact is a false negative and must never happen; a
false positive costs the planner a sample. Rates: pybullet one configuration at a time, spheres one
at a time and batched.
"""

from __future__ import annotations

import time

import numpy as np

from bench.motion import SEED, _scene


def main(argv: list[str] | None = None) -> int:
    import pybullet as p

    from robot.arm import get_arm_config
    from robot.spheres import SphereChecker, body_boxes, build_model

    n = next((int(a.split("=", 1)[1]) for a in (argv or []) if a.startswith("--n=")), 3000)
    rng = np.random.default_rng(SEED)
    scene = _scene(rng)
    arm, cid = scene.arm, scene.cid
    obstacles = [o[0] for o in scene.objects]
    model = build_model(arm, get_arm_config(arm))  # type: ignore[arg-type]
    checker = SphereChecker(model, body_boxes(cid, obstacles), table=body_boxes(cid, [scene.table])[0])
    moving = list(arm.arm_joints) + list(arm.gripper_links)  # type: ignore[attr-defined]
    Q = rng.uniform(-np.pi, np.pi, (n, 6))

    def pybullet_free(q: np.ndarray) -> bool:
        for j, v in zip(arm.arm_joints, q, strict=True):  # type: ignore[attr-defined]
            p.resetJointState(arm.body, j, float(v), physicsClientId=cid)  # type: ignore[attr-defined]
        for obs in [scene.table, *obstacles]:
            for link in moving:
                if p.getClosestPoints(arm.body, obs, 0.0, linkIndexA=link, physicsClientId=cid):  # type: ignore[attr-defined]
                    return False
        return True

    t0 = time.perf_counter()
    truth = np.array([pybullet_free(q) for q in Q])
    pyb_rate = n / (time.perf_counter() - t0)
    verdict = checker.valid(Q)
    t0 = time.perf_counter()
    for _ in range(5):
        checker.valid(Q)
    batch_rate = 5 * n / (time.perf_counter() - t0)
    t0 = time.perf_counter()
    for q in Q[:500]:
        checker.valid(q)
    single_rate = 500 / (time.perf_counter() - t0)
    false_neg = int(np.sum(verdict & ~truth))
    false_pos = int(np.sum(~verdict & truth))
    print(
        f"\nSphere checker: {len(model.radii)} spheres on {len(set(model.link.tolist()))} links,"
        f" {len(checker.boxes)} obstacle boxes + the table; {n} random configurations,"
        f" {int(truth.sum())} free in pybullet"
    )
    print(f"  false negatives (spheres free, pybullet in contact): {false_neg}")
    print(
        f"  false positives (spheres in contact, pybullet free): {false_pos}"
        f" ({false_pos / max(1, truth.sum()):.1%} of the free)"
    )
    print(f"{'checks per second':44} {'rate':>10}")
    print(f"{'pybullet getClosestPoints, one at a time':44} {pyb_rate:10.0f}")
    print(f"{'spheres, one at a time':44} {single_rate:10.0f}")
    print(f"{'spheres, batched ' + str(n):44} {batch_rate:10.0f}")
    p.disconnect(cid)
    return 1 if false_neg else 0
