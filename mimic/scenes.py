"""Scene files: where each workspace object stands, as YAML a person can read and edit.

```yaml
version: 1
seed: 3               # the seed it was drawn from (null for a hand-made scene)
task: pick-place      # optional: the task it was drawn for
objects:
  - {class: plastic-box, x: 0.512, y: 0.081, theta: 0.31}   # metres and radians, table frame
  - {class: banana, x: 0.41, y: -0.12, theta: -1.2}
```
`read_scene` checks every value where it stands (file:line:col, what is wrong, how to mend it);
`write_scene` replaces the file atomically, so a reader never sees half a scene.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import yaml

from kb.yamlio import YamlDoc, atomic_write_text, load_yaml
from robot.scenes import ObjectPose, Scene

if TYPE_CHECKING:
    from kb.catalog import Catalog

VERSION = 1
TABLE_X = (-0.30, 1.00)  # m: the table top in the robot's frame (robot.world)
TABLE_Y = (-0.70, 0.70)
_TOP_KEYS = {"version", "seed", "task", "objects"}
_POSE_KEYS = ("class", "x", "y", "theta")


def scene_to_text(scene: Scene, task: str | None = None) -> str:
    doc: dict[str, Any] = {"version": VERSION, "seed": scene.seed}
    if task:
        doc["task"] = task
    head = "# mimic scene: object poses on the table (x, y in m, theta in rad; robot base at the origin)\n"
    body = yaml.safe_dump(doc, sort_keys=False)
    lines = ["objects:"]
    for o in scene.objects:
        lines.append(f"  - {{class: {o.cls}, x: {o.x:.4f}, y: {o.y:.4f}, theta: {o.theta:.4f}}}")
    return head + body + "\n".join(lines) + "\n"


def write_scene(path: Path | str, scene: Scene, task: str | None = None) -> None:
    atomic_write_text(path, scene_to_text(scene, task))


def read_scene(path: Path | str, domains: Path | None = None) -> tuple[Scene, str | None]:
    """The scene in a file and the task it names (if any).

    With `domains`, every class is checked against its catalog and the layout against the bodies'
    footprints (no two objects overlap, none stands in the robot's base), each at its line.
    """
    doc = load_yaml(path)
    scene, task = parse_scene(doc)
    if domains is not None:
        from kb.catalog import load_catalog

        check_layout(doc, scene, load_catalog(Path(domains) / "objects.yaml"))
    return scene, task


BASE_RADIUS = 0.09  # m: the UR5's base (149 mm across) and a little room around it
OVERLAP = 0.002  # m: footprints may touch, not interpenetrate


def check_layout(doc: YamlDoc, scene: Scene, catalog: Catalog) -> None:
    """Refuse unknown classes and impossible layouts where they stand, naming the objects."""
    boxes: list[tuple[str, list[tuple[float, float]], bool, bool]] = []  # name, corners, container, zone
    for i, pose in enumerate(scene.objects):
        cls = catalog.classes.get(pose.cls.split("#", 1)[0])
        if cls is None:
            raise doc.error(
                ("objects", i, "class"),
                f"unknown object class {pose.cls!r}",
                f"use a class of {catalog.path} (e.g. {', '.join(list(catalog.classes)[:4])})",
                "S010",
            )
        corners = _footprint(pose, cls.size[0], cls.size[1])
        zone = cls.shape == "zone"
        if not zone and min(math.hypot(x, y) for x, y in _edge_points(corners)) < BASE_RADIUS:
            raise doc.error(
                ("objects", i, "x"),
                f"{pose.cls} at ({pose.x}, {pose.y}) stands inside the robot's base",
                f"keep objects more than {BASE_RADIUS} m from the origin (work area x 0.3..0.7)",
                "S011",
            )
        for name, other, container, other_zone in boxes:
            if zone or other_zone:
                continue  # a zone is a mark on the table, not a body
            stands_in = (container and _inside(corners, other)) or (cls.container and _inside(other, corners))
            if _overlap(corners, other) > OVERLAP and not stands_in:
                raise doc.error(
                    ("objects", i, "class"),
                    f"{pose.cls} overlaps {name}",
                    "move one of them: their footprints (size x, y turned by theta) must not intersect",
                    "S012",
                )
        boxes.append((pose.cls, corners, cls.container, zone))


def _footprint(pose: ObjectPose, sx: float, sy: float) -> list[tuple[float, float]]:
    c, s = math.cos(pose.theta), math.sin(pose.theta)
    out = []
    for dx, dy in ((sx / 2, sy / 2), (-sx / 2, sy / 2), (-sx / 2, -sy / 2), (sx / 2, -sy / 2)):
        out.append((pose.x + c * dx - s * dy, pose.y + s * dx + c * dy))
    return out


def _edge_points(corners: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """Points along the rectangle's edges and its centre: enough to find its nearest point to the base."""
    pts: list[tuple[float, float]] = []
    for k in range(4):
        (x0, y0), (x1, y1) = corners[k], corners[(k + 1) % 4]
        pts.extend((x0 + (x1 - x0) * t / 8, y0 + (y1 - y0) * t / 8) for t in range(8))
    cx = sum(x for x, _ in corners) / 4
    cy = sum(y for _, y in corners) / 4
    return [*pts, (cx, cy)]


def _overlap(a: list[tuple[float, float]], b: list[tuple[float, float]]) -> float:
    """How deep two convex footprints interpenetrate (separating axes); <= 0 when apart."""
    depth = math.inf
    for poly in (a, b):
        for k in range(4):
            (x0, y0), (x1, y1) = poly[k], poly[(k + 1) % 4]
            nx, ny = y0 - y1, x1 - x0
            norm = math.hypot(nx, ny)
            if norm == 0:
                continue
            nx, ny = nx / norm, ny / norm
            pa = [x * nx + y * ny for x, y in a]
            pb = [x * nx + y * ny for x, y in b]
            depth = min(depth, min(max(pa), max(pb)) - max(min(pa), min(pb)))
    return depth


def _inside(inner: list[tuple[float, float]], outer: list[tuple[float, float]]) -> bool:
    """Every corner of `inner` within `outer`: an object standing in a container."""

    def within(px: float, py: float) -> bool:
        signs = []
        for k in range(4):
            (x0, y0), (x1, y1) = outer[k], outer[(k + 1) % 4]
            signs.append((x1 - x0) * (py - y0) - (y1 - y0) * (px - x0) >= -1e-9)
        return all(signs) or not any(signs)

    return all(within(x, y) for x, y in inner)


def parse_scene(doc: YamlDoc) -> tuple[Scene, str | None]:
    data = doc.data
    if not isinstance(data, dict):
        raise doc.error(
            (), "a scene file must be a mapping with `objects:`", "see `mimic sim scene --help`", "S001"
        )
    doc.check_keys((), data, _TOP_KEYS, what="a scene file", codes=("S002", "S005"))
    if data.get("version", VERSION) != VERSION:
        raise doc.error(
            ("version",),
            f"unsupported scene version {data.get('version')!r}",
            f"this mimic reads version {VERSION}",
            "S003",
        )
    seed = data.get("seed")
    if seed is not None and (not isinstance(seed, int) or isinstance(seed, bool)):
        raise doc.error(("seed",), f"seed must be a whole number or null, got {seed!r}", None, "S004")
    task = data.get("task")
    if task is not None and not isinstance(task, str):
        raise doc.error(("task",), f"task must be a task name, got {task!r}", None, "S004")
    if "objects" not in data:
        raise doc.error(
            (), "missing field 'objects' in the scene file", "add `objects:` with one pose a line", "S005"
        )
    objects = data["objects"]
    if not isinstance(objects, list) or not objects:
        raise doc.error(
            ("objects",),
            "objects must be a non-empty list of poses",
            "write `- {class: banana, x: 0.4, y: 0.0, theta: 0.0}`",
            "S005",
        )
    poses: list[ObjectPose] = []
    for i, entry in enumerate(objects):
        poses.append(_pose(doc, i, entry, {p.cls for p in poses}))
    return Scene(tuple(poses), seed), task


def pose_numbers(doc: YamlDoc, keys: tuple[Any, ...], entry: dict[str, Any], code: str) -> dict[str, float]:
    """An object entry's x, y (m) and theta (rad), each a finite number, or an error at its place."""
    values = {}
    for key in ("x", "y", "theta"):
        v = entry[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(float(v)):
            raise doc.error(
                (*keys, key),
                f"{key} must be a finite number, got {v!r}",
                "metres for x and y, radians for theta",
                code,
            )
        values[key] = float(v)
    return values


def _pose(doc: YamlDoc, i: int, entry: Any, seen: set[str]) -> ObjectPose:
    keys = ("objects", i)
    if not isinstance(entry, dict):
        raise doc.error(
            keys,
            f"object {i + 1} must be a mapping {{class, x, y, theta}}",
            "write `- {class: banana, x: 0.4, y: 0.0, theta: 0.0}`",
            "S006",
        )
    doc.check_keys(keys, entry, _POSE_KEYS, _POSE_KEYS, what=f"object {i + 1}", codes=("S002", "S005"))
    cls = entry["class"]
    if not isinstance(cls, str) or not cls.strip():
        raise doc.error((*keys, "class"), f"class must be an object name, got {cls!r}", None, "S006")
    if cls in seen:
        raise doc.error((*keys, "class"), f"{cls!r} is placed twice", f"name a second one `{cls}#2`", "S007")
    values = pose_numbers(doc, keys, entry, "S008")
    for key, (lo, hi) in (("x", TABLE_X), ("y", TABLE_Y)):
        if not lo <= values[key] <= hi:
            raise doc.error(
                (*keys, key),
                f"{cls} at {key} = {values[key]} m is off the table",
                f"the table spans {key} in [{lo}, {hi}] m (work area x 0.3..0.7, y -0.3..0.3)",
                "S009",
            )
    return ObjectPose(cls, values["x"], values["y"], values["theta"])
