"""perception.video and perception.labels: what reads, and every bad input a clear exit-2 error."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest
from recognizer_videos import write_demo

from perception.errors import PerceptionInputError
from perception.labels import parse_labels, read_labels, write_labels
from perception.video import read_video


def _write(path: Path, frames: list[np.ndarray], fps: float = 15.0) -> None:
    h, w = frames[0].shape[:2]
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"mp4v"), fps, (w, h))  # type: ignore[attr-defined]
    for rgb in frames:
        writer.write(cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    writer.release()


def _red(h: int = 64, w: int = 96) -> np.ndarray:
    img = np.zeros((h, w, 3), np.uint8)
    img[..., 0] = 220
    return img


def test_reads_an_mp4_in_rgb_downsampled(tmp_path: Path) -> None:
    path = tmp_path / "red.mp4"
    _write(path, [_red()] * 5, fps=30)
    video = read_video(path, size=(32, 48))
    assert video.frames.shape == (5, 32, 48, 3) and video.fps == pytest.approx(30)
    assert video.source_size == (64, 96)
    assert video.frames[..., 0].mean() > 180 and video.frames[..., 2].mean() < 40  # RGB, not BGR


def test_reads_an_avi(tmp_path: Path) -> None:
    path = tmp_path / "red.avi"
    h, w = 64, 96
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 10, (w, h))  # type: ignore[attr-defined]
    for _ in range(3):
        writer.write(cv2.cvtColor(_red(), cv2.COLOR_RGB2BGR))
    writer.release()
    video = read_video(path)
    assert video.n == 3 and video.fps == pytest.approx(10)


def test_reads_a_folder_of_frames_in_name_order(tmp_path: Path) -> None:
    for i, value in enumerate([10, 200, 90]):
        cv2.imwrite(str(tmp_path / f"frame{i:03d}.png"), np.full((40, 60, 3), value, np.uint8))
    (tmp_path / "notes.txt").write_text("not a frame")
    video = read_video(tmp_path, folder_fps=12)
    assert video.n == 3 and video.fps == 12
    assert [int(f.mean()) for f in video.frames] == [10, 200, 90]


def test_missing_and_not_a_video(tmp_path: Path) -> None:
    with pytest.raises(PerceptionInputError, match="not found"):
        read_video(tmp_path / "nothing.mp4")
    text = tmp_path / "notes.mp4"
    text.write_text("this is no video\n" * 100)
    with pytest.raises(PerceptionInputError, match="not a video OpenCV can read") as err:
        read_video(text)
    assert err.value.exit_code == 2 and str(text) in err.value.render()


def test_a_video_without_frames(tmp_path: Path) -> None:
    path = tmp_path / "empty.mp4"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"mp4v"), 15, (96, 64))  # type: ignore[attr-defined]
    writer.release()
    with pytest.raises(PerceptionInputError, match="not a video|no frames") as err:
        read_video(path)
    assert err.value.exit_code == 2
    with pytest.raises(PerceptionInputError, match="no frames"):
        read_video(tmp_path)  # a folder with no images (only empty.mp4)


def test_a_one_frame_video_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "one.mp4"
    _write(path, [_red()])
    with pytest.raises(PerceptionInputError, match="one frame; a demonstration needs at least two"):
        read_video(path)


def test_bad_frames_in_a_folder(tmp_path: Path) -> None:
    cv2.imwrite(str(tmp_path / "0.png"), np.zeros((40, 60, 3), np.uint8))
    cv2.imwrite(str(tmp_path / "1.png"), np.zeros((40, 62, 3), np.uint8))
    with pytest.raises(PerceptionInputError, match="frame is 62x40 but the first frame is 60x40") as err:
        read_video(tmp_path)
    assert "1.png" in err.value.render()
    (tmp_path / "1.png").write_bytes(b"garbage")
    with pytest.raises(PerceptionInputError, match="cannot read this frame"):
        read_video(tmp_path)


def test_labels_round_trip_and_errors_name_the_line(tmp_path: Path) -> None:
    path = tmp_path / "a.labels.csv"
    write_labels(path, ["idle", "move", "pick"])
    assert read_labels(path) == ["idle", "move", "pick"]
    with pytest.raises(PerceptionInputError, match="unknown primitive 'grab'") as err:
        parse_labels("frame,primitive\n0,idle\n1,grab\n", "x.csv")
    assert err.value.where == "x.csv:3"
    with pytest.raises(PerceptionInputError, match="expected 1"):
        parse_labels("frame,primitive\n0,idle\n2,move\n", "x.csv")
    with pytest.raises(PerceptionInputError, match="header"):
        parse_labels("0,idle\n", "x.csv")
    with pytest.raises(PerceptionInputError, match="not found"):
        read_labels(tmp_path / "none.csv")


def test_synthetic_demo_matches_its_labels(tmp_path: Path) -> None:
    names = write_demo(tmp_path / "d.mp4", seed=3)
    assert read_video(tmp_path / "d.mp4").n == len(names) == len(read_labels(tmp_path / "d.labels.csv"))
