"""`mimic sim demonstrate` and `mimic dataset demos`: a person demonstrates in the simulated cell."""

from __future__ import annotations

from pathlib import Path

import typer

from mimic.config import default_domains
from mimic.output import emit_json, message

DOMAINS = typer.Option(default_domains(), "--domains", help="Folder with objects.yaml and tasks/.")
JSON = typer.Option(False, "--json", help="Print one JSON document on stdout.")
SCRIPT = typer.Argument(None, help="A demonstration script (YAML: objects and steps).")
VIDEO = typer.Option(..., "-o", "--output", help="Video to write (.mp4, or .avi).")
LABELS = typer.Option(None, "--labels", help="Per-frame labels to write (CSV: frame,primitive).")
FOLDER = typer.Option(..., "-o", "--output", help="Folder of the data set (made if missing).")


def demonstrate(
    script: Path = SCRIPT,
    task: str = typer.Option(
        None, "--task", help="Render a task file's demonstration instead (NAME or file)."
    ),
    output: Path = VIDEO,
    labels: Path = LABELS,
    seed: int = typer.Option(
        0, "--seed", help="Seed of everything drawn: poses, hand, light, camera jitter."
    ),
    camera: str = typer.Option("side", "--camera", help="side, top or front."),
    fps: int = typer.Option(30, "--fps", help="Frames per second of the video (physics runs at 240 Hz)."),
    domains: Path = DOMAINS,
    as_json: bool = JSON,
) -> None:
    """Render a person demonstrating a script in the cell: a 360x240 video and its labels."""
    from kb.errors import InputError
    from mimic.demonstrations import (
        VIDEO_SUFFIXES,
        check_output,
        label_counts,
        load_script,
        render_script,
        script_of_task,
        write_labels,
        write_video,
    )

    if (script is None) == (task is None):
        raise InputError(
            "give a script file or --task NAME (one of them)",
            "e.g. `mimic sim demonstrate --task pour-water -o demo.mp4`",
            "D022",
        )
    check_output(output, VIDEO_SUFFIXES, "the video")
    if labels is not None:
        check_output(labels, (".csv",), "the labels")
    demo = script_of_task(task, domains) if task is not None else load_script(script, domains)
    result = render_script(demo, seed=seed, camera=camera, fps=fps, domains=domains)
    write_video(output, result.frames, fps)
    if labels is not None:
        write_labels(labels, result.labels)
    doc = {
        "video": str(output),
        "labels": None if labels is None else str(labels),
        "frames": len(result.frames),
        "fps": fps,
        "camera": camera,
        "seed": seed,
        "steps": demo.step_texts(),
        "key_primitives": result.key_primitives,
        "label_counts": label_counts(result.labels),
        "scene": [{"class": o.cls, "x": o.x, "y": o.y, "theta": o.theta} for o in result.scene],
        "seconds": round(result.wall_seconds, 2),
    }
    if as_json:
        emit_json(doc)
    else:
        message(
            f"wrote {output}: {len(result.frames)} frames at {fps} fps ({len(result.frames) / fps:.1f} s), "
            f"{' '.join(result.key_primitives)}" + (f"; labels in {labels}" if labels else "")
        )


def demos(
    n: int = typer.Option(..., "--n", help="How many videos."),
    seed: int = typer.Option(0, "--seed", help="Video i is drawn from seed SEED*1000000 + i."),
    output: Path = FOLDER,
    jobs: int = typer.Option(2, "--jobs", help="Videos rendered at once (processes)."),
    fps: int = typer.Option(15, "--fps", help="Frames per second."),
    domains: Path = DOMAINS,
    as_json: bool = JSON,
) -> None:
    """Render a data set of labelled demonstrations: train / val / test, resumable, with a manifest."""
    from mimic.demo_dataset import make_dataset

    summary = make_dataset(output, n=n, seed=seed, jobs=jobs, fps=fps, domains=domains)
    if as_json:
        emit_json(summary)
    else:
        message(
            f"{output}: {summary['videos']} videos ({summary['made']} made now, "
            f"{summary['skipped']} already there); "
            + ", ".join(f"{k} {v}" for k, v in summary["splits"].items())
        )


def register(sim: typer.Typer, dataset: typer.Typer) -> None:
    """Add this module's commands to the `sim` and `dataset` groups."""
    sim.command("demonstrate")(demonstrate)
    dataset.command("demos")(demos)
