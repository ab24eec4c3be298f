"""Object roles from the demonstration video: how often each acting segment names the right objects.

`python -m bench.video_roles [--seeds=0,1,2] [--tasks=a,b] [--dir=FOLDER] [--verbose] [--segmenter]
[--skip-recognised]` renders each task's demonstration (`mimic sim demonstrate --task T --seed S
--fps 15`, side camera; kept in FOLDER, default /tmp/mimic-video-roles, reused when already there),
then scores `mimic.demo_roles.video_roles` against the task file's steps:

- truth segments: the label CSV's runs, so only the roles are judged;
- recognised segments: `mimic.perceive.perceive`'s key segments (the shipped model, default filter);
  scored only on videos whose key sequence is exactly right (the others are counted apart);
- open set (every catalog class a candidate, what `mimic perceive` does) and closed set (only the
  demonstration's own classes: the colour classification is then no longer what is measured).

With --segmenter it also counts, on each video's first (idle) frame, the demonstration's classes
found by the colour finder that `video_roles` uses and by the learned segmenter (perception/models,
trained on the 600x600 top view; detections of score >= 0.5), to show why the colour finder is used.

A role is right when its class is the step's (an object named `table` counts as a target); a
None is wrong. Reported per primitive and overall: objects right / acting segments, targets right
/ segments with a target (place, push, tilt).
"""

from __future__ import annotations

import subprocess
import sys
import time
from collections import defaultdict
from pathlib import Path

TASKS = ("pick-place", "push-away", "open-bottle", "pour-water", "deliver-object", "complex-1", "complex-2")
ACTING = ("pick", "place", "push", "tilt", "rotate")
MIMIC = Path(sys.executable).with_name("mimic")


def render(task: str, seed: int, folder: Path) -> tuple[Path, Path] | None:
    video, labels = folder / f"{task}-s{seed}.mp4", folder / f"{task}-s{seed}.csv"
    if not (video.exists() and labels.exists()):
        cmd = [str(MIMIC), "sim", "demonstrate", "--task", task, "-o", str(video), "--labels", str(labels)]
        cmd += ["--seed", str(seed), "--fps", "15"]
        done = subprocess.run(cmd, capture_output=True, text=True)
        if done.returncode != 0:
            print(f"  {task} seed {seed}: render failed: {done.stderr.strip()[-200:]}", file=sys.stderr)
            return None
    return video, labels


def truth_steps(task: str) -> tuple[list[str], list[tuple[str, tuple[str, ...]]]]:
    from mimic.tasks import load_task

    t = load_task(task)
    return list(t.demo_objects), [(s.action, s.args) for s in t.demo_steps if s.action in ACTING]


def score(
    segments: list, roles: list, steps: list[tuple[str, tuple[str, ...]]], tally: dict, misses: list, tag: str
) -> None:  # type: ignore[type-arg]
    acting = [r for s, r in zip(segments, roles, strict=True) if s.primitive in ACTING]
    for role, (action, args) in zip(acting, steps, strict=True):
        ok_obj = role.object == args[0]
        tally[(action, "object")].append(ok_obj)
        ok_tgt = True
        if len(args) > 1:
            ok_tgt = role.target == args[1]
            tally[(action, "target")].append(ok_tgt)
        if not (ok_obj and ok_tgt):
            misses.append(f"{tag}: `{action} {' '.join(args)}` got {role.object} -> {role.target}")


def seen_table(videos: list[tuple[str, Path]]) -> None:
    """Demonstration classes found in the idle frame: the colour finder against the learned segmenter."""
    from mimic.demo_roles import side_scale
    from mimic.sense import catalog_classes
    from perception.segmenter import LearnedDetector
    from perception.video import read_video
    from perception.video_roles import find_objects

    classes = catalog_classes()
    learned = LearnedDetector.from_file(None)
    tally = {"colour finder": [0, 0, 0], "learned segmenter": [0, 0, 0]}  # found, demo classes, detections
    for task, video in videos:
        demo = set(truth_steps(task)[0])
        frame = read_video(video).frames[0]
        scale = side_scale(frame.shape[1], frame.shape[0])
        found = {
            "colour finder": [o.cls for o in find_objects(frame, classes, scale)],
            "learned segmenter": [d.cls for d in learned.detect(frame) if d.score >= 0.5],
        }
        for name, names in found.items():
            tally[name][0] += len(demo & set(names))
            tally[name][1] += len(demo)
            tally[name][2] += len(names)
    print("\nthe idle frame's objects (classes of the demonstration found / all; detections that are one)")
    for name, (hit, n, d) in tally.items():
        share, right = 100 * hit / max(1, n), 100 * hit / max(1, d)
        print(f"  {name:18s} {hit}/{n} ({share:.0f}%) found, {d} detections ({right:.0f}% of them right)")


def main(argv: list[str]) -> int:
    from perception.labels import read_labels
    from perception.window_filter import runs_of

    opts = dict(a[2:].split("=", 1) if "=" in a else (a[2:], "1") for a in argv if a.startswith("--"))
    seeds = [int(s) for s in opts.get("seeds", "0,1,2").split(",")]
    tasks = opts.get("tasks", ",".join(TASKS)).split(",")
    folder = Path(opts.get("dir", "/tmp/mimic-video-roles"))
    folder.mkdir(parents=True, exist_ok=True)
    from mimic.demo_roles import video_roles
    from mimic.perceive import perceive

    tallies: dict[str, dict] = {
        k: defaultdict(list) for k in ("truth/open", "truth/closed", "recognised/open")
    }  # type: ignore[type-arg]
    misses: dict[str, list[str]] = {k: [] for k in tallies}
    videos, key_wrong, seconds = 0, 0, 0.0
    rendered: list[tuple[str, Path]] = []
    for task in tasks:
        demo_objects, steps = truth_steps(task)
        for seed in seeds:
            made = render(task, seed, folder)
            if made is None:
                continue
            video, labels = made
            videos += 1
            rendered.append((task, video))
            tag = f"{task} s{seed}"
            truth_segments = runs_of(read_labels(labels))
            t0 = time.perf_counter()
            got = video_roles(video, truth_segments)
            seconds += time.perf_counter() - t0
            score(truth_segments, got.roles, steps, tallies["truth/open"], misses["truth/open"], tag)
            closed = video_roles(video, truth_segments, classes=demo_objects)
            score(truth_segments, closed.roles, steps, tallies["truth/closed"], misses["truth/closed"], tag)
            if "verbose" in opts:
                print(f"{tag}: objects seen {[(o.cls, o.score) for o in got.objects]}", file=sys.stderr)
            if "skip-recognised" in opts:
                continue
            result = perceive(video)
            segs = result.filtered.segments
            if [s.primitive for s in segs] != [s.primitive for s in truth_segments]:
                key_wrong += 1
                continue
            rec = video_roles(video, segs)
            score(segs, rec.roles, steps, tallies["recognised/open"], misses["recognised/open"], tag)
    print(f"{videos} videos ({', '.join(tasks)}; seeds {seeds}); {key_wrong} with a wrong key sequence")
    print(f"roles: {seconds / max(1, videos):.2f} s per video (decode, background, arm track, roles)")
    print(f"{'segments / role':28s} " + "  ".join(f"{k:>16s}" for k in tallies))
    keys = sorted({k for t in tallies.values() for k in t}, key=lambda k: (ACTING.index(k[0]), k[1]))
    for key in [*keys, ("all", "object"), ("all", "target")]:
        cells = []
        for t in tallies.values():
            vals = (
                [v for k, vs in t.items() for v in vs if k[1] == key[1]]
                if key[0] == "all"
                else t.get(key, [])
            )
            cells.append(f"{sum(vals):>5d}/{len(vals):<4d} {100 * sum(vals) / max(1, len(vals)):5.1f}%")
        print(f"{key[0] + ' ' + key[1]:28s} " + "  ".join(f"{c:>16s}" for c in cells))
    if "segmenter" in opts:
        seen_table(rendered)
    if "verbose" in opts:
        for k, m in misses.items():
            print(f"\nmisses, {k}:", *m, sep="\n  ")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
