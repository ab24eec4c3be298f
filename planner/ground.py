"""Grounding: key primitives → the likeliest sequence of ground actions whose preconditions all hold.

A search over the whole sequence, not a greedy pick per step. A node (`_Node`) is a position in
the key primitives and a symbolic state; a transition grounds the next primitive on objects whose
preconditions hold in that state, at cost -log P from the knowledge base. A* with an admissible
estimate (the best primary-role cost of each remaining step) returns the valid sequence of highest
joint probability; a state reached twice at the same position keeps its cheaper path (the future
depends only on the state), which makes it exact dynamic programming. A long sequence, or one whose
A* runs past EXACT_BUDGET expansions, goes to a beam search (`SearchKind.BEAM` says so).

Repair, only when no valid grounding exists: the same search may also drop a primitive or insert a
pick or place, each one edit; nodes are ordered by (edits, cost) so the first complete sequence has
the fewest edits, then the highest probability. Past REPAIR_BUDGET, planner.repair's local repair.
"""

from __future__ import annotations

import heapq
import itertools
from collections.abc import Iterator
from dataclasses import dataclass
from typing import NamedTuple

from planner.compiled import CompiledSchema, static_predicates
from planner.domain import ACTING_PARAMS, Domain, Schema
from planner.edits import DROP_COST, INSERTABLE, MAX_EDITS
from planner.ranking import Evidence, Scorer
from planner.repair import local_repair
from planner.results import (
    Failure,
    Fixed,
    Grounded,
    GroundingResult,
    GroundStatus,
    Key,
    Origin,
    Repair,
    RepairKind,
    SearchKind,
    cannot_happen,
)
from planner.scene import Scene
from planner.state import State, apply, check

ACTING = tuple(ACTING_PARAMS)  # pick, place, push, tilt, rotate: load_domain requires each one
PASSIVE = ("idle", "move")
# Which parameter each role scores, and which parameter it is conditioned on (DESIGN.md: the primary
# role; place, push and tilt rank the destination given what is held or pushed).
ROLES: dict[str, tuple[tuple[int, int | None], ...]] = {
    "pick": ((0, None),),
    "rotate": ((0, None),),
    "place": ((1, 0),),
    "push": ((0, None), (1, 0)),
    "tilt": ((0, None), (1, 0)),
}
# Exact A* gives way to a beam search after this many expansions (a long sequence over many objects:
# orders of independent steps that cost the same multiply). The result says which one answered.
EXACT_BUDGET = 300
EXACT_MAX_STEPS = 24  # longer sequences go to the beam search at once
BEAM_WIDTH = 16
REPAIR_BUDGET = 3_000  # expansions of the exact repair search before the local repair takes over


@dataclass(frozen=True)
class _Move:
    kind: str  # "consume" | "insert" | "drop"
    action: str
    args: tuple[str, ...]
    cost: float
    evidence: tuple[Evidence, ...]
    primitive_index: int | None


class _Node(NamedTuple):
    """A search node: a position in the key primitives and the state reached, by which move."""

    position: int
    state: State
    edits: int
    cost: float  # -log P of the path so far
    parent: int  # index of the parent node, -1 for the root
    move: _Move | None  # None for the root


class _Pending(NamedTuple):
    """A heap entry: a node not yet made (its state is computed when it is popped)."""

    priority: tuple[int, float, int]  # (edits, cost + estimate, -position): fewest edits first
    tie: int  # insertion order, so equal priorities never compare moves
    parent: int
    move: _Move | None
    position: int
    edits: int
    cost: float


class Grounder:
    """Grounds key primitives for one scene, domain and knowledge base."""

    def __init__(self, domain: Domain, scene: Scene, scorer: Scorer) -> None:
        self.domain, self.scene, self.scorer = domain, scene, scorer
        self._by_type: dict[str, list[str]] = {}
        static = static_predicates(domain)
        self._compiled = {
            a: CompiledSchema(
                domain.schemas[a],
                [self.candidates(t) for _, t in domain.schemas[a].params],
                scene.init,
                static,
            )
            for a in ACTING
        }
        self._fixed: Fixed = {}
        self._scores: dict[tuple[str, tuple[str, ...]], tuple[float, tuple[Evidence, ...]]] = {}
        self._options: dict[tuple[str, State], list[tuple[tuple[str, ...], float, tuple[Evidence, ...]]]] = {}

    def candidates(self, type_name: str) -> list[str]:
        if type_name not in self._by_type:
            self._by_type[type_name] = [
                i.name for i in self.scene.instances if self.domain.is_subtype(i.type, type_name)
            ]
        return self._by_type[type_name]

    def score(self, action: str, args: tuple[str, ...]) -> tuple[float, tuple[Evidence, ...]]:
        """-log P of the roles of action(args), and the evidence (independent of the state: cached)."""
        key = (action, args)
        if key not in self._scores:
            self._scores[key] = self._score(action, args)
        return self._scores[key]

    def _score(self, action: str, args: tuple[str, ...]) -> tuple[float, tuple[Evidence, ...]]:
        cost, evidence = 0.0, []
        for param, given in ROLES[action]:
            giv = args[given] if given is not None else None
            ev = self.scorer.evidence(action, giv).get(args[param])
            cost += self.scorer.cost(action, args[param], giv)
            if ev is not None:
                evidence.append(ev)
        return cost, tuple(evidence)

    def options(self, action: str, state: State) -> list[tuple[tuple[str, ...], float, tuple[Evidence, ...]]]:
        """Every grounding of `action` applicable in `state`, likeliest first."""
        key = (action, state)
        if key not in self._options:
            schema = self.domain.schemas[action]
            found = []
            for args in self._applicable(schema, state):
                cost, ev = self.score(action, args)
                found.append((args, cost, ev))
            found.sort(key=lambda o: (o[1], o[0]))
            self._options[key] = found
        return self._options[key]

    def _applicable(self, schema: Schema, state: State) -> list[tuple[str, ...]]:
        return self._compiled[schema.name].applicable(state)

    def best_cost(self, action: str) -> float:
        """A lower bound on the cost of grounding `action` anywhere: its primary role at its likeliest."""
        schema = self.domain.schemas[action]
        param, given = ROLES[action][0]
        if given is not None:
            return 0.0
        objs = self.candidates(schema.params[param][1])
        return min((self.scorer.cost(action, o) for o in objs), default=0.0)

    def ground(self, key: Key, repair: bool = True, fixed: Fixed | None = None) -> GroundingResult:
        """The likeliest valid grounding of `key`; `fixed` pins arguments: {position: {param: object}}."""
        self._fixed = fixed or {}
        if len(key) > EXACT_MAX_STEPS:
            strict = self._beam(key, self.scene.init)
        else:
            strict = self._search(key, self.scene.init, max_edits=0)
        if strict.status is not GroundStatus.FAILED or not repair:
            return strict
        if len(key) > EXACT_MAX_STEPS:
            repaired = local_repair(self, key)
        else:
            repaired = self._search(key, self.scene.init, max_edits=MAX_EDITS)
        if repaired.status is GroundStatus.FAILED:
            repaired.failure = strict.failure
        repaired.expansions += strict.expansions
        return repaired

    def _search(self, key: Key, init: State, max_edits: int) -> GroundingResult:
        n = len(key)
        tail = [0.0] * (n + 1)
        for j in range(n - 1, -1, -1):
            tail[j] = tail[j + 1] + self.best_cost(key[j][1])
        nodes: list[_Node] = []
        # Successor states are made when popped, not when pushed: most pushed nodes are never popped.
        heap: list[_Pending] = [_Pending((0, tail[0], 0), 0, -1, None, 0, 0, 0.0)]
        tie = itertools.count(1)
        closed: set[tuple[int, State]] = set()
        deepest = (0, 0)  # (position, node id) of the deepest zero-edit node
        expansions = 0
        while heap:
            popped = heapq.heappop(heap)
            parent, move, i, edits, cost = (
                popped.parent,
                popped.move,
                popped.position,
                popped.edits,
                popped.cost,
            )
            if move is None:
                state = init
            elif move.kind == "drop":
                state = nodes[parent].state
            else:
                state = self._compiled[move.action].successor(move.args, nodes[parent].state)
            if (i, state) in closed:
                continue
            if move is not None and move.kind != "drop" and _revisits(nodes, parent, state):
                continue
            if move is not None and move.action == "place" and self._out_of_order(nodes, parent, move):
                continue
            closed.add((i, state))
            nodes.append(_Node(i, state, edits, cost, parent, move))
            nid = len(nodes) - 1
            if edits == 0 and i > deepest[0]:
                deepest = (i, nid)
            if i == n:
                return self._result(nodes, nid, max_edits, expansions)
            expansions += 1
            if expansions > (EXACT_BUDGET if max_edits == 0 else REPAIR_BUDGET):
                beam = self._beam(key, init) if max_edits == 0 else local_repair(self, key)
                beam.expansions += expansions
                return beam
            for nxt_move, step in self._moves(key, i, state, edits < max_edits):
                ne = edits + (nxt_move.kind != "consume")
                g = cost + nxt_move.cost
                heapq.heappush(
                    heap, _Pending((ne, g + tail[step], -step), next(tie), nid, nxt_move, step, ne, g)
                )
        pos, nid = deepest
        failure = self.diagnose(key, pos, nodes[nid].state, self._path(nodes, nid))
        return GroundingResult(GroundStatus.FAILED, [], failure=failure, expansions=expansions)

    def _beam(self, key: Key, init: State) -> GroundingResult:
        """Step by step, the BEAM_WIDTH cheapest distinct live states (strict grounding only).

        Moves are ranked by cost before their successor states are made, so only about BEAM_WIDTH
        states are built per step; a state in which the next primitive cannot happen is skipped.
        """
        nodes: list[_Node] = [_Node(0, init, 0, 0.0, -1, None)]
        beam = [0]
        expansions = 0
        for i in range(len(key)):
            moves = []
            for nid in beam:
                expansions += 1
                cost = nodes[nid].cost
                moves += [
                    (cost + m.cost, m.args, nid, m) for m, _ in self._moves(key, i, nodes[nid].state, False)
                ]
            moves.sort(key=lambda t: (t[0], t[1], t[2]))
            seen: set[State] = set()
            fresh: list[int] = []
            dead: tuple[float, int, _Move, State] | None = None
            for g, _, nid, move in moves:
                nxt = self._compiled[move.action].successor(move.args, nodes[nid].state)
                if nxt in seen or _revisits(nodes, nid, nxt):
                    continue
                if move.action == "place" and self._out_of_order(nodes, nid, move):
                    continue
                seen.add(nxt)
                if i + 1 < len(key) and next(self._moves(key, i + 1, nxt, False), None) is None:
                    dead = dead or (g, nid, move, nxt)
                    continue  # a dead end: the next primitive cannot happen here
                nodes.append(_Node(i + 1, nxt, 0, g, nid, move))
                fresh.append(len(nodes) - 1)
                if len(fresh) == BEAM_WIDTH:
                    break
            if not fresh:
                at, nid = i, beam[0]
                if dead is not None:  # name the primitive that cannot follow, after the likeliest prefix
                    nodes.append(_Node(i + 1, dead[3], 0, dead[0], dead[1], dead[2]))
                    at, nid = i + 1, len(nodes) - 1
                failure = self.diagnose(key, at, nodes[nid].state, self._path(nodes, nid))
                return GroundingResult(
                    GroundStatus.FAILED, [], failure=failure, expansions=expansions, search=SearchKind.BEAM
                )
            beam = fresh
        result = self._result(nodes, beam[0], 0, expansions)
        result.search = SearchKind.BEAM
        return result

    def strict(self, key: Key) -> GroundingResult:
        """Grounding without edits: exact A*, or the beam for a long sequence."""
        if len(key) > EXACT_MAX_STEPS:
            return self._beam(key, self.scene.init)
        return self._search(key, self.scene.init, 0)

    def _out_of_order(self, nodes: list[_Node], nid: int, move: _Move) -> bool:
        """Two pick/place pairs into the same container in a row are independent: both orders give the
        same state and cost. Only the order with the likelier pick first is searched."""
        chain: list[_Move] = []
        probe = nid
        while len(chain) < 3 and probe >= 0:
            last = nodes[probe].move
            if last is None:
                break
            chain.append(last)
            probe = nodes[probe].parent
        if len(chain) < 3:
            return False
        pick_x, place_y, pick_y = chain
        if any(len(m.args) != n for m, n in ((pick_x, 1), (place_y, 2), (pick_y, 1))) or len(move.args) != 2:
            return False
        if not (
            pick_x.action == "pick"
            and place_y.action == "place"
            and pick_y.action == "pick"
            and place_y.args == (pick_y.args[0], move.args[1])
            and pick_x.args[0] == move.args[0]
        ):
            return False
        return (pick_y.cost, pick_y.args) > (pick_x.cost, pick_x.args)

    def _moves(self, key: Key, i: int, state: State, may_edit: bool) -> Iterator[tuple[_Move, int]]:
        index, action = key[i]
        pins = self._fixed.get(i, {})
        for args, cost, ev in self.options(action, state):
            if all(args[p] == obj for p, obj in pins.items()):
                yield _Move("consume", action, args, cost, ev, index), i + 1
        if not may_edit:
            return
        yield _Move("drop", action, (), DROP_COST, (), index), i + 1
        for extra in INSERTABLE:
            for args, cost, ev in self.options(extra, state):
                yield _Move("insert", extra, args, cost, ev, index), i

    @staticmethod
    def _path(nodes: list[_Node], nid: int) -> list[_Move]:
        moves = []
        while nid >= 0:
            node = nodes[nid]
            if node.move is not None:
                moves.append(node.move)
            nid = node.parent
        return moves[::-1]

    def _result(self, nodes: list[_Node], nid: int, max_edits: int, expansions: int) -> GroundingResult:
        state = self.scene.init
        steps: list[Grounded] = []
        repairs: list[Repair] = []
        moves = self._path(nodes, nid)
        for k, move in enumerate(moves):
            if move.kind == "drop":
                reason = self._drop_reason(move.action, state, moves[k + 1 :])
                repairs.append(Repair(RepairKind.DROP, move.primitive_index, move.action, (), reason))
                continue
            schema = self.domain.schemas[move.action]
            pre = check(schema, move.args, state)
            note = ""
            if move.kind == "insert":
                reason = self._insert_reason(moves[k + 1 :], state)
                repairs.append(
                    Repair(RepairKind.INSERT, move.primitive_index, move.action, move.args, reason)
                )
                note = repairs[-1].text()
            state, fired = apply(schema, move.args, state)
            origin = (
                Origin.INSERTED
                if move.kind == "insert"
                else Origin.REPEATED
                if move.primitive_index is None
                else Origin.DEMONSTRATED
            )
            index = None if move.kind == "insert" else move.primitive_index
            steps.append(
                Grounded(
                    move.action, move.args, index, origin, move.cost, move.evidence, pre.held, fired, note
                )
            )
        if not steps:  # repair must not turn a demonstration into nothing
            failure = Failure(None, "", "every demonstrated step would have to be dropped", ())
            return GroundingResult(GroundStatus.FAILED, [], repairs, failure, expansions)
        status = GroundStatus.REPAIRED if repairs else GroundStatus.OK
        return GroundingResult(status, steps, repairs, None, expansions)

    def _insert_reason(self, rest: list[_Move], state: State) -> str:
        """The precondition of the next demonstrated step that failed without the inserted one."""
        nxt = next((m for m in rest if m.kind == "consume"), None)
        if nxt is None:
            return "the demonstration needs it"
        failed = check(self.domain.schemas[nxt.action], nxt.args, state).failed
        call = f"{nxt.action}({', '.join(nxt.args)})"
        return f"{call} needs {' and '.join(failed)}" if failed else f"{call} needs it"

    def _drop_reason(self, action: str, state: State, rest: list[_Move]) -> str:
        """Why `action` was dropped in `state`: none of its groundings applies, or its likeliest one
        would break a precondition of a step after it (`rest`, the moves that follow)."""
        options = self.options(action, state)
        if not options:
            return cannot_happen(action, self._why_not(action, state)[0])
        for args, _, _ in options:  # likeliest first: the one the search would have taken
            probe = self._compiled[action].successor(args, state)
            for move in rest:
                if move.kind == "drop":
                    continue
                failed = check(self.domain.schemas[move.action], move.args, probe).failed
                if failed:
                    return f"so that {_call(move.action, move.args)} has {' and '.join(failed)}"
                probe = self._compiled[move.action].successor(move.args, probe)
        return "without it the rest is valid"

    def _why_not(self, action: str, state: State) -> tuple[str, tuple[str, ...]]:
        """Why `action` cannot happen in `state`, judged on its likeliest grounding: the text, and the
        preconditions of that grounding that fail (none when the workspace lacks a type for it)."""
        schema = self.domain.schemas[action]
        typed = [self.candidates(t) for _, t in schema.params]
        if any(not c for c in typed):
            missing = next(t for (_, t), c in zip(schema.params, typed, strict=True) if not c)
            return f"the workspace has no {missing} for {action}", ()
        args = min(itertools.product(*typed), key=lambda a: (self.score(action, a)[0], a))
        failed = check(schema, args, state).failed
        call = _call(action, args)
        text = f"{call}, the likeliest, fails {' and '.join(failed)}" if failed else f"{call} applies"
        return text, failed

    def diagnose(self, key: Key, pos: int, state: State, done: list[_Move]) -> Failure:
        index, action = key[pos]
        prefix = ", ".join(_call(m.action, m.args) for m in done if m.kind == "consume") or "the start"
        detail, failed = self._why_not(action, state)
        at = f"primitive #{index}" if index else "a repeated"
        message = f"{at} `{action}` cannot be grounded after {prefix}: {detail}"
        return Failure(index, action, message, failed, pos, detail)


def _call(action: str, args: tuple[str, ...]) -> str:
    return f"{action}({', '.join(args)})"


def _revisits(nodes: list[_Node], nid: int, state: State) -> bool:
    """True when `state` is already on the path to node `nid`: a segment that undoes itself (pick a
    thing and put it straight back) is no grounding of a demonstrated step."""
    while nid >= 0:
        if nodes[nid].state == state:
            return True
        nid = nodes[nid].parent
    return False


def key_primitives(primitives: list[str]) -> Key:
    """The primitives that act on objects, with their index (1-based) in the recognised sequence."""
    return [(k, p) for k, p in enumerate(primitives, start=1) if p in ACTING]
