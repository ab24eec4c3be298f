"""Per-frame primitive labels → key primitives: the paper's window filter and three alternatives.

Pure Python over label sequences (no numpy, no torch). Every filter has the signature
`f(labels, window, probs=None) -> FilterResult` and is chosen by name from FILTERS:

- `window` — Algorithm 1 of the paper, exactly: K = []; for i = 0 … n−w−1, S_M = the most frequent
  label of S_i … S_{i+w} (w+1 labels); append S_M to K when K is empty or S_M differs from K's last.
  What the paper leaves open, decided here:
    * ties: when several labels are equally frequent in a window, the one already last in K wins if
      it is among them (a tie is no evidence of a change); otherwise the tied label that occurs
      first in the window (the oldest evidence).
    * n ≤ w (fewer than w+1 frames, so Algorithm 1 has no window at all): the whole sequence is one
      window, giving one key primitive (none for an empty sequence).
    * w = 0 is a one-label window: the plain run-length collapse. w = 1 (two labels a window) drops
      a one-frame blip: [a, b] ties and keeps a; only [b, b] appends b.
  Frames: window i speaks for its centre frame i + w//2; the first w//2 frames take window 0's
  label and the last ones the last window's, so the segments tile the video and match K one to one.
- `runs` — run-length collapse of the raw labels (`window` ignored): every change is a primitive.
- `grammar` (the default) — `viterbi` over only the sequences a demonstrating hand can perform
  (it comes in empty; pick needs it empty and leaves it holding, place and tilt need it holding,
  place empties it, push and rotate need it empty; acting steps and idle meet only through a move).
- `viterbi` — the cheapest relabelling, by dynamic programming, where relabelling a frame costs
  1 − p(label) (a hard label: 0 if kept, 1 if changed) and every change of label costs w/2; so a
  run shorter than about w frames is absorbed by its neighbours unless the network is sure of it.
  With `probs` (per-frame {label: probability}) the network's confidence decides; ties keep the
  current label, then prefer the earlier label in first-seen order.

`segments` give, per key primitive, the frames it came from as (primitive, start, end exclusive).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass


@dataclass(frozen=True)
class Segment:
    primitive: str
    start: int  # first frame
    end: int  # one past the last frame


@dataclass(frozen=True)
class FilterResult:
    key_primitives: list[str]
    segments: list[Segment]  # one per key primitive, in order, tiling 0..n
    frame_labels: list[str]  # the filtered label of every frame (what the segments are runs of)


Probs = Sequence[Mapping[str, float]] | None
Filter = Callable[[Sequence[str], int, Probs], FilterResult]


def _check(labels: Sequence[str], window: int) -> None:
    if isinstance(window, bool) or not isinstance(window, int) or window < 0:
        raise ValueError(f"window must be a whole number >= 0, got {window!r}")
    if isinstance(labels, str):
        raise TypeError("labels must be a sequence of labels, not one string")


def runs_of(frame_labels: Sequence[str]) -> list[Segment]:
    """The maximal runs of equal labels, as segments."""
    segments: list[Segment] = []
    start = 0
    for i in range(1, len(frame_labels) + 1):
        if i == len(frame_labels) or frame_labels[i] != frame_labels[start]:
            segments.append(Segment(frame_labels[start], start, i))
            start = i
    return segments


def _result(frame_labels: list[str]) -> FilterResult:
    segments = runs_of(frame_labels)
    return FilterResult([s.primitive for s in segments], segments, frame_labels)


def _mode(window: Sequence[str], last: str | None) -> str:
    counts: dict[str, int] = {}
    for label in window:  # dicts keep insertion order: first occurrence in the window
        counts[label] = counts.get(label, 0) + 1
    top = max(counts.values())
    tied = [label for label, c in counts.items() if c == top]
    if last is not None and last in tied:
        return last
    return tied[0]


def window_filter(labels: Sequence[str], window: int, probs: Probs = None) -> FilterResult:
    """Algorithm 1 of the paper (see the module docstring for ties and short inputs)."""
    _check(labels, window)
    n = len(labels)
    if n == 0:
        return FilterResult([], [], [])
    if n <= window:
        return _result([_mode(labels, None)] * n)
    modes: list[str] = []
    key: list[str] = []
    for i in range(n - window):
        s_m = _mode(labels[i : i + window + 1], key[-1] if key else None)
        if not key or s_m != key[-1]:
            key.append(s_m)
        modes.append(s_m)
    half = window // 2
    frame_labels = [modes[min(max(f - half, 0), len(modes) - 1)] for f in range(n)]
    result = _result(frame_labels)
    assert result.key_primitives == key  # the frame mapping never adds or loses a key primitive
    return result


def run_length(labels: Sequence[str], window: int = 0, probs: Probs = None) -> FilterResult:
    """Every change of the raw label starts a new key primitive."""
    _check(labels, window)
    return _result(list(labels))


def _frame_cost(labels: Sequence[str], probs: Probs) -> Callable[[int, str], float]:
    """Relabelling frame f as s costs 1 − p(s) (a hard label: 0 if kept, 1 if changed)."""
    if probs is not None and len(probs) != len(labels):
        raise ValueError(f"probs has {len(probs)} frames, labels {len(labels)}")

    def cost(f: int, s: str) -> float:
        if probs is not None:
            return 1.0 - float(probs[f].get(s, 0.0))
        return 0.0 if labels[f] == s else 1.0

    return cost


def _names(labels: Sequence[str], probs: Probs) -> list[str]:
    return list(dict.fromkeys(list(labels) + ([k for p in probs for k in p] if probs else [])))


def _cheapest_labels(
    n: int,
    states: Sequence[tuple[str, bool]],
    preds: Sequence[Sequence[int]],
    cost: Callable[[int, str], float],
    switch: float,
    may_start: Callable[[tuple[str, bool]], bool],
) -> list[str]:
    """Dynamic programming over frames: each frame's cost, `switch` a change to a state from `preds`.

    Ties keep the current state, then prefer the earlier state; the answer is each frame's label.
    """
    inf = float("inf")
    total = [cost(0, st[0]) if may_start(st) else inf for st in states]
    back: list[list[int]] = []
    for f in range(1, n):
        row: list[int] = []
        new: list[float] = []
        for k, (s, _) in enumerate(states):
            j = min(preds[k], key=lambda i: (total[i], i), default=-1)
            jump = total[j] + switch if j >= 0 else inf
            if total[k] <= jump:  # ties keep the label
                row.append(k)
                new.append(total[k] + cost(f, s))
            else:
                row.append(j)
                new.append(jump + cost(f, s))
        back.append(row)
        total = new
    k = min(range(len(states)), key=lambda i: (total[i], i))
    path = [k]
    for row in reversed(back):
        k = row[k]
        path.append(k)
    return [states[i][0] for i in reversed(path)]


def viterbi(labels: Sequence[str], window: int, probs: Probs = None) -> FilterResult:
    """The cheapest relabelling: 1 − p per frame changed, w/2 per change of label."""
    _check(labels, window)
    cost = _frame_cost(labels, probs)
    if not labels:
        return FilterResult([], [], [])
    states = [(s, False) for s in _names(labels, probs)]
    preds = [[j for j in range(len(states)) if j != k] for k in range(len(states))]
    return _result(_cheapest_labels(len(labels), states, preds, cost, window / 2.0, lambda st: True))


# What a hand must (True) or must not (False) be holding while it does each primitive, and what it
# holds once a segment of it ends: the planner's preconditions, seen from the person's side.
NEEDS_HOLDING = {"pick": False, "place": True, "tilt": True, "push": False, "rotate": False}
HOLDING_AFTER = {"pick": True, "place": False}
TRAVEL = "move"  # DESIGN.md: a move goes where the next step acts; acting steps never touch


def _may_follow(a: tuple[str, bool], b: tuple[str, bool]) -> bool:
    """Can segment `b` come right after segment `a` in a demonstration?"""
    if a[0] == b[0] or TRAVEL not in (a[0], b[0]):
        return False  # a change changes the label; idle and acting steps meet only through a move
    return HOLDING_AFTER.get(a[0], a[1]) == b[1]


def grammar(labels: Sequence[str], window: int, probs: Probs = None) -> FilterResult:
    """`viterbi` restricted to what a demonstrating hand can do.

    The same costs as `viterbi` (1 − p a frame, w/2 a change), over (primitive, holding) states:
    the hand comes in empty, a pick leaves it holding and a place empty; push and rotate need it
    empty, place and tilt need it full; an acting step is entered from a move and left to a move,
    and idle meets only move (DESIGN.md's demonstration format). A place the network takes for a
    pick (they look alike frame by frame) is then corrected by what came before and after it.
    """
    _check(labels, window)
    cost = _frame_cost(labels, probs)
    if not labels:
        return FilterResult([], [], [])
    names = _names(labels, probs)
    states = [(s, h) for s in names for h in (False, True) if NEEDS_HOLDING.get(s, h) == h]
    preds = [[j for j, a in enumerate(states) if _may_follow(a, b)] for b in states]
    empty_handed = lambda st: not st[1]  # noqa: E731 - the hand comes in empty
    return _result(_cheapest_labels(len(labels), states, preds, cost, window / 2.0, empty_handed))


FILTERS: dict[str, Filter] = {
    "window": window_filter,
    "runs": run_length,
    "viterbi": viterbi,
    "grammar": grammar,
}
# Chosen on the validation split of the shipped model's data set (key sequences exactly right, w in
# model frames at 15 fps; 400 videos, 40 validation): grammar 100 % at w = 6 (and 8) against
# viterbi's 95 % and Algorithm 1's 95 % (at w = 8). On the test split (unseen camera and objects)
# the same choice gets 95 %, viterbi 85 %, Algorithm 1 82.5 %: a pick/place confusion that
# per-frame confidence cannot settle, what the hand held before can. bench/README.md has the sweep.
DEFAULT_FILTER = "grammar"
DEFAULT_WINDOW = 6  # frames at the model's 15 fps
