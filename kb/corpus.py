"""Corpus files (domains/corpus/*.txt): one English sentence a line, `#` starts a comment.

Reading keeps each sentence's `file:line:col`; adding a sentence rewrites the file atomically, so
an interrupted write leaves the old file whole, and under a lock, so that concurrent adds all land.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from kb.errors import Location
from kb.messages import input_error, source_error
from kb.yamlio import atomic_write_text, decode_text, locked, read_bytes


@dataclass(frozen=True)
class Line:
    text: str
    location: Location


def corpus_files(folder: Path) -> list[Path]:
    """Every `*.txt` in a corpus folder, sorted, or an error saying there are none."""
    files = sorted(p for p in folder.glob("*.txt") if p.is_file()) if folder.is_dir() else []
    if not files:
        raise source_error(Location(folder), "E301", path=folder)
    return files


def split_lines(text: str, path: Path | str) -> list[Line]:
    """The sentences of a corpus text with their places; comments and blank lines dropped."""
    out = []
    # Lines end at "\n" (and a "\r" before it) only, as in an editor: str.splitlines would also
    # break at \v, \f, \x1c-\x1e, \x85, \u2028, and shift every later line number.
    for number, raw in enumerate(text.split("\n"), start=1):
        raw = raw.removesuffix("\r")
        body = _strip_comment(raw)
        stripped = body.strip()
        if stripped:
            col = len(body) - len(body.lstrip()) + 1
            out.append(Line(stripped, Location(path, number, col)))
    return out


def _strip_comment(line: str) -> str:
    # A '#' at the start or after a space opens a comment; "#" inside a word ("c#") does not.
    if line.lstrip().startswith("#"):
        return ""
    cut = line.find(" #")
    return line[:cut] if cut >= 0 else line


def check_sentence(sentence: str) -> str:
    """The sentence as it would be stored (one line, trimmed), or an InputError."""
    if "\n" in sentence.strip() or "\r" in sentence.strip():
        raise input_error("E304")
    text = sentence.strip()
    if not text:
        raise input_error("E303")
    return text


def append_sentence(path: Path, sentence: str) -> Location:
    """Add one sentence at the end of a corpus file (created if absent), atomically.

    The read, the append and the rename happen under `locked(path)`, so that two `mimic kb add`
    runs on one file both land. The file keeps its encoding (UTF-8, or UTF-16/32 with a BOM) and its
    line endings (a CRLF file gets a CRLF line).
    """
    if path.suffix != ".txt":
        raise input_error("E305", path=path)
    if not path.parent.is_dir():
        raise input_error("E306", path=path)
    text = check_sentence(sentence)
    with locked(path):
        old, encoding = decode_text(read_bytes(path), path) if path.exists() else ("", "utf-8")
        newline = "\r\n" if "\r\n" in old else "\n"
        if old and not old.endswith("\n"):
            old += newline
        line = old.count("\n") + 1
        # A failed write is E407 and leaves the old file whole: atomic_write_text renames only a
        # complete file.
        atomic_write_text(path, old + text + newline, encoding)
    return Location(path, line, 1)
