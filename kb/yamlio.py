"""YAML files a user edits, read with the place of every value kept, and written atomically.

`load_yaml(path)` gives the data as plain Python values plus `where(*keys)`, the `file:line:col` of
any value, so that a validator can say exactly where a file is wrong. Any failure to read the file
(missing, binary, not UTF-8, bad YAML) becomes a `SourceError`; no yaml exception escapes.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from kb.errors import Location, SourceError

Key = str | int


@dataclass
class YamlDoc:
    """Parsed YAML: `data` is plain dicts/lists/scalars; `where(...)` locates any value in it."""

    data: Any
    path: Path | str
    marks: dict[tuple[Key, ...], Location] = field(default_factory=dict)

    def where(self, *keys: Key) -> Location:
        """The location of the value at `keys` (or of its nearest located parent)."""
        probe = tuple(keys)
        while probe not in self.marks and probe:
            probe = probe[:-1]
        return self.marks.get(probe, Location(self.path))

    def error(
        self, keys: tuple[Key, ...], message: str, hint: str | None = None, code: str | None = None
    ) -> SourceError:
        return SourceError(self.where(*keys), message, hint, code)

    def check_keys(
        self,
        keys: tuple[Key, ...],
        mapping: dict[Any, Any],
        allowed: Iterable[str],
        required: Iterable[str] = (),
        *,
        what: str,
        codes: tuple[str, str],
    ) -> None:
        """Refuse a key not in `allowed` (at that key) and a `required` key that is missing.

        `codes` are the error codes for (unknown key, missing key), so each file format keeps its own.
        """
        known = sorted(allowed)
        for key in mapping:
            if key not in known:
                raise self.error(
                    (*keys, key),
                    f"unknown key {key!r} in {what}",
                    f"allowed keys: {', '.join(known)}",
                    codes[0],
                )
        for key in required:
            if key not in mapping:
                raise self.error(keys, f"missing field {key!r} in {what}", f"add `{key}:`", codes[1])


def read_text(path: Path | str) -> str:
    """A user's text file as a string, or a SourceError that says why it cannot be read."""
    p = Path(path)
    try:
        raw = p.read_bytes()
    except FileNotFoundError:
        raise SourceError(Location(p), "file not found", "check the path", "E001") from None
    except IsADirectoryError:
        raise SourceError(Location(p), "is a directory, not a file", "name a file", "E001") from None
    except OSError as exc:
        raise SourceError(Location(p), f"cannot read: {exc.strerror}", None, "E001") from None
    if b"\x00" in raw:
        raise SourceError(Location(p), "binary file (contains NUL bytes)", "give a UTF-8 text file", "E002")
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise SourceError(Location(p, line), "not valid UTF-8", "save the file as UTF-8", "E002") from None


def load_yaml(path: Path | str) -> YamlDoc:
    return loads_yaml(read_text(path), path)


def loads_yaml(text: str, path: Path | str = "<string>") -> YamlDoc:
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        loc = Location(path, mark.line + 1, mark.column + 1) if mark else Location(path)
        problem = exc.problem or exc.context or "malformed YAML"
        raise SourceError(
            loc, f"invalid YAML: {problem}", "check indentation, colons and quotes", "E003"
        ) from None
    except yaml.YAMLError as exc:
        raise SourceError(Location(path), f"invalid YAML: {exc}", None, "E003") from None
    doc = YamlDoc(None, path)
    if root is None:
        return doc
    doc.data = _convert(root, (), doc)
    return doc


def _convert(node: yaml.Node, keys: tuple[Key, ...], doc: YamlDoc) -> Any:
    doc.marks[keys] = Location(doc.path, node.start_mark.line + 1, node.start_mark.column + 1)
    if isinstance(node, yaml.MappingNode):
        out: dict[Any, Any] = {}
        for key_node, value_node in node.value:
            key = _scalar(key_node, doc)
            if key in out:
                loc = Location(doc.path, key_node.start_mark.line + 1, key_node.start_mark.column + 1)
                raise SourceError(
                    loc, f"duplicate key {key!r}", "each key may appear once in a mapping", "E004"
                )
            out[key] = _convert(value_node, (*keys, key), doc)
        return out
    if isinstance(node, yaml.SequenceNode):
        return [_convert(child, (*keys, i), doc) for i, child in enumerate(node.value)]
    return _scalar(node, doc)


def _scalar(node: yaml.Node, doc: YamlDoc) -> Any:
    if not isinstance(node, yaml.ScalarNode):
        loc = Location(doc.path, node.start_mark.line + 1, node.start_mark.column + 1)
        raise SourceError(loc, "a mapping key must be a plain value", None, "E003")
    loader = yaml.SafeLoader("")
    try:
        return loader.construct_object(node)
    except yaml.YAMLError as exc:
        loc = Location(doc.path, node.start_mark.line + 1, node.start_mark.column + 1)
        raise SourceError(loc, f"invalid value: {exc}", None, "E003") from None
    finally:
        loader.dispose()


def atomic_write_text(path: Path | str, text: str) -> None:
    """Replace `path` with `text` so that a reader sees the old file or the new one, never half.

    The text goes to a temporary file in the same folder, is flushed to disk, then renamed over
    the target (rename is atomic on POSIX). The original permissions are kept. Any failure (no such
    folder, a directory in the way, a full disk) is an InputError E407 and leaves the old file whole.
    """
    from kb.messages import input_error

    target = Path(path)
    if target.is_dir():
        raise input_error("E407", path=target, reason="it is a directory; name a file")
    try:
        mode = target.stat().st_mode & 0o7777 if target.exists() else None
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    except OSError as exc:
        raise input_error("E407", path=target, reason=exc.strerror or str(exc)) from None
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as handle:
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())
        if mode is not None:
            os.chmod(tmp, mode)
        os.replace(tmp, target)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        raise input_error("E407", path=target, reason=exc.strerror or str(exc)) from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
