"""Knowledge-base benchmarks: `python -m bench kb [--big] [--repeat N]`.

- build throughput: sentences → facts → counts → graph, against bare `nlp.pipe` with the same
  pipeline (same components, same sentences, same run); target ratio >= 0.9;
- warm rebuild of an unchanged corpus through the cache (target < 100 ms);
- query latency, p50 / p95 in µs (target p50 < 50 µs);
- `--big`: a 100,000-sentence corpus (bundled sentences recombined, seeded) built in a child
  process, reporting its time and peak RSS.
"""

from __future__ import annotations

import argparse
import random
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOMAINS = ROOT / "domains"
BIG = 100_000


def _corpus_lines() -> list:
    from kb.build import corpus_lines
    from kb.corpus import corpus_files

    lines = []
    for path in corpus_files(DOMAINS / "corpus"):
        lines.extend(corpus_lines(path.read_bytes(), str(path)))
    return lines


def throughput(repeat: int, lines: list | None = None) -> dict[str, float]:
    """Paired build-vs-bare timing on `lines` (default: the bundled corpus)."""
    from kb.build import parse_lines
    from kb.catalog import load_catalog
    from kb.counts import count_facts
    from kb.extract import Extractor
    from kb.graph import build_graph
    from kb.lexicon import load_lexicon
    from kb.nlp import BATCH_SIZE, load_nlp

    nlp = load_nlp()
    catalog = load_catalog(DOMAINS / "objects.yaml")
    extractor = Extractor(catalog, load_lexicon(DOMAINS / "lexicon.yaml"))
    lines = lines if lines is not None else _corpus_lines()
    texts = [ln.text for ln in lines]
    list(nlp.pipe(texts[:200], batch_size=BATCH_SIZE))  # warm up both paths
    # The machine is shared and its load changes from second to second. Both paths run on the whole
    # corpus back to back, in alternating order (ABBA), N times, and each run is timed twice: CPU
    # time of this process (what other jobs on the machine barely touch: the figure the target is
    # checked on) and wall time. A build parses all its files in one go (kb.build groups them).
    retried = 0

    def timed(work: Callable[[], None]) -> tuple[float, float]:
        cpu, wall = time.process_time(), time.perf_counter()
        work()
        return time.process_time() - cpu, time.perf_counter() - wall

    def bare() -> None:
        for _doc in nlp.pipe(texts, batch_size=BATCH_SIZE):
            pass

    def ours() -> None:
        nonlocal retried
        parsed = parse_lines(extractor, lines)
        count_facts(parsed)
        build_graph(catalog, parsed)
        retried = sum(1 for s in parsed if s.retried)

    runs: dict[str, list[tuple[float, float]]] = {"bare": [], "ours": []}
    for r in range(repeat):
        for name in ("bare", "ours") if r % 2 == 0 else ("ours", "bare"):
            runs[name].append(timed(bare if name == "bare" else ours))
    cpu_b, cpu_o = min(c for c, _ in runs["bare"]), min(c for c, _ in runs["ours"])
    wall_b, wall_o = min(w for _, w in runs["bare"]), min(w for _, w in runs["ours"])
    n = len(texts)
    return {
        "sentences": n,
        "bare_sps": n / wall_b,
        "ours_sps": n / wall_o,
        # best of N for each path, as timeit does: noise only ever adds time
        "ratio": cpu_b / cpu_o,
        "ratio_wall": wall_b / wall_o,
        "ratio_median": statistics.median(
            b[1] / o[1] for b, o in zip(runs["bare"], runs["ours"], strict=True)
        ),
        "bare_s": wall_b,
        "retried": retried,
    }


def warm_rebuild(repeat: int) -> dict[str, float]:
    from kb.api import KnowledgeBase

    with tempfile.TemporaryDirectory() as tmp:
        t = time.perf_counter()
        KnowledgeBase.load(DOMAINS, cache_dir=Path(tmp))
        cold_ms = (time.perf_counter() - t) * 1000
        times = []
        for _ in range(repeat):
            t = time.perf_counter()
            KnowledgeBase.load(DOMAINS, cache_dir=Path(tmp))
            times.append((time.perf_counter() - t) * 1000)
    return {"p50_ms": statistics.median(times), "max_ms": max(times), "cold_ms": cold_ms}


def query_latency(n: int) -> dict[str, float]:
    from kb.api import KnowledgeBase

    with tempfile.TemporaryDirectory() as tmp:
        kb = KnowledgeBase.load(DOMAINS, cache_dir=Path(tmp))
    queries = [
        ("pick", ["plastic-box", "banana"], None),
        ("place", ["plastic-box", "banana"], "banana"),
        ("tilt", ["paper-box", "blue-bottle"], "blue-bottle"),
        ("rotate", ["paper-box", "blue-bottle"], None),
        ("pick", ["plate", "mango", "apple", "toy-train", "corn"], None),
    ]
    samples: list[float] = []
    clock = time.perf_counter_ns
    for i in range(n):
        action, objects, given = queries[i % len(queries)]
        t = clock()
        kb.rank(action, objects, given)
        samples.append((clock() - t) / 1000)
    samples.sort()
    return {"p50_us": samples[len(samples) // 2], "p95_us": samples[int(len(samples) * 0.95)], "n": n}


def make_big_corpus(folder: Path, n: int, seed: int = 7) -> None:
    """n sentences recombined from the bundled ones: single sentences and pairs joined by 'then'."""
    rng = random.Random(seed)
    base = [ln.text.rstrip(".!?") for ln in _corpus_lines()]
    files = 10
    for f in range(files):
        out = []
        for _ in range(n // files):
            if rng.random() < 0.3:
                out.append(f"{rng.choice(base)}, then {rng.choice(base).lower()}.")
            else:
                out.append(rng.choice(base) + ".")
        (folder / f"big-{f:02d}.txt").write_text("\n".join(out) + "\n", encoding="utf-8")


CHILD = """
import sys, time, resource
from pathlib import Path
from kb.api import KnowledgeBase
t = time.perf_counter()
kb = KnowledgeBase.load(Path(sys.argv[1]), corpus=Path(sys.argv[2]), cache_dir=Path(sys.argv[3]))
n = sum(len(g) for g in kb.sentences.values())
print(n, len(kb.facts), time.perf_counter() - t, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
"""


def big(n: int) -> dict[str, float]:
    with tempfile.TemporaryDirectory() as tmp:
        corpus, cache_dir = Path(tmp) / "corpus", Path(tmp) / "cache"
        corpus.mkdir()
        make_big_corpus(corpus, n)
        run = subprocess.run(
            [sys.executable, "-c", CHILD, str(DOMAINS), str(corpus), str(cache_dir)],
            capture_output=True,
            text=True,
            cwd=ROOT,
            check=True,
        )
        sentences, facts, seconds, rss_kb = run.stdout.split()
        from kb.build import corpus_lines

        sample = corpus / "big-00.txt"  # 10,000 of the big corpus's sentences, paired as above
        paired = throughput(2, corpus_lines(sample.read_bytes(), str(sample)))
        baseline = subprocess.run(
            [
                sys.executable,
                "-c",
                "import resource, kb.nlp as n; n.load_nlp(); "
                "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)",
            ],
            capture_output=True,
            text=True,
            cwd=ROOT,
            check=True,
        )
        warm = subprocess.run(
            [sys.executable, "-c", CHILD, str(DOMAINS), str(corpus), str(cache_dir)],
            capture_output=True,
            text=True,
            cwd=ROOT,
            check=True,
        )
    return {
        "sentences": int(sentences),
        "facts": int(facts),
        "seconds": float(seconds),
        "peak_rss_mb": int(rss_kb) / 1024,
        "model_only_rss_mb": int(baseline.stdout) / 1024,
        "warm_seconds": float(warm.stdout.split()[2]),
        "bare_seconds": int(sentences) / paired["bare_sps"],
        "sample_ratio": paired["ratio"],
    }


def heldout_accuracy() -> dict[str, float]:
    """Fact accuracy on tests/kb/heldout.yaml, with and without re-parsing misread imperatives."""
    from kb.catalog import load_catalog
    from kb.evaluate import evaluate, load_cases
    from kb.extract import Extractor
    from kb.lexicon import load_lexicon
    from kb.parse import parse_texts

    extractor = Extractor(load_catalog(DOMAINS / "objects.yaml"), load_lexicon(DOMAINS / "lexicon.yaml"))
    cases = load_cases(ROOT / "tests" / "kb" / "heldout.yaml")
    texts = [c.text for c in cases]
    with_retry = evaluate(parse_texts(extractor, texts), cases)
    without = evaluate(parse_texts(extractor, texts, retry=False), cases)
    return {
        "n": len(cases),
        "with": with_retry.accuracy,
        "without": without.accuracy,
        "retried": with_retry.retried,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench kb")
    parser.add_argument("--big", action="store_true", help="also build a 100,000-sentence corpus (minutes)")
    parser.add_argument("--repeat", type=int, default=6)
    args, _ = parser.parse_known_args(argv or [])  # `python -m bench` passes every flag to every area
    tp = throughput(args.repeat)
    warm = warm_rebuild(20)
    q = query_latency(20_000)
    acc = heldout_accuracy()
    print(f"{'measure':38s} {'mimic kb':>14s} {'baseline':>16s} {'target':>12s}")
    print(
        f"{'build throughput (sentences/s)':38s} {tp['ours_sps']:14.0f} {tp['bare_sps']:12.0f} bare {'':>12s}"
    )
    print(f"{'  ratio to bare nlp.pipe, CPU time':38s} {tp['ratio']:14.3f} {1.0:16.3f} {'>= 0.9':>12s}")
    print(f"{'  ratio, wall time (best / median)':38s} {tp['ratio_wall']:8.3f} / {tp['ratio_median']:.3f}")
    print(f"{'  sentences / re-parsed (misparse)':38s} {tp['sentences']:>9d} / {tp['retried']:<4d}")
    print(
        f"{'warm rebuild, unchanged corpus (ms)':38s} {warm['p50_ms']:14.1f}"
        f" {tp['bare_s'] * 1000:13.0f} parse"
        f" {'< 100':>12s}"
    )
    print(f"{'cold build, empty cache (ms)':38s} {warm['cold_ms']:14.0f}")
    print(f"{'query latency p50 (µs)':38s} {q['p50_us']:14.1f} {'':16s} {'< 50':>12s}")
    print(f"{'query latency p95 (µs)':38s} {q['p95_us']:14.1f}")
    print(
        f"{'held-out fact accuracy (' + str(acc['n']) + ' sentences)':38s} {acc['with']:14.3f}"
        f" {acc['without']:9.3f} no retry {'>= 0.95':>12s}"
    )
    if args.big:
        b = big(BIG)
        print(f"{'100k corpus: sentences / facts':38s} {b['sentences']:>9d} / {b['facts']}")
        print(f"{'100k corpus: cold build (s)':38s} {b['seconds']:14.1f} {b['bare_seconds']:12.1f} bare")
        print(f"{'  ratio to bare nlp.pipe (10k, CPU)':38s} {b['sample_ratio']:14.3f}")
        print(
            f"{'100k corpus: peak RSS (MB)':38s} {b['peak_rss_mb']:14.0f}"
            f" {b['model_only_rss_mb']:11.0f} model"
        )
        print(f"{'100k corpus: warm rebuild (s)':38s} {b['warm_seconds']:14.2f}")
    ok = tp["ratio"] >= 0.9 and warm["p50_ms"] < 100 and q["p50_us"] < 50 and acc["with"] >= 0.95
    print("targets met" if ok else "TARGET MISSED")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
