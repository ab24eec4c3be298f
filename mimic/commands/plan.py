"""`mimic plan ...`: ground key primitives on detected objects and explain the plan.

The command only parses arguments and calls `planner.plan.make_plan`; it imports the planner and the
knowledge base inside the command, and never torch or pybullet.
"""

from __future__ import annotations

from pathlib import Path

import typer

from mimic.config import default_domains
from mimic.output import emit_json, message


def _split(text: str | None) -> list[str] | None:
    return None if text is None else [t.strip() for t in text.split(",")]


PRIMITIVES = typer.Option(None, "--primitives", help="Key primitives, e.g. idle,move,pick,move,place.")
OBJECTS = typer.Option(None, "--objects", help="Detected objects, e.g. plastic-box,banana.")
TASK = typer.Option(None, "--task", help="A task NAME (domains/tasks/NAME.yaml) or a task file.")
DOMAINS = typer.Option(default_domains(), "--domains", help="Folder with objects.yaml, corpus/, tasks/.")
DOMAIN_FILE = typer.Option(None, "--domain", help="PDDL domain (default DOMAINS/manipulation.pddl).")
CACHE = typer.Option(
    None, "--cache-dir", help="Knowledge base cache (default $MIMIC_CACHE_DIR or ~/.cache/mimic)."
)
EXPLAIN = typer.Option(False, "--explain", help="Print each step's evidence, preconditions and effects.")
JSON = typer.Option(False, "--json", help="Print one JSON document on stdout.")
PDDL_OUT = typer.Option(
    None, "--pddl-out", help="Write domain.pddl, problem.pddl and plan.pddl into this folder."
)
NO_GENERALIZE = typer.Option(False, "--no-generalize", help="Do not repeat demonstrated patterns.")
NO_REPAIR = typer.Option(False, "--no-repair", help="Refuse an invalid sequence instead of repairing it.")
DEMO = typer.Option(None, "--demo", help="A demonstration video: perceive it, then plan (the dry run).")
IMAGE = typer.Option(None, "--image", help="With --demo: sense the workspace in this top-camera image.")
GROUNDING = typer.Option(
    None,
    "--grounding",
    help="roles: bind the demonstration's roles (the default where a task's demonstration gives steps); "
    "paper: P(o|a) alone over the key primitives (the default otherwise).",
)


def register(app: typer.Typer) -> None:
    @app.command("plan")
    def plan(
        primitives: str = PRIMITIVES,
        objects: str = OBJECTS,
        task: str = TASK,
        domains: Path = DOMAINS,
        domain_file: Path = DOMAIN_FILE,
        cache_dir: Path = CACHE,
        explain: bool = EXPLAIN,
        as_json: bool = JSON,
        pddl_out: Path = PDDL_OUT,
        no_generalize: bool = NO_GENERALIZE,
        no_repair: bool = NO_REPAIR,
        grounding: str = GROUNDING,
        demo: Path = DEMO,
        image: Path = IMAGE,
    ) -> None:
        """Plan a task: key primitives + workspace objects + knowledge base → a valid, explained plan."""
        from mimic.pipeline import plan_primitives, plan_task
        from planner.domain import load_domain
        from planner.errors import PlanInputError
        from planner.explain import plan_json, render_text
        from planner.export import write_pddl
        from planner.role_plan import GROUNDINGS

        if grounding is not None and grounding not in GROUNDINGS:
            raise PlanInputError(
                f"unknown grounding {grounding!r}", f"use one of: {', '.join(GROUNDINGS)}", "L009"
            )
        prims, objs = _split(primitives), _split(objects)
        if demo is not None:
            _plan_demo(demo, image, objs, task, domains, cache_dir, explain, as_json)
            return
        spec = None
        if task is not None:
            from mimic.tasks import load_task

            spec = load_task(task, domains)
            objs = objs if objs is not None else spec.workspace_objects
            if prims is None:
                prims = spec.primitives
            elif grounding == "roles":
                raise PlanInputError(
                    "--grounding roles reads the task's demonstration steps, not --primitives",
                    "drop --primitives, or use --grounding paper",
                    "L010",
                )
            else:
                spec = None  # primitives given: today's grounding of them
        elif grounding == "roles":
            raise PlanInputError(
                "--grounding roles needs a demonstration's steps", "give --task NAME", "L008"
            )
        if prims is None:
            raise PlanInputError(
                "no primitives to plan", "give --primitives p1,p2,... or --task NAME", "L005"
            )
        if objs is None:
            raise PlanInputError("no objects detected", "give --objects a,b,c or --task NAME", "L006")
        domain_path = domain_file or domains / "manipulation.pddl"
        domain = load_domain(domain_path)
        if spec is not None:
            result = plan_task(
                spec,
                objs,
                domains,
                grounding=grounding,
                domain_file=domain_path,
                cache_dir=cache_dir,
                generalize=not no_generalize,
                repair=not no_repair,
            )
        else:
            result = plan_primitives(
                prims,
                objs,
                domains,
                domain_file=domain_path,
                cache_dir=cache_dir,
                generalize=not no_generalize,
                repair=not no_repair,
            )
        # The files first: a failure to write them must not follow a document that reads as success.
        written = write_pddl(result, pddl_out, domain_path, domain.name) if pddl_out and result.valid else []
        if as_json:
            emit_json(plan_json(result))
        else:
            typer.echo(render_text(result, explain=explain))
        for path in written:
            message(f"wrote {path}")
        result.require_valid()


def _plan_demo(
    video: Path,
    image: Path | None,
    objects: list[str] | None,
    task: str | None,
    domains: Path,
    cache_dir: Path | None,
    explain: bool,
    as_json: bool,
) -> None:
    """`mimic plan --demo VIDEO`: perceive, take the objects (given, the task's, or sensed in an
    image), ground the demonstration on them: what `mimic run` would execute, without executing."""
    from mimic.run import perceive_demo, plan_demonstration
    from planner.errors import PlanInputError
    from planner.explain import plan_json, render_text

    if image is not None:
        from mimic.sense import make_sensor, sense

        objects = [o.instance for o in sense(image, make_sensor("learned")).objects]
    elif objects is None and task is not None:
        from mimic.tasks import load_task

        objects = load_task(task, domains).workspace_objects
    if not objects:
        raise PlanInputError(
            "no workspace objects to plan on", "give --objects a,b, --task NAME or --image FILE", "L006"
        )
    perceived = perceive_demo(video)
    doc = perceived.to_json()
    message("key primitives: " + ", ".join(doc["key_primitives"]))
    result = plan_demonstration(doc, objects, domains, cache_dir)
    if as_json:
        emit_json({**plan_json(result), "demo": doc})
    else:
        typer.echo(render_text(result, explain=explain))
    result.require_valid()
