"""The on-disk cache: parsed facts per corpus file, and the whole built knowledge base.

Keys are hashes of file contents (plus the model and this format's version), never of times, so
an edit invalidates exactly what it touches: editing one corpus file re-parses only that file; an
unchanged corpus loads the built graph in milliseconds. Entries are JSON (kb.codec), so reading one
never runs code. A broken, foreign or unreadable entry is a miss, rebuilt with a warning on stderr;
an unwritable cache folder only costs speed, and says so once.
"""

from __future__ import annotations

import gc
import hashlib
import json
import os
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

from kb.yamlio import new_file_mode

FORMAT = "kb-cache-6"  # bump when the cached JSON shapes or the extraction rules change
KEEP_BUILDS = 8  # built knowledge bases kept (the most recent)
# The modules whose code changes what a sentence yields or how a build is stored.
CODE_FILES = (
    "extract.py",
    "parse.py",
    "facts.py",
    "catalog.py",
    "lexicon.py",
    "counts.py",
    "graph.py",
    "build.py",
    "codec.py",
)


def code_version() -> str:
    """A hash of the modules that decide what a sentence means: editing them invalidates facts."""
    here = Path(__file__).parent
    return digest(FORMAT, *[(here / name).read_bytes() for name in CODE_FILES])


def default_dir() -> Path:
    env = os.environ.get("MIMIC_CACHE_DIR")
    return Path(env) if env else Path.home() / ".cache" / "mimic"


def digest(*parts: bytes | str) -> str:
    h = hashlib.sha256()
    for part in parts:
        data = part.encode("utf-8") if isinstance(part, str) else part
        h.update(len(data).to_bytes(8, "little"))
        h.update(data)
    return h.hexdigest()


T = TypeVar("T")
_warned: set[str] = set()  # one warning per folder or entry and run, not one per file


def warn(text: str, once: str | None = None) -> None:
    """A cache problem costs speed, never the result: say so on stderr and go on."""
    if once is not None:
        if once in _warned:
            return
        _warned.add(once)
    sys.stderr.write(f"warning: {text}\n")


def read(path: Path, kind: str, decode: Callable[[Any], T]) -> T | None:
    """The value of an entry written by `write(path, kind, ...)`, rebuilt by `decode`; None on a miss.

    The entry is JSON: reading it parses data and never runs code. A missing entry is a quiet miss;
    one that cannot be read, is not JSON, is another format or kind, or does not decode (`decode`
    raises ValueError, KeyError or TypeError) is a miss with a warning, and is rebuilt.
    """
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        return None
    except OSError as exc:
        warn(f"cannot read cache entry {path} ({exc.strerror or exc}); rebuilding it", str(path))
        return None
    # Parsing makes tens of thousands of small lists; the cyclic GC would walk the whole heap many
    # times over meanwhile (a warm load went from 10 to 100 ms). None of them can form a cycle.
    collecting = gc.isenabled()
    gc.disable()
    try:
        doc = json.loads(raw)
        if not isinstance(doc, dict) or doc.get("format") != FORMAT or doc.get("kind") != kind:
            raise ValueError(f"not a {FORMAT} {kind} entry")
        return decode(doc["data"])
    except (ValueError, KeyError, TypeError, RecursionError) as exc:
        why = "not JSON" if isinstance(exc, UnicodeDecodeError | json.JSONDecodeError) else str(exc)
        warn(f"ignoring cache entry {path} ({why[:200]}); rebuilding it", str(path))
        return None
    finally:
        if collecting:
            gc.enable()


def write(path: Path, kind: str, data: Any) -> bool:
    """Write an entry atomically; False (and one warning per folder) when it cannot be written."""
    text = json.dumps(
        {"format": FORMAT, "kind": kind, "data": data}, ensure_ascii=False, separators=(",", ":")
    )
    return _write_bytes(path, text.encode("utf-8"))


def _write_bytes(path: Path, data: bytes) -> bool:
    try:
        if path.parent.exists() and not path.parent.is_dir():
            raise NotADirectoryError(20, "it is a file, not a folder")
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        try:
            with os.fdopen(fd, "wb") as handle:
                handle.write(data)
            os.chmod(tmp, new_file_mode())  # the user's umask, as for any file mimic creates
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
    except OSError as exc:
        folder = _cache_root(path)
        warn(
            f"cannot write the cache in {folder} ({exc.strerror or exc}): caching is off for this run, "
            "which only costs speed; set MIMIC_CACHE_DIR or --cache-dir to a folder you can write",
            str(folder),
        )
        return False
    return True


def _cache_root(path: Path) -> Path:
    return path.parent.parent if path.parent.name == "facts" else path.parent


MANIFEST = ".facts"  # beside kb-<key>.json: the facts/ entries that build was made of, one a line


def save_manifest(build_path: Path, fact_paths: list[Path]) -> bool:
    """Record which facts/ entries a build uses, so pruning keeps exactly those."""
    text = "".join(f"{p.name}\n" for p in fact_paths)
    return _write_bytes(build_path.with_suffix(MANIFEST), text.encode("utf-8"))


def prune(folder: Path, keep: int = KEEP_BUILDS) -> None:
    """Keep the `keep` newest builds and the facts/ entries they use; delete the rest.

    Facts are deleted only when every kept build has its manifest: without one (an unwritable
    folder, an older cache) nothing says which facts it needs, so all stay.
    """
    try:
        for stale in (*folder.glob("kb-*.pkl"), *(folder / "facts").glob("*.pkl")):
            stale.unlink(missing_ok=True)  # pickles of mimic before kb-cache-5: never read, only removed
        builds = sorted(folder.glob("kb-*.json"), key=lambda p: p.stat().st_mtime, reverse=True)
        for old in builds[keep:]:
            old.unlink(missing_ok=True)
        kept = {p.with_suffix(MANIFEST) for p in builds[:keep]}
        for manifest in folder.glob(f"kb-*{MANIFEST}"):
            if manifest not in kept:
                manifest.unlink(missing_ok=True)
        used: set[str] = set()
        for manifest in kept:
            used.update(manifest.read_text(encoding="utf-8").split())
        for entry in (folder / "facts").glob("*.json"):
            if entry.name not in used:
                entry.unlink(missing_ok=True)
    except (OSError, UnicodeDecodeError):
        pass  # a missing or unreadable manifest keeps every fact entry: pruning only saves space
