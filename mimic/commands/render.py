"""`mimic sim render` and `mimic dataset scenes`: camera images of scenes, with their ground truth."""

from __future__ import annotations

from pathlib import Path

import typer

from mimic.config import default_domains
from mimic.output import emit_json, message

SCENE = typer.Option(..., "--scene", help="A scene file, as `mimic sim scene` writes it.")
CAMERA = typer.Option("top", "--camera", help="top (600x600, 1 m above the table) or side.")
IMAGE = typer.Option(..., "-o", "--output", help="The image to write (.png).")
TRUTH = typer.Option(
    None, "--truth", help="Also write the ground truth here (.json) and its 16-bit masks PNG beside it."
)
DOMAINS = typer.Option(default_domains(), "--domains", help="Folder with objects.yaml.")
JSON = typer.Option(False, "--json", help="Print one JSON document on stdout.")
N = typer.Option(..., "--n", help="How many images.")
SEED = typer.Option(0, "--seed", help="Image i is drawn from seed SEED + i.")
FOLDER = typer.Option(..., "-o", "--output", help="Folder of the data set (made if missing).")
JOBS = typer.Option(1, "--jobs", help="Worker processes.")
FOCUS = typer.Option(
    "", "--focus", help="Comma-separated classes every scene starts with (1-3 of them): for weak classes."
)


def register(sim: typer.Typer, dataset: typer.Typer) -> None:
    """Add this module's commands to the `sim` and `dataset` groups."""
    sim.command("render")(render_cmd)
    dataset.command("scenes")(scenes_cmd)


def render_cmd(
    scene: Path = SCENE,
    camera: str = CAMERA,
    output: Path = IMAGE,
    truth: Path = TRUTH,
    domains: Path = DOMAINS,
    as_json: bool = JSON,
) -> None:
    """Render a scene with the camera (the arm parked out of view); with --truth, its true masks and poses."""
    from mimic.render import render_scene_file

    result = render_scene_file(scene, output, camera=camera, truth=truth, domains=domains)
    if as_json:
        emit_json(result.to_json())
    else:
        seen = len(result.document["objects"]) if result.document else None
        message(f"wrote {output}" + (f" and {truth} ({seen} objects in view)" if truth else ""))


def scenes_cmd(
    n: int = N,
    seed: int = SEED,
    output: Path = FOLDER,
    jobs: int = JOBS,
    focus: str = FOCUS,
    domains: Path = DOMAINS,
    as_json: bool = JSON,
) -> None:
    """Random scenes of the catalog's objects, rendered with their truth, split train/val/test; resumable."""
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    from mimic.render import make_dataset

    with Progress(
        TextColumn("scene images"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeRemainingColumn(),
        console=Console(stderr=True),
        transient=False,
    ) as bar:
        task = bar.add_task("scenes", total=max(n, 1))

        def progress(done: int, total: int) -> None:
            bar.update(task, completed=done, total=total)

        classes = [c.strip() for c in focus.split(",") if c.strip()]
        report = make_dataset(n, seed, output, jobs=jobs, domains=domains, progress=progress, focus=classes)
    if as_json:
        emit_json(report.to_json())
    message(
        f"{output}: made {report.made}, kept {report.skipped} already there"
        + (f", {len(report.failed)} failed ({', '.join(report.failed)})" if report.failed else "")
        + (f"; {report.seconds_per_image:.2f} s per image" if report.made else "")
        + f"; splits {report.counts}"
    )
    if report.failed:
        raise typer.Exit(1)
