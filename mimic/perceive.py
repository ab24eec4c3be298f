"""A demonstration video becomes key primitives: read, recognise every frame, filter, report.

`perceive(video)` → PerceiveResult (its `to_json()` is DESIGN.md's `mimic perceive` document);
`evaluate(data, split)` scores a model on a data set split before and after every filter;
`plot_bar` draws the paper's Fig. 3 colour bar. torch and OpenCV load inside these functions.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from perception.window_filter import DEFAULT_FILTER, DEFAULT_WINDOW, FILTERS, FilterResult, runs_of

INFERENCE_THREADS = 1  # one thread: inference is light, and a busy machine punishes oversubscription
COLOURS = {
    "idle": "#d9d9d9",
    "move": "#4e79a7",
    "pick": "#f28e2b",
    "place": "#59a14f",
    "push": "#e15759",
    "tilt": "#b07aa1",
    "rotate": "#edc948",
}


def default_model() -> Path:
    """The recogniser shipped with the package (perception/models/recognizer.pt)."""
    import perception

    return Path(perception.__file__).resolve().parent / "models" / "recognizer.pt"


def load_recognizer(model: Path | None) -> Any:
    from perception.errors import PerceptionInputError
    from perception.recognizer import Recognizer

    path = model or default_model()
    if model is None and not path.exists():
        raise PerceptionInputError(
            "the shipped recogniser is missing from this installation",
            hint="reinstall mimic, or train one with `mimic train recognizer` and pass --model",
            where=str(path),
        )
    return Recognizer.load(path)


def window_for(fps: float, model_fps: float, window: int | None) -> int:
    """The filter width in the video's frames: as given, or DEFAULT_WINDOW model frames at its fps."""
    if window is not None:
        return window
    return max(1, round(DEFAULT_WINDOW * fps / model_fps))


@dataclass
class PerceiveResult:
    video: Path
    fps: float
    per_frame: list[str]
    filtered: FilterResult
    filter: str
    window: int
    model: str
    truth: list[str] | None = None
    scores: dict[str, Any] = field(default_factory=dict)
    roles: list[Any] | None = None  # perception.video_roles.Role per segment, when asked for
    seen: list[dict[str, Any]] | None = None  # the objects the opening idle frames show

    def segment_docs(self) -> list[dict[str, Any]]:
        """`segments` of the document: object/target from the roles (None where unsure), with scores."""
        docs = []
        for i, s in enumerate(self.filtered.segments):
            doc: dict[str, Any] = {
                "primitive": s.primitive,
                "start": s.start,
                "end": s.end,
                "object": None,
                "target": None,
            }
            if self.roles is not None:
                r = self.roles[i]
                doc.update(object=r.object, target=r.target)
                doc.update(object_score=round(r.object_score, 4), target_score=round(r.target_score, 4))
            docs.append(doc)
        return docs

    def to_json(self) -> dict[str, Any]:
        doc: dict[str, Any] = {
            "video": str(self.video),
            "frames": len(self.per_frame),
            "fps": self.fps,
            "per_frame": self.per_frame,
            "key_primitives": self.filtered.key_primitives,
            "segments": self.segment_docs(),
            "filter": self.filter,
            "window": self.window,
            "model": self.model,
        }
        if self.truth is not None:
            doc["evaluation"] = self.scores
        return doc


def check_filter(name: str) -> None:
    from perception.errors import PerceptionInputError

    if name not in FILTERS:
        raise PerceptionInputError(f"unknown filter {name!r}", hint=f"one of {', '.join(FILTERS)}")


def perceive(
    video: Path,
    model: Path | None = None,
    filter_name: str = DEFAULT_FILTER,
    window: int | None = None,
    labels: Path | None = None,
    folder_fps: float | None = None,
    roles: bool = True,
    domains: Path | None = None,
    role_classes: list[str] | None = None,
) -> PerceiveResult:
    """Label every frame of `video`, then filter the labels into key primitives; with `roles`, name
    each acting segment's object and target from the video's own frames (mimic.demo_roles), among
    `role_classes` when the demonstration's classes are known (default: every catalog class)."""
    import torch

    from perception.errors import PerceptionInputError
    from perception.labels import read_labels
    from perception.video import read_video

    check_filter(filter_name)
    if window is not None and window < 0:
        raise PerceptionInputError(f"--window must be >= 0, got {window}")
    torch.set_num_threads(INFERENCE_THREADS)
    recognizer = load_recognizer(model)
    config = recognizer.config
    clip = read_video(video, size=(config.height, config.width), folder_fps=folder_fps)
    truth = None
    if labels is not None:
        truth = read_labels(labels)
        if len(truth) != clip.n:
            raise PerceptionInputError(
                f"the labels have {len(truth)} frames but the video {clip.n}", where=str(labels)
            )
    prediction = recognizer.predict(clip)
    w = window_for(clip.fps, config.fps, window)
    filtered = FILTERS[filter_name](prediction.labels, w, prediction.frame_probs())
    result = PerceiveResult(
        video, clip.fps, prediction.labels, filtered, filter_name, w, str(model or default_model()), truth
    )
    if truth is not None:
        result.scores = video_scores(prediction.labels, filtered, truth)
    if roles:
        from mimic.config import BUNDLED_DOMAINS
        from mimic.demo_roles import video_roles

        found = video_roles(video, filtered.segments, domains or BUNDLED_DOMAINS, role_classes, folder_fps)
        result.roles, result.seen = found.roles, found.objects_json()
    return result


def video_scores(per_frame: list[str], filtered: FilterResult, truth: list[str]) -> dict[str, Any]:
    from perception.segmentation_metrics import score

    truth_keys = [s.primitive for s in runs_of(truth)]
    return {
        "truth_key_primitives": truth_keys,
        "key_exact": filtered.key_primitives == truth_keys,
        "raw": score([(per_frame, truth)]).to_json(),
        "filtered": score([(filtered.frame_labels, truth)]).to_json(),
    }


def plot_bar(result: PerceiveResult, path: Path) -> None:
    """The paper's Fig. 3: per-frame primitives and the key primitives' segments (and the truth) as bars."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    rows: list[tuple[str, list[tuple[str, int, int]]]] = [
        ("per frame", [(s.primitive, s.start, s.end) for s in runs_of(result.per_frame)]),
        (
            f"key ({result.filter}, w={result.window})",
            [(s.primitive, s.start, s.end) for s in result.filtered.segments],
        ),
    ]
    if result.truth is not None:
        rows.append(("truth", [(s.primitive, s.start, s.end) for s in runs_of(result.truth)]))
    fig, ax = plt.subplots(figsize=(10, 0.6 + 0.55 * len(rows)), dpi=120)
    for r, (_, spans) in enumerate(reversed(rows)):
        for primitive, start, end in spans:
            ax.barh(
                r, end - start, left=start, height=0.8, color=COLOURS.get(primitive, "#000000"), linewidth=0
            )
    ax.set_yticks(range(len(rows)), [name for name, _ in reversed(rows)])
    ax.set_xlim(0, len(result.per_frame))
    ax.set_xlabel(f"frame ({result.fps:g} fps)")
    ax.set_title(" → ".join(result.filtered.key_primitives), fontsize=8)
    used = [p for p in COLOURS if any(p == s[0] for _, spans in rows for s in spans)]
    ax.legend(
        handles=[Patch(color=COLOURS[p], label=p) for p in used],
        loc="upper center",
        bbox_to_anchor=(0.5, -0.45 if len(rows) < 3 else -0.3),
        ncol=len(used),
        fontsize=7,
        frameon=False,
    )
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


@dataclass
class EvalReport:
    data: Path
    split: str
    model: str
    window: int
    videos: int
    raw: dict[str, Any]
    filters: dict[str, dict[str, Any]]
    classes: list[str]
    confusion: list[list[int]]
    misses: list[dict[str, Any]]
    confusion_png: Path | None = None

    def to_json(self) -> dict[str, Any]:
        return {
            "data": str(self.data),
            "split": self.split,
            "model": self.model,
            "videos": self.videos,
            "window": self.window,
            "raw": self.raw,
            "filters": self.filters,
            "default_filter": DEFAULT_FILTER,
            "confusion": {"classes": self.classes, "matrix": self.confusion},
            "confusion_png": str(self.confusion_png) if self.confusion_png else None,
            "misses": self.misses,
        }


def evaluate(
    data: Path,
    split: str = "test",
    model: Path | None = None,
    window: int | None = None,
    confusion_png: Path | None = None,
    progress: bool = True,
) -> EvalReport:
    """Score a model on a data set split: per frame, and after each filter (key sequence, edit, F1)."""
    import torch

    from perception.errors import PerceptionInputError
    from perception.labels import read_labels
    from perception.segmentation_metrics import confusion, plot_confusion, score
    from perception.train_recognizer import SPLITS, discover
    from perception.video import read_video

    if split not in SPLITS:
        raise PerceptionInputError(f"unknown split {split!r}", hint=f"one of {', '.join(SPLITS)}")
    torch.set_num_threads(INFERENCE_THREADS)
    recognizer = load_recognizer(model)
    config = recognizer.config
    items = [i for i in discover(data) if i.split == split]
    if not items:
        raise PerceptionInputError(f"the data set has no {split} videos", where=str(data))
    truths: list[list[str]] = []
    raws: list[list[str]] = []
    per_filter: dict[str, list[FilterResult]] = {name: [] for name in FILTERS}
    w = 0
    from mimic.output import message

    for k, item in enumerate(items):
        clip = read_video(item.video, size=(config.height, config.width))
        truth = read_labels(item.labels)
        if len(truth) != clip.n:
            raise PerceptionInputError(
                f"the labels have {len(truth)} frames but the video {clip.n}", where=str(item.labels)
            )
        prediction = recognizer.predict(clip)
        w = window_for(clip.fps, config.fps, window)
        probs = prediction.frame_probs()
        for name, fn in FILTERS.items():
            per_filter[name].append(fn(prediction.labels, w, probs))
        truths.append(truth)
        raws.append(prediction.labels)
        if progress and (k + 1) % 10 == 0:
            message(f"evaluated {k + 1}/{len(items)} videos")
    truth_keys = [[s.primitive for s in runs_of(t)] for t in truths]

    def exact(keys: list[list[str]]) -> float:
        return 100.0 * sum(a == b for a, b in zip(keys, truth_keys, strict=True)) / len(keys)

    raw = score(list(zip(raws, truths, strict=True))).to_json()
    raw["key_exact"] = exact([[s.primitive for s in runs_of(r)] for r in raws])
    filters = {}
    for name, results in per_filter.items():
        doc = score([(r.frame_labels, t) for r, t in zip(results, truths, strict=True)]).to_json()
        doc["key_exact"] = exact([r.key_primitives for r in results])
        filters[name] = doc
    matrix = confusion(list(zip(raws, truths, strict=True)), list(config.classes))
    misses = [
        {"id": item.id, "truth": tk, "predicted": r.key_primitives}
        for item, tk, r in zip(items, truth_keys, per_filter[DEFAULT_FILTER], strict=True)
        if r.key_primitives != tk
    ]
    if confusion_png is not None:
        plot_confusion(
            matrix,
            list(config.classes),
            confusion_png,
            title=f"{split} split, per frame: {raw['accuracy']:.1f}% ({len(items)} videos)",
        )
    return EvalReport(
        Path(data),
        split,
        str(model or default_model()),
        w,
        len(items),
        raw,
        filters,
        list(config.classes),
        matrix,
        misses,
        confusion_png,
    )
