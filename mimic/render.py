"""Camera images of scenes with their ground truth: `mimic sim render` and `mimic dataset scenes`.

The catalog gives the object specs; `robot.camera_truth` renders and reads the segmentation buffer;
`robot.scene_draw` draws data-set scenes. This module writes the files (formats below) and checks
the user's input.

Truth JSON (beside the image; paths in it are relative to the JSON):
`{"version": 1, "image": "00003.png", "camera": "top", "width": 600, "height": 600,
"masks": "00003.masks.png", "camera_params": {eye, target, up, fov}, "objects": [{"id", "class",
"instance", "x", "y", "z", "theta", "height", "pixels", "pixel": [u, v], "bbox": [u0, v0, u1, v1]}]}`
and, for data-set images, `seed`, `style`, `touching` (instance pairs in contact after settling)
and `inside` ({instance: container}). The masks PNG is a 16-bit label image: 0 background (table,
arm, markers, distractors), k the object with id k. bbox's u1, v1 are one past the last pixel.

A data set is DIR/{train,val,test}/NNNNN.{png,masks.png,truth.json} and DIR/manifest.json. Image i
takes seed SEED + i; ids ending in 8 are validation, in 9 test (80/10/10), and the test split's
scenes come from their own seed stream and a more crowded style (robot.scene_draw.TEST). An image
is finished when its truth JSON exists (written last, atomically), so a stopped run resumes. A
data set made with `--focus` starts every scene with objects of those classes; its manifest says so.
"""

from __future__ import annotations

import dataclasses
import json
import os
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from kb.errors import InputError
from kb.yamlio import atomic_write_text
from mimic.config import BUNDLED_DOMAINS

if TYPE_CHECKING:
    from robot.camera_truth import Truth
    from robot.objects import ObjectSpec

VERSION = 1
SETTLE_SECONDS = 0.3  # as a trial settles its scene before it starts
MANIFEST_EVERY = 25  # images between manifest rewrites


# --- files ----------------------------------------------------------------------------------


def masks_path_for(truth_path: Path) -> Path:
    """`00003.truth.json` -> `00003.masks.png`, `truth.json` -> `truth.masks.png`."""
    name = truth_path.name
    for suffix in (".truth.json", ".json"):
        if name.endswith(suffix):
            return truth_path.with_name(name[: -len(suffix)] + ".masks.png")
    return truth_path.with_name(name + ".masks.png")


def truth_document(
    truth: Truth, camera: str, image: Path, truth_path: Path, extra: dict[str, Any]
) -> dict[str, Any]:
    masks = masks_path_for(truth_path)
    return {
        "version": VERSION,
        "image": os.path.relpath(image, truth_path.parent),
        "camera": camera,
        "width": int(truth.masks.shape[1]),
        "height": int(truth.masks.shape[0]),
        "masks": os.path.relpath(masks, truth_path.parent),
        "camera_params": truth.camera_params(),
        **extra,
        "objects": [o.to_json() for o in truth.objects],
    }


def write_png(path: Path, array: np.ndarray) -> None:
    """An RGB (uint8) or label (uint16) PNG, replaced atomically."""
    import cv2

    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp.png")
    image = array[:, :, ::-1] if array.ndim == 3 else array  # OpenCV writes BGR
    try:
        if not cv2.imwrite(str(tmp), np.ascontiguousarray(image)):
            raise OSError("OpenCV could not encode the image")
        os.replace(tmp, path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise InputError(
            f"cannot write {path}: {exc.strerror or exc}", "check the folder and free space", "M107"
        ) from None


def write_render(
    rgb: np.ndarray, truth: Truth, camera: str, image: Path, truth_path: Path | None, extra: dict[str, Any]
) -> dict[str, Any] | None:
    """Write the image, and with `truth_path` the masks PNG and the truth JSON (last)."""
    write_png(image, rgb)
    if truth_path is None:
        return None
    write_png(masks_path_for(truth_path), truth.masks)
    doc = truth_document(truth, camera, image, truth_path, extra)
    atomic_write_text(truth_path, json.dumps(doc, indent=1) + "\n")
    return doc


def check_output_file(path: Path, suffix: str, what: str) -> None:
    if not path.name.endswith(suffix):
        raise InputError(f"{what} {path} must end in {suffix}", f"name it like out{suffix}", "M107")
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise InputError(f"cannot write {path}: folder {folder} does not exist", "create it first", "M107")
    if not os.access(folder, os.W_OK):
        raise InputError(
            f"cannot write {path}: folder {folder} is not writable", "choose another folder", "M107"
        )
    if path.is_dir():
        raise InputError(f"cannot write {path}: it is a directory", "name a file", "M107")


def quiet_pybullet() -> None:
    """Import pybullet with its build-time banner (on stderr) swallowed."""
    if "pybullet" in sys.modules:
        return
    sys.stderr.flush()
    saved = os.dup(2)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 2)
            import pybullet  # noqa: F401
    finally:
        os.dup2(saved, 2)
        os.close(saved)


def catalog_specs(domains: Path = BUNDLED_DOMAINS) -> list[ObjectSpec]:
    """One spec per catalog class (the person's hand zone included, the table not)."""
    from kb.catalog import load_catalog
    from mimic.simulate import object_specs

    quiet_pybullet()
    catalog = load_catalog(Path(domains) / "objects.yaml")
    return object_specs(list(catalog.classes), domains)


# --- mimic sim render ----------------------------------------------------------------------------


@dataclass
class RenderResult:
    image: Path
    truth: Path | None
    camera: str
    document: dict[str, Any] | None

    def to_json(self) -> dict[str, Any]:
        doc: dict[str, Any] = {"image": str(self.image), "camera": self.camera}
        if self.truth is not None and self.document is not None:
            doc["truth"] = str(self.truth)
            doc["masks"] = str(masks_path_for(self.truth))
            doc["objects"] = self.document["objects"]
        return doc


def render_scene_file(
    scene_file: Path,
    output: Path,
    *,
    camera: str = "top",
    truth: Path | None = None,
    domains: Path = BUNDLED_DOMAINS,
) -> RenderResult:
    """Render a scene file (as `mimic sim scene` writes it) with the arm parked; optionally its truth."""
    from kb.yamlio import load_yaml
    from mimic.scenes import parse_scene

    cameras = ("top", "side")
    if camera not in cameras:
        raise InputError(f"unknown camera {camera!r}", "use top or side", "M106")
    check_output_file(output, ".png", "the image")
    if truth is not None:
        check_output_file(truth, ".json", "the truth file")
    doc = load_yaml(scene_file)
    scene, _task = parse_scene(doc)
    quiet_pybullet()
    specs = _scene_specs(doc, scene, domains)
    from robot.camera_truth import park_arm, render_truth
    from robot.world import CAMERAS, make_world

    world = make_world()
    try:
        park_arm(world)
        for pose, spec in zip(scene.objects, specs, strict=True):
            world.spawn(spec, pose.x, pose.y, pose.theta)
        world.settle(SETTLE_SECONDS)
        rgb, found = render_truth(world, CAMERAS[camera])
    finally:
        world.close()
    written = write_render(rgb, found, camera, output, truth, {})
    return RenderResult(output, truth, camera, written)


def _scene_specs(doc: Any, scene: Any, domains: Path) -> list[ObjectSpec]:
    from kb.catalog import load_catalog
    from mimic.simulate import class_of, object_specs

    catalog = load_catalog(Path(domains) / "objects.yaml")
    for i, pose in enumerate(scene.objects):
        cls = class_of(pose.cls)
        if cls == "table":
            raise doc.error(
                ("objects", i, "class"),
                "the table is the cell's own, not an object on it",
                "leave it out of the scene file",
                "S010",
            )
        if cls not in catalog.classes:
            raise doc.error(
                ("objects", i, "class"),
                f"{pose.cls!r} is not an object class of the catalog {Path(domains) / 'objects.yaml'}",
                _class_hint(cls, [c for c in catalog.classes if c != "table"]),
                "S010",
            )
    return object_specs([pose.cls for pose in scene.objects], domains)


def _class_hint(cls: str, known: list[str]) -> str:
    import difflib

    close = difflib.get_close_matches(cls, known, n=1)
    if close:
        return f"did you mean {close[0]!r}? (or add the class to the catalog)"
    return f"use one of: {', '.join(sorted(known))} (or add the class to the catalog)"


# --- mimic dataset scenes ----------------------------------------------------------------------


def split_of(index: int) -> str:
    return {8: "val", 9: "test"}.get(index % 10, "train")


@dataclass
class DatasetReport:
    out: Path
    made: int = 0
    skipped: int = 0
    failed: list[str] = field(default_factory=list)
    seconds: float = 0.0
    counts: dict[str, int] = field(default_factory=dict)

    @property
    def seconds_per_image(self) -> float:
        return self.seconds / self.made if self.made else 0.0

    def to_json(self) -> dict[str, Any]:
        return {
            "out": str(self.out),
            "made": self.made,
            "skipped": self.skipped,
            "failed": self.failed,
            "seconds": round(self.seconds, 2),
            "seconds_per_image": round(self.seconds_per_image, 3),
            "splits": self.counts,
            "manifest": str(self.out / "manifest.json"),
        }


@dataclass(frozen=True)
class _Job:
    id: str
    index: int
    seed: int
    split: str


_SPECS: list[ObjectSpec] = []
_FOCUS: list[str] = []


def _init_worker(specs: list[dict[str, Any]], focus: tuple[str, ...] = ()) -> None:
    """Specs arrive as plain dicts: unpickling an ObjectSpec would import pybullet, banner and all."""
    quiet_pybullet()
    from robot.objects import ObjectSpec

    _SPECS[:] = [ObjectSpec(**s) for s in specs]
    _FOCUS[:] = focus


def _make_one(job: _Job, out: Path) -> dict[str, Any] | None:
    """Draw, render and write one data-set image; its manifest entry, or None if no draw settled."""
    from robot.scene_draw import STYLES, DrawError, draw_image

    style = dataclasses.replace(STYLES[job.split], focus=tuple(_FOCUS))
    try:
        rgb, truth, drawn = draw_image(_SPECS, job.seed, style)
    except DrawError:
        return None
    folder = out / job.split
    image, truth_path = folder / f"{job.id}.png", folder / f"{job.id}.truth.json"
    extra = {
        "seed": job.seed,
        "style": style.name,
        "attempt": drawn.attempt,
        "touching": [list(pair) for pair in drawn.touching],
        "inside": {pl.name: pl.inside for pl in drawn.placed if pl.inside},
    }
    doc = write_render(rgb, truth, "top", image, truth_path, extra)
    assert doc is not None
    return _entry(job, doc)


def _make_one_star(args: tuple[_Job, Path]) -> tuple[_Job, dict[str, Any] | None]:
    return args[0], _make_one(*args)


def _entry(job: _Job, truth_doc: dict[str, Any]) -> dict[str, Any]:
    return {
        "id": job.id,
        "split": job.split,
        "image": f"{job.split}/{job.id}.png",
        "truth": f"{job.split}/{job.id}.truth.json",
        "masks": f"{job.split}/{job.id}.masks.png",
        "seed": job.seed,
        "classes": sorted({o["class"] for o in truth_doc["objects"]}),
    }


def make_dataset(
    n: int,
    seed: int,
    out: Path,
    *,
    jobs: int = 1,
    domains: Path = BUNDLED_DOMAINS,
    progress: Callable[[int, int], None] | None = None,
    focus: Sequence[str] = (),
) -> DatasetReport:
    """Make (or finish) a data set of `n` images; `progress(done, total)` after each image. With
    `focus`, every scene starts with one to three objects of those classes (targeted data)."""
    if n < 1:
        raise InputError(f"--n must be at least 1, got {n}", None, "M105")
    if seed < 0:
        raise InputError(f"--seed must be 0 or more, got {seed}", "give a whole number >= 0", "M105")
    if jobs < 1:
        raise InputError(f"--jobs must be at least 1, got {jobs}", None, "M105")
    specs = catalog_specs(domains)
    focus = _check_focus(focus, specs)
    _prepare_folder(out, seed, focus)
    jobs_all = [_Job(f"{i:05d}", i, seed + i, split_of(i)) for i in range(n)]
    entries = _finished(out, jobs_all)
    todo = [j for j in jobs_all if j.id not in entries]
    report = DatasetReport(out, skipped=len(entries))
    classes = sorted(s.name for s in specs)
    start = time.perf_counter()
    done = len(entries)
    if progress:
        progress(done, n)
    try:
        for job, entry in _run(todo, out, specs, jobs, focus):
            done += 1
            if entry is None:
                report.failed.append(job.id)
            else:
                entries[job.id] = entry
                report.made += 1
            if report.made % MANIFEST_EVERY == 0:
                _write_manifest(out, seed, classes, entries, focus)
            if progress:
                progress(done, n)
    finally:
        _write_manifest(out, seed, classes, entries, focus)
    report.seconds = time.perf_counter() - start
    for e in entries.values():
        report.counts[e["split"]] = report.counts.get(e["split"], 0) + 1
    return report


def _run(todo: Sequence[_Job], out: Path, specs: list[ObjectSpec], jobs: int, focus: tuple[str, ...]) -> Any:
    plain = [dataclasses.asdict(s) for s in specs]
    if jobs == 1 or len(todo) <= 1:
        _init_worker(plain, focus)
        for job in todo:
            yield job, _make_one(job, out)
        return
    import multiprocessing as mp

    # spawn: a fresh interpreter per worker, no pybullet client or progress thread inherited.
    with mp.get_context("spawn").Pool(jobs, initializer=_init_worker, initargs=(plain, focus)) as pool:
        yield from pool.imap_unordered(_make_one_star, [(job, out) for job in todo], chunksize=2)
        pool.close()  # workers end on their own; terminate() can catch one mid-send (a BrokenPipe traceback)
        pool.join()


def _check_focus(focus: Sequence[str], specs: list[ObjectSpec]) -> tuple[str, ...]:
    known = sorted(s.name for s in specs if s.shape != "zone")
    for cls in focus:
        if cls not in known:
            raise InputError(
                f"--focus {cls}: not a class of the catalog's objects",
                "choose from " + ", ".join(known),
                "M110",
            )
    return tuple(sorted(set(focus)))


def _prepare_folder(out: Path, seed: int, focus: tuple[str, ...] = ()) -> None:
    if out.exists() and not out.is_dir():
        raise InputError(f"cannot write the data set to {out}: it is a file", "name a folder", "M107")
    try:
        for split in ("train", "val", "test"):
            (out / split).mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(
            f"cannot write the data set to {out}: {exc.strerror or exc}", "choose a writable folder", "M107"
        ) from None
    if not os.access(out, os.W_OK):
        raise InputError(
            f"cannot write the data set to {out}: not writable", "choose a writable folder", "M107"
        )
    manifest = out / "manifest.json"
    if manifest.exists():
        try:
            old = json.loads(manifest.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return  # unreadable: rebuilt from the truth files
        if isinstance(old, dict) and old.get("seed", seed) != seed:
            raise InputError(
                f"{manifest}: this folder holds a data set drawn with --seed {old.get('seed')}, not {seed}",
                "use another folder, or the same seed to resume it",
                "M108",
            )
        if isinstance(old, dict) and tuple(old.get("focus", ())) != focus:
            had, now = ",".join(old.get("focus", ())) or "none", ",".join(focus) or "none"
            raise InputError(
                f"{manifest}: this folder holds a data set drawn with --focus {had}, not {now}",
                "use another folder, or the same --focus to resume it",
                "M108",
            )


def _finished(out: Path, jobs: Sequence[_Job]) -> dict[str, dict[str, Any]]:
    """Manifest entries of the images already there (their truth JSON is written last)."""
    entries: dict[str, dict[str, Any]] = {}
    for job in jobs:
        truth = out / job.split / f"{job.id}.truth.json"
        if not truth.exists():
            continue
        try:
            doc = json.loads(truth.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            continue  # damaged: make it again
        if doc.get("seed") == job.seed and (out / job.split / f"{job.id}.png").exists():
            entries[job.id] = _entry(job, doc)
    return entries


def _write_manifest(
    out: Path, seed: int, classes: list[str], entries: dict[str, dict[str, Any]], focus: tuple[str, ...] = ()
) -> None:
    doc: dict[str, Any] = {
        "version": VERSION,
        "seed": seed,
        **({"focus": list(focus)} if focus else {}),
        "camera": "top",
        "classes": classes,
        "images": [entries[k] for k in sorted(entries)],
    }
    atomic_write_text(out / "manifest.json", json.dumps(doc, indent=1) + "\n")
