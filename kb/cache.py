"""The on-disk cache: parsed facts per corpus file, and the whole built knowledge base.

Keys are hashes of file contents (plus the model and this format's version), never of times, so
an edit invalidates exactly what it touches: editing one corpus file re-parses only that file; an
unchanged corpus loads the built graph in milliseconds. A broken or unreadable cache entry is a
miss, never an error; an unwritable cache folder only costs speed.
"""

from __future__ import annotations

import hashlib
import os
import pickle
import tempfile
from pathlib import Path
from typing import Any

FORMAT = "kb-cache-4"  # bump when the pickled types or the extraction rules change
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


def load(path: Path) -> Any | None:
    try:
        with path.open("rb") as handle:
            return pickle.load(handle)
    except FileNotFoundError:
        return None
    except Exception:  # noqa: BLE001 - a corrupt or foreign entry is a cache miss
        return None


def save(path: Path, value: Any) -> bool:
    """Write atomically; False (and no error) when the folder cannot be written."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        try:
            with os.fdopen(fd, "wb") as handle:
                pickle.dump(value, handle, protocol=pickle.HIGHEST_PROTOCOL)
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
    except OSError:
        return False
    return True


MANIFEST = ".facts"  # beside kb-<key>.pkl: the facts/ entries that build was made of, one a line


def save_manifest(build_path: Path, fact_paths: list[Path]) -> bool:
    """Record which facts/ entries a build uses, so pruning keeps exactly those."""
    text = "".join(f"{p.name}\n" for p in fact_paths)
    try:
        build_path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{build_path.name}.", suffix=".tmp", dir=build_path.parent)
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as handle:
                handle.write(text)
            os.replace(tmp, build_path.with_suffix(MANIFEST))
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
    except OSError:
        return False
    return True


def prune(folder: Path, keep: int = KEEP_BUILDS) -> None:
    """Keep the `keep` newest builds and the facts/ entries they use; delete the rest.

    Facts are deleted only when every kept build has its manifest: without one (an unwritable
    folder, an older cache) nothing says which facts it needs, so all stay.
    """
    try:
        builds = sorted(folder.glob("kb-*.pkl"), key=lambda p: p.stat().st_mtime, reverse=True)
        for old in builds[keep:]:
            old.unlink(missing_ok=True)
        kept = {p.with_suffix(MANIFEST) for p in builds[:keep]}
        for manifest in folder.glob(f"kb-*{MANIFEST}"):
            if manifest not in kept:
                manifest.unlink(missing_ok=True)
        used: set[str] = set()
        for manifest in kept:
            used.update(manifest.read_text(encoding="utf-8").split())
        for entry in (folder / "facts").glob("*.pkl"):
            if entry.name not in used:
                entry.unlink(missing_ok=True)
    except (OSError, UnicodeDecodeError):
        pass  # a missing or unreadable manifest keeps every fact entry: pruning only saves space
