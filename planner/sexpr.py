"""PDDL text as s-expressions that remember where each token stood.

The `pddl` package parses the model but its semantic errors carry no location; this reader gives
every atom and list its line and column so that our checks (planner.pddl_check) can name them.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from kb.errors import Location, SourceError


@dataclass(frozen=True)
class Atom:
    text: str  # lower-cased: PDDL names are case-insensitive
    line: int
    col: int


@dataclass(frozen=True)
class SList:
    items: tuple[Atom | SList, ...]
    line: int
    col: int
    end_line: int = 0
    end_col: int = 0

    def head(self) -> str | None:
        first = self.items[0] if self.items else None
        return first.text if isinstance(first, Atom) else None


Node = Atom | SList

MAX_DEPTH = 100  # lists nested in lists: a real domain nests about ten deep; the checks recurse
MAX_CHARS = 16_000_000  # a PDDL file a person or a planner writes is far smaller


def where(path: Path | str, node: Node) -> Location:
    return Location(path, node.line, node.col)


def read(text: str, path: Path | str = "<string>") -> list[Node]:
    """All top-level expressions of `text`; unbalanced parentheses, nesting deeper than MAX_DEPTH and
    a text over MAX_CHARS are a located SourceError (what reads the nodes may then recurse safely)."""
    if len(text) > MAX_CHARS:
        raise SourceError(
            Location(path),
            f"larger than {MAX_CHARS:,} characters: not a PDDL file mimic reads",
            "give the domain or problem file itself",
            "P003",
        )
    stack: list[tuple[list[Node], int, int]] = []
    top: list[Node] = []
    line, col, i, n = 1, 1, 0, len(text)
    while i < n:
        ch = text[i]
        if ch == "\n":
            line, col, i = line + 1, 1, i + 1
            continue
        if ch.isspace():
            col, i = col + 1, i + 1
            continue
        if ch == ";":
            while i < n and text[i] != "\n":
                i += 1
            continue
        if ch == "(":
            if len(stack) >= MAX_DEPTH:
                raise SourceError(
                    Location(path, line, col),
                    f"expressions nested deeper than {MAX_DEPTH} levels",
                    "flatten the formula (an `and` takes many arguments)",
                    "P003",
                )
            stack.append(([], line, col))
        elif ch == ")":
            if not stack:
                raise SourceError(
                    Location(path, line, col),
                    "unexpected ')': no '(' is open here",
                    "remove it, or add the '(' it should close",
                    "P001",
                )
            items, l0, c0 = stack.pop()
            node = SList(tuple(items), l0, c0, line, col)
            (stack[-1][0] if stack else top).append(node)
        else:
            start, c0 = i, col
            while i < n and not text[i].isspace() and text[i] not in "();":
                i += 1
            atom = Atom(text[start:i].lower(), line, c0)
            (stack[-1][0] if stack else top).append(atom)
            col += i - start
            continue
        col, i = col + 1, i + 1
    if stack:
        _, l0, c0 = stack[-1]
        raise SourceError(
            Location(path, l0, c0),
            "this '(' is never closed",
            "add the missing ')' (the file ends first)",
            "P002",
        )
    return top
