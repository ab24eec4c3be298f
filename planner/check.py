"""Check one PDDL file, domain or problem (told apart by its header), for `mimic domain check`."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from kb.yamlio import read_text
from planner import sexpr
from planner.domain import check_problem_text, load_domain, parse_domain_text


@dataclass(frozen=True)
class CheckReport:
    path: Path
    kind: str  # "domain" | "problem"
    name: str
    actions: tuple[str, ...] = ()
    predicates: tuple[str, ...] = ()
    types: dict[str, str | None] = field(default_factory=dict)
    objects: dict[str, str] = field(default_factory=dict)

    def text(self) -> str:
        if self.kind == "domain":
            return (
                f"{self.path}: ok: domain {self.name}: "
                f"{len(self.actions)} actions ({', '.join(self.actions)}), "
                f"{len(self.predicates)} predicates, {len(self.types) - 1} types"
            )
        return f"{self.path}: ok: problem {self.name}: {len(self.objects)} objects"

    def to_json(self) -> dict[str, Any]:
        return {
            "file": str(self.path),
            "ok": True,
            "kind": self.kind,
            "name": self.name,
            "actions": list(self.actions),
            "predicates": list(self.predicates),
            "types": dict(self.types),
            "objects": dict(self.objects),
        }


def file_kind(text: str, path: Path | str) -> str:
    """`domain` or `problem`, from `(define (KIND ...` (a domain when it cannot tell)."""
    nodes = sexpr.read(text, path)
    top = nodes[0] if nodes else None
    if isinstance(top, sexpr.SList) and len(top.items) > 1 and isinstance(top.items[1], sexpr.SList):
        if top.items[1].head() == "problem":
            return "problem"
    return "domain"


def check_file(path: Path, domain_path: Path) -> CheckReport:
    text = read_text(path)
    if file_kind(text, path) == "domain":
        d = parse_domain_text(text, path)
        return CheckReport(Path(path), "domain", d.name, tuple(d.schemas), tuple(d.predicates), dict(d.types))
    domain = load_domain(domain_path)
    name, objects = check_problem_text(text, path, domain)
    return CheckReport(Path(path), "problem", name, objects=objects)
