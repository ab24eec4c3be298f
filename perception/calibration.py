"""Camera calibration: where a pixel lies on the table, in the robot's base frame.

A calibration file is YAML (OpenCV conventions: camera x right, y down, z forward):

```yaml
camera: top
width: 600
height: 600
intrinsics: {fx: 564.2, fy: 564.2, cx: 300.0, cy: 300.0}
pose:                      # the camera frame in the base frame
  position: [0.5, 0.0, 1.0]
  rotation: [[0, -1, 0], [-1, 0, 0], [0, 0, -1]]   # rows; columns are the camera axes in the base frame
table_z: 0.0
points:                    # optional: measured table points, rechecked on load
  - {pixel: [120.5, 88.0], table: [0.62, 0.15]}
max_error_mm: 5.0          # optional: the largest reprojection error accepted on load
```

Three ways to get one: `Calibration.from_camera` (a known pose, e.g. the simulator's camera),
`calibrate_from_points` (four or more measured table points: a homography checks them, the pose
follows from it and the intrinsics) and `calibrate_from_board` (a ChArUco board lying on the table).
A measurements file (`load_measurements`) is a calibration file without `pose`, with `points`: what
`mimic calibrate points` solves. `mimic calibrate board` and `mimic calibrate check` are the others.
Every problem with a file is a PerceptionInputError naming `file:line` (exit 2).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from perception.errors import PerceptionInputError

MAX_ERROR_MM = 5.0  # default: a calibration whose measured points miss by more is refused
MIN_POINTS = 4
_KEYS = {"camera", "width", "height", "intrinsics", "pose", "table_z", "points", "max_error_mm"}
_REQUIRED = ("width", "height", "intrinsics", "pose")


@dataclass(frozen=True)
class TablePoint:
    """A measured correspondence: where a table point (x, y in m, base frame) shows in the image."""

    pixel: tuple[float, float]
    table: tuple[float, float]


@dataclass(frozen=True)
class Calibration:
    """A pinhole camera (no lens distortion) and its pose in the robot's base frame."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    position: tuple[float, float, float]
    rotation: tuple[tuple[float, float, float], ...]  # 3x3, camera axes as columns, in the base frame
    table_z: float = 0.0
    camera: str = "camera"
    points: tuple[TablePoint, ...] = field(default=(), compare=False)
    max_error_mm: float = MAX_ERROR_MM

    @property
    def K(self) -> np.ndarray:  # noqa: N802 - the usual name of the camera matrix
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    @property
    def R(self) -> np.ndarray:  # noqa: N802
        return np.array(self.rotation, dtype=float)

    @property
    def C(self) -> np.ndarray:  # noqa: N802 - the camera centre in the base frame
        return np.array(self.position, dtype=float)

    @property
    def pixels_per_metre(self) -> float:
        """Image scale at the table top below the camera (a rough figure for sizes, not for poses)."""
        return self.fx / max(1e-6, self.position[2] - self.table_z)

    def ray(self, u: float | np.ndarray, v: float | np.ndarray) -> np.ndarray:
        """Directions (base frame, not normalised) of the rays through pixels (u, v); shape (..., 3)."""
        d = np.stack(
            [
                (np.asarray(u, float) - self.cx) / self.fx,
                (np.asarray(v, float) - self.cy) / self.fy,
                np.ones(np.shape(u)),
            ],
            axis=-1,
        )
        return d @ self.R.T

    def to_plane(self, u: float | np.ndarray, v: float | np.ndarray, z: float | np.ndarray) -> np.ndarray:
        """Where the rays through (u, v) meet the horizontal plane at height z above the table: (..., 2)."""
        d = self.ray(u, v)
        t = (self.table_z + np.asarray(z, float) - self.C[2]) / d[..., 2]
        return self.C[:2] + t[..., None] * d[..., :2]

    def project(self, xyz: Sequence[float] | np.ndarray) -> np.ndarray:
        """Pixels (u, v) of base-frame points (..., 3)."""
        p = (np.asarray(xyz, float) - self.C) @ self.R  # into the camera frame
        return np.stack(
            [self.cx + self.fx * p[..., 0] / p[..., 2], self.cy + self.fy * p[..., 1] / p[..., 2]], -1
        )

    def reprojection_errors_mm(self, points: Sequence[TablePoint] | None = None) -> np.ndarray:
        """Distance (mm) on the table between each measured point and where its pixel's ray lands."""
        pts = self.points if points is None else points
        if not pts:
            return np.zeros(0)
        px = np.array([p.pixel for p in pts], float)
        xy = np.array([p.table for p in pts], float)
        return 1000.0 * np.linalg.norm(self.to_plane(px[:, 0], px[:, 1], 0.0) - xy, axis=1)

    @classmethod
    def from_camera(
        cls,
        eye: Sequence[float],
        target: Sequence[float],
        up: Sequence[float],
        fov_deg: float,
        width: int,
        height: int,
        camera: str = "camera",
        principal_offset: tuple[float, float] = (0.0, 0.0),
    ) -> Calibration:
        """A look-at camera (vertical field of view, square pixels, centred principal point).

        OpenCV's pixel convention: pixel (0, 0)'s centre is at (0, 0), so a centred principal point
        is ((width - 1) / 2, (height - 1) / 2), and a mask's mean pixel index goes straight in.
        `principal_offset` (px) moves it, for a renderer whose raster is shifted.
        """
        eye_, target_, up_ = (np.asarray(a, float) for a in (eye, target, up))
        z = target_ - eye_
        z /= np.linalg.norm(z)
        x = np.cross(z, up_)  # image right = forward x up (up is image top, so -y)
        x /= np.linalg.norm(x)
        y = np.cross(z, x)
        f = (height / 2) / math.tan(math.radians(fov_deg) / 2)
        rot = np.stack([x, y, z], axis=1)
        cx, cy = (width - 1) / 2 + principal_offset[0], (height - 1) / 2 + principal_offset[1]
        return cls(width, height, f, f, cx, cy, _tuple3(eye_), _rows(rot), 0.0, camera)

    def to_doc(self) -> dict[str, Any]:
        doc: dict[str, Any] = {
            "camera": self.camera,
            "width": self.width,
            "height": self.height,
            "intrinsics": {k: round(float(getattr(self, k)), 6) for k in ("fx", "fy", "cx", "cy")},
            "pose": {
                "position": [round(float(v), 6) for v in self.position],
                "rotation": [[_clean(v) for v in row] for row in self.rotation],
            },
            "table_z": float(self.table_z),
        }
        if self.points:
            doc["points"] = [{"pixel": list(p.pixel), "table": list(p.table)} for p in self.points]
            doc["max_error_mm"] = float(self.max_error_mm)
        return doc


def _clean(v: float) -> float:
    r = round(float(v), 9)
    return 0.0 if r == 0 else r  # no "-0.0" in a file a person reads


def _tuple3(a: np.ndarray) -> tuple[float, float, float]:
    return (float(a[0]), float(a[1]), float(a[2]))


def _rows(m: np.ndarray) -> tuple[tuple[float, float, float], ...]:
    return tuple(_tuple3(row) for row in m)


# --- the YAML file -----------------------------------------------------------------------------


def calibration_to_text(cal: Calibration) -> str:
    import yaml

    head = "# mimic camera calibration (OpenCV camera frame: x right, y down, z forward; metres)\n"
    return head + yaml.safe_dump(cal.to_doc(), sort_keys=False, default_flow_style=None)


def write_calibration(path: Path | str, cal: Calibration) -> None:
    """Replace the file atomically."""
    from perception.files import atomic_write

    text = calibration_to_text(cal)
    atomic_write(path, lambda f: f.write(text), binary=False)


def load_calibration(path: Path | str) -> Calibration:
    """Read and check a calibration file (its measured points too, against `max_error_mm`)."""
    return parse_calibration(_read_text(Path(path)), str(path))


def load_measurements(path: Path | str) -> Measurements:
    """Read a measurements file: a calibration file's keys without `pose`, with `points`."""
    return parse_measurements(_read_text(Path(path)), str(path))


def _read_text(path: Path) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise PerceptionInputError(
            "calibration file not found", "give an existing YAML file", "C001", str(path)
        ) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise PerceptionInputError(
            f"cannot read the calibration file ({exc.__class__.__name__})",
            "it must be UTF-8 YAML",
            "C001",
            str(path),
        ) from None


MAX_TEXT = 1_000_000  # characters: a calibration is a few hundred
MAX_DEPTH = 8  # a calibration nests three levels; refuse what only a hostile file needs


def _check_bounded(text: str, where: str) -> None:
    """Refuse, before building anything, a file too large, nested too deep or using aliases."""
    import yaml

    if len(text) > MAX_TEXT:
        raise PerceptionInputError(
            f"the calibration file is {len(text):,} characters; at most {MAX_TEXT:,}",
            "a calibration is a short YAML file: see domains/cameras/top.yaml",
            "C004",
            where,
        )
    depth = 0
    for event in yaml.parse(text, Loader=yaml.SafeLoader):
        at = f"{where}:{event.start_mark.line + 1}:{event.start_mark.column + 1}"
        if isinstance(event, yaml.AliasEvent) or getattr(event, "anchor", None):
            raise PerceptionInputError(
                "anchors and aliases (&, *) are not allowed in a calibration file",
                "write the values out in full",
                "C004",
                at,
            )
        if isinstance(event, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
            depth += 1
            if depth > MAX_DEPTH:
                raise PerceptionInputError(
                    f"the calibration nests deeper than {MAX_DEPTH} levels",
                    "see domains/cameras/top.yaml for the format",
                    "C004",
                    at,
                )
        elif isinstance(event, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
            depth -= 1


def parse_calibration(text: str, where: str = "<calibration>") -> Calibration:
    return _parse(text, where, solving=False)  # type: ignore[return-value]


@dataclass(frozen=True)
class Measurements:
    """A camera still to calibrate: its intrinsics and the table points measured in its image."""

    width: int
    height: int
    intrinsics: tuple[float, float, float, float]
    table_z: float
    camera: str
    points: tuple[TablePoint, ...]
    max_error_mm: float
    where: str


def parse_measurements(text: str, where: str = "<measurements>") -> Measurements:
    """A calibration file without its `pose` (the pose is what `calibrate_from_points` solves for)."""
    return _parse(text, where, solving=True)  # type: ignore[return-value]


def calibrate_measurements(m: Measurements) -> Calibration:
    return calibrate_from_points(
        m.points,
        m.intrinsics,
        m.width,
        m.height,
        table_z=m.table_z,
        max_error_mm=m.max_error_mm,
        camera=m.camera,
        where=m.where,
    )


def _parse(text: str, where: str, *, solving: bool) -> Calibration | Measurements:
    import yaml

    try:
        _check_bounded(text, where)
        node = yaml.compose(text, Loader=yaml.SafeLoader)
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        at = f"{where}:{mark.line + 1}:{mark.column + 1}" if mark is not None else where
        problem = getattr(exc, "problem", None) or "not valid YAML"
        raise PerceptionInputError(
            f"not valid YAML: {problem}", "check the indentation and brackets", "C002", at
        ) from None
    lines = _lines(node)

    def fail(
        keys: tuple[Any, ...], msg: str, hint: str | None = None, code: str = "C003"
    ) -> PerceptionInputError:
        probe = keys
        while probe and probe not in lines:
            probe = probe[:-1]
        line = lines.get(probe)
        return PerceptionInputError(msg, hint, code, f"{where}:{line}" if line else where)

    if not isinstance(data, dict):
        raise fail(
            (),
            "a calibration file must be a mapping (width, height, intrinsics, pose)",
            "see `perception/calibration.py` or domains/cameras/top.yaml for the format",
        )
    for key in data:
        if key not in _KEYS:
            raise fail((key,), f"unknown key {key!r}", f"the keys are {', '.join(sorted(_KEYS))}")
    required = [k for k in _REQUIRED if k != "pose"] + ["points"] if solving else _REQUIRED
    for key in required:
        if key not in data:
            raise fail((), f"missing key {key!r}", "see domains/cameras/top.yaml for a complete file")
    if solving and "pose" in data:
        raise fail(
            ("pose",),
            "a measurements file has no pose: calibrating solves for it",
            "delete the pose, or use the file as a calibration directly",
        )

    def number(keys: tuple[Any, ...], value: Any, positive: bool = False) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(float(value)):
            raise fail(keys, f"{'.'.join(map(str, keys))} must be a finite number, got {value!r}")
        if positive and value <= 0:
            raise fail(keys, f"{'.'.join(map(str, keys))} must be positive, got {value!r}")
        return float(value)

    size = []
    for key in ("width", "height"):
        v = data[key]
        if isinstance(v, bool) or not isinstance(v, int) or v <= 0:
            raise fail((key,), f"{key} must be a positive whole number of pixels, got {v!r}")
        size.append(v)
    intr = data["intrinsics"]
    if not isinstance(intr, dict) or set(intr) != {"fx", "fy", "cx", "cy"}:
        raise fail(("intrinsics",), "intrinsics must be a mapping {fx, fy, cx, cy} (pixels)")
    fx, fy = (number(("intrinsics", k), intr[k], positive=True) for k in ("fx", "fy"))
    cx, cy = (number(("intrinsics", k), intr[k]) for k in ("cx", "cy"))
    table_z = number(("table_z",), data.get("table_z", 0.0))
    max_err = number(("max_error_mm",), data.get("max_error_mm", MAX_ERROR_MM), positive=True)
    points = _points(data.get("points", []), fail, number)
    camera = data.get("camera", "camera")
    if not isinstance(camera, str):
        raise fail(("camera",), f"camera must be a name, got {camera!r}")
    if solving:
        at = f"{where}:{lines[('points',)]}" if ("points",) in lines else where
        return Measurements(size[0], size[1], (fx, fy, cx, cy), table_z, camera, points, max_err, at)
    pose = data["pose"]
    if not isinstance(pose, dict) or set(pose) != {"position", "rotation"}:
        raise fail(("pose",), "pose must be a mapping {position: [x, y, z], rotation: 3x3 rows}")
    pos = pose["position"]
    if not isinstance(pos, list) or len(pos) != 3:
        raise fail(("pose", "position"), "pose.position must be [x, y, z] in metres")
    position = tuple(number(("pose", "position", i), v) for i, v in enumerate(pos))
    rot = pose["rotation"]
    if not isinstance(rot, list) or len(rot) != 3 or any(not isinstance(r, list) or len(r) != 3 for r in rot):
        raise fail(("pose", "rotation"), "pose.rotation must be 3 rows of 3 numbers")
    rotation = np.array(
        [[number(("pose", "rotation", i, j), v) for j, v in enumerate(r)] for i, r in enumerate(rot)]
    )
    ortho = float(np.abs(rotation @ rotation.T - np.eye(3)).max())
    if ortho > 1e-3 or np.linalg.det(rotation) < 0:
        raise fail(
            ("pose", "rotation"),
            f"pose.rotation is not a rotation (off orthonormal by {ortho:.3g})",
            "give the camera axes in the base frame as the columns of a proper rotation matrix",
        )
    cal = Calibration(
        size[0],
        size[1],
        fx,
        fy,
        cx,
        cy,
        (position[0], position[1], position[2]),
        _rows(rotation),
        table_z,
        camera,
        points,
        max_err,
    )
    if rotation[:, 2] @ np.array([0.0, 0.0, -1.0]) <= 0 or position[2] <= table_z:
        raise fail(
            ("pose",),
            "the camera does not look down at the table from above",
            "position z must be above table_z and the camera's z axis (third column) point down",
        )
    errors = cal.reprojection_errors_mm()
    if errors.size and errors.max() > max_err:
        worst = int(errors.argmax())
        raise fail(
            ("points", worst),
            f"reprojection error {errors.max():.1f} mm at point {worst + 1} "
            f"(mean {errors.mean():.1f} mm) is above max_error_mm {max_err:g} mm",
            "re-measure that point, or recalibrate",
            "C005",
        )
    return cal


def _points(raw: Any, fail: Any, number: Any) -> tuple[TablePoint, ...]:
    if not isinstance(raw, list):
        raise fail(("points",), "points must be a list of {pixel: [u, v], table: [x, y]}")
    out = []
    for i, entry in enumerate(raw):
        if not isinstance(entry, dict) or set(entry) != {"pixel", "table"}:
            raise fail(("points", i), f"point {i + 1} must be {{pixel: [u, v], table: [x, y]}}")
        pair = []
        for key in ("pixel", "table"):
            v = entry[key]
            if not isinstance(v, list) or len(v) != 2:
                raise fail(("points", i, key), f"point {i + 1}: {key} must be two numbers")
            pair.append((number(("points", i, key, 0), v[0]), number(("points", i, key, 1), v[1])))
        out.append(TablePoint(pair[0], pair[1]))
    return tuple(out)


def _lines(node: Any, keys: tuple[Any, ...] = ()) -> dict[tuple[Any, ...], int]:
    """1-based line of every value in a composed YAML node tree, by key path."""
    import yaml

    out = {keys: node.start_mark.line + 1}
    if isinstance(node, yaml.MappingNode):
        for k, v in node.value:
            out.update(_lines(v, (*keys, k.value)))
            out[(*keys, k.value)] = k.start_mark.line + 1
    elif isinstance(node, yaml.SequenceNode):
        for i, v in enumerate(node.value):
            out.update(_lines(v, (*keys, i)))
    return out


# --- calibrating a real camera -------------------------------------------------------------------


class CalibrationError(PerceptionInputError):
    """The measurements cannot give a calibration (too few, collinear, too inaccurate)."""


def calibrate_from_points(
    points: Sequence[TablePoint],
    intrinsics: tuple[float, float, float, float],
    width: int,
    height: int,
    *,
    table_z: float = 0.0,
    max_error_mm: float = MAX_ERROR_MM,
    camera: str = "camera",
    where: str | None = None,
) -> Calibration:
    """The camera's pose from >= 4 measured table points and its intrinsics (fx, fy, cx, cy).

    A homography (cv2.findHomography) first checks the points: too few, collinear or inconsistent
    ones are refused; the pose comes from OpenCV's planar PnP (IPPE, then Levenberg-Marquardt).
    """
    import cv2

    if len(points) < MIN_POINTS:
        raise CalibrationError(
            f"{len(points)} table point(s) given; a calibration needs at least {MIN_POINTS}",
            "measure four or more points spread over the table, not all on one line",
            "C010",
            where,
        )
    px = np.array([p.pixel for p in points], np.float64)
    xy = np.array([p.table for p in points], np.float64)
    for name, arr, unit in (("table", xy, 0.01), ("pixel", px, 5.0)):
        centred = arr - arr.mean(axis=0)
        sv = np.linalg.svd(centred, compute_uv=False)
        if sv[1] < unit * math.sqrt(len(arr)):
            raise CalibrationError(
                f"the {name} points are (nearly) collinear: they cannot fix a plane's mapping",
                "add points off the line, spread over the work area",
                "C011",
                where,
            )
    homography, _ = cv2.findHomography(px, xy, 0)
    if homography is None:
        raise CalibrationError(
            "OpenCV found no homography for these points", "check the measurements", "C011", where
        )
    fx, fy, cx, cy = intrinsics
    K = np.array([[fx, 0, cx], [0, fy, cy], [0, 0, 1]], float)  # noqa: N806
    obj = np.column_stack([xy, np.full(len(xy), table_z)]).astype(np.float64)
    ok, rvec, tvec = cv2.solvePnP(obj, px, K, None, flags=cv2.SOLVEPNP_IPPE)
    if not ok:
        raise CalibrationError(
            "OpenCV could not solve for the camera pose", "check the points", "C011", where
        )
    rvec, tvec = cv2.solvePnPRefineLM(obj, px, K, None, rvec, tvec)
    r_cw, _ = cv2.Rodrigues(rvec)  # base -> camera
    rot = r_cw.T
    centre = -rot @ tvec.reshape(3)
    cal = Calibration(
        width,
        height,
        fx,
        fy,
        cx,
        cy,
        _tuple3(centre),
        _rows(rot),
        table_z,
        camera,
        tuple(points),
        max_error_mm,
    )
    if rot[:, 2] @ np.array([0.0, 0.0, -1.0]) <= 0 or centre[2] <= table_z:
        raise CalibrationError(
            "the solved camera is below the table or looks up: the points are mislabelled",
            "check that each pixel matches its table point",
            "C012",
            where,
        )
    errors = cal.reprojection_errors_mm()
    h_err = 1000.0 * np.linalg.norm(_apply_h(homography, px) - xy, axis=1)
    if errors.max() > max_error_mm:
        worst = int(errors.argmax())
        raise CalibrationError(
            f"reprojection error {errors.max():.1f} mm at point {worst + 1} (mean {errors.mean():.1f} mm, "
            f"homography {h_err.max():.1f} mm) is above the limit of {max_error_mm:g} mm",
            "re-measure the worst points or add more",
            "C013",
            where,
        )
    return cal


def _apply_h(h: np.ndarray, px: np.ndarray) -> np.ndarray:
    q = np.column_stack([px, np.ones(len(px))]) @ h.T
    return q[:, :2] / q[:, 2:3]


@dataclass(frozen=True)
class BoardSpec:
    """A ChArUco board lying face up on the table: its origin corner at (x, y) in the base frame, its
    x axis (along the printed rows) at `yaw` from the base x axis (rad). OpenCV's board frame has y
    down the printed page and z into it, so seen from above its y axis lies to the right of x."""

    squares_x: int = 7
    squares_y: int = 5
    square_m: float = 0.06
    marker_m: float = 0.045
    dictionary: str = "DICT_4X4_50"
    origin: tuple[float, float] = (0.29, 0.15)
    yaw: float = 0.0

    def board(self) -> Any:
        import cv2

        name = getattr(cv2.aruco, self.dictionary, None)
        if name is None:
            raise CalibrationError(
                f"unknown ArUco dictionary {self.dictionary!r}", "use e.g. DICT_4X4_50", "C020"
            )
        dictionary = cv2.aruco.getPredefinedDictionary(name)
        return cv2.aruco.CharucoBoard(
            (self.squares_x, self.squares_y), self.square_m, self.marker_m, dictionary
        )

    def to_base(self, pts: np.ndarray) -> np.ndarray:
        """Board-frame points (N, 3) into the base frame (the board's z is the table's down)."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        rot = np.array([[c, s, 0], [s, -c, 0], [0, 0, -1]])
        return pts @ rot.T + np.array([self.origin[0], self.origin[1], 0.0])


def calibrate_from_board(
    image: np.ndarray,
    spec: BoardSpec,
    intrinsics: tuple[float, float, float, float],
    *,
    table_z: float = 0.0,
    max_error_mm: float = MAX_ERROR_MM,
    camera: str = "camera",
    where: str | None = None,
) -> Calibration:
    """The camera's pose from one image of a ChArUco board on the table (cv2.aruco)."""
    import cv2

    board = spec.board()
    gray = image if image.ndim == 2 else cv2.cvtColor(image, cv2.COLOR_RGB2GRAY)
    corners, ids, _, _ = cv2.aruco.CharucoDetector(board).detectBoard(gray)
    n = 0 if ids is None else len(ids)
    if n < MIN_POINTS:
        raise CalibrationError(
            f"found {n} ChArUco corner(s) in the image; at least {MIN_POINTS} are needed",
            "show the whole board, lit evenly and in focus, with the dictionary and size given",
            "C021",
            where,
        )
    obj, img = board.matchImagePoints(corners, ids)
    base = spec.to_base(obj.reshape(-1, 3).astype(float))
    base[:, 2] = table_z
    points = [
        TablePoint((float(u), float(v)), (float(x), float(y)))
        for (u, v), (x, y, _) in zip(img.reshape(-1, 2), base, strict=True)
    ]
    return calibrate_from_points(
        points,
        intrinsics,
        image.shape[1],
        image.shape[0],
        table_z=table_z,
        max_error_mm=max_error_mm,
        camera=camera,
        where=where,
    )
