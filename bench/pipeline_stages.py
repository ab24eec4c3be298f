"""End to end, where the time goes: perception, sensing, grounding, motion planning, execution.

    python -m bench pipeline_stages [--trials=N] [--tasks=a,b] [--seed=S]

For pick-place and complex-1 (default), the task's demonstration is rendered (30 fps, as `mimic
eval` does) and perceived once, then N trials (default 3, seeds S..S+N-1) run mimic.run's whole
pipeline on random placements; each stage's wall seconds come from RunResult.stages. Beside them,
in the same run: the simulated seconds the arm moved (what the task takes in real time on a real
UR5) and `mimic sim run`'s trial on the same seeds (the simulator's own poses, no camera: the
oracle baseline).
"""

from __future__ import annotations

import os
import statistics
import sys
import time
from pathlib import Path

TASKS = ["pick-place", "complex-1"]
STAGES = ["perception", "sensing", "grounding", "planning", "execution"]
REPO = Path(__file__).resolve().parent.parent


def demo_of(task: str, seed: int) -> tuple[object, float, float, bool]:
    """The task's demonstration perceived: (demo, render s, perception s, key primitives right)."""
    import tempfile

    from mimic.demonstrations import render_script, script_of_task, write_video
    from mimic.evaluate import DEMO_FPS
    from mimic.run import perceive_demo

    t0 = time.perf_counter()
    rendered = render_script(script_of_task(task, REPO / "domains"), seed=seed, fps=DEMO_FPS)
    render_s = time.perf_counter() - t0
    with tempfile.TemporaryDirectory() as folder:
        video = Path(folder) / f"{task}.mp4"
        write_video(video, rendered.frames, DEMO_FPS)
        t0 = time.perf_counter()
        demo = perceive_demo(video)
        perceive_s = time.perf_counter() - t0
    right = demo.to_json()["key_primitives"] == list(rendered.key_primitives)
    return demo, render_s, perceive_s, right


def run_task(task: str, trials: int, seed: int) -> dict[str, object]:
    from mimic.run import run_pipeline
    from mimic.simulate import simulate
    from mimic.tasks import load_task

    spec = load_task(task, REPO / "domains")
    demo, render_s, perceive_s, right = demo_of(task, seed)
    rows = []
    for i in range(trials):
        t0 = time.perf_counter()
        result = run_pipeline(demo, task=spec, scene=None, seed=seed + i)  # type: ignore[arg-type]
        wall = time.perf_counter() - t0
        stages = {k: float(v) for k, v in result.stages.items()}
        rows.append({"wall": wall, "sim": result.sim_seconds, "stages": stages, "success": result.success})
    t0 = time.perf_counter()
    oracle = simulate(task, trials=trials, seed=seed, domains=REPO / "domains")
    oracle_wall = (time.perf_counter() - t0) / trials
    return {
        "task": task,
        "render_s": render_s,
        "perceive_s": perceive_s,
        "recognised": right,
        "trials": rows,
        "oracle_wall": oracle_wall,
        "oracle_success": sum(t.success for t in oracle.trials),
    }


def main(argv: list[str]) -> int:
    trials, tasks, seed = 3, TASKS, 0
    for arg in argv:
        key, _, value = arg.partition("=")
        if key == "--trials":
            trials = int(value)
        elif key == "--tasks":
            tasks = [t for t in value.split(",") if t]
        elif key == "--seed":
            seed = int(value)
    from mimic.evaluate import PipelineBackend

    PipelineBackend().init_worker()  # pybullet, OMPL and TOPP-RA imported quietly, outside the timings
    print(
        f"pipeline stages: {trials} trial(s) per task, seeds {seed}..{seed + trials - 1}; wall seconds, "
        f"medians over the trials; load average {os.getloadavg()[0]:.1f}"
    )
    head = " ".join(f"{s:>10}" for s in STAGES)
    print(
        f"{'task':12} {'render':>7} {head} {'total':>7} {'sim s':>6} {'x real':>6} {'ok':>5} {'oracle':>7} ok"
    )
    for task in tasks:
        row = run_task(task, trials, seed)
        runs = row["trials"]
        assert isinstance(runs, list)

        def med(key: str, runs: list[dict[str, object]] = runs) -> float:
            return statistics.median(float(r["stages"].get(key, 0.0)) for r in runs)  # type: ignore[attr-defined]

        # Perception runs once per task (all its trials share one demonstration): shown as measured.
        stage_text = [f"{row['perceive_s']:>9.2f}s"] + [f"{med(s):>9.2f}s" for s in STAGES[1:]]
        wall = statistics.median(float(r["wall"]) for r in runs)
        sim = statistics.median(float(r["sim"]) for r in runs)
        ok = sum(bool(r["success"]) for r in runs)
        speed = sim / wall if wall else float("nan")
        print(
            f"{task:12} {row['render_s']:>6.1f}s {' '.join(stage_text)} {wall:>6.1f}s {sim:>6.1f} "
            f"{speed:>5.2f}x {ok:>2}/{len(runs):<2} {row['oracle_wall']:>6.1f}s "
            f"{row['oracle_success']}/{len(runs)}"
            + ("" if row["recognised"] else "  (key primitives misread)"),
            flush=True,
        )
    print(
        "total: one trial's wall seconds after perception (sensing to execution); sim s: simulated seconds "
        "the arm moved, i.e. real time on a UR5; x real: sim s per wall s; oracle: `mimic sim run`'s wall "
        "seconds a trial on the same seeds (the simulator's poses, no camera)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
