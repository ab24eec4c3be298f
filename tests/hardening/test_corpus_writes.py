"""Writes of user files: concurrent `kb add` all land, new files follow the umask, encodings and
line endings are kept, and what is not a regular file is refused before it is opened."""

from __future__ import annotations

import os
import stat
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from kb.build import corpus_lines
from kb.corpus import append_sentence
from kb.errors import SourceError
from kb.yamlio import atomic_write_text, read_text

ROOT = Path(__file__).resolve().parents[2]

# Each process appends its sentences one `append_sentence` at a time: the same read-modify-write
# that `mimic kb add` does after parsing (a CLI run per sentence would cost seconds of spaCy each).
WRITER = """
import sys, time
from pathlib import Path
from kb.corpus import append_sentence
path, who, n = Path(sys.argv[1]), sys.argv[2], int(sys.argv[3])
start = float(sys.argv[4])
while time.time() < start:
    time.sleep(0.001)
for i in range(n):
    append_sentence(path, f"Pick up banana {who}-{i}.")
"""


def test_concurrent_appends_keep_every_sentence(tmp_path: Path) -> None:
    import time

    corpus = tmp_path / "added.txt"
    corpus.write_text("# shared file\n" + "Grab the apple.\n" * 20_000, encoding="utf-8")  # slow renames
    writers, per = 8, 15
    start = time.time() + 1.5  # all start together, after their imports
    procs = [
        subprocess.Popen([sys.executable, "-c", WRITER, str(corpus), f"w{w}", str(per), str(start)], cwd=ROOT)
        for w in range(writers)
    ]
    assert all(p.wait(timeout=120) == 0 for p in procs)
    lines = corpus.read_text(encoding="utf-8").splitlines()
    added = {ln for ln in lines if ln.startswith("Pick up banana")}
    assert added == {f"Pick up banana w{w}-{i}." for w in range(writers) for i in range(per)}
    assert len(lines) == 1 + 20_000 + writers * per
    assert not list(tmp_path.glob(".added.txt.*.tmp"))


def test_concurrent_appends_in_threads_keep_every_sentence(tmp_path: Path) -> None:
    corpus = tmp_path / "t.txt"
    errors: list[BaseException] = []

    def add(k: int) -> None:
        try:
            for i in range(10):
                append_sentence(corpus, f"Grab the pear {k}-{i}.")
        except BaseException as exc:  # noqa: BLE001 - reported by the assert below
            errors.append(exc)

    threads = [threading.Thread(target=add, args=(k,)) for k in range(6)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    assert len(corpus.read_text(encoding="utf-8").splitlines()) == 60


@pytest.mark.parametrize("umask", [0o022, 0o002, 0o077])
def test_new_files_follow_the_umask(tmp_path: Path, umask: int) -> None:
    old = os.umask(umask)
    try:
        target = tmp_path / f"new-{umask:o}.txt"
        append_sentence(target, "Grab the pear.")
        written = tmp_path / f"scene-{umask:o}.yaml"
        atomic_write_text(written, "objects: []\n")
    finally:
        os.umask(old)
    for path in (target, written):
        assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~umask


def test_an_existing_file_keeps_its_mode(tmp_path: Path) -> None:
    target = tmp_path / "c.txt"
    target.write_text("Grab the pear.\n", encoding="utf-8")
    target.chmod(0o640)
    append_sentence(target, "Drop the pear.")
    assert stat.S_IMODE(target.stat().st_mode) == 0o640


def test_a_crlf_file_keeps_crlf(tmp_path: Path) -> None:
    target = tmp_path / "crlf.txt"
    target.write_bytes(b"Grab the pear.\r\nDrop the pear.")  # no final newline either
    where = append_sentence(target, "Pick up the apple.")
    assert target.read_bytes() == b"Grab the pear.\r\nDrop the pear.\r\nPick up the apple.\r\n"
    assert where.line == 3


@pytest.mark.parametrize("encoding", ["utf-16", "utf-16-be", "utf-32", "utf-8-sig"])
def test_a_bom_corpus_is_read_and_extended_in_its_encoding(tmp_path: Path, encoding: str) -> None:
    target = tmp_path / "wide.txt"
    bom = {"utf-16-be": b"\xfe\xff"}.get(encoding, b"")
    target.write_bytes(bom + "Grab the pear.\n# note\nDrop the pear.\n".encode(encoding))
    # kb build reads it as text (not as binary lines) ...
    assert [ln.text for ln in corpus_lines(target.read_bytes(), str(target))] == [
        "Grab the pear.",
        "Drop the pear.",
    ]
    # ... and kb add extends it, in an encoding that reads back the same way
    assert append_sentence(target, "Pick up the apple.").line == 4
    assert read_text(target).splitlines()[-1] == "Pick up the apple."
    assert [ln.text for ln in corpus_lines(target.read_bytes(), str(target))][-1] == "Pick up the apple."


def test_a_broken_utf16_file_says_save_as_utf8(tmp_path: Path) -> None:
    target = tmp_path / "bad.txt"
    target.write_bytes(b"\xff\xfe" + "Grab\n".encode("utf-16-le") + b"\x00\xd8\x41\x00")  # lone surrogate
    with pytest.raises(SourceError) as err:
        append_sentence(target, "Drop the pear.")
    assert "save the file as UTF-8" in err.value.render()


def test_a_fifo_and_a_device_are_refused_without_blocking(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe.txt"
    os.mkfifo(fifo)
    for path in (fifo, Path("/dev/zero")):
        with pytest.raises(SourceError) as err:
            read_text(path)
        assert "not a regular file" in err.value.render()


def _mimic(*args: str, timeout: float = 60) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "mimic", *args], capture_output=True, text=True, cwd=ROOT, timeout=timeout
    )


def test_kb_build_refuses_dev_zero_and_a_fifo(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe.txt"
    os.mkfifo(fifo)
    for corpus in ("/dev/zero", str(fifo)):
        run = _mimic("kb", "build", "--corpus", corpus, "--cache-dir", str(tmp_path / "c"), timeout=30)
        assert run.returncode == 2, run.stderr
        assert f"{corpus}: error[E001]: is not a regular file" in run.stderr
        assert "Traceback" not in run.stderr


def test_a_200kb_line_is_not_echoed_whole(tmp_path: Path) -> None:
    corpus = tmp_path / "long.txt"
    corpus.write_text("Grab the pear.\n" + "word " * 40_000 + "\n", encoding="utf-8")
    run = _mimic("kb", "build", "--corpus", str(corpus), "--cache-dir", str(tmp_path / "c"))
    assert run.returncode == 0, run.stderr
    (warning,) = [ln for ln in run.stderr.splitlines() if "W301" in ln]
    assert len(warning) < 400 and "199,999 characters" in warning and f"{corpus}:2:1" in warning


def test_line_numbers_count_newlines_only(tmp_path: Path) -> None:
    from kb.corpus import split_lines

    text = "Grab the pear.\x0bstill line one\nDrop\x1ethe pear.\x85\nPick up the apple.\r\n"
    assert [(ln.text, ln.location.line) for ln in split_lines(text, "c.txt")] == [
        ("Grab the pear.\x0bstill line one", 1),
        ("Drop\x1ethe pear.", 2),
        ("Pick up the apple.", 3),
    ]
