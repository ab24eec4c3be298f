"""A model-agnostic training loop: epochs, a progress bar, early stopping, checkpoints, resume.

    from perception.training import FitConfig, fit

    result = fit(
        model, optimizer,
        batches=lambda epoch: make_batches(epoch),  # a list (or sized iterable) of batches
        step=lambda batch: train_step(batch),        # forward + backward + optimizer.step(); returns the loss
        validate=lambda: val_accuracy(),             # called under torch.no_grad() with model.eval()
        config=FitConfig(epochs=30, patience=5, run_dir=Path("runs/recognizer"), metric="val_acc"),
        settings={"lr": 1e-3, ...},                  # what built the model; saved to run_dir/config.json
    )
    result.best_metric, result.best_epoch, result.history, result.stopped_early

The loop knows nothing of the model's inputs. `step` does the whole optimisation step, so a model
with its own loss, clipping or scheduler still fits. After `fit` returns, the model holds the
best epoch's weights (by `metric`, higher better unless `FitConfig.higher_is_better` is False).

Files in `run_dir`:
- `checkpoint.pt`: written at the end of every epoch (atomically): model, optimizer, best weights,
  history, the epochs without improvement, torch's RNG state. `resume=True` continues from it;
  it refuses (PerceptionInputError, exit 2) a checkpoint whose settings differ from this run's.
- `config.json`: the settings and the FitConfig; `metrics.json`: per-epoch loss, metric, seconds,
  and the best epoch, rewritten every epoch.

`FitConfig.max_seconds` is a wall-time budget: once spent, the epoch under way ends after its current
batch (validated and recorded as usual) and no new one starts (reported as stopping early).

Resumes reproduce a fresh run only when `batches(epoch)` seeds its own draws from the epoch number.
The progress bar (rich) goes to stderr with the running loss and the last validation metric;
`FitConfig.progress=False` silences it (tests).
"""

from __future__ import annotations

import json
import math
import sys
import time
from collections.abc import Callable, Iterable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from perception.errors import PerceptionInputError
from perception.files import atomic_write

CHECKPOINT = "checkpoint.pt"


@dataclass(frozen=True)
class FitConfig:
    """How long to train and where to keep the run's files."""

    epochs: int
    run_dir: Path
    patience: int = 5  # epochs without a better metric before stopping; 0 = never stop early
    metric: str = "val_acc"  # the name shown and saved for what `validate` returns
    higher_is_better: bool = True
    resume: bool = False
    progress: bool = True
    max_seconds: float | None = None  # wall-time budget: training ends at the first batch past it


@dataclass(frozen=True)
class EpochRecord:
    epoch: int  # from 1
    loss: float  # mean training loss over the epoch's batches
    metric: float  # what validate() returned after the epoch
    seconds: float


@dataclass
class FitResult:
    best_epoch: int
    best_metric: float
    history: list[EpochRecord] = field(default_factory=list)
    stopped_early: bool = False
    resumed_from: int = 0  # the epoch a resumed run picked up after (0: a fresh run)


def fit(
    model: Any,
    optimizer: Any,
    batches: Callable[[int], Iterable[Any]],
    step: Callable[[Any], float],
    validate: Callable[[], float],
    config: FitConfig,
    settings: dict[str, Any] | None = None,
) -> FitResult:
    """Train `model` for up to `config.epochs` epochs; return the history, the model at its best."""
    import torch

    run_dir = Path(config.run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    settings = dict(settings or {})
    better = (lambda a, b: a > b) if config.higher_is_better else (lambda a, b: a < b)
    result = FitResult(best_epoch=0, best_metric=-math.inf if config.higher_is_better else math.inf)
    best_state = _copy_state(model)
    bad_epochs = 0
    ckpt_path = run_dir / CHECKPOINT
    if config.resume and ckpt_path.exists():
        ckpt = _read_checkpoint(ckpt_path, settings)
        model.load_state_dict(ckpt["model"])
        optimizer.load_state_dict(ckpt["optimizer"])
        best_state = ckpt["best_state"]
        torch.set_rng_state(ckpt["rng"])
        result.history = [EpochRecord(**h) for h in ckpt["history"]]
        result.best_epoch, result.best_metric = ckpt["best_epoch"], ckpt["best_metric"]
        bad_epochs = ckpt["bad_epochs"]
        result.resumed_from = len(result.history)
    _write_json(run_dir / "config.json", {"settings": settings, "fit": _jsonable(asdict(config))})

    start = len(result.history) + 1
    stop = config.patience > 0 and bad_epochs >= config.patience
    began = time.perf_counter()
    with _Progress(config) as bar:
        for epoch in range(start, config.epochs + 1):
            if stop:
                break
            t0 = time.perf_counter()
            work = batches(epoch)
            total = len(work) if hasattr(work, "__len__") else None  # type: ignore[arg-type]
            bar.start_epoch(epoch, total)
            model.train()
            losses: list[float] = []
            for batch in work:
                losses.append(float(step(batch)))
                bar.advance(sum(losses) / len(losses))
                if config.max_seconds is not None and time.perf_counter() - began >= config.max_seconds:
                    break  # the budget is spent mid-epoch: validate what there is and stop
            model.eval()
            with torch.no_grad():
                metric = float(validate())
            record = EpochRecord(epoch, sum(losses) / max(1, len(losses)), metric, time.perf_counter() - t0)
            result.history.append(record)
            if better(metric, result.best_metric) or result.best_epoch == 0:
                result.best_metric, result.best_epoch = metric, epoch
                best_state = _copy_state(model)
                bad_epochs = 0
            else:
                bad_epochs += 1
            stop = config.patience > 0 and bad_epochs >= config.patience
            if config.max_seconds is not None and time.perf_counter() - began >= config.max_seconds:
                stop = True
            bar.end_epoch(record, result.best_metric)
            _save_checkpoint(ckpt_path, model, optimizer, best_state, result, bad_epochs, settings)
            _write_json(run_dir / "metrics.json", _metrics(result, config))
    result.stopped_early = stop and len(result.history) < config.epochs
    model.load_state_dict(best_state)
    _write_json(run_dir / "metrics.json", _metrics(result, config))
    return result


def _copy_state(model: Any) -> dict[str, Any]:
    return {k: v.detach().clone() for k, v in model.state_dict().items()}


def _save_checkpoint(
    path: Path,
    model: Any,
    optimizer: Any,
    best_state: dict[str, Any],
    result: FitResult,
    bad: int,
    settings: dict[str, Any],
) -> None:
    import torch

    doc = {
        "model": model.state_dict(),
        "optimizer": optimizer.state_dict(),
        "best_state": best_state,
        "best_epoch": result.best_epoch,
        "best_metric": result.best_metric,
        "bad_epochs": bad,
        "history": [asdict(h) for h in result.history],
        "rng": torch.get_rng_state(),
        "settings": json.loads(json.dumps(_jsonable(settings))),
    }
    atomic_write(path, lambda f: torch.save(doc, f))


def _read_checkpoint(path: Path, settings: dict[str, Any]) -> dict[str, Any]:
    import torch

    try:
        ckpt = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # noqa: BLE001 - any unreadable checkpoint is the same user problem
        raise PerceptionInputError(
            f"cannot read the checkpoint ({type(exc).__name__})",
            hint="delete it to start afresh, or drop --resume",
            where=str(path),
        ) from None
    saved = ckpt.get("settings") if isinstance(ckpt, dict) else None
    if saved != json.loads(json.dumps(_jsonable(settings))):
        raise PerceptionInputError(
            "the checkpoint was made with other training settings than this run's",
            hint="resume with the same data, model and options, or drop --resume (or delete the checkpoint)",
            where=str(path),
        )
    return ckpt  # type: ignore[no-any-return]


def _metrics(result: FitResult, config: FitConfig) -> dict[str, Any]:
    return {
        "metric": config.metric,
        "best_epoch": result.best_epoch,
        "best": result.best_metric if result.best_epoch else None,
        "stopped_early": result.stopped_early,
        "epochs": [asdict(h) for h in result.history],
    }


def _jsonable(value: Any) -> Any:
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, Path):
        return str(value)
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _write_json(path: Path, doc: Any) -> None:
    text = json.dumps(_jsonable(doc), indent=2) + "\n"
    atomic_write(path, lambda f: f.write(text), binary=False)


class _Progress:
    """A rich progress bar on stderr: one task per epoch, loss and validation metric in its text.

    When stderr is no terminal (a log file, CI), rich draws nothing until the end, so each epoch
    also writes one plain line there.
    """

    def __init__(self, config: FitConfig) -> None:
        self.config = config
        self.progress: Any = None
        self.task: Any = None
        self.last = "-"
        self.plain = False

    def __enter__(self) -> _Progress:
        if self.config.progress:
            from rich.console import Console
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

            console = Console(file=sys.stderr)
            self.plain = not console.is_terminal
            self.progress = Progress(
                TextColumn("epoch {task.fields[epoch]}/{task.fields[epochs]}"),
                BarColumn(),
                MofNCompleteColumn(),
                TextColumn("loss {task.fields[loss]}  {task.fields[name]} {task.fields[metric]}"),
                TimeElapsedColumn(),
                console=console,
                transient=False,
                disable=self.plain,
            )
            self.progress.__enter__()
        return self

    def start_epoch(self, epoch: int, total: int | None) -> None:
        if self.progress is None:
            return
        self.task = self.progress.add_task(
            "",
            total=total,
            epoch=epoch,
            epochs=self.config.epochs,
            loss="-",
            name=self.config.metric,
            metric=self.last,
        )

    def advance(self, loss: float) -> None:
        if self.progress is not None:
            self.progress.update(self.task, advance=1, loss=f"{loss:.4f}")

    def end_epoch(self, record: EpochRecord, best: float) -> None:
        self.last = f"{record.metric:.4f} (best {best:.4f})"
        if self.progress is not None:
            self.progress.update(self.task, loss=f"{record.loss:.4f}", metric=self.last)
        if self.plain:
            sys.stderr.write(
                f"epoch {record.epoch}/{self.config.epochs} loss {record.loss:.4f} "
                f"{self.config.metric} {self.last} {record.seconds:.0f} s\n"
            )
            sys.stderr.flush()

    def __exit__(self, *exc: object) -> None:
        if self.progress is not None:
            self.progress.__exit__(None, None, None)
