"""A Plan rendered for a person (`--explain`) and as the public JSON document (`--json`, DESIGN.md).

The JSON keeps DESIGN.md's keys (`valid`, `errors`, `steps[].action/args/preconditions/effects/why`)
and adds, never renames: `status`, `goal`, `final_state`, `repairs`, `generalized`, `objects`,
`failed`, `joint_p`, and per step `p`, `origin`, `primitive_index`, `evidence`.
"""

from __future__ import annotations

from typing import Any

from planner.plan import Plan, Step
from planner.results import Origin


def step_why(step: Step) -> str:
    """The ranking each role came from, and for an added step what was changed and why."""
    parts = [e.text() for e in step.evidence] or ["no ranking (the knowledge base has no evidence)"]
    text = " × ".join(parts)
    if step.origin is not Origin.DEMONSTRATED:
        text = f"{step.note or step.origin.value}. {text}"
    if step.role:
        text = f"{step.role}. {text}"
    return text


def plan_json(plan: Plan) -> dict[str, Any]:
    return {
        "valid": plan.valid,
        "errors": list(plan.errors),
        "steps": [_step_json(s) for s in plan.steps],
        "status": plan.status.value,
        "goal": list(plan.goal),
        "final_state": list(plan.final_state),
        "repairs": list(plan.repairs),
        "generalized": list(plan.generalized),
        "failed": list(plan.failed),
        "joint_p": plan.joint_p if plan.valid else 0.0,
        "primitives": list(plan.primitives),
        "search": plan.search,
        "grounding": plan.grounding,
        "roles": list(plan.roles),
        "objects": [
            {"name": i.name, "class": i.cls, "type": i.type, "known": i.known} for i in plan.scene.instances
        ],
    }


def _step_json(step: Step) -> dict[str, Any]:
    return {
        "action": step.action,
        "args": list(step.args),
        "preconditions": list(step.preconditions),
        "effects": list(step.effects),
        "why": step_why(step),
        "p": step.p,
        "origin": step.origin.value,
        "primitive_index": step.primitive_index,
        "evidence": [
            {
                "action": e.action,
                "role": e.role,
                "given": e.given,
                "object": e.object,
                "p": e.p,
                "count": e.count,
                "why": e.why,
                "backoff": e.backoff,
                "examples": list(e.examples),
            }
            for e in step.evidence
        ],
    }


def render_text(plan: Plan, explain: bool = False) -> str:
    """The plan for a person; with `explain`, each step's evidence, preconditions and effects."""
    lines = [f"primitives: {' '.join(plan.primitives)}"]
    lines.append(
        "objects:    "
        + ", ".join(
            f"{i.name} ({i.type}{'' if i.known else ', unknown class'})" for i in plan.scene.instances
        )
    )
    if not plan.valid:
        lines.append("no valid plan:")
        lines += [f"  {e}" for e in plan.errors]
        if plan.failed:
            lines.append(f"  failed precondition(s): {' and '.join(plan.failed)}")
        return "\n".join(lines)
    how = "grounded by the demonstration's roles" if plan.grounding == "roles" else f"{plan.search} search"
    lines.append(f"plan ({plan.status.value}, joint P = {plan.joint_p:.3g}, {how}):")
    lines += [f"  role {r}" for r in plan.roles]
    for k, step in enumerate(plan.steps, start=1):
        src = f"primitive #{step.primitive_index}" if step.primitive_index else step.origin.value
        lines.append(f"  {k}. {step.call}    [{src}, P = {step.p:.3f}]")
        if explain:
            lines += [f"       why:    {w}" for w in step_why(step).split(" × ")]
            lines.append(f"       holds:  {' '.join(step.preconditions)}")
            lines.append(f"       effect: {' '.join(step.effects)}")
    for note in plan.repairs:
        lines.append(f"repair: {note}")
    for note in plan.generalized:
        lines.append(f"generalised: {note}")
    lines.append(f"goal:        {' '.join(plan.goal)}")
    if explain:
        lines.append(f"final state: {' '.join(plan.final_state)}")
    return "\n".join(lines)
