"""`mimic calibrate`: where a real camera stands above the table, as a calibration file `mimic sense` reads.

Three commands over `perception.calibration`:
- `points MEASURED.yaml -o camera.yaml`: a calibration file without `pose`, with four or more table
  points measured in the image (pixel and base-frame x, y); OpenCV's planar PnP solves the pose.
- `board IMAGE --intrinsics fx,fy,cx,cy -o camera.yaml`: one image of a ChArUco board lying on the
  table at a known origin and yaw.
- `check camera.yaml`: load a calibration, recheck its points and print where the camera is.
Every written file is rechecked on load, so what `check` accepts `mimic sense --calibration` accepts.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import typer

from mimic.output import emit_json, message

app = typer.Typer(
    help="Calibrate a camera: its pose above the table in the robot's base frame.", no_args_is_help=True
)
OUTPUT = typer.Option(..., "-o", "--output", help="Calibration file to write (.yaml).")
MEASURED = typer.Argument(..., help="Measurements YAML: a calibration file without pose, with points.")
BOARD_IMAGE = typer.Argument(..., help="A camera image (PNG or JPEG) of a ChArUco board on the table.")
CALIBRATION = typer.Argument(..., help="A calibration YAML file.")
JSON = typer.Option(False, "--json", help="Print one JSON document on stdout.")


def register(app_root: typer.Typer) -> None:
    app_root.add_typer(app, name="calibrate")


def summary(cal: Any, written: Path | None = None) -> dict[str, Any]:
    """What a person checks: where the camera is, where it looks, how well its points fit."""
    errors = cal.reprojection_errors_mm()
    view = cal.R[:, 2]
    return {
        "camera": cal.camera,
        "file": None if written is None else str(written),
        "width": cal.width,
        "height": cal.height,
        "position": [round(float(v), 5) for v in cal.position],
        "view_direction": [round(float(v), 5) for v in view],
        "tilt_deg": round(math.degrees(math.acos(max(-1.0, min(1.0, -float(view[2]))))), 3),
        "points": int(errors.size),
        "error_mm": None
        if not errors.size
        else {"mean": round(float(errors.mean()), 3), "max": round(float(errors.max()), 3)},
        "max_error_mm": cal.max_error_mm,
    }


def _report(doc: dict[str, Any], as_json: bool) -> None:
    if as_json:
        emit_json(doc)
        return
    x, y, z = doc["position"]
    head = f"{doc['camera']}: {doc['width']}x{doc['height']} at ({x:.3f}, {y:+.3f}, {z:.3f}) m"
    message(f"{head}, {doc['tilt_deg']:.1f} deg off straight down")
    if doc["error_mm"]:
        e = doc["error_mm"]
        fit = f"reprojection error {e['mean']:.2f} mm mean, {e['max']:.2f} mm max"
        message(f"{doc['points']} table points: {fit}")
    if doc["file"]:
        message(f"wrote {doc['file']}")


def _check_output(path: Path) -> None:
    from perception.errors import PerceptionInputError

    if path.suffix.lower() not in (".yaml", ".yml"):
        raise PerceptionInputError(f"{path} must end in .yaml", "name it like camera.yaml", "C030", str(path))
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise PerceptionInputError(f"folder {folder} does not exist", "create it first", "C030", str(path))


def _pair(text: str, what: str, n: int, sep: str = ",") -> tuple[float, ...]:
    from perception.errors import PerceptionInputError

    parts = text.split(sep)
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        values = ()
    if len(values) != n or not all(math.isfinite(v) for v in values):
        raise PerceptionInputError(
            f"{what} must be {n} numbers separated by {sep!r}, got {text!r}",
            None,
            "C031",
            what,
        )
    return values


@app.command("points")
def points_cmd(
    measured: Path = MEASURED,
    output: Path = OUTPUT,
    as_json: bool = JSON,
) -> None:
    """Solve the camera's pose from four or more measured table points."""
    from perception.calibration import calibrate_measurements, load_measurements, write_calibration

    _check_output(output)
    cal = calibrate_measurements(load_measurements(measured))
    write_calibration(output, cal)
    _report(summary(cal, output), as_json)


@app.command("board")
def board_cmd(
    image: Path = BOARD_IMAGE,
    intrinsics: str = typer.Option(..., "--intrinsics", help="fx,fy,cx,cy (pixels)."),
    output: Path = OUTPUT,
    squares: str = typer.Option("7x5", "--squares", help="Board squares, columns x rows."),
    square_mm: float = typer.Option(60.0, "--square-mm", help="Side of one chessboard square (mm)."),
    marker_mm: float = typer.Option(45.0, "--marker-mm", help="Side of one ArUco marker (mm)."),
    dictionary: str = typer.Option("DICT_4X4_50", "--dictionary", help="OpenCV ArUco dictionary."),
    origin: str = typer.Option(
        "0.29,0.15", "--origin", help="x,y of the board's origin corner (m, base frame)."
    ),
    yaw_deg: float = typer.Option(0.0, "--yaw", help="The board's x axis from the base x axis (degrees)."),
    table_z: float = typer.Option(0.0, "--table-z", help="Height of the table top in the base frame (m)."),
    camera: str = typer.Option("camera", "--camera", help="The camera's name in the file."),
    as_json: bool = JSON,
) -> None:
    """Solve the camera's pose from one image of a ChArUco board lying on the table."""
    from mimic.sense import read_image
    from perception.calibration import BoardSpec, calibrate_from_board, write_calibration
    from perception.errors import PerceptionInputError

    _check_output(output)
    fx, fy, cx, cy = _pair(intrinsics, "--intrinsics", 4)
    cols_rows = _pair(squares, "--squares", 2, "x")
    ox, oy = _pair(origin, "--origin", 2)
    if fx <= 0 or fy <= 0 or min(cols_rows) < 2 or any(c != int(c) for c in cols_rows):
        raise PerceptionInputError(
            "fx, fy must be positive and the board at least 2x2 whole squares",
            None,
            "C031",
            "--intrinsics/--squares",
        )
    if not 0 < marker_mm < square_mm:
        raise PerceptionInputError(
            f"--marker-mm {marker_mm:g} must be positive and smaller than --square-mm {square_mm:g}",
            None,
            "C031",
            "--marker-mm",
        )
    spec = BoardSpec(
        int(cols_rows[0]),
        int(cols_rows[1]),
        square_mm / 1000.0,
        marker_mm / 1000.0,
        dictionary,
        (ox, oy),
        math.radians(yaw_deg),
    )
    cal = calibrate_from_board(
        read_image(image), spec, (fx, fy, cx, cy), table_z=table_z, camera=camera, where=str(image)
    )
    write_calibration(output, cal)
    _report(summary(cal, output), as_json)


@app.command("check")
def check_cmd(
    calibration: Path = CALIBRATION,
    as_json: bool = JSON,
) -> None:
    """Load a calibration, recheck its measured points, print where the camera stands."""
    from perception.calibration import load_calibration

    _report(summary(load_calibration(calibration)), as_json)
