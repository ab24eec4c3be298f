"""What grounding returns: plain frozen types with status enums (no status strings between layers)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum

from planner.ranking import Evidence


class Origin(Enum):
    DEMONSTRATED = "demonstrated"
    INSERTED = "inserted"  # added by repair
    REPEATED = "repeated"  # added by generalisation


class GroundStatus(Enum):
    OK = "ok"
    REPAIRED = "repaired"
    FAILED = "failed"


class SearchKind(Enum):
    EXACT = "exact"  # A*: the valid sequence of highest joint probability
    BEAM = "beam"  # the best found keeping the likeliest states per step (planner.ground.BEAM_WIDTH)


class RepairKind(Enum):
    INSERT = "insert"
    DROP = "drop"


@dataclass(frozen=True)
class Repair:
    kind: RepairKind
    primitive_index: int | None  # the primitive dropped, or the one the insert comes before
    action: str
    args: tuple[str, ...]
    reason: str

    def text(self) -> str:
        call = f"{self.action}({', '.join(self.args)})" if self.args else self.action
        verb = "inserted" if self.kind is RepairKind.INSERT else "dropped"
        where = "before" if self.kind is RepairKind.INSERT else "at"
        at = f"primitive #{self.primitive_index}" if self.primitive_index else "a repeated step"
        return f"{verb} {call} {where} {at}: {self.reason}"


@dataclass(frozen=True)
class Grounded:
    """One ground action of the plan, with what made it and what it did."""

    action: str
    args: tuple[str, ...]
    primitive_index: int | None
    origin: Origin
    cost: float
    evidence: tuple[Evidence, ...]
    held: tuple[str, ...] = ()  # ground preconditions (all hold)
    effects: tuple[str, ...] = ()  # effects that fired
    note: str = ""  # for a repaired or repeated step: what was changed and why
    role: str = ""  # role grounding: which role of the demonstration bound these objects

    @property
    def p(self) -> float:
        return math.exp(-self.cost)


def cannot_happen(action: str, detail: str) -> str:
    """Why a step was dropped when none of its groundings applies (`detail`: planner.ground's why)."""
    return f"no {action} can happen here: {detail}"


@dataclass(frozen=True)
class Failure:
    primitive_index: int | None
    action: str
    message: str
    failed: tuple[str, ...]
    position: int = -1  # in the key primitives
    detail: str = ""  # why `action` cannot be grounded there, e.g. "rotate(x), the likeliest, fails ..."


@dataclass
class GroundingResult:
    status: GroundStatus
    steps: list[Grounded]
    repairs: list[Repair] = field(default_factory=list)
    failure: Failure | None = None
    expansions: int = 0
    search: SearchKind = SearchKind.EXACT


# A key primitive: its 1-based index in the recognised sequence (None: added by generalisation).
Key = list[tuple[int | None, str]]
Fixed = dict[int, dict[int, str]]
