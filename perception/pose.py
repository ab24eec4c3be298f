"""Mask -> pose, as the paper does it: the mask's mean pixel and its main axis by PCA, then through
the calibration onto the table, corrected for the object's height.

Angles in the image are OpenCV's: measured from the image's horizontal axis (u, to the right)
towards v (down), i.e. atan2(dv, du). Every angle of an axis is wrapped to (-pi/2, pi/2]: an axis
has no head. The camera sees an object's top and upper sides, not its footprint, so the mask's
centre lies on the ray through a point at some effective height above the footprint's centre;
`to_table` intersects that ray with the plane at `height_factor * height`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from perception.calibration import Calibration

MID_HEIGHT = 0.5  # the geometric default: a convex solid's silhouette is centred near mid-height
MIN_AXIS_RATIO = 1.0 + 1e-9  # eigenvalue ratio below which a mask has no main axis at all


@dataclass(frozen=True)
class PixelPose:
    """A mask's centre (u, v) in pixels and its main axis angle in the image (rad), None: no axis."""

    u: float
    v: float
    theta: float | None
    pixels: int


@dataclass(frozen=True)
class TablePose:
    """An object's footprint centre (x, y in m) and long-axis yaw (rad) in the robot's base frame."""

    x: float
    y: float
    theta: float | None


def wrap_axis(angle: float) -> float:
    """An axis angle in (-pi/2, pi/2]."""
    a = math.fmod(angle, math.pi)
    if a > math.pi / 2:
        a -= math.pi
    elif a <= -math.pi / 2:
        a += math.pi
    return a


def mask_pose(mask: np.ndarray, has_axis: bool = True) -> PixelPose | None:
    """The mean pixel and the PCA main axis of a boolean mask (None for an empty mask).

    `has_axis` False (round or square footprints, the caller knows which) gives theta None.
    """
    vs, us = np.nonzero(mask)
    if us.size == 0:
        return None
    u, v = float(us.mean()), float(vs.mean())
    theta = principal_angle(us, vs) if has_axis else None
    return PixelPose(u, v, theta, int(us.size))


def principal_angle(us: np.ndarray, vs: np.ndarray) -> float | None:
    """The direction of largest variance of points (u, v) against the u axis, by PCA (OpenCV)."""
    import cv2

    if us.size < 3:
        return None
    data = np.column_stack([us, vs]).astype(np.float64)
    _, vectors, values = cv2.PCACompute2(data, mean=None)  # type: ignore[call-overload]
    if values[0, 0] <= 0 or values[0, 0] <= MIN_AXIS_RATIO * values[1, 0]:
        return None
    du, dv = float(vectors[0, 0]), float(vectors[0, 1])
    return wrap_axis(math.atan2(dv, du))


def wrap_quarter(angle: float) -> float:
    """A square's side angle in (-pi/4, pi/4]: its four sides are alike."""
    a = math.fmod(angle, math.pi / 2)
    if a > math.pi / 4:
        a -= math.pi / 2
    elif a <= -math.pi / 4:
        a += math.pi / 2
    return a


def side_angle(mask: np.ndarray) -> float | None:
    """The sides' angle in the image of a square footprint's outline (its smallest rotated
    rectangle, OpenCV), in (-pi/4, pi/4]; None for too small a mask. A square has no main axis, but
    the fingers close across two of its faces and it is laid square in a box."""
    import cv2

    vs, us = np.nonzero(mask)
    if us.size < 10:
        return None
    (_, _), (_, _), degrees = cv2.minAreaRect(np.stack([us, vs], 1).astype(np.float32))
    return wrap_quarter(math.radians(float(degrees)))


def to_table(
    pose: PixelPose, cal: Calibration, height: float, height_factor: float = MID_HEIGHT
) -> TablePose:
    """The footprint centre and yaw in the base frame of an object `height` m tall seen as `pose`."""
    z = height_factor * height
    x, y = cal.to_plane(pose.u, pose.v, z)
    theta = None if pose.theta is None else table_angle(pose.u, pose.v, pose.theta, cal, z)
    return TablePose(float(x), float(y), theta)


def table_angle(u: float, v: float, angle: float, cal: Calibration, z: float) -> float:
    """An axis through pixel (u, v) at image angle `angle`, as a yaw on the plane at height z."""
    step = 10.0  # px along the axis; both ends on the same plane, so the plane's scale cancels
    x, y = cal.to_plane(u, v, z)
    x2, y2 = cal.to_plane(u + step * math.cos(angle), v + step * math.sin(angle), z)
    return wrap_axis(math.atan2(float(y2 - y), float(x2 - x)))


def fit_height_factor(
    pixels: Sequence[tuple[float, float]],
    truths: Sequence[tuple[float, float]],
    heights: Sequence[float],
    cals: Calibration | Sequence[Calibration],
) -> float | None:
    """The factor k (least squares) that best maps mask centres to true footprint centres.

    The point where pixel i's ray meets the plane at height h is A_i + h * B_i (linear in h), so the
    best k over all objects is sum(H_i B_i . (xy_i - A_i)) / sum(|H_i B_i|^2). Objects near the
    optical axis (B_i ~ 0) say little about k and weigh little. `cals` is one calibration or one per
    object (a jittered camera per image). None when nothing constrains k.
    """
    if not pixels:
        return None
    per = list(cals) if isinstance(cals, Sequence) else [cals] * len(pixels)
    num = den = 0.0
    for (u, v), xy, h, cal in zip(pixels, truths, heights, per, strict=True):
        a = cal.to_plane(u, v, 0.0)
        hb = float(h) * (cal.to_plane(u, v, 1.0) - a)  # per metre of height, times the height
        num += float(hb @ (np.asarray(xy, float) - a))
        den += float(hb @ hb)
    return num / den if den > 1e-12 else None


def axis_error(a: float, b: float) -> float:
    """The angle between two axes (rad, in [0, pi/2]): errors are taken mod pi."""
    d = abs(wrap_axis(a - b))
    return min(d, math.pi - d)
