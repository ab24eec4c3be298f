"""`mimic perceive` and `mimic train recognizer` as a user meets them: JSON, plots, exit codes."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tests" / "perception"))
from recognizer_videos import write_dataset, write_demo  # noqa: E402

PERCEIVE_KEYS = {
    "video",
    "frames",
    "fps",
    "per_frame",
    "key_primitives",
    "segments",
    "filter",
    "window",
    "model",
}


def mimic(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "mimic", *args], capture_output=True, text=True, timeout=300, cwd=REPO
    )


@pytest.fixture(scope="module")
def data(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_dataset(tmp_path_factory.mktemp("demos"), n_train=6, n_val=2, n_test=2)


@pytest.fixture(scope="module")
def model(data: Path) -> Path:
    out = data / "model.pt"
    result = mimic(
        "train",
        "recognizer",
        "--data",
        str(data),
        "-o",
        str(out),
        "--epochs",
        "2",
        "--size",
        "32x48",
        "--threads",
        "1",
        "--json",
    )
    assert result.returncode == 0, result.stderr
    doc = json.loads(result.stdout)
    assert doc["epochs_run"] == 2 and doc["videos"] == {"train": 6, "val": 2, "test": 2}
    assert "epoch 2/2" in result.stderr and "val_acc" in result.stderr  # the progress bar, on stderr
    assert (data / "runs" / "recognizer-seed0" / "metrics.json").exists()
    return out


def test_perceive_prints_the_public_json_shape(model: Path, data: Path, tmp_path: Path) -> None:
    video = data / "test" / "00008.mp4"
    bar = tmp_path / "bar.png"
    result = mimic("perceive", str(video), "--model", str(model), "--plot", str(bar), "--json")
    assert result.returncode == 0, result.stderr
    doc = json.loads(result.stdout)
    assert set(doc) == PERCEIVE_KEYS
    assert doc["frames"] == len(doc["per_frame"]) and doc["fps"] == 15.0
    assert doc["filter"] == "grammar" and doc["model"] == str(model) and doc["window"] >= 1
    assert [s["primitive"] for s in doc["segments"]] == doc["key_primitives"]
    assert doc["segments"][0]["start"] == 0 and doc["segments"][-1]["end"] == doc["frames"]
    for s in doc["segments"]:  # a catalog class, "table" for a target, or null where unsure
        assert s["object"] is None or isinstance(s["object"], str)
        assert s["target"] is None or isinstance(s["target"], str)
        assert set(s) >= {"primitive", "start", "end", "object", "target"}
    assert bar.read_bytes()[:4] == b"\x89PNG"


def test_labels_add_scores_without_changing_the_rest(model: Path, data: Path) -> None:
    video = data / "test" / "00009.mp4"
    result = mimic(
        "perceive",
        str(video),
        "--model",
        str(model),
        "--labels",
        str(video.with_suffix(".labels.csv")),
        "--filter",
        "window",
        "--window",
        "4",
        "--json",
    )
    assert result.returncode == 0, result.stderr
    doc = json.loads(result.stdout)
    assert set(doc) == PERCEIVE_KEYS | {"evaluation"}
    assert doc["filter"] == "window" and doc["window"] == 4
    scores = doc["evaluation"]
    assert scores["truth_key_primitives"] == ["idle", "move", "pick", "move", "idle"]
    assert set(scores["raw"]) >= {"accuracy", "edit", "F1@10", "F1@25", "F1@50"}
    assert isinstance(scores["key_exact"], bool)


def test_a_30_fps_video_gets_a_label_per_frame(model: Path, tmp_path: Path) -> None:
    names = write_demo(tmp_path / "fast.mp4", seed=5, fps=30)
    doc = json.loads(mimic("perceive", str(tmp_path / "fast.mp4"), "--model", str(model), "--json").stdout)
    assert doc["frames"] == len(names) == len(doc["per_frame"]) and doc["fps"] == 30.0


def test_evaluate_scores_a_split_before_and_after_each_filter(
    model: Path, data: Path, tmp_path: Path
) -> None:
    png = tmp_path / "confusion.png"
    result = mimic(
        "perceive",
        "--evaluate",
        str(data),
        "--split",
        "test",
        "--model",
        str(model),
        "--confusion",
        str(png),
        "--json",
    )
    assert result.returncode == 0, result.stderr
    doc = json.loads(result.stdout)
    assert doc["videos"] == 2 and set(doc["filters"]) == {"window", "runs", "viterbi", "grammar"}
    for scores in [doc["raw"], *doc["filters"].values()]:
        assert set(scores) >= {"accuracy", "key_exact", "edit", "F1@10", "F1@25", "F1@50"}
    assert len(doc["confusion"]["matrix"]) == 7 and png.read_bytes()[:4] == b"\x89PNG"


def test_resume_continues_the_run(model: Path, data: Path) -> None:
    out = data / "more.pt"
    result = mimic(
        "train",
        "recognizer",
        "--data",
        str(data),
        "-o",
        str(out),
        "--epochs",
        "3",
        "--size",
        "32x48",
        "--threads",
        "1",
        "--resume",
        "--json",
    )
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["epochs_run"] == 3
    assert "epoch 1/3" not in result.stderr and "epoch 3/3" in result.stderr


@pytest.mark.parametrize(
    ("make", "args", "needle"),
    [
        ("text", [], "not a video OpenCV can read"),
        ("one-frame", [], "needs at least two"),
        ("missing", [], "video not found"),
        ("video", ["--filter", "median"], "unknown filter 'median'"),
        ("video", ["--window", "-3"], "--window must be >= 0"),
        ("nothing", [], "give a VIDEO"),
    ],
)
def test_bad_input_exits_2_with_a_message(
    model: Path, tmp_path: Path, make: str, args: list[str], needle: str
) -> None:
    video = tmp_path / "in.mp4"
    if make == "text":
        video.write_text("hello\n" * 50)
    elif make == "one-frame":
        import cv2
        import numpy as np

        writer = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"mp4v"), 15, (96, 64))  # type: ignore[attr-defined]
        writer.write(np.zeros((64, 96, 3), np.uint8))
        writer.release()
    elif make == "video":
        write_demo(video, 1)
    target = [] if make == "nothing" else [str(video)]
    result = mimic("perceive", *target, "--model", str(model), *args, "--json")
    assert result.returncode == 2, result.stderr
    assert needle in result.stderr and "Traceback" not in result.stderr
    assert needle in json.loads(result.stdout)["error"]["message"]  # --json: a script still reads JSON
    assert "moov atom" not in result.stderr  # FFmpeg's own noise stays out


def test_a_wrong_or_corrupt_model_exits_2(data: Path, tmp_path: Path) -> None:
    video = data / "test" / "00008.mp4"
    corrupt = tmp_path / "corrupt.pt"
    corrupt.write_bytes(b"\x00" * 100)
    result = mimic("perceive", str(video), "--model", str(corrupt), "--json")
    assert (
        result.returncode == 2
        and "not a readable model file" in result.stderr
        and str(corrupt) in result.stderr
    )
    missing = mimic("perceive", str(video), "--model", str(tmp_path / "none.pt"))
    assert missing.returncode == 2 and "model file not found" in missing.stderr


def test_train_refuses_a_folder_without_videos(tmp_path: Path) -> None:
    result = mimic("train", "recognizer", "--data", str(tmp_path), "-o", str(tmp_path / "m.pt"))
    assert result.returncode == 2 and "no labelled videos" in result.stderr


def test_the_shipped_model_perceives_a_video(tmp_path: Path) -> None:
    write_demo(tmp_path / "demo.mp4", seed=2)
    result = mimic("perceive", str(tmp_path / "demo.mp4"), "--json")
    assert result.returncode == 0, result.stderr
    doc = json.loads(result.stdout)
    assert doc["model"].endswith("recognizer.pt") and doc["frames"] == len(doc["per_frame"])
