"""`mimic kb ...` through the real entry point: JSON shapes, exit codes, atomic adds, pictures."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from kb.api import KnowledgeBase
from mimic.cli import main

ROOT = Path(__file__).resolve().parents[2]


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    with pytest.raises(SystemExit) as info:
        main(list(argv))
    out, err = capsys.readouterr()
    return int(info.value.code or 0), out, err


def test_parse_json_shape(capsys: pytest.CaptureFixture[str], tiny: Path) -> None:
    code, out, _ = run(
        capsys, "kb", "parse", "Give the grape to the person.", "", "--json", "--domains", str(tiny)
    )
    assert code == 0
    doc = json.loads(out)
    assert list(doc) == ["sentences"] and len(doc["sentences"]) == 2
    first = doc["sentences"][0]
    assert list(first) == ["text", "facts"]
    assert first["facts"] == [
        {
            "primitive": "place",
            "verb": "give",
            "object": "grape",
            "target": "human-hand",
            "source": None,
            "preposition": "to",
            "attributes": [],
        }
    ]
    assert doc["sentences"][1] == {"text": "", "facts": []}


def test_query_json_shape(capsys: pytest.CaptureFixture[str], tiny: Path) -> None:
    code, out, _ = run(
        capsys,
        "kb",
        "query",
        "place",
        "--objects",
        "plastic-box,banana,plate",
        "--given",
        "banana",
        "--json",
        "--domains",
        str(tiny),
    )
    assert code == 0
    doc = json.loads(out)
    assert list(doc) == ["action", "role", "given", "ranking"]
    assert doc["action"] == "place" and doc["role"] == "target" and doc["given"] == "banana"
    assert [list(e) for e in doc["ranking"]] == [["object", "p", "count", "why"]] * 2
    assert doc["ranking"][0]["object"] == "plastic-box"
    assert sum(e["p"] for e in doc["ranking"]) == pytest.approx(1.0)


def test_query_table_and_bad_query(capsys: pytest.CaptureFixture[str], tiny: Path) -> None:
    code, out, _ = run(
        capsys, "kb", "query", "pick", "--objects", "plate,banana", "--explain", "--domains", str(tiny)
    )
    assert code == 0 and "banana" in out and "P(object)" in out
    code, out, err = run(
        capsys, "kb", "query", "fly", "--objects", "banana", "--json", "--domains", str(tiny)
    )
    assert code == 2 and "E401" in err and "Traceback" not in err
    assert json.loads(out)["error"]["code"] == "E401"  # under --json the error is a document on stdout
    code, _, err = run(
        capsys, "kb", "query", "pick", "--objects", "banana", "--given", "x", "--domains", str(tiny)
    )
    assert code == 2 and "E403" in err


def test_bad_catalog_exits_2_with_location(capsys: pytest.CaptureFixture[str], tiny: Path) -> None:
    cat = tiny / "objects.yaml"
    cat.write_text(
        cat.read_text(encoding="utf-8").replace("shape: capsule", "shape: blob", 1), encoding="utf-8"
    )
    code, out, err = run(capsys, "kb", "build", "--domains", str(tiny))
    assert code == 2 and out == ""
    assert f"{cat}:" in err and "E104" in err and "hint:" in err and "Traceback" not in err


def test_build_json_and_stats(capsys: pytest.CaptureFixture[str], tiny: Path) -> None:
    code, out, err = run(capsys, "kb", "build", "--json", "--domains", str(tiny))
    assert code == 0
    doc = json.loads(out)
    assert doc["origin"] == "built" and doc["sentences"] == 9 and doc["facts"] == 9
    assert doc["skipped"][0]["source"].endswith("a.txt:6:1") and "W301" in err
    code, out, _ = run(capsys, "kb", "build", "--json", "--domains", str(tiny))
    assert json.loads(out)["origin"] == "cached"
    code, out, _ = run(capsys, "kb", "stats", "--json", "--domains", str(tiny))
    stats = json.loads(out)
    assert stats["facts"] == 9 and stats["per_primitive"]["place"] == 4 and stats["skipped"] == 1
    code, out, _ = run(capsys, "kb", "stats", "--domains", str(tiny))
    assert code == 0 and "facts: place" in out


def test_check_lists_sentences_without_facts(capsys: pytest.CaptureFixture[str], tiny: Path) -> None:
    code, _, err = run(capsys, "kb", "check", "--domains", str(tiny))
    assert code == 1 and "a.txt:6:1" in err and "The sky is blue." in err
    code, out, _ = run(
        capsys, "kb", "check", str(tiny / "corpus" / "b.txt"), "--json", "--domains", str(tiny)
    )
    assert code == 0 and json.loads(out) == {"ok": True, "sentences": 4, "skipped": []}


def test_add_appends_valid_sentences_atomically(capsys: pytest.CaptureFixture[str], tiny: Path) -> None:
    target = tiny / "corpus" / "b.txt"
    code, out, _ = run(
        capsys,
        "kb",
        "add",
        "Put the mango in the bowl.",
        "--corpus",
        str(target),
        "--json",
        "--domains",
        str(tiny),
    )
    assert code == 0
    assert json.loads(out)["added"] == f"{target}:5:1"
    assert target.read_text(encoding="utf-8").endswith("across the table.\nPut the mango in the bowl.\n")
    code, out, _ = run(
        capsys,
        "kb",
        "query",
        "place",
        "--objects",
        "plate,bowl",
        "--given",
        "mango",
        "--json",
        "--domains",
        str(tiny),
    )
    assert json.loads(out)["ranking"][0] == {
        "object": "bowl",
        "p": pytest.approx(json.loads(out)["ranking"][0]["p"]),
        "count": 1,
        "why": "1 sentence(s): place mango → bowl",
    }


def test_a_pronoun_target_is_never_the_sentence_own_object(
    capsys: pytest.CaptureFixture[str], tiny: Path
) -> None:
    code, out, _ = run(capsys, "kb", "parse", "Put the banana in it.", "--json", "--domains", str(tiny))
    assert code == 0
    fact = json.loads(out)["sentences"][0]["facts"][0]
    assert (fact["object"], fact["target"], fact["preposition"]) == ("banana", None, None)
    # It still yields a fact (as "Put the banana down." does), so `kb add` takes it, without a target.
    target = tiny / "corpus" / "b.txt"
    code, out, _ = run(
        capsys,
        "kb",
        "add",
        "Put the banana in it.",
        "--corpus",
        str(target),
        "--json",
        "--domains",
        str(tiny),
    )
    assert code == 0 and json.loads(out)["facts"][0]["target"] is None
    assert target.read_text(encoding="utf-8").endswith("Put the banana in it.\n")
    added = [
        f
        for f in KnowledgeBase.load(tiny).facts
        if f.where and f.where.line == 5 and Path(f.where.path).name == "b.txt"
    ]
    assert [(f.object, f.target) for f in added] == [("banana", None)]
    code, out, _ = run(
        capsys, "kb", "query", "place", "--objects", "banana,plastic-box", "--json", "--domains", str(tiny)
    )
    # place's primary role is the target: the added sentence made banana no destination
    assert {e["object"]: e["count"] for e in json.loads(out)["ranking"]}["banana"] == 0


def test_a_thing_is_not_its_own_destination(capsys: pytest.CaptureFixture[str], tiny: Path) -> None:
    code, out, err = run(
        capsys, "kb", "query", "place", "--objects", "banana", "--given", "banana", "--domains", str(tiny)
    )
    assert code == 2 and out == "" and "E408" in err and "own destination" in err and "Traceback" not in err
    code, out, _ = run(
        capsys,
        "kb",
        "query",
        "place",
        "--objects",
        "banana,plastic-box",
        "--given",
        "bananas",
        "--json",
        "--domains",
        str(tiny),
    )
    assert code == 0
    assert [e["object"] for e in json.loads(out)["ranking"]] == ["plastic-box"]


@pytest.mark.parametrize(
    "sentence, code_",
    [
        ("The sky is blue.", "E302"),
        ("", "E303"),
        ("   ", "E303"),
        ("Grab the apple.\nGrab the pear.", "E304"),
        ("Eat the apple.", "E302"),
    ],
)
def test_add_refuses_bad_sentences_and_leaves_the_file(
    capsys: pytest.CaptureFixture[str], tiny: Path, sentence: str, code_: str
) -> None:
    target = tiny / "corpus" / "a.txt"
    before = target.read_bytes()
    code, _, err = run(capsys, "kb", "add", sentence, "--corpus", str(target), "--domains", str(tiny))
    assert code == 2 and code_ in err
    assert target.read_bytes() == before


def test_add_to_a_bad_path(capsys: pytest.CaptureFixture[str], tiny: Path) -> None:
    code, _, err = run(
        capsys,
        "kb",
        "add",
        "Grab the apple.",
        "--corpus",
        str(tiny / "corpus" / "x.md"),
        "--domains",
        str(tiny),
    )
    assert code == 2 and "E305" in err
    code, _, err = run(
        capsys,
        "kb",
        "add",
        "Grab the apple.",
        "--corpus",
        str(tiny / "nope" / "x.txt"),
        "--domains",
        str(tiny),
    )
    assert code == 2 and "E306" in err


def test_interrupted_add_leaves_the_file_intact(
    capsys: pytest.CaptureFixture[str], tiny: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    target = tiny / "corpus" / "a.txt"
    before = target.read_bytes()

    def crash(src: str, dst: str) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", crash)
    code, _, err = run(capsys, "kb", "add", "Grab the pear.", "--corpus", str(target), "--domains", str(tiny))
    assert code == 2 and "E407" in err and "No space left" in err
    assert target.read_bytes() == before
    # no temp file left (the empty lock file `kb add` holds stays, by design: kb.yamlio.locked)
    assert [p.name for p in target.parent.iterdir() if p.name.startswith(".")] == [".a.txt.lock"]


def test_export_show_plot(capsys: pytest.CaptureFixture[str], tiny: Path, tmp_path: Path) -> None:
    code, out, _ = run(capsys, "kb", "export", "--format", "json", "--domains", str(tiny))
    assert code == 0 and "links" in json.loads(out)
    gml = tmp_path / "kb.graphml"
    code, _, _ = run(capsys, "kb", "export", "--format", "graphml", "-o", str(gml), "--domains", str(tiny))
    assert code == 0 and gml.read_text(encoding="utf-8").startswith("<?xml")
    code, out, _ = run(capsys, "kb", "export", "--format", "graphml", "--domains", str(tiny))
    assert code == 0 and "<graphml" in out
    code, _, err = run(capsys, "kb", "export", "--format", "csv", "--domains", str(tiny))
    assert code == 2 and "E404" in err
    code, out, _ = run(capsys, "kb", "show", "banana", "--json", "--domains", str(tiny))
    doc = json.loads(out)
    assert doc["node"] == "object:banana"
    assert {"direction": "in", "node": "action:pick", "edge": "object", "count": 1} in doc["neighbours"]
    code, out, _ = run(capsys, "kb", "show", "pick", "--domains", str(tiny))
    assert code == 0 and "object:banana" in out
    code, _, err = run(capsys, "kb", "show", "unicorn", "--domains", str(tiny))
    assert code == 2 and "E405" in err
    for kind in ("table", "graph"):
        png = tmp_path / f"{kind}.png"
        code, _, _ = run(capsys, "kb", "plot", "-o", str(png), "--kind", kind, "--domains", str(tiny))
        assert code == 0 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
    code, _, err = run(capsys, "kb", "plot", "--kind", "pie", "--domains", str(tiny))
    assert code == 2 and "E410" in err


def test_kb_query_never_imports_torch_or_pybullet(tiny: Path, cache_dir: Path) -> None:
    probe = (
        "import sys\nfrom mimic.cli import main\ntry:\n    main(sys.argv[1:])\nexcept SystemExit:\n    pass\n"
        "heavy = sorted(m for m in ('torch', 'pybullet', 'spacy') if m in sys.modules)\n"
        "print('HEAVY', heavy, file=sys.stderr)"
    )
    args = ["kb", "query", "pick", "--objects", "banana,plate", "--json", "--domains", str(tiny)]
    env = {**os.environ, "MIMIC_CACHE_DIR": str(cache_dir)}
    cold = subprocess.run(
        [sys.executable, "-c", probe, *args], capture_output=True, text=True, env=env, cwd=ROOT
    )
    assert cold.returncode == 0, cold.stderr
    assert "HEAVY ['spacy']" in cold.stderr  # a cold cache parses, but without torch
    warm = subprocess.run(
        [sys.executable, "-c", probe, *args], capture_output=True, text=True, env=env, cwd=ROOT
    )
    assert "HEAVY []" in warm.stderr and json.loads(warm.stdout)["ranking"][0]["object"] == "banana"


def test_missing_corpus_file_is_bad_input(capsys: pytest.CaptureFixture[str], tiny: Path) -> None:
    missing = tiny / "corpus" / "nope.txt"
    code, out, err = run(capsys, "kb", "check", str(missing), "--domains", str(tiny))
    assert code == 2 and out == "" and f"{missing}: error[E001]: file not found" in err
    code, _, err = run(capsys, "kb", "build", "--corpus", str(missing), "--domains", str(tiny))
    assert code == 2 and "E001" in err
    code, _, err = run(capsys, "kb", "stats", "--domains", str(tiny / "nowhere"))
    assert code == 2 and "E406" in err


def test_build_with_explicit_corpus_files(capsys: pytest.CaptureFixture[str], tiny: Path) -> None:
    code, out, _ = run(
        capsys, "kb", "build", "--corpus", str(tiny / "corpus" / "b.txt"), "--json", "--domains", str(tiny)
    )
    assert code == 0
    doc = json.loads(out)
    assert [f["path"] for f in doc["files"]] == [str(tiny / "corpus" / "b.txt")] and doc["facts"] == 4
    code, out, _ = run(capsys, "kb", "build", "--domains", str(tiny))
    assert code == 0 and "knowledge base built" in out and out.count("cached") == 1  # b.txt was parsed before


def test_evaluate_scores_a_heldout_set(
    capsys: pytest.CaptureFixture[str], tiny: Path, tmp_path: Path
) -> None:
    sets = tmp_path / "heldout.yaml"
    sets.write_text(
        "sentences:\n"
        "  - text: Take the pear out of the bowl.\n"
        "    facts: [{primitive: pick, verb: take, object: pear, source: bowl, preposition: out of}]\n"
        "  - text: Wait a moment.\n"
        "    facts: [{primitive: idle, verb: wait}]\n"
        "  - text: Grab the pear.\n"
        "    facts: [{primitive: pick, verb: grab, object: apple}]\n",
        encoding="utf-8",
    )
    code, out, _ = run(capsys, "kb", "evaluate", str(sets), "--json", "--domains", str(tiny))
    (got,) = json.loads(out)["sets"]
    assert code == 0 and (got["total"], got["correct"]) == (3, 2)
    assert [m["text"] for m in got["misses"]] == ["Grab the pear."]
    code, _, _ = run(capsys, "kb", "evaluate", str(sets), "--min", "0.9", "--domains", str(tiny))
    assert code == 1
    sets.write_text("sentences:\n  - text: Lift it.\n    facts: [{primitive: pick, verb: lift, target: 3}]\n")
    code, _, err = run(capsys, "kb", "evaluate", str(sets), "--domains", str(tiny))
    assert code == 2 and "heldout.yaml:3:" in err and "E204" in err
