"""`mimic calibrate points|board|check` as a person calibrating a real camera meets it."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tests" / "perception"))
from test_calibration import SPREAD, TOP, board_image, measured  # noqa: E402

from perception.calibration import BoardSpec, load_calibration  # noqa: E402


def mimic(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "mimic", *args], capture_output=True, text=True, timeout=120, cwd=REPO
    )


def measurements_text(noise_px: float = 0.3) -> str:
    lines = [
        "camera: realsense",
        "width: 600",
        "height: 600",
        f"intrinsics: {{fx: {TOP.fx}, fy: {TOP.fy}, cx: {TOP.cx}, cy: {TOP.cy}}}",
        "table_z: 0.0",
        "points:",
    ]
    for p in measured(SPREAD, noise_px=noise_px):
        u, v = p.pixel
        lines.append(f"  - {{pixel: [{u:.2f}, {v:.2f}], table: [{p.table[0]}, {p.table[1]}]}}")
    return "\n".join(lines) + "\n"


def test_points_solve_the_pose_and_sense_reads_the_file(tmp_path: Path) -> None:
    src = tmp_path / "measured.yaml"
    src.write_text(measurements_text())
    out = tmp_path / "camera.yaml"
    r = mimic("calibrate", "points", str(src), "-o", str(out), "--json")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["camera"] == "realsense" and doc["points"] == 6
    assert np.allclose(doc["position"], TOP.position, atol=0.01)
    assert doc["error_mm"]["max"] < 2.0
    cal = load_calibration(out)  # the written file loads and rechecks its points
    assert np.allclose(cal.R, TOP.R, atol=0.01)
    check = mimic("calibrate", "check", str(out))
    assert check.returncode == 0 and "reprojection error" in check.stderr


def test_board_image_calibrates(tmp_path: Path) -> None:
    spec = BoardSpec(origin=(0.33, -0.12), yaw=math.radians(10))
    image = tmp_path / "board.png"
    cv2.imwrite(str(image), board_image(spec, TOP)[:, :, ::-1])
    out = tmp_path / "camera.yaml"
    r = mimic(
        "calibrate", "board", str(image), "--intrinsics", f"{TOP.fx},{TOP.fy},{TOP.cx},{TOP.cy}",
        "--origin", "0.33,-0.12", "--yaw", "10", "-o", str(out), "--json",
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert np.allclose(json.loads(r.stdout)["position"], TOP.position, atol=0.01)
    assert load_calibration(out).camera == "camera"


def test_bad_measurements_name_the_line_and_write_nothing(tmp_path: Path) -> None:
    out = tmp_path / "camera.yaml"
    cases = {
        "pose": measurements_text() + "pose: {position: [0, 0, 1], rotation: [[1,0,0],[0,1,0],[0,0,1]]}\n",
        "points": "\n".join(measurements_text().splitlines()[:5]) + "\n",
        "mislabelled": measurements_text().replace("table: [0.3, -0.25]", "table: [0.9, 0.4]"),
        "mismeasured": measurements_text().replace("table: [0.3, -0.25]", "table: [0.33, -0.25]"),
    }
    words = {
        "pose": "has no pose",
        "points": "missing key 'points'",
        "mislabelled": "points are mislabelled",
        "mismeasured": "reprojection error",
    }
    for name, text in cases.items():
        src = tmp_path / f"{name}.yaml"
        src.write_text(text)
        r = mimic("calibrate", "points", str(src), "-o", str(out))
        assert r.returncode == 2, (name, r.stderr)
        assert words[name] in r.stderr and str(src) in r.stderr, (name, r.stderr)
        assert not out.exists()


def test_bad_options_exit_2(tmp_path: Path) -> None:
    image = tmp_path / "grey.png"
    cv2.imwrite(str(image), np.full((600, 600, 3), 128, np.uint8))
    good = f"{TOP.fx},{TOP.fy},{TOP.cx},{TOP.cy}"
    for args, words in (
        (("--intrinsics", "564,564,300"), "--intrinsics must be 4 numbers"),
        (("--intrinsics", good, "--marker-mm", "70"), "smaller than --square-mm"),
        (("--intrinsics", good), "ChArUco corner"),
    ):
        r = mimic("calibrate", "board", str(image), *args, "-o", str(tmp_path / "c.yaml"))
        assert r.returncode == 2 and words in r.stderr, (args, r.stderr)
    r = mimic("calibrate", "points", str(tmp_path / "none.yaml"), "-o", str(tmp_path / "c.txt"))
    assert r.returncode == 2 and "must end in .yaml" in r.stderr
    assert not list(tmp_path.glob("c.*"))
