"""Per-frame primitive labels on disk: CSV with a header `frame,primitive`, one row a frame from 0.

`read_labels(path)` checks every row (errors name `file:line`, exit 2); `write_labels` writes the
same format. The seven primitives, in the order the recogniser's outputs use, are PRIMITIVES.
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from pathlib import Path

from perception.errors import PerceptionInputError

PRIMITIVES = ("idle", "move", "pick", "place", "push", "tilt", "rotate")
HEADER = ["frame", "primitive"]


def parse_labels(text: str, where: str) -> list[str]:
    """The labels of a CSV text, frame 0 first; `where` names the file in errors."""
    rows = list(csv.reader(text.splitlines()))
    if not rows or [c.strip() for c in rows[0]] != HEADER:
        raise PerceptionInputError(
            "a labels file starts with the header `frame,primitive`",
            hint="one row per frame after it: `0,idle`",
            where=f"{where}:1",
        )
    labels: list[str] = []
    for line, row in enumerate(rows[1:], start=2):
        if not row or all(not c.strip() for c in row):
            continue
        if len(row) != 2:
            raise PerceptionInputError(f"expected 2 columns, got {len(row)}", where=f"{where}:{line}")
        frame_text, primitive = row[0].strip(), row[1].strip()
        if not frame_text.isdigit() or int(frame_text) != len(labels):
            raise PerceptionInputError(
                f"frame {frame_text!r} out of order: expected {len(labels)}",
                hint="frames are numbered from 0, one row each, in order",
                where=f"{where}:{line}",
            )
        if primitive not in PRIMITIVES:
            raise PerceptionInputError(
                f"unknown primitive {primitive!r}",
                hint=f"one of {', '.join(PRIMITIVES)}",
                where=f"{where}:{line}",
            )
        labels.append(primitive)
    if not labels:
        raise PerceptionInputError("the labels file has no frames", where=where)
    return labels


def read_labels(path: Path) -> list[str]:
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise PerceptionInputError("labels file not found", where=str(path)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise PerceptionInputError(
            f"cannot read the labels file ({type(exc).__name__})", where=str(path)
        ) from None
    return parse_labels(text, str(path))


def write_labels(path: Path, labels: Sequence[str]) -> None:
    with open(path, "w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(HEADER)
        writer.writerows([i, label] for i, label in enumerate(labels))
