"""The cached types as plain JSON values, and back: a cache entry is data, never code.

Each `*_to_json` gives lists, dicts, strings and numbers only; each `*_from_json` rebuilds the
type and checks the shape as it goes. Anything that does not fit raises `BadEntry`, which the
cache turns into a miss (rebuilt, with a warning): a foreign, truncated or hand-edited entry can
cost time but can never run code or reach the user as a traceback.
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import Any

import networkx as nx

from kb.catalog import Catalog, ObjectClass
from kb.counts import Counts
from kb.errors import Location
from kb.facts import Fact, SentenceFacts
from kb.lexicon import Lexicon


class BadEntry(ValueError):
    """A cache entry that is not what this version of mimic writes."""


def _str(v: Any) -> str:
    if not isinstance(v, str):
        raise BadEntry(f"expected a string, got {type(v).__name__}")
    return v


def _opt_str(v: Any) -> str | None:
    return None if v is None else _str(v)


def _int(v: Any) -> int:
    if isinstance(v, bool) or not isinstance(v, int):
        raise BadEntry(f"expected a whole number, got {type(v).__name__}")
    return v


def _float(v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise BadEntry(f"expected a number, got {type(v).__name__}")
    return float(v)


def _list(v: Any) -> list[Any]:
    if not isinstance(v, list):
        raise BadEntry(f"expected a list, got {type(v).__name__}")
    return v


def _dict(v: Any) -> dict[str, Any]:
    if not isinstance(v, dict):
        raise BadEntry(f"expected a mapping, got {type(v).__name__}")
    return v


# -- locations, facts, sentences -------------------------------------------------------------


# Sentences are the bulk of a build (thousands): their locations name a path by its index in a
# table, and the decoder checks each field inline; this keeps a warm load in milliseconds.


def sentences_to_json(sentences: list[SentenceFacts]) -> dict[str, Any]:
    paths: dict[str, int] = {}

    def loc(where: Location | None) -> list[int] | None:
        if where is None:
            return None
        index = paths.setdefault(str(where.path), len(paths))
        return [index, where.line, where.col]

    rows = [
        [
            s.text,
            [
                [
                    f.primitive,
                    f.verb,
                    f.object,
                    f.target,
                    f.preposition,
                    list(f.attributes),
                    f.source,
                    loc(f.where),
                ]
                for f in s.facts
            ],
            s.reason,
            loc(s.source),
            s.retried,
        ]
        for s in sentences
    ]
    return {"paths": list(paths), "rows": rows}


def _loc(raw: Any, paths: list[str]) -> Location | None:
    if raw is None:
        return None
    index, line, col = raw
    if type(index) is not int or type(line) is not int or type(col) is not int or not 0 <= index < len(paths):
        raise BadEntry("a location must be [path index, line, col]")
    return Location(paths[index], line, col)


def _opt(v: Any) -> str | None:
    if v is not None and type(v) is not str:
        raise BadEntry(f"expected a string or null, got {type(v).__name__}")
    return v


def sentences_from_json(raw: Any) -> list[SentenceFacts]:
    data = _dict(raw)
    paths = [_str(p) for p in _list(data["paths"])]
    out = []
    for text, facts, reason, where, retried in _list(data["rows"]):
        if type(text) is not str or type(retried) is not bool or type(facts) is not list:
            raise BadEntry("a sentence must be [text, facts, reason, location, retried]")
        parsed = []
        for prim, verb, obj, target, prep, attrs, source, at in facts:
            if type(prim) is not str or type(verb) is not str or type(attrs) is not list:
                raise BadEntry(
                    "a fact must be [primitive, verb, object, target, preposition, attributes, source, where]"
                )
            if any(type(a) is not str for a in attrs):
                raise BadEntry("attributes must be strings")
            parsed.append(
                Fact(
                    prim,
                    verb,
                    _opt(obj),
                    _opt(target),
                    _opt(prep),
                    tuple(attrs),
                    _opt(source),
                    _loc(at, paths),
                )
            )
        out.append(SentenceFacts(text, parsed, _opt(reason), _loc(where, paths), retried))
    return out


# -- catalog and lexicon ---------------------------------------------------------------------


def catalog_to_json(c: Catalog) -> dict[str, Any]:
    return {
        "path": str(c.path),
        "parents": c.parents,
        "classes": [
            [
                o.name,
                list(o.aliases),
                list(o.categories),
                o.graspable,
                o.container,
                o.pourable,
                o.shape,
                list(o.size),
                list(o.colour),
                o.mass,
                o.extra,
            ]
            for o in c.classes.values()
        ],
    }


def _triple(raw: Any) -> tuple[float, float, float]:
    a, b, c = _list(raw)
    return (_float(a), _float(b), _float(c))


def _bool(v: Any) -> bool:
    if not isinstance(v, bool):
        raise BadEntry("expected true or false")
    return v


def catalog_from_json(raw: Any) -> Catalog:
    data = _dict(raw)
    parents = {_str(k): _opt_str(v) for k, v in _dict(data["parents"]).items()}
    classes: dict[str, ObjectClass] = {}
    for item in _list(data["classes"]):
        name, aliases, cats, grasp, cont, pour, shape, size, colour, mass, extra = _list(item)
        classes[_str(name)] = ObjectClass(
            name=_str(name),
            aliases=tuple(_str(a) for a in _list(aliases)),
            categories=tuple(_str(x) for x in _list(cats)),
            graspable=_bool(grasp),
            container=_bool(cont),
            pourable=_bool(pour),
            shape=_str(shape),
            size=_triple(size),
            colour=_triple(colour),
            mass=_float(mass),
            extra={_str(k): _float(v) for k, v in _dict(extra).items()},
        )
    for cls in classes.values():
        if any(cat not in parents for cat in cls.categories):
            raise BadEntry("a class names a category the entry does not have")
    return Catalog(classes, parents, Path(_str(data["path"])))


_LEXICON_SETS = (
    "source_object",
    "destination_prepositions",
    "source_prepositions",
    "part_nouns",
    "quantity_nouns",
    "pronouns",
    "effector_nouns",
)


def lexicon_to_json(lex: Lexicon) -> dict[str, Any]:
    doc: dict[str, Any] = {
        "path": str(lex.path),
        "verbs": lex.verbs,
        "with_destination": lex.with_destination,
        "without_object": lex.without_object,
    }
    for name in _LEXICON_SETS:
        doc[name] = sorted(getattr(lex, name))
    return doc


def lexicon_from_json(raw: Any) -> Lexicon:
    data = _dict(raw)
    verbs = {_str(k): _str(v) for k, v in _dict(data["verbs"]).items()}
    if any(not k.split() for k in verbs):
        raise BadEntry("an empty verb")
    sets = {name: frozenset(_str(w) for w in _list(data[name])) for name in _LEXICON_SETS}
    return Lexicon(
        verbs=verbs,
        with_destination={_str(k): _str(v) for k, v in _dict(data["with_destination"]).items()},
        without_object={_str(k): _str(v) for k, v in _dict(data["without_object"]).items()},
        path=Path(_str(data["path"])),
        **sets,
    )


# -- counts and graph ------------------------------------------------------------------------


def counts_to_json(c: Counts) -> dict[str, Any]:
    return {
        "primary": {k: dict(v) for k, v in c.primary.items()},
        "pairs": {k: [[a, b, n] for (a, b), n in v.items()] for k, v in c.pairs.items()},
        "targets": {k: dict(v) for k, v in c.targets.items()},
        "named": sorted(c.named),
        "examples": [[list(k), v] for k, v in c.examples.items()],
        "n_facts": c.n_facts,
    }


def _counter(raw: Any) -> Counter[str]:
    return Counter({_str(k): _int(n) for k, n in _dict(raw).items()})


def counts_from_json(raw: Any) -> Counts:
    data = _dict(raw)
    counts = Counts()
    counts.primary = {_str(k): _counter(v) for k, v in _dict(data["primary"]).items()}
    counts.targets = {_str(k): _counter(v) for k, v in _dict(data["targets"]).items()}
    pairs: dict[str, Counter[tuple[str, str]]] = {}
    for k, rows in _dict(data["pairs"]).items():
        got: Counter[tuple[str, str]] = Counter()
        for row in _list(rows):
            a, b, n = _list(row)
            got[(_str(a), _str(b))] = _int(n)
        pairs[_str(k)] = got
    counts.pairs = pairs
    counts.named = {_str(n) for n in _list(data["named"])}
    examples: dict[tuple[str, ...], list[str]] = {}
    for row in _list(data["examples"]):
        key, texts = _list(row)
        examples[tuple(_str(x) for x in _list(key))] = [_str(t) for t in _list(texts)]
    counts.examples = examples
    counts.n_facts = _int(data["n_facts"])
    return counts


def graph_to_json(g: nx.MultiDiGraph) -> dict[str, Any]:
    return {
        "nodes": [[n, d] for n, d in g.nodes(data=True)],
        "edges": [[u, v, k, d] for u, v, k, d in g.edges(keys=True, data=True)],
    }


def graph_from_json(raw: Any) -> nx.MultiDiGraph:
    data = _dict(raw)
    g = nx.MultiDiGraph()
    for row in _list(data["nodes"]):
        node, attrs = _list(row)
        g.add_node(_str(node), **_dict(attrs))
    for row in _list(data["edges"]):
        u, v, key, attrs = _list(row)
        g.add_edge(_str(u), _str(v), key=_str(key), **_dict(attrs))
    return g
