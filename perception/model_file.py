"""One trained model as one torch file: what it is, how it was built, its weights.

A model file is a single `torch.save`d dict

    {"kind": "recognizer" | "segmenter", "version": int, "config": {...}, "state_dict": {...}}

holding only tensors and plain values (str, int, float, bool, None, lists, dicts), so it is read
with `torch.load(weights_only=True)`: loading a model never unpickles code.

API:
    save_model(path, kind, version, config, state_dict)   # atomic: a crash never leaves half a file
    load_model(path, kind, max_version) -> ModelFile       # every bad file: PerceptionInputError (exit 2)
    load_weights(module, model_file)                       # a state dict that does not fit: exit 2

`config` is whatever the consumer needs to rebuild its network (sizes, class names, fps...);
`version` is the consumer's format version: a file newer than the code that reads it is refused.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from perception.errors import PerceptionInputError
from perception.files import atomic_write

KINDS = ("recognizer", "segmenter")


@dataclass(frozen=True)
class ModelFile:
    """A model file's contents, checked."""

    path: Path
    kind: str
    version: int
    config: dict[str, Any]
    state_dict: dict[str, Any]


def save_model(
    path: Path, kind: str, version: int, config: dict[str, Any], state_dict: dict[str, Any]
) -> None:
    """Write the model file atomically (a temporary file in the same folder, then rename)."""
    import torch

    if kind not in KINDS:
        raise ValueError(f"unknown model kind {kind!r}; one of {', '.join(KINDS)}")
    path = Path(path)
    if str(path.parent) and not path.parent.is_dir():
        raise PerceptionInputError(
            f"cannot write the model: folder {path.parent} does not exist",
            hint="create the folder or choose another -o",
            where=str(path),
        )
    doc = {"kind": kind, "version": int(version), "config": config, "state_dict": dict(state_dict)}
    atomic_write(path, lambda f: torch.save(doc, f))


def load_model(path: Path, kind: str, max_version: int) -> ModelFile:
    """Read and check a model file of `kind`; any problem is a PerceptionInputError naming the file."""
    import torch

    path = Path(path)
    where = str(path)
    if not path.exists():
        raise PerceptionInputError(
            "model file not found", hint="give --model an existing .pt file", where=where
        )
    if not path.is_file():
        raise PerceptionInputError("model path is not a file", hint="give --model a .pt file", where=where)
    try:
        doc = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # noqa: BLE001 - torch raises many kinds for a bad file
        detail = str(exc).strip().splitlines()[0][:200] if str(exc).strip() else type(exc).__name__
        raise PerceptionInputError(
            f"not a readable model file ({detail})",
            hint=f"the file is corrupt or not a mimic {kind} model; train one with `mimic train {kind}`",
            where=where,
        ) from None
    if not isinstance(doc, dict) or not {"kind", "version", "config", "state_dict"} <= set(doc):
        raise PerceptionInputError(
            "not a mimic model file (needs kind, version, config and state_dict)",
            hint=f"train one with `mimic train {kind}`",
            where=where,
        )
    if doc["kind"] != kind:
        raise PerceptionInputError(
            f"this is a {doc['kind']!s} model, not a {kind} model",
            hint=f"give a file made by `mimic train {kind}`",
            where=where,
        )
    version = doc["version"]
    if not isinstance(version, int) or version < 1 or version > max_version:
        raise PerceptionInputError(
            f"{kind} model format version {version!r} is not one this mimic reads (1..{max_version})",
            hint="retrain the model with this version of mimic, or update mimic",
            where=where,
        )
    if not isinstance(doc["config"], dict) or not isinstance(doc["state_dict"], dict):
        raise PerceptionInputError("model file's config or state_dict is not a mapping", where=where)
    return ModelFile(path, kind, version, doc["config"], doc["state_dict"])


def load_weights(module: Any, model: ModelFile) -> None:
    """Load `model.state_dict` into a torch module built from `model.config`; a misfit is exit 2."""
    try:
        module.load_state_dict(model.state_dict, strict=True)
    except (RuntimeError, KeyError, TypeError) as exc:
        first = str(exc).strip().splitlines()[0][:200]
        raise PerceptionInputError(
            f"the weights do not fit the network its config describes ({first})",
            hint=f"the file is damaged or was edited; retrain with `mimic train {model.kind}`",
            where=str(model.path),
        ) from None
