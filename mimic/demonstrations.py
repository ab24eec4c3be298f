"""Demonstration scripts: read and check them, render them in the cell, write the video and labels.

A script is YAML (DESIGN.md "Demonstration scripts and labels"):

```yaml
objects: [banana, plastic-box]          # or [{class: banana, x: 0.5, y: 0.1, theta: 0.3}, ...]
steps: [idle, move, pick banana, move, place banana plastic-box, move, idle]
distractors: [cup]                       # optional: on the table, never acted on
```
Every value is checked where it stands (file:line:col, exit 2): the objects against the catalog,
the steps' primitives and objects, and what the catalog says an object can do (only a graspable
object is picked, only a container receives, only a bottle is tilted or unscrewed), and the order
the hand can act out (robot.demonstration.check_script). mimic reads the catalog and hands the
robot plain ObjectSpecs.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from kb.errors import InputError, KBError, Location, SourceError
from kb.yamlio import YamlDoc, atomic_write_text, load_yaml, loads_yaml
from mimic.config import BUNDLED_DOMAINS
from mimic.scenes import pose_numbers

if TYPE_CHECKING:
    from robot.demonstration import DemoResult
    from robot.objects import ObjectSpec

VIDEO_SUFFIXES = (".mp4", ".avi")
_SCRIPT_KEYS = {"objects", "steps", "distractors", "name", "description"}
_POSE_KEYS = ("class", "x", "y", "theta")
CAMERAS = ("side", "top", "front")


class DemonstrationFailed(KBError):
    """The rendered video does not show the script (exit 1)."""

    exit_code = 1


@dataclass(frozen=True)
class ScriptObject:
    name: str  # a class or `class#N`
    pose: tuple[float, float, float] | None = None  # x, y, theta when the script fixes it


@dataclass
class DemoScript:
    """A checked script: objects on the table, the steps, distractors; `where` locates each step."""

    objects: list[ScriptObject]
    steps: list[tuple[str, tuple[str, ...]]]
    distractors: list[str] = field(default_factory=list)
    source: str = "<script>"
    step_places: list[Location] = field(default_factory=list)

    @property
    def names(self) -> list[str]:
        return [o.name for o in self.objects]

    def step_texts(self) -> list[str]:
        return [" ".join((a, *args)) for a, args in self.steps]

    def to_yaml(self, header: str = "") -> str:
        objs = []
        for o in self.objects:
            if o.pose is None:
                objs.append(o.name)
            else:
                objs.append(
                    f"{{class: {o.name}, x: {o.pose[0]:.4f}, y: {o.pose[1]:.4f}, theta: {o.pose[2]:.4f}}}"
                )
        lines = [header.rstrip("\n")] if header else []
        lines.append(f"objects: [{', '.join(objs)}]")
        if self.distractors:
            lines.append(f"distractors: [{', '.join(self.distractors)}]")
        lines.append("steps:")
        lines += [f"  - {t}" for t in self.step_texts()]
        return "\n".join(lines) + "\n"


# --- reading ---------------------------------------------------------------------------------


def load_script(path: Path | str, domains: Path = BUNDLED_DOMAINS) -> DemoScript:
    return parse_script(load_yaml(path), domains)


def parse_script_text(text: str, domains: Path = BUNDLED_DOMAINS, name: str = "<script>") -> DemoScript:
    return parse_script(loads_yaml(text, name), domains)


def parse_script(doc: YamlDoc, domains: Path = BUNDLED_DOMAINS) -> DemoScript:
    from mimic.tasks import parse_steps

    data = doc.data
    if not isinstance(data, dict):
        raise doc.error(
            (),
            "a demonstration script must be a mapping with `objects:` and `steps:`",
            "write `objects: [banana, plastic-box]` and `steps: [idle, move, pick banana, ...]`",
            "D001",
        )
    doc.check_keys(
        (), data, _SCRIPT_KEYS, ("objects", "steps"), what="a demonstration script", codes=("D002", "D003")
    )
    objects = _objects(doc)
    known = {o.name for o in objects} | {"table"}
    steps = parse_steps(doc, ("steps",), known)
    distractors = _distractors(doc, known)
    script = DemoScript(
        objects,
        [(s.action, s.args) for s in steps],
        distractors,
        str(doc.path),
        [doc.where("steps", i) for i in range(len(steps))],
    )
    check_script(script, domains, doc)
    return script


def _objects(doc: YamlDoc) -> list[ScriptObject]:
    from mimic.tasks import INSTANCE_RE

    value = doc.data["objects"]
    if not isinstance(value, list) or not value:
        raise doc.error(
            ("objects",), "objects must be a non-empty list", "write `objects: [banana, plastic-box]`", "D004"
        )
    out: list[ScriptObject] = []
    for i, entry in enumerate(value):
        keys = ("objects", i)
        pose = None
        if isinstance(entry, dict):
            doc.check_keys(
                keys, entry, _POSE_KEYS, _POSE_KEYS, what=f"object {i + 1}", codes=("D002", "D003")
            )
            name = entry["class"]
            nums = list(pose_numbers(doc, keys, entry, "D005").values())
            if not (-0.3 <= nums[0] <= 1.0 and -0.7 <= nums[1] <= 0.7):
                raise doc.error(
                    keys,
                    f"{name} at ({nums[0]}, {nums[1]}) is off the table",
                    "the work area is x 0.3..0.7, y -0.3..0.3 m",
                    "D005",
                )
            pose = (nums[0], nums[1], nums[2])
        else:
            name = entry
        if not isinstance(name, str) or not INSTANCE_RE.match(name):
            raise doc.error(
                keys,
                f"bad object name {name!r}",
                "use a catalog class such as `banana`, or `class#N` for a second one",
                "D006",
            )
        if name == "table":
            raise doc.error(keys, "the table is always there; do not list it", "remove `table`", "D006")
        if any(o.name == name for o in out):
            raise doc.error(keys, f"object {name!r} is listed twice", f"name a second one `{name}#2`", "D007")
        out.append(ScriptObject(name, pose))
    return out


def _distractors(doc: YamlDoc, known: set[str]) -> list[str]:
    from mimic.tasks import INSTANCE_RE

    if "distractors" not in doc.data:
        return []
    value = doc.data["distractors"]
    if not isinstance(value, list):
        raise doc.error(("distractors",), "distractors must be a list of object names", None, "D004")
    out = []
    for i, name in enumerate(value):
        if not isinstance(name, str) or not INSTANCE_RE.match(name) or name in known or name in out:
            raise doc.error(
                ("distractors", i),
                f"bad or repeated distractor {name!r}",
                "name catalog classes not already in `objects`",
                "D006",
            )
        out.append(name)
    return out


def check_script(script: DemoScript, domains: Path, doc: YamlDoc | None = None) -> None:
    """Catalog facts (known class, graspable, container, bottle) and the robot's order check."""
    from kb.catalog import load_catalog
    from mimic.simulate import class_of

    catalog = load_catalog(Path(domains) / "objects.yaml")

    def at_object(name: str) -> Location:
        if doc is None:
            return Location(script.source)
        for i, o in enumerate(script.objects):
            if o.name == name:
                return doc.where("objects", i)
        for i, d in enumerate(script.distractors):
            if d == name:
                return doc.where("distractors", i)
        return Location(script.source)

    def at_step(i: int | None) -> Location:
        if i is not None and i < len(script.step_places):
            return script.step_places[i]
        return Location(script.source)

    for name in [*script.names, *script.distractors]:
        if class_of(name) not in catalog.classes:
            raise SourceError(
                at_object(name),
                f"object {name!r} is not in the catalog",
                f"use a class of {Path(domains) / 'objects.yaml'} or add it there",
                "D010",
            )
    cls = {n: catalog.classes[class_of(n)] for n in [*script.names, *script.distractors]}
    for i, (action, args) in enumerate(script.steps):
        text = " ".join((action, *args))
        if action == "pick" and not cls[args[0]].graspable:
            raise SourceError(
                at_step(i),
                f"`{text}`: {args[0]} cannot be picked up (the catalog says not graspable)",
                "pick a graspable object, or push it",
                "D011",
            )
        if action in ("place", "tilt") and args[1] != "table" and not cls[args[1]].container:
            raise SourceError(
                at_step(i),
                f"`{text}`: {args[1]} is not a container",
                "place on a container, the person's hand (human-hand) or the table",
                "D011",
            )
        if action in ("tilt", "rotate") and not cls[args[0]].pourable:
            raise SourceError(
                at_step(i), f"`{text}`: {args[0]} is not a bottle", "tilt or unscrew a bottle", "D011"
            )
    from mimic.simulate import quiet_imports

    quiet_imports()  # robot.demonstration imports pybullet: keep its banner off the terminal
    from robot.demonstration import DemoStep, ScriptError
    from robot.demonstration import check_script as robot_check

    specs = _specs(script.names, domains)
    try:
        robot_check([DemoStep(a, args) for a, args in script.steps], specs)
    except ScriptError as exc:
        raise SourceError(at_step(exc.index), exc.message, exc.hint, "D012") from None


def _specs(names: Sequence[str], domains: Path) -> list[ObjectSpec]:
    from mimic.simulate import object_specs

    return object_specs(list(names), domains)


def script_of_task(task_ref: str, domains: Path = BUNDLED_DOMAINS) -> DemoScript:
    """A task file's demonstration as a script (its `steps` are the source of truth)."""
    from mimic.tasks import load_task

    task = load_task(task_ref, domains)
    if not task.demo_steps:
        raise InputError(
            f"{task.path}: task {task.name!r} gives only `primitives`, no demonstration `steps`",
            "add `steps:` under `demonstration:` (e.g. `[idle, move, pick apple, ...]`)",
            "D013",
        )
    doc = load_yaml(task.path)
    script = DemoScript(
        [ScriptObject(n) for n in task.demo_objects],
        [(s.action, s.args) for s in task.demo_steps],
        [],
        str(task.path),
        [doc.where("demonstration", "steps", i) for i in range(len(task.demo_steps))],
    )
    check_script(script, domains, None)
    return script


# --- rendering -------------------------------------------------------------------------------


def check_output(path: Path, suffixes: tuple[str, ...], what: str) -> None:
    if path.suffix.lower() not in suffixes:
        raise InputError(f"cannot write {what} {path}: use a {' or '.join(suffixes)} file name", None, "D020")
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise InputError(f"cannot write {path}: folder {folder} does not exist", "create it first", "D020")


def render_script(
    script: DemoScript,
    *,
    seed: int = 0,
    camera: str = "side",
    fps: int = 30,
    domains: Path = BUNDLED_DOMAINS,
    check_places: bool = True,
) -> DemoResult:
    """Render a checked script; a video that does not show the script is DemonstrationFailed
    (`check_places`: including an object that did not stay in the container it was placed in)."""
    from mimic.simulate import check_seed, quiet_imports

    check_seed(seed)
    if camera not in CAMERAS:
        raise InputError(f"unknown camera {camera!r}", f"use one of: {', '.join(CAMERAS)}", "D021")
    if not 1 <= fps <= 60:
        raise InputError(f"--fps must be 1..60, got {fps}", None, "D021")
    quiet_imports()
    from robot.demonstration import DemonstrationError, DemoStep, run_demonstration
    from robot.scenes import ObjectPose

    specs = _specs(script.names, domains)
    distractors = _specs(script.distractors, domains)
    poses = {o.name: ObjectPose(o.name, *o.pose) for o in script.objects if o.pose is not None}
    steps = [DemoStep(a, args) for a, args in script.steps]
    try:
        return run_demonstration(
            specs,
            steps,
            seed=seed,
            camera=camera,
            fps=fps,
            poses=poses,
            distractors=distractors,
            check_places=check_places,
        )
    except DemonstrationError as exc:
        raise DemonstrationFailed(f"{script.source}: {exc}", "try another --seed", "D030") from None
    except ValueError as exc:  # no room on the table
        raise InputError(f"{script.source}: {exc}", None, "D031") from None


def write_video(path: Path, frames: Sequence[Any], fps: int) -> None:
    """mp4 (OpenCV mp4v) or avi (MJPG), written to a temporary name and renamed into place."""
    import cv2
    import numpy as np

    tmp = path.with_name(f".{path.stem}.part{path.suffix}")
    fourcc = "MJPG" if path.suffix.lower() == ".avi" else "mp4v"
    h, w = frames[0].shape[:2]
    writer = cv2.VideoWriter(str(tmp), cv2.VideoWriter.fourcc(*fourcc), float(fps), (w, h))
    if not writer.isOpened():
        raise InputError(f"OpenCV cannot write {path}", None, "D020")
    for frame in frames:
        writer.write(np.ascontiguousarray(frame[:, :, ::-1]))
    writer.release()
    tmp.replace(path)


def labels_csv(labels: Sequence[str]) -> str:
    return "frame,primitive\n" + "".join(f"{i},{lab}\n" for i, lab in enumerate(labels))


def write_labels(path: Path, labels: Sequence[str]) -> None:
    atomic_write_text(path, labels_csv(labels))


def label_counts(labels: Sequence[str]) -> dict[str, int]:
    from robot.demonstration import PRIMITIVES

    counts = Counter(labels)
    return {p: counts.get(p, 0) for p in PRIMITIVES}
