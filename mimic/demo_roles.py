"""The demonstration's object roles from its video: the catalog and the camera in, per-segment roles out.

`video_roles(video, segments)` reads the video at its own size, finds the objects in its opening
idle frames and names what each key primitive acted on (perception.video_roles); mimic supplies
the catalog classes as plain values and the table's scale as the side camera sees it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from mimic.config import BUNDLED_DOMAINS

if TYPE_CHECKING:
    from perception.video_roles import Role, SceneObject, SegmentLike


@dataclass
class VideoRoles:
    roles: list[Role]  # one per segment
    objects: list[SceneObject]  # what the opening idle frames show

    def objects_json(self) -> list[dict[str, Any]]:
        return [
            {
                "class": o.cls,
                "score": o.score,
                "box": list(o.box),
                "alternatives": [{"class": c, "score": s} for c, s in o.alternatives],
            }
            for o in self.objects
        ]


def side_scale(width: int, height: int) -> Callable[[float], float]:
    """Pixels per metre on the table (z = 0) at image row v, for the side camera the person is filmed by.

    The nominal camera of robot.person_scene (each video's own is jittered a few cm: a rough scale is
    all the size fit needs), scaled to the video's size.
    """
    import numpy as np

    from mimic.render import quiet_pybullet

    quiet_pybullet()  # robot.world imports pybullet: keep its banner off the terminal
    from robot.person_scene import CAMERAS

    cam = CAMERAS["side"]
    eye, target, up = (np.array(x, float) for x in (cam.eye, cam.target, cam.up))
    forward = (target - eye) / np.linalg.norm(target - eye)
    right = np.cross(forward, up)
    right /= np.linalg.norm(right)
    true_up = np.cross(right, forward)
    f = (height / 2) / math.tan(math.radians(cam.fov) / 2)

    def scale(v: float) -> float:
        ray = forward * f - true_up * (v - height / 2)  # through the image's centre column
        if ray[2] >= -1e-6:
            return f / 2.0  # at or above the horizon: as if 2 m away
        s = -eye[2] / ray[2]  # eye + s * ray lies on the table; the depth along the axis is s * f
        return 1.0 / s

    return scale


def video_roles(
    video: Path,
    segments: Sequence[SegmentLike],
    domains: Path = BUNDLED_DOMAINS,
    classes: Sequence[str] | None = None,
    folder_fps: float | None = None,
) -> VideoRoles:
    """Roles per segment of `video`; `classes` limits the candidates (default: every catalog class)."""
    from mimic.sense import catalog_classes
    from perception.video import read_video
    from perception.video_roles import assign_roles, background_of, find_objects

    infos = catalog_classes(domains)
    if classes is not None:
        wanted = set(classes)
        infos = [c for c in infos if c.name in wanted]
    clip = read_video(video, folder_fps=folder_fps)
    frames = clip.frames
    background = background_of(frames, segments)
    objects = find_objects(background, infos, side_scale(frames.shape[2], frames.shape[1]))
    roles = assign_roles(frames, segments, objects, infos, background)
    return VideoRoles(roles, objects)


# --- the demonstration as a script a person checks ------------------------------------------------------

UNKNOWN = "FIXME"  # what a step says where perception could not tell the object: the parser refuses it
ARITY = {"idle": 0, "move": 0, "pick": 1, "place": 2, "push": 2, "tilt": 2, "rotate": 1}


def steps_script(
    segments: Sequence[dict[str, Any]], video: str, seen: Sequence[dict[str, Any]] | None = None
) -> tuple[str, list[str]]:
    """The perceived demonstration as a demonstration script (DESIGN.md's `objects:` and `steps:`, the
    task files' `demonstration:` block), and a warning per step whose object had to be left to a person.

    An unknown object is written FIXME with a comment, so the script cannot be used before it is
    mended (the parser names the line).
    """
    steps: list[str] = []
    warnings: list[str] = []
    names: list[str] = []
    for i, seg in enumerate(segments):
        primitive = str(seg["primitive"])
        args = [seg.get("object"), seg.get("target")][: ARITY.get(primitive, 0)]
        text = " ".join([primitive, *(a if a else UNKNOWN for a in args)])
        if any(not a for a in args):
            what = " and ".join(r for r, a in zip(("object", "target"), args, strict=False) if not a)
            note = f"the {what} of `{primitive}` (frames {seg['start']}-{seg['end'] - 1}) is unknown"
            warnings.append(f"step {i + 1}: {note}; edit it before using the script")
            text += f"  # {UNKNOWN}: {note}"
        names += [a for a in args if a and a != "table" and a not in names]
        steps.append(text)
    lines = [
        f"# The demonstration `mimic perceive` saw in {video}: check each step against the video.",
        "# Paste `objects` and `steps` under a task file's `demonstration:`, or render it with",
        "# `mimic sim demonstrate THIS.yaml`.",
    ]
    others = [o for o in (seen or []) if o["class"] not in names]
    if others:
        lines.append(
            "# Also seen, never acted on (add them to `objects` if they belong): "
            + ", ".join(f"{o['class']} ({o['score']:.2f})" for o in others)
        )
    if warnings:
        lines.append(f"# {UNKNOWN}: {len(warnings)} step(s) below need an object named by hand.")
    lines.append(
        f"objects: [{', '.join(names)}]" if names else f"objects: [{UNKNOWN}]  # {UNKNOWN}: no object"
    )
    lines.append("steps:")
    lines += [f"  - {t}" for t in steps]
    return "\n".join(lines) + "\n", warnings


def check_steps_out(path: Path) -> None:
    """Refuse, before any work, a --steps-out the script cannot be written to (exit 2)."""
    import os

    from kb.errors import InputError

    if path.suffix.lower() not in (".yaml", ".yml"):
        raise InputError(f"cannot write the steps to {path}: use a .yaml file name", None, "D020")
    if path.is_dir():
        raise InputError(f"cannot write the steps to {path}: it is a directory", "name a file", "D020")
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise InputError(f"cannot write {path}: folder {folder} does not exist", "create it first", "D020")
    if not os.access(folder, os.W_OK | os.X_OK) or (path.exists() and not os.access(path, os.W_OK)):
        raise InputError(
            f"cannot write {path}: permission denied", "choose a folder you can write to", "D020"
        )
