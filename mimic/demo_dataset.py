"""`mimic dataset demos`: scripts drawn from a grammar over the seven primitives, rendered and labelled.

A script is an opening `idle, move`, one to three blocks joined by `move` (sometimes the hand leaves
and comes back: `move, idle, move`), and now and then a closing `move, idle`. The blocks are the
paper's task shapes (pick-place, push, unscrew, pour, deliver, fill a box and hand it over, unscrew
and pour and hand over) and their pieces recombined (push then pick, place on the table, ...).

Splits: every tenth video (i % 10 == 9) is test, the one before it (i % 10 == 8) validation, the
rest train. The test split shows only object classes and a camera the train and validation splits
never do: its items, containers and bottle come from held-out pools and it is filmed from the
`front` family; train and validation use the `side` and `top` families. The person's hand mark
(`human-hand`) and the table are the cell's own and appear in every split.

Video i is drawn from seed SEED*1000000 + i; a render that does not show its script (rare: an
object slipped) is redrawn with the next attempt's seed, recorded as `render_seed`. Finished videos
are skipped on a rerun; the manifest is rewritten atomically after each video.
"""

from __future__ import annotations

import json
import multiprocessing
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from kb.errors import InputError
from kb.yamlio import atomic_write_text
from mimic.config import BUNDLED_DOMAINS

MANIFEST_VERSION = 1
SPLITS = ("train", "val", "test")
ATTEMPTS = 4

# Role pools: what stands in for an item, a container, a graspable box, a bottle.
TRAIN_POOLS: dict[str, tuple[str, ...]] = {
    "item": (
        "apple",
        "banana",
        "carrot",
        "grape",
        "croissant",
        "ginger",
        "carambola",
        "cake",
        "toy-train",
        "corn",
        "mango",
        "orange",
        "potato",
        "bread",
        "spoon",
        "red-block",
        "green-block",
    ),
    "container": ("plate", "plastic-box", "paper-box", "basket"),
    "box": ("plastic-box", "paper-box"),
    "bottle": ("black-bottle",),
}
TEST_POOLS: dict[str, tuple[str, ...]] = {
    "item": ("pear", "cucumber", "can", "sponge", "tomato", "lemon"),
    "container": ("bowl", "tray", "cup"),
    "box": ("cup",),
    "bottle": ("blue-bottle",),
}
TRAIN_CAMERAS = ("side", "top")
TEST_CAMERAS = ("front",)
HAND_ZONE = "human-hand"


def split_of(i: int) -> str:
    return "test" if i % 10 == 9 else "val" if i % 10 == 8 else "train"


def video_seed(seed: int, i: int) -> int:
    return seed * 1_000_000 + i


# --- the grammar -----------------------------------------------------------------------------


class _Draw:
    """Draws objects by role without repeats; `used` lists what the script put on the table."""

    def __init__(self, rng: np.random.Generator, pools: dict[str, tuple[str, ...]]) -> None:
        self.rng, self.pools = rng, pools
        self.used: list[str] = []

    def take(self, role: str) -> str | None:
        free = [c for c in self.pools[role] if c not in self.used]
        if not free:
            return None
        name = free[int(self.rng.integers(0, len(free)))]
        self.used.append(name)
        return name

    def hand_zone(self) -> str:
        if HAND_ZONE not in self.used:
            self.used.append(HAND_ZONE)
        return HAND_ZONE


Block = list[str]


def _pick_place(d: _Draw) -> Block | None:
    item, dest = d.take("item"), d.take("container")
    return None if not (item and dest) else [f"pick {item}", "move", f"place {item} {dest}"]


def _pick_place_table(d: _Draw) -> Block | None:
    item = d.take("item")
    return None if not item else [f"pick {item}", "move", f"place {item} table"]


def _push(d: _Draw) -> Block | None:
    item = d.take("item")
    return None if not item else [f"push {item} table"]


def _rotate(d: _Draw) -> Block | None:
    bottle = d.take("bottle")
    return None if not bottle else [f"rotate {bottle}"]


def _pour(d: _Draw) -> Block | None:
    bottle, dest = d.take("bottle"), d.take("container")
    if not (bottle and dest):
        return None
    return [f"pick {bottle}", "move", f"tilt {bottle} {dest}", "move", f"place {bottle} table"]


def _rotate_pour(d: _Draw) -> Block | None:
    bottle, dest = d.take("bottle"), d.take("box")
    if not (bottle and dest):
        return None
    block = [
        f"rotate {bottle}",
        "move",
        f"pick {bottle}",
        "move",
        f"tilt {bottle} {dest}",
        "move",
        f"place {bottle} table",
    ]
    if d.rng.uniform() < 0.5:  # complex task 2: then hand the box over
        block += ["move", f"pick {dest}", "move", f"place {dest} {d.hand_zone()}"]
    return block


def _deliver(d: _Draw) -> Block | None:
    item = d.take("item")
    return None if not item else [f"pick {item}", "move", f"place {item} {d.hand_zone()}"]


def _fill_box(d: _Draw) -> Block | None:
    box = d.take("box")
    if not box:
        return None
    k = 1 if box == "cup" else int(d.rng.integers(2, 4))
    block: Block = []
    for _ in range(k):
        item = d.take("item")
        if item is None:
            break
        block += (["move"] if block else []) + [f"pick {item}", "move", f"place {item} {box}"]
    if not block:
        return None
    return block + ["move", f"pick {box}", "move", f"place {box} {d.hand_zone()}"]


def _push_pick(d: _Draw) -> Block | None:
    item, dest = d.take("item"), d.take("container")
    if not (item and dest):
        return None
    return [f"push {item} table", "move", f"pick {item}", "move", f"place {item} {dest}"]


# The paper's seven task shapes, and pieces to combine.
TASK_BLOCKS: tuple[Callable[[_Draw], Block | None], ...] = (
    _pick_place,
    _push,
    _rotate,
    _pour,
    _deliver,
    _fill_box,
    _rotate_pour,
)
PIECES: tuple[Callable[[_Draw], Block | None], ...] = (
    _pick_place,
    _pick_place_table,
    _push,
    _rotate,
    _pour,
    _deliver,
    _push_pick,
)


def draw_script(
    rng: np.random.Generator, pools: dict[str, tuple[str, ...]]
) -> tuple[list[str], list[str], list[str]]:
    """(objects, steps, distractors) of one random script."""
    d = _Draw(rng, pools)
    blocks: list[Block] = []
    if rng.uniform() < 0.5:
        block = TASK_BLOCKS[int(rng.integers(0, len(TASK_BLOCKS)))](d)
        if block:
            blocks.append(block)
    else:
        for _ in range(int(rng.integers(1, 4))):
            block = PIECES[int(rng.integers(0, len(PIECES)))](d)
            if block:
                blocks.append(block)
            if sum(len(b) for b in blocks) >= 5:  # keep videos short: at most ~7 acting steps
                break
    if not blocks:
        blocks = [_pick_place(d) or ["push " + (d.take("item") or "apple") + " table"]]
    steps = ["idle", "move"]
    for k, block in enumerate(blocks):
        if k:
            steps += ["move", "idle", "move"] if rng.uniform() < 0.15 else ["move"]
        steps += block
    if rng.uniform() < 0.5:
        steps += ["move", "idle"]
    objects = list(d.used)
    distractors = []
    for _ in range(int(rng.integers(0, 3))):
        extra = d.take("item") if rng.uniform() < 0.7 else d.take("container")
        if extra:
            distractors.append(extra)
    return objects, steps, distractors


# --- one video -------------------------------------------------------------------------------


@dataclass(frozen=True)
class VideoPlan:
    """What video i of a data set shows, before it is rendered."""

    split: str
    camera: str
    objects: list[str]
    steps: list[str]
    distractors: list[str]
    render_seed: int


def plan_video(seed: int, i: int, attempt: int = 0) -> VideoPlan:
    """Video i's split, camera family, script and render seed (attempt > 0: a redraw)."""
    split = split_of(i)
    pools = TEST_POOLS if split == "test" else TRAIN_POOLS
    cameras = TEST_CAMERAS if split == "test" else TRAIN_CAMERAS
    base = video_seed(seed, i)
    rng = np.random.default_rng([base, attempt])
    objects, steps, distractors = draw_script(rng, pools)
    camera = cameras[int(rng.integers(0, len(cameras)))]
    return VideoPlan(split, camera, objects, steps, distractors, base * ATTEMPTS + attempt)


def _make_one(job: dict[str, Any]) -> dict[str, Any]:
    """Render video `job['index']` and write its files; returns its manifest entry."""
    from mimic.demonstrations import (
        DemonstrationFailed,
        DemoScript,
        ScriptObject,
        check_script,
        render_script,
        write_labels,
        write_video,
    )
    from mimic.simulate import class_of

    out, i, seed, fps = Path(job["out"]), job["index"], job["seed"], job["fps"]
    domains = Path(job["domains"])
    split = split_of(i)
    base = video_seed(seed, i)
    last: Exception | None = None
    for attempt in range(ATTEMPTS):
        plan = plan_video(seed, i, attempt)
        objects, steps, distractors, camera = plan.objects, plan.steps, plan.distractors, plan.camera
        render_seed = plan.render_seed
        script = DemoScript(
            [ScriptObject(o) for o in objects],
            [(s.split()[0], tuple(s.split()[1:])) for s in steps],
            distractors,
            f"video {i:05d}",
        )
        try:
            check_script(script, domains)
            # the recogniser learns primitives: a place whose object bounced out still shows a place
            result = render_script(
                script, seed=render_seed, camera=camera, fps=fps, domains=domains, check_places=False
            )
        except (DemonstrationFailed, InputError) as exc:
            last = exc
            continue
        stem = f"{i:05d}"
        folder = out / split
        write_video(folder / f"{stem}.mp4", result.frames, fps)
        write_labels(folder / f"{stem}.labels.csv", result.labels)
        header = (
            f"# mimic demonstration {stem} ({split}): render with\n"
            f"#   mimic sim demonstrate {stem}.yaml --seed {render_seed} --camera {camera} --fps {fps}\n"
        )
        atomic_write_text(folder / f"{stem}.yaml", script.to_yaml(header))
        return {
            "id": stem,
            "split": split,
            "video": f"{split}/{stem}.mp4",
            "labels": f"{split}/{stem}.labels.csv",
            "script": f"{split}/{stem}.yaml",
            "seed": base,
            "render_seed": render_seed,
            "camera": camera,
            "classes": sorted({class_of(n) for n in [*objects, *distractors]}),
            "steps": steps,
            "frames": len(result.labels),
            "seconds": round(result.wall_seconds, 2),
        }
    raise RuntimeError(f"video {i}: no attempt rendered its script ({last})")


# --- the data set ----------------------------------------------------------------------------


def _read_manifest(path: Path, fps: int) -> dict[str, dict[str, Any]]:
    if not path.is_file():
        return {}
    try:
        doc = json.loads(path.read_text())
        videos = doc["videos"]
        old_fps = doc["fps"]
    except (OSError, ValueError, KeyError, TypeError):
        raise InputError(f"{path} is not a demonstration manifest", "use an empty folder", "D040") from None
    if old_fps != fps:
        raise InputError(
            f"{path.parent} holds a data set at {old_fps} fps, not {fps}",
            f"rerun with --fps {old_fps} to resume it, or write to another folder",
            "D041",
        )
    return {v["id"]: v for v in videos if isinstance(v, dict) and "id" in v}


def _finished(out: Path, entry: dict[str, Any]) -> bool:
    return all((out / entry[k]).is_file() for k in ("video", "labels", "script"))


def _write_manifest(path: Path, fps: int, seed: int, entries: dict[str, dict[str, Any]]) -> None:
    doc = {
        "version": MANIFEST_VERSION,
        "fps": fps,
        "seed": seed,
        "held_out": {
            "classes": sorted({c for pool in TEST_POOLS.values() for c in pool}),
            "cameras": list(TEST_CAMERAS),
        },
        "videos": [entries[k] for k in sorted(entries)],
    }
    atomic_write_text(path, json.dumps(doc, indent=1) + "\n")


def make_dataset(
    out: Path,
    *,
    n: int,
    seed: int = 0,
    jobs: int = 2,
    fps: int = 15,
    domains: Path = BUNDLED_DOMAINS,
    progress: bool = True,
) -> dict[str, Any]:
    """Render videos 0..n-1 into out/{train,val,test}/ (skipping finished ones); write the manifest."""
    from mimic.simulate import check_seed

    if n < 1:
        raise InputError(f"--n must be at least 1, got {n}", None, "D042")
    if jobs < 1:
        raise InputError(f"--jobs must be at least 1, got {jobs}", None, "D042")
    if not 1 <= fps <= 60:
        raise InputError(f"--fps must be 1..60, got {fps}", None, "D042")
    check_seed(seed)
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InputError(f"{out} is a file, not a folder", "name a folder for the data set", "D043")
    for split in SPLITS:
        (out / split).mkdir(parents=True, exist_ok=True)
    manifest = out / "manifest.json"
    entries = _read_manifest(manifest, fps)
    entries = {k: v for k, v in entries.items() if _finished(out, v)}
    if entries and any(v.get("seed", 0) // 1_000_000 != seed for v in entries.values()):
        raise InputError(
            f"{out} holds a data set drawn from another --seed",
            "use the same --seed or another folder",
            "D041",
        )
    todo = [i for i in range(n) if f"{i:05d}" not in entries]
    jobs_list = [
        {"out": str(out), "index": i, "seed": seed, "fps": fps, "domains": str(domains)} for i in todo
    ]
    made = 0
    failed: list[str] = []
    bar = _progress(progress)
    with bar:
        task = bar.add_task("rendering demonstrations", total=n, completed=n - len(todo))
        if jobs == 1 or len(jobs_list) <= 1:
            results = (_safe(j) for j in jobs_list)
            for entry in results:
                made, failed = _collect(entry, entries, manifest, fps, seed, made, failed)
                bar.advance(task)
        else:
            ctx = multiprocessing.get_context("spawn")
            with ctx.Pool(jobs) as pool:
                for entry in pool.imap_unordered(_safe, jobs_list):
                    made, failed = _collect(entry, entries, manifest, fps, seed, made, failed)
                    bar.advance(task)
                pool.close()  # let the workers end on their own: terminate() can catch one mid-send,
                pool.join()  # and its BrokenPipeError traceback reached the user's terminal
    _write_manifest(manifest, fps, seed, entries)
    splits = {s: sum(1 for v in entries.values() if v["split"] == s) for s in SPLITS}
    return {
        "dataset": str(out),
        "videos": len(entries),
        "made": made,
        "skipped": n - len(todo),
        "failed": failed,
        "splits": splits,
        "manifest": str(manifest),
    }


def _safe(job: dict[str, Any]) -> dict[str, Any]:
    try:
        return _make_one(job)
    except Exception as exc:  # noqa: BLE001 - one bad video must not end the data set
        return {"error": f"video {job['index']:05d}: {exc}"}


def _collect(
    entry: dict[str, Any],
    entries: dict[str, dict[str, Any]],
    manifest: Path,
    fps: int,
    seed: int,
    made: int,
    failed: list[str],
) -> tuple[int, list[str]]:
    from mimic.output import message

    if "error" in entry:
        message(f"warning: {entry['error']}")
        return made, [*failed, entry["error"]]
    entries[entry["id"]] = entry
    _write_manifest(manifest, fps, seed, entries)
    return made + 1, failed


def _progress(enabled: bool) -> Any:
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    return Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeRemainingColumn(),
        console=Console(stderr=True),
        disable=not enabled,
        transient=False,
    )
