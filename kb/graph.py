"""The verb–object graph (networkx): what a person can look at, export and plot.

Nodes: `action:pick`, `object:banana`, `category:fruit` (attribute `kind`, `name`). Edges:
- action → object or category, key = role ("object" / "target"), with `count` and `provenance`
  (the first MAX_PROVENANCE `file:line`s);
- object → object, key = the action ("place"), for the second role: what was put where;
- object → category and category → parent category, key "is_a", from the catalog.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import networkx as nx

from kb.catalog import Catalog
from kb.facts import SentenceFacts
from kb.lexicon import OBJECT_PRIMITIVES

MAX_PROVENANCE = 20


def node_id(kind: str, name: str) -> str:
    return f"{kind}:{name}"


def build_graph(catalog: Catalog, sentences: Iterable[SentenceFacts]) -> nx.MultiDiGraph:
    g = nx.MultiDiGraph()
    for action in OBJECT_PRIMITIVES:
        g.add_node(node_id("action", action), kind="action", name=action)
    for cat in catalog.parents:
        g.add_node(node_id("category", cat), kind="category", name=cat)
    for cat, parent in catalog.parents.items():
        if parent:
            g.add_edge(node_id("category", cat), node_id("category", parent), key="is_a", role="is_a")
    for cls in catalog.classes.values():
        g.add_node(node_id("object", cls.name), kind="object", name=cls.name)
        for cat in cls.categories:
            g.add_edge(node_id("object", cls.name), node_id("category", cat), key="is_a", role="is_a")
    for sent in sentences:
        for fact in sent.facts:
            if fact.primitive not in OBJECT_PRIMITIVES:
                continue  # idle and move act on no object
            where = str(fact.where) if fact.where else ""
            for role, name in (("object", fact.object), ("target", fact.target)):
                if name is not None:
                    _count(g, node_id("action", fact.primitive), _node(catalog, name), role, where)
            if fact.object and fact.target and fact.primitive in ("place", "push", "tilt"):
                _count(g, _node(catalog, fact.object), _node(catalog, fact.target), fact.primitive, where)
    return g


def _node(catalog: Catalog, name: str) -> str:
    return node_id("category" if catalog.is_category(name) else "object", name)


def _count(g: nx.MultiDiGraph, u: str, v: str, key: str, where: str) -> None:
    if g.has_edge(u, v, key):
        data = g.edges[u, v, key]
        data["count"] += 1
        if where and len(data["provenance"]) < MAX_PROVENANCE:
            data["provenance"].append(where)
    else:
        g.add_edge(
            u,
            v,
            key=key,
            role=key if key in ("object", "target") else "pair",
            count=1,
            provenance=[where] if where else [],
        )


def neighbours(g: nx.MultiDiGraph, node: str) -> list[tuple[str, str, str, int]]:
    """(direction, other node, edge key, count) around a node, largest counts first."""
    out = []
    for _, v, key, data in g.out_edges(node, keys=True, data=True):
        out.append(("out", v, key, int(data.get("count", 0))))
    for u, _, key, data in g.in_edges(node, keys=True, data=True):
        out.append(("in", u, key, int(data.get("count", 0))))
    out.sort(key=lambda r: (-r[3], r[0], r[1], r[2]))
    return out


def export_json(g: nx.MultiDiGraph) -> str:
    data = nx.node_link_data(g, edges="links")
    return json.dumps(data, indent=1, ensure_ascii=False) + "\n"


def export_graphml(g: nx.MultiDiGraph, path: Path) -> None:
    # GraphML holds scalars only: provenance becomes one "; "-joined string.
    flat = nx.MultiDiGraph()
    flat.add_nodes_from(g.nodes(data=True))
    for u, v, key, data in g.edges(keys=True, data=True):
        attrs: dict[str, Any] = {k: ("; ".join(x) if isinstance(x, list) else x) for k, x in data.items()}
        flat.add_edge(u, v, key=key, **attrs)
    nx.write_graphml(flat, path)
