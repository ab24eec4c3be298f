"""Task files (domains/tasks/*.yaml): a demonstration, a workspace, the expected plan, success checks.

`load_task("pick-place")` finds domains/tasks/pick-place.yaml; a path works too. Every value is
checked where it stands, so an error names `file:line:col`, what is wrong and how to mend it
(exit 2). Object names are classes or `class#N` instances; the catalog check (is the class known?)
belongs to the planner, which keeps unknown classes with a back-off prior.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from kb.errors import InputError
from kb.yamlio import YamlDoc, load_yaml
from mimic.config import BUNDLED_DOMAINS
from planner.domain import ACTING_PARAMS
from planner.plan import PRIMITIVES
from planner.role_plan import Demonstration
from robot.predicates import SIGNATURES

# The primitives and each acting one's arity come from the planner, whose domain check enforces them.
ACTION_ARITY = {name: len(params) for name, params in ACTING_PARAMS.items()}
# Implicitly present in every workspace: place(?o table) puts down, push(?o table) pushes along it.
TABLE = "table"
INSTANCE_RE = re.compile(r"^[a-z0-9][a-z0-9-]*(#[1-9][0-9]*)?$")

_TOP_KEYS = {"name", "description", "demonstration", "workspace", "expected", "success"}
_DEMO_KEYS = {"objects", "primitives", "steps"}
_WORKSPACE_KEYS = {"objects"}
# Success parameters that name an object of the workspace (checked against it).
_OBJECT_PARAMS = {"object", "container", "target", "destination"}


@dataclass(frozen=True)
class GroundStep:
    """One expected step: `pick banana` is GroundStep("pick", ("banana",))."""

    action: str
    args: tuple[str, ...]

    def __str__(self) -> str:
        return f"{self.action}({', '.join(self.args)})"


@dataclass(frozen=True)
class SuccessSpec:
    """A physics success predicate: `{predicate: inside, object: apple, container: box}`."""

    predicate: str
    params: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Task:
    name: str
    description: str
    path: Path
    demo_objects: list[str]
    primitives: list[str]
    workspace_objects: list[str]
    expected: list[GroundStep]
    success: list[SuccessSpec]
    # What the demonstration shows, step by step (`pick apple`, bare `idle`); empty when the file
    # gives only `primitives`. `primitives` is derived from it.
    demo_steps: list[GroundStep] = field(default_factory=list)

    def demonstration(self) -> Demonstration | None:
        """The demonstration as the planner's role grounding reads it; None with only `primitives`."""
        if not self.demo_steps:
            return None
        return Demonstration(tuple(self.demo_objects), tuple((s.action, s.args) for s in self.demo_steps))


def task_path(name_or_path: str | Path, domains: Path = BUNDLED_DOMAINS) -> Path:
    """A NAME finds domains/tasks/NAME.yaml; anything that looks like a path is taken as one."""
    text = str(name_or_path)
    if "/" in text or text.endswith((".yaml", ".yml")) or Path(text).is_file():
        return Path(text)
    path = Path(domains) / "tasks" / f"{text}.yaml"
    if not path.is_file():
        known = ", ".join(list_tasks(domains)) or "none"
        raise InputError(
            f"no task named {text!r} in {Path(domains) / 'tasks'}", f"known tasks: {known}", "T001"
        )
    return path


def list_tasks(domains: Path = BUNDLED_DOMAINS) -> list[str]:
    folder = Path(domains) / "tasks"
    return sorted(p.stem for p in folder.glob("*.yaml")) if folder.is_dir() else []


def load_task(name_or_path: str | Path, domains: Path = BUNDLED_DOMAINS) -> Task:
    path = task_path(name_or_path, domains)
    return parse_task(load_yaml(path), path)


def parse_task(doc: YamlDoc, path: Path) -> Task:
    """Validate a parsed task file and build the Task."""
    top = _mapping(doc, (), _TOP_KEYS, required=("name", "demonstration", "workspace"))
    name = _string(doc, ("name",))
    description = _string(doc, ("description",)) if "description" in top else ""
    demo = _mapping(doc, ("demonstration",), _DEMO_KEYS, required=())
    _mapping(doc, ("workspace",), _WORKSPACE_KEYS, required=("objects",))
    demo_objects = _objects(doc, ("demonstration", "objects"), allow_empty=True)
    demo_steps, primitives = _demonstration(doc, demo, demo_objects)
    workspace = _objects(doc, ("workspace", "objects"), allow_empty=False)
    known = set(workspace) | {TABLE}
    expected = _expected(doc, known) if "expected" in top else []
    success = _success(doc, known) if "success" in top else []
    return Task(
        name, description, Path(path), demo_objects, primitives, workspace, expected, success, demo_steps
    )


def _demonstration(
    doc: YamlDoc, demo: dict[str, Any], objects: list[str]
) -> tuple[list[GroundStep], list[str]]:
    """The demonstration's steps (the source of truth) and its primitives (derived, or given alone)."""
    if "steps" not in demo and "primitives" not in demo:
        raise doc.error(
            ("demonstration",),
            "missing field 'steps' in demonstration",
            "add `steps: [idle, move, pick apple, move, place apple plate]`",
            "T004",
        )
    if "steps" not in demo:
        return [], _primitives(doc, ("demonstration", "primitives"))
    steps = parse_steps(doc, ("demonstration", "steps"), set(objects) | {TABLE})
    derived = [s.action for s in steps]
    if "primitives" in demo:
        given = _primitives(doc, ("demonstration", "primitives"))
        if given != derived:
            raise doc.error(
                ("demonstration", "primitives"),
                f"primitives [{', '.join(given)}] disagree with the steps, which show [{', '.join(derived)}]",
                "drop `primitives:` (the steps are the source of truth) or make it match them",
                "T013",
            )
    return steps, derived


def parse_steps(doc: YamlDoc, keys: tuple[Any, ...], known: set[str] | None) -> list[GroundStep]:
    """Demonstration steps: `idle`, `move`, `pick O`, `place O DEST`, `push O DEST`, `tilt O DEST`,
    `rotate O`; each object (when `known` is given) one of `known`."""
    steps = []
    for i, value in enumerate(_list(doc, keys, allow_empty=False)):
        words = value.split() if isinstance(value, str) else []
        if not words:
            raise doc.error(
                (*keys, i), f"a step must be a string like `pick banana`, got {_kind(value)}", None, "T010"
            )
        action, args = words[0], tuple(words[1:])
        if action not in PRIMITIVES:
            raise doc.error(
                (*keys, i), f"unknown primitive {action!r}", f"use one of: {', '.join(PRIMITIVES)}", "T009"
            )
        arity = ACTION_ARITY.get(action, 0)
        if len(args) != arity:
            example = {0: action, 1: f"{action} banana", 2: f"{action} banana plastic-box"}[arity]
            raise doc.error(
                (*keys, i), f"{action} takes {arity} object(s), got {len(args)}", f"write `{example}`", "T011"
            )
        for arg in args:
            if known is not None and arg not in known:
                raise doc.error(
                    (*keys, i),
                    f"{arg!r} is not one of the demonstration's objects",
                    f"add it to `objects:` or use one of: {', '.join(sorted(known))}",
                    "T012",
                )
            if known is None and not INSTANCE_RE.match(arg):
                raise doc.error((*keys, i), f"bad object name {arg!r}", "use a catalog class", "T007")
        steps.append(GroundStep(action, args))
    return steps


def _mapping(
    doc: YamlDoc, keys: tuple[Any, ...], allowed: set[str], required: tuple[str, ...]
) -> dict[str, Any]:
    value = _get(doc, keys)
    what = ".".join(map(str, keys)) or "the task file"
    if not isinstance(value, dict):
        raise doc.error(
            keys,
            f"{what} must be a mapping, got {_kind(value)}",
            f"write {' / '.join(sorted(allowed))} as `key: value` lines",
            "T002",
        )
    doc.check_keys(keys, value, allowed, required, what=what, codes=("T003", "T004"))
    return value


def _get(doc: YamlDoc, keys: tuple[Any, ...]) -> Any:
    value = doc.data
    for key in keys:
        value = value[key]
    return value


def _kind(value: Any) -> str:
    if value is None:
        return "nothing"
    return {dict: "a mapping", list: "a list", str: "a string", bool: "a boolean"}.get(
        type(value), f"a {type(value).__name__}"
    )


def _string(doc: YamlDoc, keys: tuple[Any, ...]) -> str:
    value = _get(doc, keys)
    if not isinstance(value, str) or not value.strip():
        raise doc.error(
            keys, f"{'.'.join(map(str, keys))} must be a non-empty string, got {_kind(value)}", None, "T005"
        )
    return value.strip()


def _list(doc: YamlDoc, keys: tuple[Any, ...], allow_empty: bool) -> list[Any]:
    value = _get(doc, keys)
    what = ".".join(map(str, keys))
    if not isinstance(value, list):
        raise doc.error(keys, f"{what} must be a list, got {_kind(value)}", "write it as `[a, b, c]`", "T005")
    if not value and not allow_empty:
        raise doc.error(keys, f"{what} is empty", "name at least one", "T006")
    return value


def _objects(doc: YamlDoc, keys: tuple[Any, ...], allow_empty: bool) -> list[str]:
    if keys[-1] not in _get(doc, keys[:-1]):
        return []
    names = []
    for i, value in enumerate(_list(doc, keys, allow_empty)):
        if not isinstance(value, str) or not INSTANCE_RE.match(value):
            raise doc.error(
                (*keys, i),
                f"bad object name {value!r}",
                "use a catalog class such as `blue-bottle`, or `class#N` for a second one",
                "T007",
            )
        if value in names:
            raise doc.error(
                (*keys, i), f"object {value!r} is listed twice", f"name a second one `{value}#2`", "T008"
            )
        names.append(value)
    return names


def _primitives(doc: YamlDoc, keys: tuple[Any, ...]) -> list[str]:
    out = []
    for i, value in enumerate(_list(doc, keys, allow_empty=False)):
        if value not in PRIMITIVES:
            raise doc.error(
                (*keys, i), f"unknown primitive {value!r}", f"use one of: {', '.join(PRIMITIVES)}", "T009"
            )
        out.append(value)
    return out


def _expected(doc: YamlDoc, known: set[str]) -> list[GroundStep]:
    steps = []
    for i, value in enumerate(_list(doc, ("expected",), allow_empty=True)):
        words = value.split() if isinstance(value, str) else []
        if not words:
            raise doc.error(
                ("expected", i),
                f"expected step must be a string like `pick banana`, got {_kind(value)}",
                None,
                "T010",
            )
        action, args = words[0], tuple(words[1:])
        if action not in ACTION_ARITY:
            raise doc.error(
                ("expected", i),
                f"unknown action {action!r} in an expected step",
                f"use one of: {', '.join(ACTION_ARITY)}",
                "T009",
            )
        if len(args) != ACTION_ARITY[action]:
            raise doc.error(
                ("expected", i),
                f"{action} takes {ACTION_ARITY[action]} object(s), got {len(args)}",
                "e.g. `pick banana`, `place banana plastic-box`",
                "T011",
            )
        for arg in args:
            if arg not in known:
                raise doc.error(
                    ("expected", i),
                    f"{arg!r} is not a workspace object",
                    f"add it to workspace.objects or use one of: {', '.join(sorted(known))}",
                    "T012",
                )
        steps.append(GroundStep(action, args))
    return steps


def _in_range(value: Any, low: float, high: float) -> bool:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return False
    return math.isfinite(value) and low <= value <= high


def _success(doc: YamlDoc, known: set[str]) -> list[SuccessSpec]:
    specs = []
    for i, value in enumerate(_list(doc, ("success",), allow_empty=True)):
        if not isinstance(value, dict):
            raise doc.error(
                ("success", i),
                f"a success check must be a mapping, got {_kind(value)}",
                "write `{predicate: inside, object: apple, container: plastic-box}`",
                "T002",
            )
        if "predicate" not in value:
            raise doc.error(
                ("success", i),
                "missing field 'predicate' in a success check",
                "add `predicate: inside` (or pushed, poured, cap-turned)",
                "T004",
            )
        predicate = _string(doc, ("success", i, "predicate"))
        signature = SIGNATURES.get(predicate)
        if signature is None:
            raise doc.error(
                ("success", i, "predicate"),
                f"unknown success predicate {predicate!r}",
                f"use one of: {', '.join(SIGNATURES)}",
                "T014",
            )
        params = {k: v for k, v in value.items() if k != "predicate"}
        for key in signature.objects:
            example = ", ".join(f"{k}: ..." for k in signature.objects)
            if key not in params:
                raise doc.error(
                    ("success", i),
                    f"the {predicate} check needs a {key!r} parameter",
                    f"write `{{predicate: {predicate}, {example}}}`",
                    "T015",
                )
        for key, param in params.items():
            if not isinstance(key, str):
                raise doc.error(
                    ("success", i, key), f"success parameter name must be a string, got {key!r}", None, "T005"
                )
            if isinstance(param, (dict, list)) or param is None:
                raise doc.error(
                    ("success", i, key),
                    f"success parameter {key!r} must be a plain value, got {_kind(param)}",
                    None,
                    "T005",
                )
            if key not in signature.keys:
                raise doc.error(
                    ("success", i, key),
                    f"the {predicate} check has no parameter {key!r}",
                    f"its parameters are: {', '.join(signature.keys)}",
                    "T016",
                )
            number = signature.numbers.get(key)
            if number is not None and not _in_range(param, number.low, number.high):
                raise doc.error(
                    ("success", i, key),
                    f"{key} must be a number from {number.low:g} to {number.high:g} ({number.unit}), "
                    f"got {param!r}",
                    f"write e.g. `{key}: {number.default:g}`",
                    "T017",
                )
            if key in _OBJECT_PARAMS and param not in known:
                raise doc.error(
                    ("success", i, key),
                    f"{param!r} is not a workspace object",
                    f"add it to workspace.objects or use one of: {', '.join(sorted(known))}",
                    "T012",
                )
        specs.append(SuccessSpec(predicate, params))
    return specs
