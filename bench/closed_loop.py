"""The closed loop against the open loop, with a fault injected into the simulated real cell.

    python -m bench closed_loop [--trials=N] [--tasks=a,b] [--seed=S]

For each task (default pick-place and deliver-object) and each fault (`nudge`: the first object
picked slides 4.5 cm across its axis after it was seen; `slip`: the held object falls out of the
fingers before its place), N trials (default 5, seeds S..S+N-1) run mimic.run's pipeline twice on
the same placement: open loop (no second look, no recovery) and closed loop (look after each step,
recover). Perception is given (the task's own demonstration as a perceive document), so the two
differ only in what happens after a fault. The no-fault closed loop runs beside them as the
baseline.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any

TASKS = ["pick-place", "deliver-object"]
FAULTS = [None, "nudge", "slip"]
REPO = Path(__file__).resolve().parent.parent


def truth_doc(task: Any) -> dict[str, Any]:
    demo = task.demonstration()
    segments = [
        {
            "primitive": a,
            "start": i,
            "end": i + 1,
            "object": args[0] if args else None,
            "target": args[1] if len(args) > 1 else None,
        }
        for i, (a, args) in enumerate(demo.steps)
    ]
    return {"key_primitives": [s["primitive"] for s in segments], "segments": segments}


def measure(task_name: str, trials: int, seed: int) -> list[dict[str, Any]]:
    from mimic.run import run_pipeline
    from mimic.tasks import load_task

    task = load_task(task_name, REPO / "domains")
    doc = truth_doc(task)
    rows = []
    for fault in FAULTS:
        for closed in (False, True) if fault else (True,):
            ok, replans, seconds = 0, 0, 0.0
            for i in range(trials):
                t0 = time.perf_counter()
                result = run_pipeline(doc, task=task, seed=seed + i, fault=fault, closed_loop=closed)
                seconds += time.perf_counter() - t0
                ok += result.success
                replans += sum(s.replans > 0 for s in result.steps)
            rows.append(
                {
                    "task": task_name,
                    "fault": fault or "none",
                    "loop": "closed" if closed else "open",
                    "successes": ok,
                    "trials": trials,
                    "replans": replans,
                    "seconds": seconds / trials,
                }
            )
            print(
                f"{task_name:15s} {fault or 'none':6s} {'closed' if closed else 'open':6s} "
                f"{ok}/{trials}  replans {replans}  {seconds / trials:.1f} s a trial",
                flush=True,
            )
    return rows


def main(argv: list[str]) -> int:
    opts = dict(a[2:].split("=", 1) for a in argv if a.startswith("--") and "=" in a)
    trials = int(opts.get("trials", 5))
    seed = int(opts.get("seed", 0))
    tasks = opts["tasks"].split(",") if "tasks" in opts else TASKS
    print(f"closed loop vs open loop, {trials} trials each (seeds {seed}..{seed + trials - 1})")
    for task in tasks:
        measure(task, trials, seed)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
