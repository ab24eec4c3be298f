"""The recogniser: frame-rate resampling, a tiny training that learns, fine-tuning, model file errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch
from recognizer_videos import write_dataset, write_demo

from perception.errors import PerceptionInputError
from perception.model_file import save_model
from perception.recognizer import APCNN, Recognizer, RecognizerConfig, resample_indices
from perception.train_recognizer import TrainOptions, discover, train, training_windows
from perception.video import read_video

TINY = {"height": 32, "width": 48, "channels": (8, 16, 16, 16), "feature": 32, "hidden": 16}


def tiny_options(data: Path, out: Path, **kw: object) -> TrainOptions:
    opts: dict[str, object] = {
        "batch": 4,
        "clip": 32,
        "lr": 1e-2,
        "patience": 0,
        "progress": False,
        "threads": 1,
        **TINY,
        **kw,
    }
    return TrainOptions(data=data, output=out, **opts)  # type: ignore[arg-type]


@pytest.fixture(scope="module")
def dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_dataset(tmp_path_factory.mktemp("synth"), n_train=12, n_val=4, n_test=2)


@pytest.fixture(scope="module")
def trained(dataset: Path, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, float]:
    out = tmp_path_factory.mktemp("model") / "r.pt"
    report = train(tiny_options(dataset, out, epochs=20))
    return out, report.val_accuracy


def test_training_windows_show_a_videos_last_frames_as_often_as_its_middle() -> None:
    # The last place of a video is its last frames: a sampler that favours the middle under-trains it.
    rng = np.random.default_rng(0)
    length, clip = 100, 20
    seen = np.zeros(length)
    windows = training_windows(rng, [length, 10], clip, 20000)
    for k, start in windows:
        assert 0 <= start and (start + clip <= [length, 10][k] or start == 0)
        if k == 0:
            seen[start : start + clip] += 1
    middle = seen[40:60].mean()
    assert abs(seen[-1] / middle - 1) < 0.1 and abs(seen[0] / middle - 1) < 0.1


def test_resampling_30_fps_to_15_and_back() -> None:
    seen, back = resample_indices(10, 30.0, 15.0)
    assert seen.tolist() == [0, 2, 4, 6, 8]
    assert back.tolist() == [0, 0, 1, 2, 2, 2, 3, 4, 4, 4]  # numpy rounds half to even
    assert len(back) == 10 and back.max() == len(seen) - 1
    same, ident = resample_indices(4, 15.0, 15.0)
    assert same.tolist() == ident.tolist() == [0, 1, 2, 3]


def test_a_tiny_training_learns_the_synthetic_primitives(trained: tuple[Path, float], dataset: Path) -> None:
    path, val_accuracy = trained
    majority = 0.55  # 'move' is about half the frames: a model that learnt nothing scores this
    assert val_accuracy >= 0.75 > majority
    recognizer = Recognizer.load(path)
    video = read_video(dataset / "val" / "00012.mp4", size=(32, 48))
    prediction = recognizer.predict(video)
    assert len(prediction.labels) == video.n and prediction.labels[0] == "idle"
    assert np.allclose(prediction.probs.sum(axis=1), 1.0, atol=1e-5)


def test_a_30_fps_video_is_labelled_at_every_original_frame(
    trained: tuple[Path, float], tmp_path: Path
) -> None:
    recognizer = Recognizer.load(trained[0])
    names = write_demo(tmp_path / "fast.mp4", seed=99, fps=30.0)
    video = read_video(tmp_path / "fast.mp4", size=(32, 48))
    assert video.fps == pytest.approx(30.0)
    prediction = recognizer.predict(video)
    assert len(prediction.labels) == len(names)


def test_fine_tuning_starts_from_the_given_model(
    trained: tuple[Path, float], dataset: Path, tmp_path: Path
) -> None:
    out = tmp_path / "tuned.pt"
    report = train(tiny_options(dataset, out, epochs=1, init=trained[0], lr=1e-5))
    assert report.val_accuracy >= trained[1] - 0.1  # one tiny step from a trained model, not from scratch
    assert Recognizer.load(out).config.channels == TINY["channels"]


def test_a_plain_folder_of_labelled_videos_trains(tmp_path: Path) -> None:
    for seed in range(5):
        write_demo(tmp_path / f"clip{seed}.mp4", seed)
    items = discover(tmp_path)
    assert [i.split for i in items] == ["train"] * 4 + ["val"]
    report = train(tiny_options(tmp_path, tmp_path / "m.pt", epochs=1))
    assert report.videos == {"train": 4, "val": 1, "test": 0} and (tmp_path / ".cache").is_dir()


def test_a_video_without_labels_is_named(tmp_path: Path) -> None:
    write_demo(tmp_path / "a.mp4", 0)
    write_demo(tmp_path / "b.mp4", 1)
    (tmp_path / "b.labels.csv").unlink()
    with pytest.raises(PerceptionInputError, match="b.mp4 has no labels file"):
        discover(tmp_path)


def test_labels_of_another_length_than_the_video(tmp_path: Path) -> None:
    write_demo(tmp_path / "a.mp4", 0)
    lines = (tmp_path / "a.labels.csv").read_text().splitlines()
    (tmp_path / "a.labels.csv").write_text("\n".join(lines[:-3]) + "\n")
    with pytest.raises(PerceptionInputError, match="labels have"):
        train(tiny_options(tmp_path, tmp_path / "m.pt", epochs=1))


def test_a_segmenter_file_or_a_damaged_config_is_refused(tmp_path: Path) -> None:
    net = APCNN(RecognizerConfig(**TINY))  # type: ignore[arg-type]
    seg = tmp_path / "seg.pt"
    save_model(seg, "segmenter", 1, {}, net.state_dict())
    with pytest.raises(PerceptionInputError, match="segmenter model, not a recognizer"):
        Recognizer.load(seg)
    bad = tmp_path / "bad.pt"
    save_model(bad, "recognizer", 1, {**net.config.to_json(), "motion": "teleport"}, net.state_dict())
    with pytest.raises(PerceptionInputError, match="config is not one"):
        Recognizer.load(bad)
    mismatched = tmp_path / "mismatch.pt"
    save_model(mismatched, "recognizer", 1, {**net.config.to_json(), "hidden": 32}, net.state_dict())
    with pytest.raises(PerceptionInputError, match="do not fit"):
        Recognizer.load(mismatched)
    corrupt = tmp_path / "corrupt.pt"
    corrupt.write_bytes(b"PK\x03\x04 truncated zip")
    with pytest.raises(PerceptionInputError, match="not a readable model file"):
        Recognizer.load(corrupt)


def test_single_frame_input_has_three_channels() -> None:
    net = APCNN(RecognizerConfig(motion="none", **TINY))  # type: ignore[arg-type]
    out = net(torch.zeros(1, 5, 3, 32, 48))
    assert out.shape == (1, 5, 7)
