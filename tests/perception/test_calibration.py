"""Camera calibration: the YAML file, measured table points, a ChArUco board image."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from perception.calibration import (
    BoardSpec,
    Calibration,
    CalibrationError,
    TablePoint,
    calibrate_from_board,
    calibrate_from_points,
    calibration_to_text,
    parse_calibration,
)
from perception.errors import PerceptionInputError

TOP = Calibration.from_camera((0.5, 0.0, 1.0), (0.5, 0.0, 0.0), (1.0, 0.0, 0.0), 56.0, 600, 600, "top")
INTRINSICS = (TOP.fx, TOP.fy, TOP.cx, TOP.cy)
GOOD = calibration_to_text(TOP)


def measured(xy: list[tuple[float, float]], noise_px: float = 0.0, seed: int = 0) -> list[TablePoint]:
    rng = np.random.default_rng(seed)
    out = []
    for x, y in xy:
        u, v = TOP.project([x, y, 0.0]) + rng.normal(0, noise_px, 2)
        out.append(TablePoint((float(u), float(v)), (x, y)))
    return out


SPREAD = [(0.3, -0.25), (0.7, -0.25), (0.7, 0.25), (0.3, 0.25), (0.5, 0.0), (0.6, 0.1)]


def test_round_trip_of_the_yaml_file() -> None:
    cal = parse_calibration(GOOD, "top.yaml")
    assert (cal.width, cal.height, cal.camera, cal.rotation) == (
        TOP.width,
        TOP.height,
        TOP.camera,
        TOP.rotation,
    )
    assert np.allclose([cal.fx, cal.fy, cal.cx, cal.cy], [TOP.fx, TOP.fy, TOP.cx, TOP.cy], atol=1e-5)
    u, v = cal.project([0.61, -0.2, 0.0])
    assert np.allclose(cal.to_plane(u, v, 0.0), [0.61, -0.2])


def test_pixel_ray_meets_planes_at_height() -> None:
    u, v = TOP.project([0.65, 0.22, 0.12])
    assert np.allclose(TOP.to_plane(u, v, 0.12), [0.65, 0.22])


@pytest.mark.parametrize(
    ("text", "line", "words"),
    [
        (GOOD.replace("width: 600", "width: -3"), 3, "width must be a positive"),
        (GOOD.replace("camera: top", "camera: top\nlens: wide"), 3, "unknown key 'lens'"),
        (GOOD.replace("fx: 564.21794", "fx: wide"), 5, "intrinsics.fx must be a finite number"),
        (GOOD.replace("- [0.0, 0.0, -1.0]", "- [0.0, 0.0, 1.0]"), 8, "not a rotation"),
        ("width: [600\n", 2, "not valid YAML"),
    ],
)
def test_bad_files_name_the_line(text: str, line: int, words: str) -> None:
    with pytest.raises(PerceptionInputError) as info:
        parse_calibration(text, "cam.yaml")
    err = info.value
    assert err.exit_code == 2
    assert words in err.message
    assert err.where is not None and err.where.startswith(f"cam.yaml:{line}")


def test_missing_keys_and_a_camera_below_the_table() -> None:
    with pytest.raises(PerceptionInputError, match="missing key 'pose'"):
        parse_calibration("width: 600\nheight: 600\nintrinsics: {fx: 1, fy: 1, cx: 0, cy: 0}\n", "c.yaml")
    with pytest.raises(PerceptionInputError, match="does not look down"):
        parse_calibration(GOOD.replace("position: [0.5, 0.0, 1.0]", "position: [0.5, 0.0, -1.0]"), "c.yaml")


def test_calibration_from_points_recovers_the_pose() -> None:
    cal = calibrate_from_points(measured(SPREAD, noise_px=0.3), INTRINSICS, 600, 600)
    assert np.allclose(cal.position, TOP.position, atol=0.01)
    assert np.allclose(cal.R, TOP.R, atol=0.01)
    assert cal.reprojection_errors_mm().max() < 2.0
    again = parse_calibration(calibration_to_text(cal), "c.yaml")  # the points are rechecked on load
    assert len(again.points) == len(SPREAD)


def test_too_few_points_are_refused() -> None:
    with pytest.raises(CalibrationError, match="needs at least 4") as info:
        calibrate_from_points(measured(SPREAD[:3]), INTRINSICS, 600, 600)
    assert info.value.exit_code == 2


def test_collinear_points_are_refused() -> None:
    line = [(0.3 + 0.1 * i, -0.2 + 0.1 * i) for i in range(5)]
    with pytest.raises(CalibrationError, match="collinear"):
        calibrate_from_points(measured(line), INTRINSICS, 600, 600)


def test_too_much_reprojection_error_is_refused_in_mm() -> None:
    points = measured(SPREAD)
    u, v = points[2].pixel
    points[2] = TablePoint((u + 25.0, v), points[2].table)  # 25 px ~ 44 mm off on the table
    with pytest.raises(CalibrationError, match=r"reprojection error \d+\.\d mm at point \d") as info:
        calibrate_from_points(points, INTRINSICS, 600, 600, max_error_mm=5.0)
    assert "above the limit of 5 mm" in info.value.message


def test_a_file_whose_points_miss_is_refused_on_load() -> None:
    cal = calibrate_from_points(measured(SPREAD), INTRINSICS, 600, 600)
    text = calibration_to_text(cal)
    x0 = f"table: [{SPREAD[1][0]}, {SPREAD[1][1]}]"
    assert x0 in text
    bad = text.replace(x0, "table: [0.75, -0.25]")
    with pytest.raises(PerceptionInputError, match=r"reprojection error .* mm at point 2") as info:
        parse_calibration(bad, "c.yaml")
    assert info.value.where is not None and info.value.where.startswith("c.yaml:")


def board_image(spec: BoardSpec, cal: Calibration) -> np.ndarray:
    """A camera image of the board lying on the table (a homography warp of OpenCV's drawing)."""
    board = spec.board()
    ppsq = 80
    w, h = spec.squares_x * ppsq, spec.squares_y * ppsq
    drawing = board.generateImage((w, h), marginSize=0)
    corners_board = np.array(
        [
            [0, 0, 0],
            [spec.squares_x * spec.square_m, 0, 0],
            [spec.squares_x * spec.square_m, spec.squares_y * spec.square_m, 0],
            [0, spec.squares_y * spec.square_m, 0],
        ],
        float,
    )
    image_pts = cal.project(spec.to_base(corners_board)).astype(np.float32)
    drawing_pts = np.array([[0, 0], [w, 0], [w, h], [0, h]], np.float32) - 0.5
    homography = cv2.getPerspectiveTransform(drawing_pts, image_pts)
    out = cv2.warpPerspective(
        drawing, homography, (cal.width, cal.height), flags=cv2.INTER_LINEAR, borderValue=170
    )
    return cv2.cvtColor(out, cv2.COLOR_GRAY2RGB)


def test_charuco_board_calibration() -> None:
    spec = BoardSpec(origin=(0.33, -0.12), yaw=math.radians(10))
    image = board_image(spec, TOP)
    cal = calibrate_from_board(image, spec, INTRINSICS)
    assert np.allclose(cal.position, TOP.position, atol=0.01)
    assert np.allclose(cal.R, TOP.R, atol=0.01)
    u, v = TOP.project([0.62, 0.21, 0.0])
    probe = cal.to_plane(u, v, 0.0)
    assert np.linalg.norm(probe - [0.62, 0.21]) < 0.003


def test_no_board_in_the_image() -> None:
    with pytest.raises(CalibrationError, match="ChArUco corner"):
        calibrate_from_board(np.full((600, 600, 3), 128, np.uint8), BoardSpec(), INTRINSICS)


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("a: &x [1, 2]\nb: *x\n", "anchors and aliases"),
        ("a: " + "[" * 50 + "]" * 50 + "\n", "nests deeper"),
        ("#" + "x" * 1_000_001 + "\n", "at most"),
    ],
)
def test_a_hostile_calibration_is_refused_before_it_is_built(text: str, words: str) -> None:
    from perception.calibration import parse_calibration
    from perception.errors import PerceptionInputError

    with pytest.raises(PerceptionInputError) as err:
        parse_calibration(text, "cam.yaml")
    assert words in err.value.message and err.value.exit_code == 2
    assert str(err.value.where).startswith("cam.yaml")
