"""Action-segmentation scores as MS-TCN computes them (Farha & Gall, CVPR 2019, its eval.py).

Pure Python over label sequences; only `plot_confusion` imports matplotlib (inside it).

- per-frame accuracy: correct frames / all frames × 100, pooled over every video.
- segmental edit score: per video, (1 − levenshtein(P, Y) / max(|P|, |Y|)) × 100 on the sequences
  of segment labels (runs), then the mean over videos.
- F1@k (k = 10, 25, 50): per video, predicted segments in order; each takes the ground-truth segment
  of the same label with the highest IoU; a true positive if IoU ≥ k/100 and that truth segment is
  not hit yet, else a false positive; unhit truth segments are false negatives. TP, FP, FN are
  summed over all videos before precision, recall and F1 (× 100).
- no background class (every one of our seven primitives counts, idle too).
- MS-TCN's own quirk kept so numbers compare: a video's last segment ends at frame n−1, not n
  (`get_labels_start_end_time` appends the loop index), which shortens it by one frame for IoU.

Also: a confusion matrix (rows truth, columns prediction) and `plot_confusion`, its picture.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

OVERLAPS = (0.10, 0.25, 0.50)


@dataclass(frozen=True)
class Scores:
    """Scores over a set of videos, each in percent (0..100)."""

    videos: int
    frames: int
    accuracy: float
    edit: float
    f1: dict[str, float] = field(default_factory=dict)  # "F1@10" → value

    def to_json(self) -> dict[str, object]:
        return {
            "videos": self.videos,
            "frames": self.frames,
            "accuracy": self.accuracy,
            "edit": self.edit,
            **self.f1,
        }


def segments_of(labels: Sequence[str]) -> tuple[list[str], list[int], list[int]]:
    """(labels, starts, ends) of the runs, as MS-TCN's get_labels_start_end_time (no background)."""
    if not labels:
        return [], [], []
    names, starts, ends = [labels[0]], [0], []
    last = labels[0]
    for i, label in enumerate(labels):
        if label != last:
            names.append(label)
            starts.append(i)
            ends.append(i)
            last = label
    ends.append(len(labels) - 1)  # MS-TCN: the loop's last index, n − 1
    return names, starts, ends


def levenshtein(p: Sequence[str], y: Sequence[str]) -> int:
    """Edit distance between two label sequences (insert, delete, substitute: 1 each)."""
    prev = list(range(len(y) + 1))
    for i in range(1, len(p) + 1):
        cur = [i] + [0] * len(y)
        for j in range(1, len(y) + 1):
            cur[j] = prev[j - 1] if p[i - 1] == y[j - 1] else 1 + min(prev[j], cur[j - 1], prev[j - 1])
        prev = cur
    return prev[-1]


def edit_score(predicted: Sequence[str], truth: Sequence[str]) -> float:
    """MS-TCN's normalised segmental edit score of one video, 0..100."""
    p, y = segments_of(predicted)[0], segments_of(truth)[0]
    if not p and not y:
        return 100.0
    return (1.0 - levenshtein(p, y) / max(len(p), len(y))) * 100.0


def f_counts(predicted: Sequence[str], truth: Sequence[str], overlap: float) -> tuple[int, int, int]:
    """(tp, fp, fn) of one video at an IoU threshold, as MS-TCN's f_score."""
    p_label, p_start, p_end = segments_of(predicted)
    y_label, y_start, y_end = segments_of(truth)
    hits = [False] * len(y_label)
    tp = fp = 0
    for j, label in enumerate(p_label):
        best, best_iou = -1, -float("inf")
        for x in range(len(y_label)):
            inter = min(p_end[j], y_end[x]) - max(p_start[j], y_start[x])
            union = max(p_end[j], y_end[x]) - min(p_start[j], y_start[x])
            iou = (inter / union if union else 0.0) * (label == y_label[x])
            if iou > best_iou:  # first maximum, as numpy's argmax
                best, best_iou = x, iou
        if best >= 0 and best_iou >= overlap and not hits[best]:
            tp += 1
            hits[best] = True
        else:
            fp += 1
    return tp, fp, len(y_label) - sum(hits)


def f1_from_counts(tp: int, fp: int, fn: int) -> float:
    precision = tp / (tp + fp) if tp + fp else 0.0
    recall = tp / (tp + fn) if tp + fn else 0.0
    return 2 * precision * recall / (precision + recall) * 100.0 if precision + recall else 0.0


def score(pairs: Sequence[tuple[Sequence[str], Sequence[str]]]) -> Scores:
    """Scores of (predicted, truth) label sequences, one pair a video, equal lengths each."""
    correct = frames = 0
    edits: list[float] = []
    counts = {k: [0, 0, 0] for k in OVERLAPS}
    for predicted, truth in pairs:
        if len(predicted) != len(truth):
            raise ValueError(f"a video has {len(predicted)} predicted labels but {len(truth)} true ones")
        correct += sum(a == b for a, b in zip(predicted, truth, strict=True))
        frames += len(truth)
        edits.append(edit_score(predicted, truth))
        for k in OVERLAPS:
            tp, fp, fn = f_counts(predicted, truth, k)
            counts[k][0] += tp
            counts[k][1] += fp
            counts[k][2] += fn
    return Scores(
        videos=len(pairs),
        frames=frames,
        accuracy=100.0 * correct / frames if frames else 0.0,
        edit=sum(edits) / len(edits) if edits else 0.0,
        f1={f"F1@{round(k * 100)}": f1_from_counts(*counts[k]) for k in OVERLAPS},
    )


def confusion(
    pairs: Sequence[tuple[Sequence[str], Sequence[str]]], classes: Sequence[str]
) -> list[list[int]]:
    """Frame counts: row = true class, column = predicted class, in the order of `classes`."""
    index = {c: i for i, c in enumerate(classes)}
    matrix = [[0] * len(classes) for _ in classes]
    for predicted, truth in pairs:
        for p, t in zip(predicted, truth, strict=True):
            matrix[index[t]][index[p]] += 1
    return matrix


def plot_confusion(
    matrix: Sequence[Sequence[int]], classes: Sequence[str], path: Path, title: str = ""
) -> None:
    """Row-normalised confusion matrix as a PNG, each cell with its share and frame count."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    shares = [[c / max(1, sum(row)) for c in row] for row in matrix]
    fig, ax = plt.subplots(figsize=(6.4, 5.6), dpi=120)
    image = ax.imshow(shares, cmap="Blues", vmin=0.0, vmax=1.0)
    ax.set_xticks(range(len(classes)), classes, rotation=35, ha="right")
    ax.set_yticks(range(len(classes)), classes)
    ax.set_xlabel("predicted")
    ax.set_ylabel("true")
    for r, row in enumerate(matrix):
        for c, count in enumerate(row):
            if count:
                colour = "white" if shares[r][c] > 0.5 else "black"
                ax.text(
                    c, r, f"{shares[r][c]:.0%}\n{count}", ha="center", va="center", fontsize=7, color=colour
                )
    if title:
        ax.set_title(title, fontsize=10)
    fig.colorbar(image, ax=ax, fraction=0.046, pad=0.04)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
