"""Mask -> pose: the PCA axis on drawn masks, the (-pi/2, pi/2] wrap, perspective correction."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from perception.calibration import Calibration
from perception.pose import axis_error, fit_height_factor, mask_pose, to_table, wrap_axis

TOP = Calibration.from_camera((0.5, 0.0, 1.0), (0.5, 0.0, 0.0), (1.0, 0.0, 0.0), 56.0, 600, 600, "top")


def rectangle(
    angle: float, centre: tuple[float, float] = (300.0, 300.0), size: tuple[float, float] = (160, 40)
) -> np.ndarray:
    """A filled rectangle whose long side is at `angle` from the image's u axis (towards v)."""
    box = cv2.boxPoints((centre, size, math.degrees(angle)))
    mask = np.zeros((600, 600), np.uint8)
    cv2.fillConvexPoly(mask, np.round(box).astype(np.int32), 1)
    return mask.astype(bool)


@pytest.mark.parametrize("deg", [0, 15, 30, 45, 60, 89, 90, -30, -60, -89])
def test_pca_angle_of_a_rectangle(deg: float) -> None:
    pose = mask_pose(rectangle(math.radians(deg)))
    assert pose is not None and pose.theta is not None
    assert -math.pi / 2 < pose.theta <= math.pi / 2
    assert math.degrees(axis_error(pose.theta, math.radians(deg))) < 0.5


def test_centre_is_the_mask_mean() -> None:
    pose = mask_pose(rectangle(0.3, centre=(200.0, 410.0)))
    assert pose is not None
    assert pose.u == pytest.approx(200.0, abs=0.6) and pose.v == pytest.approx(410.0, abs=0.6)


def test_wrap_axis_range() -> None:
    assert wrap_axis(math.pi / 2) == pytest.approx(math.pi / 2)
    assert wrap_axis(-math.pi / 2) == pytest.approx(math.pi / 2)
    assert wrap_axis(math.pi) == pytest.approx(0.0, abs=1e-12)
    assert wrap_axis(3 * math.pi / 4) == pytest.approx(-math.pi / 4)
    for a in np.linspace(-7, 7, 57):
        w = wrap_axis(float(a))
        assert -math.pi / 2 < w <= math.pi / 2
        assert math.isclose(math.cos(2 * w), math.cos(2 * a), abs_tol=1e-9)


def test_no_axis_for_round_classes_and_empty_masks() -> None:
    disc = np.zeros((100, 100), np.uint8)
    cv2.circle(disc, (50, 50), 20, 1, -1)
    pose = mask_pose(disc.astype(bool), has_axis=False)
    assert pose is not None and pose.theta is None
    assert mask_pose(np.zeros((10, 10), bool)) is None


def test_image_axis_to_base_frame_top_camera() -> None:
    # The top camera's image top is +x and its right is -y: an axis along u is the base y axis.
    centre = mask_pose(rectangle(0.0))
    assert centre is not None
    along_u = to_table(centre, TOP, 0.0)
    assert along_u.theta is not None and abs(abs(along_u.theta) - math.pi / 2) < 1e-6
    along_v = to_table(mask_pose(rectangle(math.pi / 2)), TOP, 0.0)  # type: ignore[arg-type]
    assert along_v.theta is not None and abs(along_v.theta) < 1e-3
    # 30 deg towards v (down = -x) from u (right = -y): yaw atan2(-cos 30, -sin 30) wrapped
    tilted = to_table(mask_pose(rectangle(math.radians(30))), TOP, 0.0)  # type: ignore[arg-type]
    want = wrap_axis(math.atan2(-math.cos(math.radians(30)), -math.sin(math.radians(30))))
    assert tilted.theta is not None and axis_error(tilted.theta, want) < 0.01


def test_perspective_correction_finds_the_footprint() -> None:
    # A point 0.2 m up at (0.7, 0.3) shows further out than its footprint; the plane at that height
    # gives the footprint back, the table plane does not (the 9 cm for a bottle's top).
    top = TOP.project([0.7, 0.3, 0.2])
    pose = mask_pose(np.zeros((1, 1), bool) | True)
    assert pose is not None
    from perception.pose import PixelPose

    seen = PixelPose(float(top[0]), float(top[1]), None, 1)
    right = to_table(seen, TOP, 0.2, 1.0)
    assert right.x == pytest.approx(0.7, abs=1e-9) and right.y == pytest.approx(0.3, abs=1e-9)
    flat = to_table(seen, TOP, 0.2, 0.0)
    assert math.hypot(flat.x - 0.7, flat.y - 0.3) > 0.08


def test_height_factor_fit_recovers_a_known_factor() -> None:
    rng = np.random.default_rng(0)
    pixels, truths, heights = [], [], []
    for _ in range(40):
        x, y, h = rng.uniform(0.3, 0.7), rng.uniform(-0.3, 0.3), rng.uniform(0.03, 0.2)
        u, v = TOP.project([x, y, 0.6 * h])
        pixels.append((float(u), float(v)))
        truths.append((x, y))
        heights.append(h)
    k = fit_height_factor(pixels, truths, heights, TOP)
    assert k == pytest.approx(0.6, abs=1e-6)
    assert fit_height_factor([], [], [], TOP) is None


def test_a_square_has_no_main_axis_but_its_sides_have_an_angle() -> None:
    from perception.pose import side_angle, wrap_quarter

    for degrees in (0.0, 20.0, 32.0, 44.0, 60.0, -70.0):
        mask = np.zeros((120, 120), np.uint8)
        box = cv2.boxPoints(((60.0, 60.0), (40.0, 40.0), degrees)).astype(np.int32)
        cv2.fillPoly(mask, [box], 1)
        angle = side_angle(mask > 0)
        assert angle is not None and -math.pi / 4 < angle <= math.pi / 4
        assert abs(wrap_quarter(angle - math.radians(degrees))) < math.radians(2.0)
    assert side_angle(np.zeros((10, 10), bool)) is None
    assert wrap_quarter(math.radians(50)) == pytest.approx(math.radians(-40))
