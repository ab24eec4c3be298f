"""Simulation speed: simulated seconds per wall second while executing, and wall time per trial.

`python -m bench sim [--trials=N]` runs N trials (default 3) of each of the five simple tasks and
times, separately, the trajectory execution (`robot.execute.play`: position control + physics
steps) inside them. Baselines measured in the same run: the bare cell (arm only, nothing to touch)
stepped at 240 Hz, and real time (1x). Target: >= 10x real time while executing.
"""

from __future__ import annotations

import os
import statistics
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

TASKS = ["pick-place", "push-away", "open-bottle", "pour-water", "deliver-object"]
REPO = Path(__file__).resolve().parent.parent


@contextmanager
def timed_execution(totals: dict[str, float]) -> Iterator[None]:
    """Accumulate wall, CPU and simulated seconds spent in robot.skills.sim calls to play()."""
    import robot.skills.sim as skills

    original = skills.play

    def play(world, traj, **kw):  # type: ignore[no-untyped-def]
        t0, c0, s0 = time.perf_counter(), time.process_time(), world.sim_seconds
        try:
            return original(world, traj, **kw)
        finally:
            totals["wall"] += time.perf_counter() - t0
            totals["cpu"] += time.process_time() - c0
            totals["sim"] += world.sim_seconds - s0

    skills.play = play  # type: ignore[assignment]
    try:
        yield
    finally:
        skills.play = original  # type: ignore[assignment]


def bare_cell_rate(seconds: float = 4.0) -> float:
    """Simulated s per wall s of the arm alone, holding still (the physics floor)."""
    from robot.world import PHYSICS_HZ, make_world

    world = make_world()
    try:
        n = int(seconds * PHYSICS_HZ)
        t0 = time.perf_counter()
        world.step(n)
        return seconds / (time.perf_counter() - t0)
    finally:
        world.close()


def main(argv: list[str]) -> int:
    trials = 3  # per task; `python -m bench sim --trials=N` for more
    for arg in argv:
        if arg.startswith("--trials="):
            trials = int(arg.split("=", 1)[1])
    import ompl.geometric  # noqa: F401 - import outside the timings

    from mimic.simulate import simulate

    rows = []
    all_totals = {"wall": 0.0, "cpu": 0.0, "sim": 0.0}
    for task in TASKS:
        totals = {"wall": 0.0, "cpu": 0.0, "sim": 0.0}
        t0 = time.perf_counter()
        with timed_execution(totals):
            report = simulate(task, trials=trials, seed=0, domains=REPO / "domains")
        wall = time.perf_counter() - t0
        for key in all_totals:
            all_totals[key] += totals[key]
        per = [t.wall_seconds for t in report.trials]
        rows.append(
            (
                task,
                f"{report.success_rate:.0%}",
                statistics.median(per),
                max(per),
                statistics.median(t.planning_ms for t in report.trials),
                statistics.median(t.sim_seconds for t in report.trials),
                totals["sim"] / totals["wall"] if totals["wall"] else float("nan"),
                totals["sim"] / totals["cpu"] if totals["cpu"] else float("nan"),
                wall,
            )
        )
    bare = bare_cell_rate()
    print(
        f"sim benchmark: {trials} trial(s) per task, seeds 0..{trials - 1}, physics 240 Hz, DIRECT (headless)"
    )
    print(
        f"{'task':16} {'success':>7} {'wall/trial med':>14} {'max':>6} {'plan ms med':>11} "
        f"{'sim s med':>9} {'exec x real':>11} {'per CPU s':>9}"
    )
    for task, rate, med, mx, plan, sim, factor, cpu_factor, _ in rows:
        print(
            f"{task:16} {rate:>7} {med:>12.2f} s {mx:>5.2f}s {plan:>11.0f} {sim:>9.1f} {factor:>10.1f}x"
            f" {cpu_factor:>8.1f}x"
        )
    overall = all_totals["sim"] / all_totals["wall"]
    per_cpu = all_totals["sim"] / all_totals["cpu"]
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(
        f"\nexecution, all tasks: {overall:.1f}x real time by the wall clock (target >= 10x), "
        f"{per_cpu:.1f}x per CPU second (what an idle machine gives); load average {load:.1f}"
    )
    print(f"baseline: bare cell (arm only) {bare:.1f}x real time; real time 1.0x")
    return 0 if overall >= 10 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
