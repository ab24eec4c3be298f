"""P(o|a) from the knowledge base, per workspace instance, cached for one planning call.

The knowledge base ranks classes; a workspace may hold two of a class (`apple`, `apple#2`), which
share their class's evidence. A candidate the knowledge base gives no probability to keeps a small
floor so that a valid plan still exists, ranked last, and its `why` says so.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Protocol

from planner.scene import Scene

P_FLOOR = 1e-6  # probability of a candidate with no evidence at all


class Ranker(Protocol):
    def rank(self, action: str, objects: list[str], given: str | None = None) -> Any: ...


@dataclass(frozen=True)
class Evidence:
    """Why an object fills a role: the ranking entry it came from."""

    action: str
    role: str  # "object" | "target"
    given: str | None
    object: str  # the instance
    p: float
    count: int
    why: str
    backoff: str | None
    examples: tuple[str, ...] = ()

    def text(self) -> str:
        cond = f"{self.object} | {self.action}" + (f", {self.given}" if self.given else "")
        why = self.why or "no evidence"
        count = "" if f"{self.count} sentence" in why else f" ({self.count} sentence(s) say exactly this)"
        text = f"P({cond}) = {self.p:.3f}{count}: {why}"
        if self.backoff and self.backoff not in text:
            text += f" (back-off: {self.backoff})"
        if self.examples:
            text += f"; e.g. {self.examples[0]}"
        return text


@dataclass
class Scorer:
    ranker: Ranker
    scene: Scene
    _cache: dict[tuple[str, str | None], dict[str, Evidence]] = field(default_factory=dict)
    calls: int = 0

    def evidence(self, action: str, given: str | None = None) -> dict[str, Evidence]:
        """Evidence per instance for the role `rank(action, given)` fills."""
        key = (action, given)
        if key not in self._cache:
            self._cache[key] = self._rank(action, given)
        return self._cache[key]

    def cost(self, action: str, obj: str, given: str | None = None) -> float:
        """-log P: what the search adds up (lower is likelier)."""
        ev = self.evidence(action, given).get(obj)
        return -math.log(max(ev.p, P_FLOOR)) if ev else -math.log(P_FLOOR)

    def _rank(self, action: str, given: str | None) -> dict[str, Evidence]:
        classes = list(dict.fromkeys(i.cls for i in self.scene.instances))
        given_cls = self.scene.get(given).cls if given else None
        self.calls += 1
        ranking = self.ranker.rank(action, classes, given=given_cls)
        role = getattr(getattr(ranking, "role", None), "value", None) or str(
            getattr(ranking, "role", "object")
        )
        by_cls = {e.object: e for e in ranking.entries}
        out: dict[str, Evidence] = {}
        for inst in self.scene.instances:
            entry = by_cls.get(inst.cls)
            if entry is None:
                out[inst.name] = Evidence(action, role, given, inst.name, 0.0, 0, "no evidence", None)
                continue
            out[inst.name] = Evidence(
                action,
                role,
                given,
                inst.name,
                float(entry.p),
                int(entry.count),
                str(entry.why or ""),
                entry.backoff,
                tuple(entry.examples or ())[:3],
            )
        return out
