"""`mimic sense` and `mimic train segmenter`: a workspace image becomes objects with poses.

The commands only parse arguments and call `mimic.sense`, `mimic.sense_eval` and
`perception.train_segmenter`; torch and OpenCV are imported inside them.
"""

from __future__ import annotations

from pathlib import Path

import typer

from mimic.config import default_domains
from mimic.output import emit_json, message

DETECTOR_NAMES = ("learned", "colour", "oracle")
IMAGE = typer.Argument(None, help="The workspace image (PNG or JPEG, e.g. from `mimic sim render`).")
CALIBRATION = typer.Option(
    None, "--calibration", help="Camera calibration YAML (default: the bundled top camera)."
)
TRUTH = typer.Option(None, "--truth", help="truth.json of the image (for --detector oracle).")
MODEL = typer.Option(None, "--model", help="Segmenter model file (default: the bundled one).")
SHOW = typer.Option(None, "--show", help="Draw masks, centres, axes, classes and scores to this PNG.")
SCENE_OUT = typer.Option(None, "--scene-out", help="Write the sensed poses as a scene file (YAML).")
EVALUATE = typer.Option(
    None, "--evaluate", help="Instead of one image: measure the detectors on this data set's split."
)
DOMAINS = typer.Option(default_domains(), "--domains", help="Folder with objects.yaml.")
DATA = typer.Option(..., "--data", help="A scene data set (from `mimic dataset scenes`).")
TRAIN_DATA = typer.Option(
    ...,
    "--data",
    help="A scene data set (from `mimic dataset scenes`); give --data again to train on several together.",
)
OUTPUT = typer.Option(..., "-o", "--output", help="Model file to write (.pt).")
INIT = typer.Option(None, "--init", help="Start from this model's weights (fine-tuning).")


def register(app: typer.Typer, train: typer.Typer) -> None:
    """Add `sense` to the top level and `segmenter` to the `train` group."""
    app.command("sense")(sense_cmd)
    train.command("segmenter")(train_segmenter_cmd)


def sense_cmd(
    image: Path = IMAGE,
    calibration: Path = CALIBRATION,
    detector: str = typer.Option("learned", "--detector", help="learned, colour or oracle."),
    truth: Path = TRUTH,
    model: Path = MODEL,
    show: Path = SHOW,
    scene_out: Path = SCENE_OUT,
    evaluate: Path = EVALUATE,
    split: str = typer.Option("test", "--split", help="With --evaluate: train, val or test."),
    detectors: str = typer.Option(
        "learned,colour,oracle", "--detectors", help="With --evaluate: the detectors to compare."
    ),
    limit: int = typer.Option(0, "--limit", help="With --evaluate: at most this many images (0: all)."),
    domains: Path = DOMAINS,
    as_json: bool = typer.Option(False, "--json", help="Print one JSON document on stdout."),
) -> None:
    """Find the objects in a workspace image: class, instance, x, y, theta in the robot's base frame."""
    from kb.errors import InputError

    if evaluate is not None:
        _evaluate(evaluate, split, detectors, limit, calibration, model, domains, as_json)
        return
    if image is None:
        raise InputError(
            "give an IMAGE to sense (or --evaluate DIR)", "e.g. `mimic sense top.png --json`", "S100"
        )
    if detector not in DETECTOR_NAMES:
        raise InputError(
            f"unknown detector {detector!r}", f"choose one of {', '.join(DETECTOR_NAMES)}", "S104"
        )
    if detector == "oracle" and truth is None:
        raise InputError(
            "--detector oracle needs --truth truth.json", "render with `--truth` to get one", "S105"
        )
    for out, suffix, what in ((show, ".png", "--show"), (scene_out, ".yaml", "--scene-out")):
        if out is not None:
            _check_output(out, suffix, what)
    from mimic.sense import draw_figure, make_sensor, read_image, write_sensed_scene

    pixels = read_image(image)
    sensor = make_sensor(detector, calibration=calibration, truth=truth, model=model, domains=domains)
    if sensor.unknown_classes:
        message(
            f"warning: the segmenter never learned {len(sensor.unknown_classes)} catalog class(es): "
            f"{', '.join(sensor.unknown_classes)}; it cannot see them (retrain with `mimic train segmenter`)"
        )
    result = sensor.sense_array(pixels, str(image))
    if show is not None:
        draw_figure(pixels, result, show)
    if scene_out is not None:
        for warning in write_sensed_scene(scene_out, result):
            message(f"warning: {warning}")
    if as_json:
        emit_json(result.to_json())
        return
    if not result.objects:
        message(f"{image}: no objects found")
    for o in result.objects:
        theta = "-" if o.theta is None else f"{o.theta:+.3f}"
        message(f"{o.instance:<16} x {o.x:.3f}  y {o.y:+.3f}  theta {theta:>6}  score {o.score:.2f}")


def _check_output(path: Path, suffix: str, what: str) -> None:
    from kb.errors import InputError

    if path.suffix.lower() != suffix:
        raise InputError(f"{what} {path} must end in {suffix}", f"name it like out{suffix}", "S106")
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise InputError(f"cannot write {path}: folder {folder} does not exist", "create it first", "S106")


def _evaluate(
    data: Path,
    split: str,
    detectors: str,
    limit: int,
    calibration: Path | None,
    model: Path | None,
    domains: Path,
    as_json: bool,
) -> None:
    from kb.errors import InputError
    from mimic import sense_eval
    from mimic.sense import make_sensor

    names = [d.strip() for d in detectors.split(",") if d.strip()]
    bad = [n for n in names if n not in DETECTOR_NAMES]
    if bad or not names:
        raise InputError(
            f"unknown detector(s) {', '.join(bad) or '(none)'}", f"use {','.join(DETECTOR_NAMES)}", "S104"
        )
    if split not in ("train", "val", "test"):
        raise InputError(f"unknown split {split!r}", "use train, val or test", "S107")

    def make(name: str, truth: object = None) -> object:
        return make_sensor(name, calibration=calibration, truth=truth, model=model, domains=domains)  # type: ignore[arg-type]

    def progress(name: str, k: int, n: int) -> None:
        if k == n or k % 50 == 0:
            message(f"{name}: {k}/{n} images")

    reports = sense_eval.evaluate(data, split, names, make, limit=limit or None, progress=progress)
    if as_json:
        emit_json({"data": str(data), "split": split, "detectors": [r.to_json() for r in reports]})
    else:
        message(sense_eval.table(reports))


def train_segmenter_cmd(
    data: list[Path] = TRAIN_DATA,
    output: Path = OUTPUT,
    epochs: int = typer.Option(
        12,
        "--epochs",
        help="At most this many epochs (early stopping may end sooner); 0 with --init only refits the "
        "model's object margin and height factors.",
    ),
    seed: int = typer.Option(0, "--seed", help="Seed of the weights and the batch order."),
    resume: bool = typer.Option(False, "--resume", help="Continue from DATA/runs/segmenter/checkpoint.pt."),
    size: int = typer.Option(256, "--size", help="Network input size (the 600x600 image is shrunk to it)."),
    patience: int = typer.Option(
        4, "--patience", help="Stop after this many epochs without a better val loss."
    ),
    max_train: int = typer.Option(0, "--max-train", help="Use at most this many training images (0: all)."),
    crops: int = typer.Option(2, "--crops", help="Training crops of each image per epoch."),
    lr: float = typer.Option(3e-3, "--lr", help="Peak learning rate (Adam, cosine schedule)."),
    init: Path = INIT,
    threads: int = typer.Option(
        2, "--threads", help="torch threads (1 is faster on a machine busy with other work)."
    ),
    max_minutes: float = typer.Option(
        0, "--max-minutes", help="Stop after this much training (0: no limit)."
    ),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON document on stdout."),
) -> None:
    """Train the instance segmenter on a scene data set; writes the model and MODEL.json beside it."""
    import json

    from kb.errors import InputError
    from mimic.sense import calibration_of_truth
    from perception.train_segmenter import train_segmenter

    if output.suffix != ".pt":
        raise InputError(f"-o {output} must end in .pt", "name it like segmenter.pt", "S108")
    if not output.parent.is_dir() and str(output.parent):
        raise InputError(f"cannot write {output}: folder {output.parent} does not exist", None, "S108")
    if epochs < 0 or seed < 0 or size < 64 or size % 16:
        raise InputError(
            "--epochs must be >= 0, --seed >= 0, --size a multiple of 16 and >= 64", None, "S109"
        )
    for folder in data:
        if not folder.is_dir():
            raise InputError(
                f"data folder {folder} does not exist", "make one with `mimic dataset scenes`", "S109"
            )
    report = train_segmenter(
        data,
        output,
        epochs=epochs,
        seed=seed,
        resume=resume,
        size=size,
        patience=patience,
        max_train=max_train or None,
        crops_per_image=crops,
        max_minutes=max_minutes or None,
        lr=lr,
        init=init,
        threads=max(1, threads),
        calibration_of=calibration_of_truth,
        message=message,
    )
    side = output.with_suffix(".json")
    side.write_text(json.dumps(report.to_json(), indent=2) + "\n", encoding="utf-8")
    if as_json:
        emit_json(report.to_json())
    elif epochs == 0:
        message(
            f"wrote {output} (the weights of {init}; object margin {report.fg_margin:.2f}, "
            "height factors refitted)"
        )
    else:
        message(
            f"wrote {output} ({len(report.classes)} classes; best epoch {report.best_epoch} of "
            f"{report.epochs_run}, val loss {report.best_val_loss:.4f}, {report.seconds / 60:.1f} min)"
        )
