"""A run's report folder: the pictures and one explanation, from the video to the last motion.

    primitives.png   the paper's Fig. 3: per-frame primitives and the key primitives' segments
    workspace.png    the paper's Fig. 4: what the top camera saw, masks, centres, main axes, scores
    execution.gif    the run in the real cell, from the side camera (when recorded)
    explanation.md   the explanation in Markdown, embedding the pictures
    run.json         the `mimic run` JSON document

The folder is built beside its destination and moved into place when complete, so a failure half
way leaves the destination as it was.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, Any

from kb.errors import InputError

if TYPE_CHECKING:
    from mimic.perceive import PerceiveResult
    from mimic.run import RunResult

MARKER = "run.json"  # a folder holding this is a report a later run may replace


def check_report_dir(path: Path) -> None:
    """Before any work: the folder can be made, and replacing it loses nothing of the user's."""
    path = Path(path)
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise InputError(f"cannot write the report to {path}: folder {parent} does not exist", None, "R110")
    if path.exists() and not path.is_dir():
        raise InputError(f"cannot write the report to {path}: it is a file", "name a folder", "R110")
    if path.is_dir() and any(path.iterdir()) and not (path / MARKER).is_file():
        raise InputError(
            f"{path} holds files that are not a mimic report: not replacing them",
            "name a new or empty folder",
            "R110",
        )
    if not os.access(parent, os.W_OK):
        raise InputError(f"cannot write the report to {path}: {parent} is not writable", None, "R110")


def staging_dir(path: Path) -> Path:
    """A fresh folder beside `path` to build the report in."""
    parent = Path(path).parent if str(Path(path).parent) else Path(".")
    return Path(tempfile.mkdtemp(prefix=f".{Path(path).name}.", dir=parent))


def publish(staged: Path, path: Path) -> None:
    """Move the finished report into place (the old report, if any, goes only once the new is in)."""
    path = Path(path)
    old = None
    if path.exists():
        old = Path(tempfile.mkdtemp(prefix=f".{path.name}.old.", dir=path.parent))
        os.replace(path, old / "report")
    os.replace(staged, path)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def write_pictures(staged: Path, perceived: PerceiveResult | None, result: RunResult) -> list[str]:
    from mimic.perceive import plot_bar
    from mimic.sense import draw_figure

    names = []
    if perceived is not None:
        plot_bar(perceived, staged / "primitives.png")
        names.append("primitives.png")
    if result.image is not None and result.seen is not None:
        draw_figure(result.image, result.seen, staged / "workspace.png")
        names.append("workspace.png")
    if (staged / "execution.gif").is_file():
        names.append("execution.gif")
    return names


def explanation_markdown(result: RunResult, pictures: list[str], video: str | None) -> str:
    """The whole run in words a person can follow."""
    doc = result.to_json()
    demo = doc["demo"]
    out = [f"# mimic run: {'SUCCESS' if result.success else 'FAILED'}", ""]
    out.append(f"**{result.reason}**" + (f" (cause: {result.cause})" if result.cause else ""))
    out += ["", "## The demonstration", ""]
    if video:
        out.append(f"Video `{video}`: {demo.get('frames', '?')} frames at {demo.get('fps', '?')} fps.")
    out.append("Key primitives: " + ", ".join(demo.get("key_primitives", [])))
    out.append("")
    if "primitives.png" in pictures:
        out += ["![primitives per frame and key primitives](primitives.png)", ""]
    out += ["| # | primitive | frames | object | target |", "| --- | --- | --- | --- | --- |"]
    for i, seg in enumerate(demo.get("segments", [])):
        out.append(
            f"| {i} | {seg['primitive']} | {seg['start']}–{seg['end']} | {seg.get('object') or '—'} "
            f"| {seg.get('target') or '—'} |"
        )
    out += ["", "## What the camera saw", ""]
    if "workspace.png" in pictures:
        out += ["![the workspace as sensed](workspace.png)", ""]
    out += ["| object | x (m) | y (m) | θ (rad) | score |", "| --- | --- | --- | --- | --- |"]
    for o in doc["sensed"].get("objects", []):
        theta = "—" if o["theta"] is None else f"{o['theta']:+.3f}"
        out.append(f"| {o['instance']} | {o['x']:.3f} | {o['y']:.3f} | {theta} | {o['score']:.2f} |")
    out += ["", "## The plan", ""]
    plan = doc["plan"]
    if plan:
        for step in plan.get("steps", []):
            out.append(f"- **{step['action']}({', '.join(step['args'])})** — {step.get('why', '')}")
            if step.get("preconditions"):
                out.append(f"  - needs: {', '.join(step['preconditions'])}")
    else:
        out.append("No plan was made.")
    out += ["", "## Execution", ""]
    if "execution.gif" in pictures:
        out += ["![the run in the cell](execution.gif)", ""]
    out += ["| step | ok | replans | reason |", "| --- | --- | --- | --- |"]
    for s in doc["steps"]:
        out.append(
            f"| {s['action']}({', '.join(s['args'])}) | {'yes' if s['ok'] else 'no'} | {s['replans']} "
            f"| {s['reason']} |"
        )
    out += ["", "## Final check (the physics of the cell)", ""]
    for c in doc["checks"]:
        out.append(f"- {c['predicate']}: {'ok' if c['ok'] else 'FAILED'} — {c['reason']}")
    out += ["", "## Time by stage", "", "| stage | seconds |", "| --- | --- |"]
    for stage, seconds in doc["stages"].items():
        out.append(f"| {stage} | {seconds:.2f} |")
    out.append(f"| simulated time in the cell | {doc['sim_seconds']:.1f} |")
    out += ["", "## Everything that happened, in order", ""]
    out += [f"{i + 1}. {line}" for i, line in enumerate(doc["events"])]
    return "\n".join(out) + "\n"


def write_report(
    staged: Path, path: Path, perceived: PerceiveResult | None, result: RunResult, video: str | None
) -> list[str]:
    """Fill the staged folder and move it to `path`; the names of the files written. On any error
    the staged folder goes and `path` is as it was."""
    import json

    try:
        pictures = write_pictures(staged, perceived, result)
        explanation = explanation_markdown(result, pictures, video)
        (staged / "explanation.md").write_text(explanation, encoding="utf-8")
        doc: dict[str, Any] = result.to_json()
        (staged / MARKER).write_text(json.dumps(doc, indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
        publish(staged, path)
    except BaseException:
        shutil.rmtree(staged, ignore_errors=True)
        raise
    return [*pictures, "explanation.md", MARKER]
