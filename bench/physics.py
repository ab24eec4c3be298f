"""Success rates on honest physics: trials per task with failures by cause, a sensitivity table of
the gripper pads' contact settings, and simulation speed (simulated s per wall s and per CPU s).

    python -m bench physics [--trials=N] [--tasks=a,b] [--sensitivity=N] [--json=PATH]

`--trials=0 --sensitivity=N` runs the sensitivity table alone, over the simple tasks named.

Trials use the simulator's own poses (the oracle), seeds 0..N-1, as `mimic sim run` does. The
sensitivity table runs the five simple tasks with robot.world's pad settings varied: the defaults
(friction 1.0, anchor off), the anchor on, pad friction 0.8, and the old 1.5 with the anchor.
"""

from __future__ import annotations

import json
import os
import re
import sys
import time
from collections import Counter
from pathlib import Path

from bench.sim import timed_execution

SIMPLE = ["pick-place", "push-away", "open-bottle", "pour-water", "deliver-object"]
COMPLEX = ["complex-1", "complex-2"]
REPO = Path(__file__).resolve().parent.parent


def cause(reason: str) -> str:
    """A failure's cause in a few words: the failed skill and status, or the failed check."""
    m = re.match(r"(\w+)\([^)]*\): ([a-z ]+):", reason)
    if m:
        return f"{m.group(1)}: {m.group(2)}"
    m = re.search(
        r"is not inside [\w-]+: [a-z ]+|not held up from inside|still on its thread|"
        r"does not touch|touches [\w-]+ but also the table|content pieces|leans|mm above the table",
        reason,
    )
    return m.group(0) if m else reason[:60]


def run(task: str, trials: int) -> dict[str, object]:
    from mimic.simulate import simulate

    totals = {"wall": 0.0, "cpu": 0.0, "sim": 0.0}
    t0, c0 = time.perf_counter(), time.process_time()
    with timed_execution(totals):
        report = simulate(task, trials=trials, seed=0, domains=REPO / "domains")
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    sim = sum(t.sim_seconds for t in report.trials)
    causes = Counter(cause(t.reason) for t in report.trials if not t.success)
    return {
        "task": task,
        "trials": len(report.trials),
        "successes": sum(t.success for t in report.trials),
        "failures": dict(causes),
        "failed": {str(t.seed): t.reason for t in report.trials if not t.success},
        "sim_per_wall": sim / wall,  # whole trials: planning, checks and physics
        "sim_per_cpu": sim / cpu,
        "exec_per_cpu": totals["sim"] / totals["cpu"] if totals["cpu"] else float("nan"),
    }


def main(argv: list[str]) -> int:
    trials, sens, tasks, out = 3, 0, SIMPLE + COMPLEX, None
    for arg in argv:
        key, _, value = arg.partition("=")
        if key == "--trials":
            trials = int(value)
        elif key == "--sensitivity":
            sens = int(value)
        elif key == "--tasks":
            tasks = [t for t in value.split(",") if t]
        elif key == "--json":
            out = Path(value)
    from mimic.simulate import quiet_imports

    quiet_imports()
    import robot.world as world

    rows: list[dict[str, object]] = []
    doc: dict[str, object] = {
        "load_average": os.getloadavg()[0],
        "pad_friction": world.PAD_FRICTION,
        "friction_anchor": world.PAD_FRICTION_ANCHOR,
        "tasks": rows,
    }
    print(f"{'task':16} {'ok':>7} {'sim/wall':>8} {'sim/CPU':>8}  failures by cause")
    for task in tasks if trials > 0 else []:
        row = run(task, trials)
        rows.append(row)
        print(
            f"{task:16} {row['successes']:>3}/{row['trials']:<3} {row['sim_per_wall']:>7.1f}x "
            f"{row['sim_per_cpu']:>7.1f}x  {row['failures'] or ''}",
            flush=True,
        )
    if sens:
        default = (world.PAD_FRICTION, world.PAD_FRICTION_ANCHOR)
        variants = {
            "defaults": default,
            "anchor on": (default[0], True),
            "pad friction 0.8": (0.8, default[1]),
            "old: 1.5 + anchor": (1.5, True),
        }
        table: dict[str, dict[str, str]] = {}
        for label, (mu, anchor) in variants.items():
            world.PAD_FRICTION, world.PAD_FRICTION_ANCHOR = mu, anchor
            for task in [t for t in tasks if t in SIMPLE]:
                row = run(task, sens)
                table.setdefault(task, {})[label] = f"{row['successes']}/{row['trials']}"
                print(
                    f"  {label:16} {task:16} {row['successes']}/{row['trials']} {row['failures'] or ''}",
                    flush=True,
                )
        world.PAD_FRICTION, world.PAD_FRICTION_ANCHOR = default
        doc["sensitivity"] = table
        print(f"\n{'task':16} " + " ".join(f"{k:>16}" for k in variants))
        for task, cells in table.items():
            print(f"{task:16} " + " ".join(f"{cells[k]:>16}" for k in variants))
    print(f"load average {os.getloadavg()[0]:.1f} at the end")
    if out is not None:
        out.write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
