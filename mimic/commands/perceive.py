"""`mimic perceive` and `mimic train recognizer`: a demonstration video becomes key primitives.

The commands only parse arguments and call `mimic.perceive` / `perception.train_recognizer`; torch
and OpenCV load inside them, never when the command line starts.
"""

from __future__ import annotations

from pathlib import Path

import typer

from mimic.output import emit_json, message

JSON = typer.Option(False, "--json", help="Print one JSON document on stdout.")
VIDEO_OPT = typer.Argument(None, help="A video OpenCV reads (mp4, avi, ...) or a folder of frames.")
MODEL_OPT = typer.Option(None, "--model", help="Recogniser model file (default: the shipped one).")
FILTER_NAME_OPT = typer.Option(
    "grammar",
    "--filter",
    help="grammar (default: viterbi over what a hand can do), viterbi, window (Algorithm 1) or runs.",
)
WINDOW_OPT = typer.Option(None, "--window", help="Filter width w in video frames (default 0.4 s).")
PLOT_OPT = typer.Option(None, "--plot", help="Draw the per-frame / key-primitive colour bar (PNG).")
LABELS_OPT = typer.Option(None, "--labels", help="True labels (CSV frame,primitive): adds scores.")
FPS_OPT = typer.Option(None, "--fps", help="Frame rate of a folder of frames (default 15).")
STEPS_OUT_OPT = typer.Option(
    None,
    "--steps-out",
    help="Write the demonstration as a script's objects and steps (YAML) to check and edit.",
)
OBJECTS_OPT = typer.Option(
    None, "--objects", help="The demonstration's classes when known (a,b,c): roles are chosen among them."
)
ROLES_OPT = typer.Option(
    True, "--roles/--no-roles", help="Name each segment's object and target from the video (default on)."
)
EVALUATE_OPT = typer.Option(None, "--evaluate", help="Score the model on a data set folder instead.")
SPLIT_OPT = typer.Option("test", "--split", help="With --evaluate: train, val or test.")
CONFUSION_OPT = typer.Option(None, "--confusion", help="With --evaluate: confusion matrix PNG.")
DATA_OPT = typer.Option(..., "--data", help="Data set folder (manifest.json) or videos + labels CSVs.")
OUTPUT_OPT = typer.Option(..., "-o", "--output", help="Model file to write (.pt).")
EPOCHS_OPT = typer.Option(30, "--epochs", help="At most this many epochs.")
SEED_OPT = typer.Option(0, "--seed", help="Seed of the weights and the windows drawn.")
INIT_OPT = typer.Option(None, "--init", help="Fine-tune this recogniser instead of starting afresh.")
RESUME_OPT = typer.Option(False, "--resume", help="Continue from the run folder's checkpoint.")
RUN_DIR_OPT = typer.Option(None, "--run-dir", help="Checkpoint, config and metrics (default DATA/runs/).")
PATIENCE_OPT = typer.Option(6, "--patience", help="Stop after this many epochs without a better val score.")
MOTION_OPT = typer.Option("diff", "--motion", help="diff (frame + its difference) or none (RGB only).")
SIZE_OPT = typer.Option("64x96", "--size", help="Network input HEIGHTxWIDTH.")
LR_OPT = typer.Option(2e-3, "--lr", help="Adam's learning rate.")
MAX_MINUTES_OPT = typer.Option(None, "--max-minutes", help="Start no new epoch after this long.")
CLIP_OPT = typer.Option(64, "--clip", help="Frames in each training window.")
BATCH_OPT = typer.Option(8, "--batch", help="Windows per training step.")
CHANNELS_OPT = typer.Option("16,32,64,96", "--channels", help="Output channels of the four conv blocks.")
THREADS_OPT = typer.Option(2, "--threads", help="torch CPU threads (1 on a busy machine).")


def register(app: typer.Typer, train: typer.Typer) -> None:
    """Add `perceive` to the top level and `recognizer` to the `train` group."""

    @app.command()
    def perceive(
        video: Path = VIDEO_OPT,
        model: Path = MODEL_OPT,
        filter_name: str = FILTER_NAME_OPT,
        window: int = WINDOW_OPT,
        plot: Path = PLOT_OPT,
        labels: Path = LABELS_OPT,
        fps: float = FPS_OPT,
        evaluate: Path = EVALUATE_OPT,
        split: str = SPLIT_OPT,
        confusion: Path = CONFUSION_OPT,
        steps_out: Path = STEPS_OUT_OPT,
        roles: bool = ROLES_OPT,
        objects: str = OBJECTS_OPT,
        as_json: bool = JSON,
    ) -> None:
        """Recognise the primitives a person demonstrates in a video; print the key primitives."""
        from perception.errors import PerceptionInputError

        if (video is None) == (evaluate is None):
            raise PerceptionInputError(
                "give a VIDEO to perceive, or --evaluate DATA to score the model on a data set (not both)"
            )
        if evaluate is not None:
            if steps_out is not None:
                raise PerceptionInputError(
                    "--steps-out writes one VIDEO's steps; it does not go with --evaluate"
                )
            _evaluate(evaluate, split, model, window, confusion, as_json)
            return
        from mimic.perceive import perceive as run_perceive
        from mimic.perceive import plot_bar

        if steps_out is not None:
            from mimic.demo_roles import check_steps_out

            if not roles:
                raise PerceptionInputError("--steps-out needs the roles", hint="drop --no-roles")
            check_steps_out(steps_out)  # before the work: a bad path costs nothing
        if plot is not None:
            _check_parent(plot)
        role_classes = _classes(objects) if objects else None
        result = run_perceive(
            video, model, filter_name, window, labels, fps, roles=roles, role_classes=role_classes
        )
        if plot is not None:
            plot_bar(result, plot)
        if steps_out is not None:
            _write_steps(result, video, steps_out)
        if as_json:
            emit_json(result.to_json())
        else:
            message(f"{video}: {len(result.per_frame)} frames at {result.fps:g} fps")
            message("key primitives: " + ", ".join(result.filtered.key_primitives))
            if result.roles is not None:
                message("steps: " + ", ".join(_step_text(d) for d in result.segment_docs()))
            if result.truth is not None:
                s = result.scores
                message(
                    f"per-frame accuracy {s['raw']['accuracy']:.1f}%, key sequence "
                    f"{'exact' if s['key_exact'] else 'WRONG: truth ' + ', '.join(s['truth_key_primitives'])}"
                )
        if plot is not None:
            message(f"wrote {plot}")

    @train.command("recognizer")
    def recognizer(
        data: Path = DATA_OPT,
        output: Path = OUTPUT_OPT,
        epochs: int = EPOCHS_OPT,
        seed: int = SEED_OPT,
        init: Path = INIT_OPT,
        resume: bool = RESUME_OPT,
        run_dir: Path = RUN_DIR_OPT,
        patience: int = PATIENCE_OPT,
        motion: str = MOTION_OPT,
        size: str = SIZE_OPT,
        lr: float = LR_OPT,
        max_minutes: float = MAX_MINUTES_OPT,
        threads: int = THREADS_OPT,
        clip: int = CLIP_OPT,
        batch: int = BATCH_OPT,
        channels: str = CHANNELS_OPT,
        as_json: bool = JSON,
    ) -> None:
        """Train the primitive recogniser (CNN + LSTM) on labelled demonstration videos."""
        from perception.errors import PerceptionInputError
        from perception.recognizer import MOTIONS
        from perception.train_recognizer import TrainOptions, train

        if motion not in MOTIONS:
            raise PerceptionInputError(f"unknown --motion {motion!r}", hint=f"one of {', '.join(MOTIONS)}")
        try:
            height, width = (int(v) for v in size.lower().split("x"))
        except ValueError:
            raise PerceptionInputError(f"--size must be HEIGHTxWIDTH, like 64x96, not {size!r}") from None
        try:
            convs = tuple(int(c) for c in channels.split(","))
        except ValueError:
            raise PerceptionInputError(
                f"--channels must be whole numbers like 16,32,64,96, not {channels!r}"
            ) from None
        if min(epochs, threads, clip, batch) < 1 or patience < 0 or height < 16 or width < 16:
            raise PerceptionInputError(
                "--epochs, --threads, --clip and --batch must be >= 1, --patience >= 0, --size at least 16x16"
            )
        if min(convs) < 4 or any(c % 4 for c in convs):
            raise PerceptionInputError("--channels: one or more numbers, each a multiple of 4")
        _check_parent(output)
        report = train(
            TrainOptions(
                data=data,
                output=output,
                epochs=epochs,
                seed=seed,
                init=init,
                resume=resume,
                run_dir=run_dir,
                patience=patience,
                motion=motion,
                height=height,
                width=width,
                lr=lr,
                max_minutes=max_minutes,
                threads=threads,
                clip=clip,
                batch=batch,
                channels=convs,
            ),
            log=message,
        )
        if as_json:
            emit_json(report.to_json())
        message(
            f"wrote {output}: best val accuracy {report.val_accuracy:.1%} at epoch {report.best_epoch} "
            f"of {report.epochs_run} ({report.seconds / 60:.1f} min); run files in {report.run_dir}"
        )


def _evaluate(
    data: Path, split: str, model: Path | None, window: int | None, png: Path | None, as_json: bool
) -> None:
    from mimic.perceive import evaluate

    if png is not None:
        _check_parent(png)
    report = evaluate(data, split, model, window, png)
    if as_json:
        emit_json(report.to_json())
        return
    message(f"{report.videos} {split} videos, window {report.window}")
    rows = [("per frame (no filter)", report.raw)] + [(f"filter {k}", v) for k, v in report.filters.items()]
    for name, s in rows:
        message(
            f"{name:24s} acc {s['accuracy']:5.1f}  key exact {s['key_exact']:5.1f}  edit {s['edit']:5.1f}  "
            f"F1@10 {s['F1@10']:5.1f}  F1@25 {s['F1@25']:5.1f}  F1@50 {s['F1@50']:5.1f}"
        )


def _classes(objects: str) -> list[str]:
    """--objects a,b,c: catalog classes (exit 2 naming an unknown one)."""
    from kb.errors import InputError
    from mimic.sense import catalog_classes

    names = [n.strip() for n in objects.split(",") if n.strip()]
    known = {c.name for c in catalog_classes()}
    unknown = [n for n in names if n not in known]
    if unknown or not names:
        raise InputError(
            f"--objects: {', '.join(unknown) or 'nothing given'} not in the catalog",
            "name catalog classes, like --objects apple,plate",
            "D020",
        )
    return names


def _step_text(seg: dict[str, object]) -> str:
    from mimic.demo_roles import ARITY

    args = [seg.get("object"), seg.get("target")][: ARITY.get(str(seg["primitive"]), 0)]
    return " ".join([str(seg["primitive"]), *(str(a) if a else "?" for a in args)])


def _write_steps(result: object, video: Path, path: Path) -> None:
    from kb.yamlio import atomic_write_text
    from mimic.demo_roles import steps_script
    from mimic.perceive import PerceiveResult

    assert isinstance(result, PerceiveResult)
    text, warnings = steps_script(result.segment_docs(), str(video), result.seen)
    atomic_write_text(path, text)
    for w in warnings:
        message(f"warning: {w}")
    message(f"wrote {path}" + (f" ({len(warnings)} step(s) marked FIXME to edit)" if warnings else ""))


def _check_parent(path: Path) -> None:
    from perception.errors import PerceptionInputError

    if str(path.parent) and not path.parent.is_dir():
        raise PerceptionInputError(
            f"folder {path.parent} does not exist", hint="create it first", where=str(path)
        )
