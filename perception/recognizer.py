"""The primitive recogniser: the paper's AP-CNN (a CNN per frame → LSTM → dropout → FC + ReLU → softmax).

Ours is trained from scratch on a CPU, so it is small: four strided conv + BatchNorm blocks encode each
downsampled frame (default 64 × 96, cv2.INTER_AREA) into a feature vector, a bidirectional LSTM
reads the sequence (offline video: the future of a frame is known), then dropout, a fully
connected layer with ReLU and a linear layer give the seven primitives' scores (softmax at use).

Motion: one frame rarely tells a travelling hand from one about to close on an object, so with
`motion="diff"` the encoder sees the frame and its difference from the previous frame (6 channels);
`motion="none"` is the plain single-frame RGB input, kept for the ablation.

The model works at its own frame rate (`fps`, the data set's 15): a video of another rate is
resampled (nearest frame) before the network sees it, and the labels are mapped back to every
original frame. A model file (perception.model_file) holds {"kind": "recognizer", "version",
"config": RecognizerConfig.to_json(), "state_dict"}.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from perception.errors import PerceptionInputError
from perception.labels import PRIMITIVES
from perception.model_file import ModelFile, load_model, load_weights, save_model
from perception.video import Video

VERSION = 1
MOTIONS = ("diff", "none")
ENCODE_CHUNK = 256  # frames encoded at once at inference (bounds memory on long videos)


@dataclass(frozen=True)
class RecognizerConfig:
    height: int = 64
    width: int = 96
    fps: float = 15.0
    motion: str = "diff"
    channels: tuple[int, ...] = (16, 32, 64, 96)
    feature: int = 128
    hidden: int = 96
    bidirectional: bool = True
    dropout: float = 0.3
    classes: tuple[str, ...] = PRIMITIVES
    extra: dict[str, Any] = field(default_factory=dict)  # training facts (data, epochs, scores); not the net

    def to_json(self) -> dict[str, Any]:
        doc = asdict(self)
        doc["channels"], doc["classes"] = list(self.channels), list(self.classes)
        return doc

    @classmethod
    def from_json(cls, doc: dict[str, Any], where: str = "") -> RecognizerConfig:
        known = {f.name for f in fields(cls)}
        try:
            kw = {k: v for k, v in doc.items() if k in known}
            kw["channels"] = tuple(int(c) for c in kw.get("channels", cls.channels))
            kw["classes"] = tuple(str(c) for c in kw.get("classes", cls.classes))
            config = cls(**kw)
        except (TypeError, ValueError) as exc:
            raise PerceptionInputError(f"the recogniser's config is damaged ({exc})", where=where) from None
        if config.motion not in MOTIONS or config.height < 16 or config.width < 16 or not config.fps > 0:
            raise PerceptionInputError(
                f"the recogniser's config is not one this mimic builds: {doc}", where=where
            )
        return config

    @property
    def in_channels(self) -> int:
        return 6 if self.motion == "diff" else 3


class APCNN(nn.Module):
    """Frames (batch, time, channels, height, width) → primitive scores (batch, time, classes)."""

    def __init__(self, config: RecognizerConfig) -> None:
        super().__init__()
        self.config = config
        layers: list[nn.Module] = []
        c_in = config.in_channels
        for c_out in config.channels:
            layers += [
                nn.Conv2d(c_in, c_out, 3, stride=2, padding=1, bias=False),
                nn.BatchNorm2d(c_out),
                nn.ReLU(),
            ]
            c_in = c_out
        self.encoder = nn.Sequential(*layers, nn.AdaptiveAvgPool2d((2, 3)), nn.Flatten())
        self.project = nn.Sequential(nn.Linear(c_in * 6, config.feature), nn.ReLU())
        self.lstm = nn.LSTM(
            config.feature, config.hidden, batch_first=True, bidirectional=config.bidirectional
        )
        width = config.hidden * (2 if config.bidirectional else 1)
        self.head = nn.Sequential(
            nn.Dropout(config.dropout), nn.Linear(width, 64), nn.ReLU(), nn.Linear(64, len(config.classes))
        )

    def encode(self, x: torch.Tensor) -> torch.Tensor:
        b, t = x.shape[:2]
        return self.project(self.encoder(x.reshape(b * t, *x.shape[2:]))).reshape(b, t, -1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        features = self.encode(x)
        out, _ = self.lstm(features)
        return self.head(out)  # type: ignore[no-any-return]


def add_motion(rgb: torch.Tensor, motion: str) -> torch.Tensor:
    """RGB in [0, 1], time on dim −4 ((time, 3, h, w) or (batch, time, 3, h, w)) → the network's input:
    RGB centred on 0, and with `diff` the difference from the previous frame (zero for the first)."""
    if motion == "none":
        return rgb - 0.5
    diff = torch.zeros_like(rgb)
    diff[..., 1:, :, :, :] = (rgb[..., 1:, :, :, :] - rgb[..., :-1, :, :, :]) * 2.0  # small: scale up
    return torch.cat([rgb - 0.5, diff], dim=-3)


def to_tensor(frames: np.ndarray) -> torch.Tensor:
    """uint8 frames (time, h, w, 3) → float (time, 3, h, w) in [0, 1]."""
    return torch.from_numpy(np.array(frames, copy=True)).permute(0, 3, 1, 2).float().div_(255.0)


def network_input(frames: np.ndarray, motion: str) -> torch.Tensor:
    """uint8 frames (time, h, w, 3) → the network's input (time, channels, h, w)."""
    return add_motion(to_tensor(frames), motion)


def resample_indices(n: int, fps: float, model_fps: float) -> tuple[np.ndarray, np.ndarray]:
    """(which original frames the model sees, which of those each original frame takes its label from)."""
    if abs(fps - model_fps) < 1e-6:
        idx = np.arange(n)
        return idx, idx
    k = max(2, int(round(n * model_fps / fps)))
    seen = np.minimum(n - 1, np.round(np.arange(k) * fps / model_fps).astype(int))
    back = np.minimum(k - 1, np.round(np.arange(n) * model_fps / fps).astype(int))
    return seen, back


@dataclass(frozen=True)
class Prediction:
    labels: list[str]  # one per original frame
    probs: np.ndarray  # (n, classes) softmax per original frame
    classes: tuple[str, ...]

    def frame_probs(self) -> list[dict[str, float]]:
        return [dict(zip(self.classes, map(float, row), strict=True)) for row in self.probs]


class Recognizer:
    """A trained network with its config; `predict` labels every frame of a video."""

    def __init__(self, net: APCNN, path: Path | None = None) -> None:
        self.net = net.eval()
        self.config = net.config
        self.path = path

    @classmethod
    def load(cls, path: Path) -> Recognizer:
        model = load_model(path, "recognizer", max_version=VERSION)
        return cls.from_model_file(model)

    @classmethod
    def from_model_file(cls, model: ModelFile) -> Recognizer:
        config = RecognizerConfig.from_json(model.config, where=str(model.path))
        net = APCNN(config)
        load_weights(net, model)
        return cls(net, model.path)

    def save(self, path: Path) -> None:
        save_model(path, "recognizer", VERSION, self.config.to_json(), self.net.state_dict())

    def scores(self, frames: np.ndarray) -> torch.Tensor:
        """Softmax (time, classes) for frames already at the model's size and rate."""
        x = network_input(frames, self.config.motion)
        with torch.no_grad():
            self.net.eval()
            parts = [self.net.encode(x[i : i + ENCODE_CHUNK][None]) for i in range(0, len(x), ENCODE_CHUNK)]
            out, _ = self.net.lstm(torch.cat(parts, dim=1))
            return torch.softmax(self.net.head(out)[0], dim=-1)

    def predict(self, video: Video) -> Prediction:
        if video.frames.shape[1:3] != (self.config.height, self.config.width):
            raise ValueError(
                "read the video at the model's size: read_video(path, size=(config.height, config.width))"
            )
        seen, back = resample_indices(video.n, video.fps, self.config.fps)
        probs = self.scores(video.frames[seen]).numpy()[back]
        labels = [self.config.classes[i] for i in probs.argmax(axis=1)]
        return Prediction(labels, probs, self.config.classes)
