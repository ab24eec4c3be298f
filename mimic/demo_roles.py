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
