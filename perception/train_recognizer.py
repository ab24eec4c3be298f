"""Training the recogniser on labelled videos: a rendered data set, or videos a user labelled.

Data (`discover`):
- a data set folder with `manifest.json` (`mimic dataset demos`): its train / val / test splits;
- any other folder: every video in it (.mp4, .avi, .mov, .mkv, .webm) with its labels beside it as
  `STEM.labels.csv` (or `STEM.csv`); every fifth video (by name) is held out for validation when
  there are five or more, else all of them validate too (fine-tuning on a handful of real videos).

Decoded frames, downsampled to the model's size and resampled to its frame rate, are cached as .npy
under `DIR/.cache/recognizer-HxW-FPS/`, so epochs after the first decode nothing.

Training (`train`) draws random windows of `clip` frames (default 64: about 4 s at 15 fps) in
batches, augments them (per window: colour gain and bias, a small shift and zoom) and minimises a
class-weighted cross-entropy with Adam (2e-3: from scratch, not the paper's fine-tuning 1e-4).
Validation labels each whole val video, as `mimic perceive` does; the metric is per-frame accuracy.
The loop is perception.training.fit: progress bar, early stopping, checkpoint and resume in the run
folder (default `DIR/runs/recognizer-seedS`), config.json and metrics.json there.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F

from perception.errors import PerceptionInputError
from perception.files import atomic_write
from perception.labels import read_labels
from perception.recognizer import APCNN, Recognizer, RecognizerConfig, add_motion, resample_indices, to_tensor
from perception.training import FitConfig, fit
from perception.video import read_video

VIDEO_SUFFIXES = (".mp4", ".avi", ".mov", ".mkv", ".webm")
SPLITS = ("train", "val", "test")


@dataclass(frozen=True)
class Item:
    """One labelled video of a data set."""

    id: str
    split: str
    video: Path
    labels: Path


def discover(data: Path) -> list[Item]:
    """The labelled videos of a data set folder (manifest.json) or of a plain folder of videos."""
    data = Path(data)
    if not data.is_dir():
        raise PerceptionInputError("data set folder not found", hint="give --data a folder", where=str(data))
    manifest = data / "manifest.json"
    items = _from_manifest(manifest) if manifest.exists() else _from_folder(data)
    if not items:
        raise PerceptionInputError(
            "no labelled videos in the data set",
            hint="render one with `mimic dataset demos`, or put VIDEO + STEM.labels.csv pairs in the folder",
            where=str(data),
        )
    return items


def _from_manifest(manifest: Path) -> list[Item]:
    where = str(manifest)
    try:
        doc = json.loads(manifest.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise PerceptionInputError(f"cannot read the manifest ({exc})", where=where) from None
    if not isinstance(doc, dict) or not isinstance(doc.get("videos"), list):
        raise PerceptionInputError("a demos manifest has a `videos` list", where=where)
    items = []
    for i, entry in enumerate(doc["videos"]):
        try:
            item = Item(
                str(entry["id"]),
                str(entry["split"]),
                manifest.parent / entry["video"],
                manifest.parent / entry["labels"],
            )
        except (KeyError, TypeError):
            raise PerceptionInputError(
                f"videos[{i}] needs id, split, video and labels", where=where
            ) from None
        if item.split not in SPLITS:
            raise PerceptionInputError(
                f"videos[{i}] has split {item.split!r}, not one of {SPLITS}", where=where
            )
        for path in (item.video, item.labels):
            if not path.exists():
                raise PerceptionInputError(f"videos[{i}] names a missing file {path}", where=where)
        items.append(item)
    return items


def _from_folder(folder: Path) -> list[Item]:
    videos = sorted(p for p in folder.iterdir() if p.suffix.lower() in VIDEO_SUFFIXES and p.is_file())
    items = []
    for k, video in enumerate(videos):
        labels = next(
            (p for p in (video.with_suffix(".labels.csv"), video.with_suffix(".csv")) if p.exists()), None
        )
        if labels is None:
            raise PerceptionInputError(
                f"video {video.name} has no labels file",
                hint=f"write {video.stem}.labels.csv (header frame,primitive; one row per frame)",
                where=str(video),
            )
        split = "val" if len(videos) >= 5 and k % 5 == 4 else "train"
        items.append(Item(video.stem, split, video, labels))
    if items and not any(i.split == "val" for i in items):
        items += [replace(i, split="val") for i in items]
    return items


@dataclass(frozen=True)
class Clip:
    """A video's frames at the model's size and rate, with their label indices."""

    item: Item
    frames: np.ndarray  # uint8 (t, h, w, 3), memory-mapped from the cache
    labels: np.ndarray  # int64 (t,)


def load_clip(item: Item, config: RecognizerConfig, cache_root: Path) -> Clip:
    """Decode once (cached as .npy), then memory-map."""
    folder = cache_root / f"recognizer-{config.height}x{config.width}-{config.fps:g}"
    frames_file = folder / f"{item.split}-{item.id}.frames.npy"
    labels_file = folder / f"{item.split}-{item.id}.labels.npy"
    newest = max(item.video.stat().st_mtime, item.labels.stat().st_mtime)
    if not (frames_file.exists() and labels_file.exists() and frames_file.stat().st_mtime >= newest):
        video = read_video(item.video, size=(config.height, config.width))
        labels = read_labels(item.labels)
        if len(labels) != video.n:
            raise PerceptionInputError(
                f"the labels have {len(labels)} frames but the video {video.n}",
                hint="one labels row per video frame",
                where=str(item.labels),
            )
        seen, _ = resample_indices(video.n, video.fps, config.fps)
        index = {c: i for i, c in enumerate(config.classes)}
        folder.mkdir(parents=True, exist_ok=True)
        _save_npy(frames_file, video.frames[seen])
        _save_npy(labels_file, np.array([index[labels[i]] for i in seen], dtype=np.int64))
    return Clip(item, np.load(frames_file, mmap_mode="r"), np.load(labels_file))


def _save_npy(path: Path, array: np.ndarray) -> None:
    atomic_write(path, lambda f: np.save(f, array))


@dataclass(frozen=True)
class TrainOptions:
    data: Path
    output: Path
    epochs: int = 30
    seed: int = 0
    init: Path | None = None  # fine-tune this model (its config wins over the options below)
    resume: bool = False
    run_dir: Path | None = None
    patience: int = 6
    batch: int = 8
    clip: int = 64
    lr: float = 2e-3
    motion: str = "diff"
    height: int = 64
    width: int = 96
    channels: tuple[int, ...] = RecognizerConfig.channels
    feature: int = RecognizerConfig.feature
    hidden: int = RecognizerConfig.hidden
    max_minutes: float | None = None
    progress: bool = True
    threads: int = 2


@dataclass
class TrainReport:
    output: Path
    run_dir: Path
    config: RecognizerConfig
    epochs_run: int
    best_epoch: int
    val_accuracy: float
    stopped_early: bool
    seconds: float
    videos: dict[str, int] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        return {
            "model": str(self.output),
            "run_dir": str(self.run_dir),
            "epochs_run": self.epochs_run,
            "best_epoch": self.best_epoch,
            "val_accuracy": self.val_accuracy,
            "stopped_early": self.stopped_early,
            "seconds": round(self.seconds, 1),
            "videos": self.videos,
            "config": self.config.to_json(),
        }


def class_weights(clips: Sequence[Clip], n_classes: int) -> torch.Tensor:
    """Inverse square root of each class's frame share (short primitives weigh more); unseen: 1."""
    counts = np.bincount(np.concatenate([c.labels for c in clips]), minlength=n_classes).astype(float)
    share = counts / counts.sum()
    w = np.where(counts > 0, 1.0 / np.sqrt(np.maximum(share, 1e-12)), 0.0)
    w = w / (w[counts > 0].mean() if (counts > 0).any() else 1.0)
    return torch.tensor(np.where(counts > 0, w, 1.0), dtype=torch.float32)


def training_windows(
    rng: np.random.Generator, lengths: Sequence[int], clip: int, n: int
) -> list[tuple[int, int]]:
    """n windows (video index, first frame) of `clip` frames, every frame of a video equally likely.

    A start drawn uniformly among the windows that fit would show a video's last frame in one
    window of every ~len and a middle frame in `clip` of them; a video that ends on its last
    place (the hand still opening) was then read as a pick. So the start is drawn over every
    window that overlaps the video and clamped to one that fits: the edge windows take the mass
    of those that hang over the edge, and each frame is in a window with the same probability.
    """
    picks = rng.integers(0, len(lengths), n)
    windows = []
    for k in picks:
        length = int(lengths[k])
        start = int(rng.integers(-(clip - 1), length))
        windows.append((int(k), min(max(start, 0), max(0, length - clip))))
    return windows


def augment(x: torch.Tensor, gen: torch.Generator) -> torch.Tensor:
    """(batch, time, 3, h, w) in [0, 1]: per window one colour change and one geometric warp.

    The test split is filmed from a camera the training never shows, so the views vary: a mirror
    image half the time, zoom 0.85-1.15, vertical squash 0.8-1.05 (a steeper or flatter view),
    rotation up to 8 degrees, shift up to 8 % (the same for every frame of the window).
    """
    b = x.shape[0]

    def u(*shape: int) -> torch.Tensor:
        return torch.rand(*shape, generator=gen)

    gain = 1.0 + 0.25 * (u(b, 1, 3, 1, 1) - 0.5)
    bias = 0.16 * (u(b, 1, 1, 1, 1) - 0.5) + 0.04 * (u(b, 1, 3, 1, 1) - 0.5)
    x = (x * gain + bias).clamp_(0.0, 1.0)
    zoom = 0.85 + 0.3 * u(b)
    squash = 0.8 + 0.25 * u(b)
    angle = (u(b) - 0.5) * 2 * 0.14
    flip = torch.where(u(b) < 0.5, -1.0, 1.0)
    cos, sin = torch.cos(angle), torch.sin(angle)
    theta = torch.zeros(b, 2, 3)  # output → input sampling: (flip · rotate · scale)^-1, roughly
    theta[:, 0, 0] = cos / zoom * flip
    theta[:, 0, 1] = -sin / zoom
    theta[:, 1, 0] = sin / (zoom * squash) * flip
    theta[:, 1, 1] = cos / (zoom * squash)
    theta[:, :, 2] = 0.16 * (u(b, 2) - 0.5)
    t, c, h, w = x.shape[1:]
    grid = F.affine_grid(theta, [b, c, h, w], align_corners=False)
    grid = grid.repeat_interleave(t, dim=0)
    out = F.grid_sample(x.reshape(b * t, c, h, w), grid, padding_mode="border", align_corners=False)
    return out.reshape(b, t, c, h, w)


def accuracy(recognizer: Recognizer, clips: Sequence[Clip]) -> float:
    """Per-frame accuracy (0..1) over whole clips, already at the model's rate."""
    correct = total = 0
    for clip in clips:
        predicted = recognizer.scores(np.asarray(clip.frames)).argmax(dim=1).numpy()
        correct += int((predicted == clip.labels).sum())
        total += len(clip.labels)
    return correct / max(1, total)


def train(options: TrainOptions, log: Callable[[str], None] = lambda _m: None) -> TrainReport:
    """Train (or fine-tune, or resume) a recogniser and write its model file."""
    started = time.perf_counter()
    torch.set_num_threads(options.threads)
    torch.manual_seed(options.seed)
    items = discover(options.data)
    if options.init is not None:
        base = Recognizer.load(options.init)
        config = replace(base.config, extra={})
        net = base.net
    else:
        config = RecognizerConfig(
            height=options.height,
            width=options.width,
            motion=options.motion,
            channels=tuple(options.channels),
            feature=options.feature,
            hidden=options.hidden,
        )
        net = APCNN(config)
    cache = Path(options.data) / ".cache"
    log(f"reading {len(items)} videos (cached under {cache})")
    clips = {s: [load_clip(i, config, cache) for i in items if i.split == s] for s in SPLITS}
    if not clips["train"]:
        raise PerceptionInputError("the data set has no training videos", where=str(options.data))
    val = clips["val"] or clips["train"]
    n_classes = len(config.classes)
    weights = class_weights(clips["train"], n_classes)
    optimizer = torch.optim.Adam(net.parameters(), lr=options.lr)
    recognizer = Recognizer(net)
    lengths = [len(c.labels) for c in clips["train"]]
    frames_per_epoch = sum(lengths)

    def batches(epoch: int) -> list[list[tuple[int, int]]]:
        rng = np.random.default_rng([options.seed, epoch])
        n_windows = max(options.batch, int(round(frames_per_epoch / options.clip)))
        windows = training_windows(rng, lengths, options.clip, n_windows)
        return [windows[i : i + options.batch] for i in range(0, len(windows), options.batch)]

    gen = torch.Generator().manual_seed(options.seed)

    def step(batch: list[tuple[int, int]]) -> float:
        xs, ys = [], []
        for k, start in batch:
            clip = clips["train"][k]
            frames = np.asarray(clip.frames[start : start + options.clip])
            labels = clip.labels[start : start + options.clip]
            pad = options.clip - len(labels)
            if pad > 0:  # a video shorter than a window: repeat its last frame, ignore those labels
                frames = np.concatenate([frames, np.repeat(frames[-1:], pad, axis=0)])
                labels = np.concatenate([labels, np.full(pad, -100)])
            xs.append(to_tensor(frames))
            ys.append(torch.from_numpy(labels.astype(np.int64)))
        x = add_motion(augment(torch.stack(xs), gen), config.motion)
        y = torch.stack(ys)
        optimizer.zero_grad()
        scores = net(x)
        loss = F.cross_entropy(
            scores.reshape(-1, n_classes), y.reshape(-1), weight=weights, ignore_index=-100
        )
        loss.backward()
        torch.nn.utils.clip_grad_norm_(net.parameters(), 5.0)
        optimizer.step()
        return loss.item()

    run_dir = options.run_dir or Path(options.data) / "runs" / f"recognizer-seed{options.seed}"
    settings = {
        "data": str(Path(options.data).resolve()),
        "seed": options.seed,
        "init": str(options.init) if options.init else None,
        "batch": options.batch,
        "clip": options.clip,
        "lr": options.lr,
        "model": config.to_json(),
        "videos": {s: len(c) for s, c in clips.items()},
    }
    fit_config = FitConfig(
        epochs=options.epochs,
        run_dir=run_dir,
        patience=options.patience,
        metric="val_acc",
        resume=options.resume,
        progress=options.progress,
        max_seconds=None if options.max_minutes is None else options.max_minutes * 60.0,
    )
    result = fit(net, optimizer, batches, step, lambda: accuracy(recognizer, val), fit_config, settings)
    config = replace(
        config,
        extra={
            "seed": options.seed,
            "data": Path(options.data).name,
            "videos": settings["videos"],
            "epochs_run": len(result.history),
            "best_epoch": result.best_epoch,
            "val_accuracy": result.best_metric,
        },
    )
    net.config = config
    Recognizer(net).save(options.output)
    return TrainReport(
        output=options.output,
        run_dir=run_dir,
        config=config,
        epochs_run=len(result.history),
        best_epoch=result.best_epoch,
        val_accuracy=result.best_metric,
        stopped_early=result.stopped_early,
        seconds=time.perf_counter() - started,
        videos=settings["videos"],  # type: ignore[arg-type]
    )
