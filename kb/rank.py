"""P(o | a) over a detected set of objects, and P(target | a, object) for the second role.

The estimate of each candidate is its count in the corpus plus a pseudo-count ALPHA, normalised over
the candidates, so the answer is a distribution over exactly the objects given. Objects the
corpus never names back off to their catalog category: the mean count of the category's members
that the corpus does name (a never-seen mango is picked as fruits are). A name outside the catalog
keeps only the floor ALPHA. For the second role the pair count (banana → plastic-box) is used,
backed off the same way on both sides, and smoothed towards the target's own popularity for that
action, so that with no pair evidence a bowl still beats a banana as a place to put things.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from enum import StrEnum

from kb.catalog import Catalog
from kb.counts import Counts
from kb.lexicon import OBJECT_PRIMITIVES, TWO_ROLE
from kb.messages import input_error

ALPHA = 0.5  # pseudo-count of every candidate (Laplace-style smoothing)
BETA = 1.0  # weight of the target's own popularity when ranking a target given an object

VERB_OF = {"pick": "picked", "place": "placed at", "push": "pushed", "tilt": "tilted", "rotate": "rotated"}


class Role(StrEnum):
    OBJECT = "object"
    TARGET = "target"


@dataclass(frozen=True)
class RankEntry:
    object: str
    p: float
    count: int  # sentences that say exactly this (no back-off)
    why: str
    backoff: str | None = None  # "category fruit" when the estimate came from the category
    examples: list[str] = field(default_factory=list, hash=False, compare=False)  # "file:line: sentence"


@dataclass(frozen=True)
class Ranking:
    action: str
    role: Role
    given: str | None
    entries: list[RankEntry] = field(default_factory=list, hash=False)  # p descending, ties by name

    @property
    def best(self) -> RankEntry | None:
        return self.entries[0] if self.entries else None

    def to_json(self) -> dict[str, object]:
        """The public shape of DESIGN.md (`mimic kb query --json`)."""
        return {
            "action": self.action,
            "role": self.role.value,
            "given": self.given,
            "ranking": [{"object": e.object, "p": e.p, "count": e.count, "why": e.why} for e in self.entries],
        }


@dataclass(frozen=True)
class _Estimate:
    value: float
    count: int
    why: str
    backoff: str | None
    examples: list[str]


def primary_role(action: str) -> Role:
    return Role.TARGET if action == "place" else Role.OBJECT


def rank(
    counts: Counts, catalog: Catalog, action: str, objects: Sequence[str], given: str | None = None
) -> Ranking:
    """P(o | action) over `objects`, or P(target | action, given) over `objects` less `given` (a
    thing is not its own destination; InputError E408 when nothing else is left)."""
    action = action.strip().lower()
    if action not in OBJECT_PRIMITIVES:
        raise input_error("E401", action=action, known=", ".join(OBJECT_PRIMITIVES))
    names = _canonical(catalog, objects)
    if not names:
        raise input_error("E402")
    if given is not None:
        if action not in TWO_ROLE:
            raise input_error("E403", action=action)
        g = catalog.resolve_name(given) or given.strip()
        # A thing is never its own destination: the given object is no candidate for the target.
        names = [n for n in names if n != g]
        if not names:
            raise input_error("E408", given=g)
        estimates = _given_estimates(counts, catalog, action, g, names)
        role = Role.TARGET
    else:
        g = None
        estimates = [_primary(counts, catalog, action, n) for n in names]
        role = primary_role(action)
    total = sum(e.value + ALPHA for e in estimates)
    entries = [
        RankEntry(n, (e.value + ALPHA) / total, e.count, e.why, e.backoff, e.examples)
        for n, e in zip(names, estimates, strict=True)
    ]
    entries.sort(key=lambda e: (-e.p, e.object))
    return Ranking(action, role, g, entries)


def _canonical(catalog: Catalog, objects: Sequence[str]) -> list[str]:
    out: list[str] = []
    for raw in objects:
        if not raw.strip():
            continue
        name = catalog.resolve_name(raw) or raw.strip()
        if name not in out:
            out.append(name)
    return out


def _backoff_members(counts: Counts, catalog: Catalog, name: str) -> tuple[str | None, list[str]]:
    """For a name the corpus never uses: the nearest category with named members, and those."""
    chain = ([name] if catalog.is_category(name) else []) + list(catalog.ancestors(name))
    for cat in chain:
        members = [m for m in catalog.members(cat) if m in counts.named and m != name]
        if cat in counts.named and cat != name:
            members.append(cat)
        if members:
            return cat, members
    return None, []


def _primary(counts: Counts, catalog: Catalog, action: str, name: str) -> _Estimate:
    table: Mapping[str, int] = counts.primary.get(action, {})
    count = table.get(name, 0)
    verb = VERB_OF[action]
    if name in counts.named:
        return _Estimate(
            count, count, f"{count} sentence(s): {name} {verb}", None, counts.examples.get((action, name), [])
        )
    if catalog.resolve_name(name) is None:
        return _Estimate(0.0, 0, f"not in the catalog; smoothed floor {ALPHA}", None, [])
    cat, members = _backoff_members(counts, catalog, name)
    if cat is None:
        return _Estimate(
            0.0, 0, "never named in the corpus and no category of it is; smoothed floor", None, []
        )
    value = sum(table.get(m, 0) for m in members) / len(members)
    examples = [ex for m in members for ex in counts.examples.get((action, m), [])][:3]
    why = f"never named in the corpus; back-off to category {cat}: mean {value:.1f} over {', '.join(members)}"
    return _Estimate(value, 0, why, f"category {cat}", examples)


def _given_estimates(
    counts: Counts, catalog: Catalog, action: str, given: str, names: list[str]
) -> list[_Estimate]:
    pairs: Mapping[tuple[str, str], int] = counts.pairs.get(action, {})
    gcat, gset = (None, [given]) if given in counts.named else _backoff_members(counts, catalog, given)
    if not gset:
        gset = [given]
    # The target's own popularity for this action (second role), backed off like a primary estimate.
    marginal = [_target_marginal(counts, catalog, action, n) for n in names]
    msum = sum(m + ALPHA for m in marginal)
    out = []
    for name, m in zip(names, marginal, strict=True):
        tcat, tset = (None, [name]) if name in counts.named else _backoff_members(counts, catalog, name)
        if not tset:
            tset = [name]
        value = sum(pairs.get((g, t), 0) for g in gset for t in tset) / (len(gset) * len(tset))
        count = pairs.get((given, name), 0)
        prior = BETA * (m + ALPHA) / msum
        gdesc = f"{given} (as a {gcat})" if gcat else given
        tdesc = f"{name} (as a {tcat})" if tcat and name != given else name
        if value > 0 and (gcat or tcat):
            why = f"back-off: {action} {gdesc} → {tdesc}, {value:.1f} sentence(s) per pair on average"
        elif value > 0:
            why = f"{value:g} sentence(s): {action} {given} → {name}"
        else:
            why = f"no sentence: {action} {gdesc} → {tdesc}; by how often {name} is a {action} target ({m:g})"
        backoff = ", ".join(f"category {c}" for c in (gcat, tcat) if c) or None
        examples = [ex for g in gset for t in tset for ex in counts.examples.get((action, g, t), [])][:3]
        out.append(_Estimate(value + prior, count, why, backoff, examples))
    return out


def _target_marginal(counts: Counts, catalog: Catalog, action: str, name: str) -> float:
    """How often `name` is the target of `action`, with category back-off for unnamed objects."""
    table: Mapping[str, int] = counts.targets.get(action, {})
    if name in counts.named:
        return float(table.get(name, 0))
    _, members = _backoff_members(counts, catalog, name)
    return sum(table.get(m, 0) for m in members) / len(members) if members else 0.0
