"""`mimic kb ...`: build, inspect and query the knowledge base (corpus → graph → P(o|a)).

Each command parses its arguments and calls `kb` (imported inside the command, so that
`mimic --help` stays fast and `mimic kb query` loads neither spaCy on a warm cache nor torch).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from mimic.config import default_domains
from mimic.output import emit_json, message

if TYPE_CHECKING:
    from kb.api import KnowledgeBase
    from kb.facts import SentenceFacts

app = typer.Typer(
    help="The knowledge base: corpus sentences → verb–object graph → P(object | action).",
    no_args_is_help=True,
)

DEFAULT_DOMAINS = default_domains()
Domains = Annotated[Path, typer.Option("--domains", help="Folder with objects.yaml, lexicon.yaml, corpus/.")]
CacheDir = Annotated[
    Path | None,
    typer.Option("--cache-dir", help="Cache folder (default $MIMIC_CACHE_DIR or ~/.cache/mimic)."),
]
AsJson = Annotated[bool, typer.Option("--json", help="Print one JSON document on stdout.")]


def _load(domains: Path, cache_dir: Path | None, corpus: list[Path] | None = None) -> KnowledgeBase:
    from kb.api import KnowledgeBase

    return KnowledgeBase.load(domains, corpus or None, cache_dir)


def _table(title: str, columns: list[str], rows: list[list[Any]]) -> None:
    from rich.console import Console
    from rich.table import Table

    table = Table(title=title, title_justify="left")
    for col in columns:
        table.add_column(col, overflow="fold")  # a long path wraps instead of losing its end
    for row in rows:
        table.add_row(*[str(x) for x in row])
    Console(soft_wrap=True).print(table)


def _skipped(kb: KnowledgeBase) -> list[SentenceFacts]:
    return [s for group in kb.sentences.values() for s in group if not s.facts]


ECHO_CHARS = 120  # a warning quotes this much of a sentence: a 200 KB line must not flood the terminal


def _quote(text: str) -> str:
    if len(text) <= ECHO_CHARS:
        return repr(text)
    return f"{text[:ECHO_CHARS]!r}… ({len(text):,} characters)"


def _warn_skipped(skipped: list[SentenceFacts]) -> None:
    for s in skipped:
        message(f"{s.source}: warning[W301]: no fact: {s.reason}: {_quote(s.text)}")


@app.command()
def build(
    corpus: Annotated[
        list[Path] | None,
        typer.Option("--corpus", help="Corpus file(s); default every domains/corpus/*.txt."),
    ] = None,
    domains: Domains = DEFAULT_DOMAINS,
    cache_dir: CacheDir = None,
    as_json: AsJson = False,
) -> None:
    """Build the knowledge base (or load it from the cache when nothing changed)."""
    kb = _load(domains, cache_dir, corpus)
    report = kb.report
    skipped = _skipped(kb)
    _warn_skipped(skipped)
    if as_json:
        emit_json(
            {
                "origin": report.origin.value,
                "seconds": report.seconds,
                "key": report.key,
                "sentences": sum(f.sentences for f in report.files),
                "facts": sum(f.facts for f in report.files),
                "files": [
                    {
                        "path": f.path,
                        "sentences": f.sentences,
                        "facts": f.facts,
                        "skipped": f.skipped,
                        "origin": f.origin.value,
                    }
                    for f in report.files
                ],
                "skipped": [{"source": str(s.source), "text": s.text, "reason": s.reason} for s in skipped],
            }
        )
        return
    _table(
        f"knowledge base {report.origin.value} in {report.seconds * 1000:.0f} ms",
        ["file", "sentences", "facts", "skipped", "from"],
        [[f.path, f.sentences, f.facts, f.skipped, f.origin.value] for f in report.files],
    )


@app.command()
def stats(domains: Domains = DEFAULT_DOMAINS, cache_dir: CacheDir = None, as_json: AsJson = False) -> None:
    """Sizes of the corpus and the graph, facts per primitive."""
    from collections import Counter

    kb = _load(domains, cache_dir)
    facts = kb.facts
    per = Counter(f.primitive for f in facts)
    sentences = [s for group in kb.sentences.values() for s in group]
    doc = {
        "files": len(kb.sentences),
        "sentences": len(sentences),
        "facts": len(facts),
        "skipped": sum(1 for s in sentences if not s.facts),
        "retried": sum(1 for s in sentences if s.retried),
        "per_primitive": dict(sorted(per.items())),
        "objects_named": sorted(kb.counts.named),
        "catalog_classes": len(kb.catalog.classes),
        "lexicon_verbs": len(kb.lexicon.verbs),
        "nodes": kb.graph.number_of_nodes(),
        "edges": kb.graph.number_of_edges(),
    }
    if as_json:
        emit_json(doc)
        return
    rows = [[k, ", ".join(v) if isinstance(v, list) else v] for k, v in doc.items() if k != "per_primitive"]
    rows += [[f"facts: {k}", v] for k, v in doc["per_primitive"].items()]  # type: ignore[union-attr]
    _table("knowledge base", ["what", "value"], rows)


@app.command()
def parse(
    sentences: Annotated[list[str], typer.Argument(help="English sentences, one argument each.")],
    domains: Domains = DEFAULT_DOMAINS,
    cache_dir: CacheDir = None,
    as_json: AsJson = False,
) -> None:
    """The facts of sentences (nothing is added to the corpus)."""
    kb = _load(domains, cache_dir)
    parsed = kb.parse(sentences)
    if as_json:
        emit_json({"sentences": [s.to_json() for s in parsed]})
        return
    rows = []
    for s in parsed:
        if not s.facts:
            rows.append([s.text, "-", "-", "-", "-", "-", "-", f"no fact: {s.reason}"])
        for f in s.facts:
            rows.append(
                [
                    s.text,
                    f.primitive,
                    f.verb,
                    f.object or "-",
                    f.target or "-",
                    f.source or "-",
                    f.preposition or "-",
                    ", ".join(f.attributes),
                ]
            )
    header = ["sentence", "primitive", "verb", "object", "target", "source", "preposition", "attributes"]
    _table("facts", header, rows)


@app.command()
def evaluate(
    heldout: Annotated[list[Path], typer.Argument(help="Held-out sets (tests/kb/heldout*.yaml format).")],
    domains: Domains = DEFAULT_DOMAINS,
    cache_dir: CacheDir = None,
    minimum: Annotated[
        float | None, typer.Option("--min", help="Exit 1 when a set scores below this accuracy.")
    ] = None,
    as_json: AsJson = False,
) -> None:
    """Fact-extraction accuracy on held-out sentences: a sentence is right when its facts are exactly
    the expected ones, in order."""
    from kb.evaluate import evaluate as score
    from kb.evaluate import load_cases

    kb = _load(domains, cache_dir)
    sets: list[dict[str, Any]] = []
    worst = 1.0
    for path in heldout:
        cases = load_cases(path)
        report = score(kb.parse([c.text for c in cases]), cases)
        worst = min(worst, report.accuracy)
        misses = [
            {
                "text": m.case.text,
                "want": [f.to_json() for f in m.case.facts],
                "got": [f.to_json() for f in m.got.facts],
            }
            for m in report.misses
        ]
        sets.append(
            {
                "file": str(path),
                "total": report.total,
                "correct": report.correct,
                "accuracy": report.accuracy,
                "retried": report.retried,
                "misses": misses,
            }
        )
    if as_json:
        emit_json({"sets": sets})
    else:
        for got in sets:
            message(f"{got['file']}: {got['correct']}/{got['total']} = {got['accuracy']:.3f}")
            for miss in got["misses"]:
                message(f"  miss: {_quote(miss['text'])}")
    if minimum is not None and worst < minimum:
        raise typer.Exit(1)


@app.command()
def query(
    action: Annotated[str, typer.Argument(help="pick, place, push, tilt or rotate.")],
    objects: Annotated[str, typer.Option("--objects", help="Detected objects, comma-separated.")],
    given: Annotated[
        str | None, typer.Option("--given", help="The object held/pushed/tilted: rank its destination.")
    ] = None,
    explain: Annotated[
        bool, typer.Option("--explain", help="Also print example sentences (file:line).")
    ] = False,
    domains: Domains = DEFAULT_DOMAINS,
    cache_dir: CacheDir = None,
    as_json: AsJson = False,
) -> None:
    """Rank objects for an action: P(object | action), or P(target | action, given)."""
    kb = _load(domains, cache_dir)
    ranking = kb.rank(action, objects.split(","), given)
    if as_json:
        emit_json(ranking.to_json())
        return
    title = f"{ranking.action}: P({ranking.role.value}" + (f" | {ranking.given})" if ranking.given else ")")
    _table(
        title,
        ["object", "p", "count", "why"],
        [[e.object, f"{e.p:.3f}", e.count, e.why] for e in ranking.entries],
    )
    if explain:
        for e in ranking.entries:
            for ex in e.examples:
                message(f"  {e.object}: {ex}")


@app.command()
def check(
    files: Annotated[
        list[Path] | None, typer.Argument(help="Corpus files; default every domains/corpus/*.txt.")
    ] = None,
    domains: Domains = DEFAULT_DOMAINS,
    cache_dir: CacheDir = None,
    as_json: AsJson = False,
) -> None:
    """Validate the catalog, lexicon and corpus; list every sentence that yields no fact (exit 1 if any)."""
    kb = _load(domains, cache_dir, files)
    skipped = _skipped(kb)
    total = sum(len(g) for g in kb.sentences.values())
    if as_json:
        emit_json(
            {
                "ok": not skipped,
                "sentences": total,
                "skipped": [{"source": str(s.source), "text": s.text, "reason": s.reason} for s in skipped],
            }
        )
    else:
        _warn_skipped(skipped)
        message(f"{total} sentences, {total - len(skipped)} with facts, {len(skipped)} without")
    if skipped:
        raise typer.Exit(1)


@app.command()
def add(
    sentence: Annotated[str, typer.Argument(help="One English sentence.")],
    corpus: Annotated[
        Path | None,
        typer.Option("--corpus", help="Corpus file to append to (default domains/corpus/added.txt)."),
    ] = None,
    domains: Domains = DEFAULT_DOMAINS,
    cache_dir: CacheDir = None,
    as_json: AsJson = False,
) -> None:
    """Add a sentence to the corpus; refused (exit 2, file untouched) when it yields no fact."""
    from kb.corpus import append_sentence, check_sentence
    from kb.messages import input_error

    text = check_sentence(sentence)
    kb = _load(domains, cache_dir)
    parsed = kb.parse([text])[0]
    if not parsed.facts:
        raise input_error("E302", reason=parsed.reason)
    target = corpus if corpus is not None else domains / "corpus" / "added.txt"
    where = append_sentence(target, text)
    if as_json:
        emit_json({"added": str(where), **parsed.to_json()})
    else:
        message(
            f"{where}: added; facts: "
            + "; ".join(
                f"{f.primitive}({f.object or ''}" + (f" → {f.target})" if f.target else ")")
                for f in parsed.facts
            )
        )


@app.command()
def export(
    fmt: Annotated[str, typer.Option("--format", help="json (node-link) or graphml.")] = "json",
    output: Annotated[
        Path | None, typer.Option("-o", "--output", help="File to write; default stdout.")
    ] = None,
    domains: Domains = DEFAULT_DOMAINS,
    cache_dir: CacheDir = None,
) -> None:
    """Export the graph as node-link JSON or GraphML."""
    import io

    from kb.graph import export_graphml, export_json
    from kb.messages import input_error
    from kb.yamlio import atomic_write_text

    if fmt not in ("json", "graphml"):
        raise input_error("E404", fmt=fmt)
    kb = _load(domains, cache_dir)
    if fmt == "json":
        text = export_json(kb.graph)
    else:
        buf = io.BytesIO()
        export_graphml(kb.graph, buf)  # type: ignore[arg-type]
        text = buf.getvalue().decode("utf-8")
    if output is None:
        typer.echo(text, nl=False)
        return
    atomic_write_text(output, text)
    message(f"wrote {output}")


@app.command()
def show(
    name: Annotated[str, typer.Argument(help="An action (pick, place, ...), an object or a category.")],
    domains: Domains = DEFAULT_DOMAINS,
    cache_dir: CacheDir = None,
    as_json: AsJson = False,
) -> None:
    """Neighbours of an action, object or category in the graph, with counts."""
    from kb.graph import neighbours, node_id
    from kb.lexicon import OBJECT_PRIMITIVES
    from kb.messages import input_error

    kb = _load(domains, cache_dir)
    key = name.strip().lower()
    if key in OBJECT_PRIMITIVES:
        node = node_id("action", key)
    else:
        resolved = kb.catalog.resolve_name(key)
        if resolved is None:
            raise input_error(
                "E405",
                name=name,
                hint="name an action ("
                + ", ".join(OBJECT_PRIMITIVES)
                + ") or a class of domains/objects.yaml",
            )
        node = node_id("category" if kb.catalog.is_category(resolved) else "object", resolved)
    rows = neighbours(kb.graph, node)
    if as_json:
        emit_json(
            {
                "node": node,
                "neighbours": [{"direction": d, "node": n, "edge": k, "count": c} for d, n, k, c in rows],
            }
        )
        return
    _table(
        node,
        ["direction", "node", "edge", "count"],
        [["→" if d == "out" else "←", n, k, c if k != "is_a" else ""] for d, n, k, c in rows],
    )


@app.command()
def plot(
    output: Annotated[Path, typer.Option("-o", "--output", help="PNG file to write.")] = Path("kb.png"),
    kind: Annotated[str, typer.Option("--kind", help="table (P(o|a) heatmap) or graph.")] = "table",
    domains: Domains = DEFAULT_DOMAINS,
    cache_dir: CacheDir = None,
) -> None:
    """Draw P(object | action) as a heatmap (or the graph) into a PNG."""
    from kb.messages import input_error
    from kb.plot import plot_graph, plot_table

    if kind not in ("table", "graph"):
        raise input_error("E410", kind=kind)
    kb = _load(domains, cache_dir)
    try:
        (plot_table if kind == "table" else plot_graph)(kb, output)
    except OSError as exc:
        raise input_error("E407", path=output, reason=exc.strerror or str(exc)) from None
    message(f"wrote {output}")
