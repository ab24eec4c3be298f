"""Pictures of the knowledge base: the P(o | a) table as a heatmap, or the verb–object graph."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from kb.lexicon import OBJECT_PRIMITIVES
from kb.rank import primary_role

if TYPE_CHECKING:
    from kb.api import KnowledgeBase


def _pyplot():  # type: ignore[no-untyped-def]
    import matplotlib

    matplotlib.use("Agg")  # files only, never a window
    import matplotlib.pyplot as plt

    return plt


def probability_table(kb: KnowledgeBase) -> tuple[list[str], list[str], list[list[float]]]:
    """Rows: actions; columns: every catalog class; cells: P(o | a) over the whole catalog."""
    names = list(kb.catalog.classes)
    rows, table = [], []
    for action in OBJECT_PRIMITIVES:
        ranking = kb.rank(action, names)
        p = {e.object: e.p for e in ranking.entries}
        rows.append(f"{action} ({primary_role(action).value})")
        table.append([p[n] for n in names])
    return rows, names, table


def plot_table(kb: KnowledgeBase, path: Path) -> None:
    plt = _pyplot()
    rows, cols, table = probability_table(kb)
    fig, ax = plt.subplots(figsize=(max(10.0, 0.42 * len(cols) + 2.5), 4.2))
    image = ax.imshow(table, cmap="viridis", aspect="auto", vmin=0.0)
    ax.set_xticks(range(len(cols)), cols, rotation=60, ha="right", fontsize=9)
    ax.set_yticks(range(len(rows)), rows, fontsize=10)
    top = max(max(r) for r in table) or 1.0
    for i, row in enumerate(table):
        for j, value in enumerate(row):
            if value >= 0.01:
                ax.text(
                    j,
                    i,
                    f"{value:.2f}".lstrip("0"),
                    ha="center",
                    va="center",
                    fontsize=7,
                    color="black" if value > 0.6 * top else "white",
                )
    ax.set_title("P(object | action) over the whole catalog (primary role of each action)")
    fig.colorbar(image, ax=ax, fraction=0.025, pad=0.01, label="P")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_graph(kb: KnowledgeBase, path: Path) -> None:
    """Actions in the middle column, objects named by the corpus around them; edge width = count."""
    import networkx as nx

    plt = _pyplot()
    g = kb.graph
    edges = [
        (u, v, d)
        for u, v, k, d in g.edges(keys=True, data=True)
        if g.nodes[u]["kind"] == "action" and d.get("count")
    ]
    used = sorted({v for _, v, _ in edges})
    actions = [n for n in g.nodes if g.nodes[n]["kind"] == "action"]
    sub = nx.DiGraph()
    sub.add_nodes_from(actions + used)
    for u, v, d in edges:
        w = sub.edges[u, v]["count"] + d["count"] if sub.has_edge(u, v) else d["count"]
        sub.add_edge(u, v, count=w)
    pos = nx.shell_layout(sub, [actions, used])
    fig, ax = plt.subplots(figsize=(12, 12))
    top = max((d["count"] for _, _, d in sub.edges(data=True)), default=1)
    nx.draw_networkx_edges(
        sub,
        pos,
        ax=ax,
        width=[0.3 + 6 * d["count"] / top for _, _, d in sub.edges(data=True)],
        alpha=0.5,
        edge_color="tab:blue",
        arrows=False,
    )
    nx.draw_networkx_nodes(sub, pos, nodelist=actions, node_color="tab:orange", node_size=1600, ax=ax)
    nx.draw_networkx_nodes(sub, pos, nodelist=used, node_color="lightgrey", node_size=500, ax=ax)
    nx.draw_networkx_labels(sub, pos, labels={n: g.nodes[n]["name"] for n in sub.nodes}, font_size=9, ax=ax)
    ax.set_title("verb–object graph: actions (orange) and the objects the corpus names; width = sentences")
    ax.axis("off")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
