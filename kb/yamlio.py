"""YAML files a user edits, read with the place of every value kept, and written atomically.

`load_yaml(path)` gives the data as plain Python values plus `where(*keys)`, the `file:line:col` of
any value, so that a validator can say exactly where a file is wrong. Any failure to read the file
(missing, binary, not UTF-8, bad YAML) becomes a `SourceError`; no yaml exception escapes.
"""

from __future__ import annotations

import codecs
import os
import stat
import tempfile
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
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
    key_marks: dict[tuple[Key, ...], Location] = field(default_factory=dict)  # where each key is written

    def where(self, *keys: Key) -> Location:
        """The location of the value at `keys` (or of its nearest located parent)."""
        probe = tuple(keys)
        while probe not in self.marks and probe:
            probe = probe[:-1]
        return self.marks.get(probe, Location(self.path))

    def where_key(self, *keys: Key) -> Location:
        """Where the mapping key at `keys` is written (a block mapping's value starts a line below)."""
        return self.key_marks.get(tuple(keys)) or self.where(*keys)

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


# Byte-order marks a text editor may save with; UTF-32's must be tried before UTF-16's (same start).
_BOMS = (
    (codecs.BOM_UTF32_LE, "utf-32"),
    (codecs.BOM_UTF32_BE, "utf-32"),
    (codecs.BOM_UTF16_LE, "utf-16"),
    (codecs.BOM_UTF16_BE, "utf-16"),
    (codecs.BOM_UTF8, "utf-8-sig"),
)


def text_encoding(raw: bytes) -> str:
    """The encoding a file's byte-order mark says (utf-16, utf-32, utf-8-sig), else utf-8."""
    for bom, name in _BOMS:
        if raw.startswith(bom):
            return name
    return "utf-8"


def check_regular_file(path: Path | str) -> None:
    """Refuse what is not a plain file before opening it: a FIFO would block, /dev/zero never ends."""
    p = Path(path)
    try:
        info = p.stat()
    except FileNotFoundError:
        raise SourceError(Location(p), "file not found", "check the path", "E001") from None
    except OSError as exc:
        raise SourceError(Location(p), f"cannot read: {exc.strerror}", None, "E001") from None
    if stat.S_ISDIR(info.st_mode):
        raise SourceError(Location(p), "is a directory, not a file", "name a file", "E001")
    if not stat.S_ISREG(info.st_mode):
        raise SourceError(
            Location(p),
            "is not a regular file (a device, pipe or socket)",
            "save the text to a file and name that file",
            "E001",
        )


def read_bytes(path: Path | str) -> bytes:
    """A user's file as bytes, or a SourceError that says why it cannot be read."""
    p = Path(path)
    check_regular_file(p)
    try:
        return p.read_bytes()
    except FileNotFoundError:
        raise SourceError(Location(p), "file not found", "check the path", "E001") from None
    except IsADirectoryError:
        raise SourceError(Location(p), "is a directory, not a file", "name a file", "E001") from None
    except OSError as exc:
        raise SourceError(Location(p), f"cannot read: {exc.strerror}", None, "E001") from None


def decode_text(raw: bytes, path: Path | str) -> tuple[str, str]:
    """(text, encoding) of a user's file: UTF-8, or UTF-16/32 with a byte-order mark; else a SourceError."""
    p = Path(path)
    encoding = text_encoding(raw)
    if encoding in ("utf-16", "utf-32"):
        try:
            return raw.decode(encoding), encoding
        except UnicodeDecodeError as exc:
            line = raw[: exc.start].decode(encoding, errors="replace").count("\n") + 1
            raise SourceError(
                Location(p, line), f"not valid {encoding.upper()}", "save the file as UTF-8", "E002"
            ) from None
    if b"\x00" in raw:
        raise SourceError(Location(p), "binary file (contains NUL bytes)", "give a UTF-8 text file", "E002")
    try:
        return raw.decode("utf-8-sig"), encoding
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise SourceError(Location(p, line), "not valid UTF-8", "save the file as UTF-8", "E002") from None


def read_text(path: Path | str) -> str:
    """A user's text file as a string, or a SourceError that says why it cannot be read."""
    return decode_text(read_bytes(path), path)[0]


def load_yaml(path: Path | str) -> YamlDoc:
    return loads_yaml(read_text(path), path)


MAX_YAML_BYTES = 16_000_000  # a data file is kilobytes; a bigger text is not one a person wrote
MAX_YAML_DEPTH = 64  # mappings and lists nested in each other; the data files nest five deep
MAX_YAML_VALUES = 50_000  # values after expanding aliases (the catalog has ~700): bounds a "billion laughs"


class _BoundedLoader(yaml.SafeLoader):
    """SafeLoader whose composer refuses nesting deeper than MAX_YAML_DEPTH, where it stands
    (PyYAML composes recursively: 3,000 levels would end in a RecursionError)."""

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self.depth = 0
        self.path: Path | str = "<string>"

    def compose_node(self, parent: yaml.Node | None, index: Any) -> yaml.Node | None:
        self.depth += 1
        try:
            if self.depth > MAX_YAML_DEPTH:
                mark = self.peek_event().start_mark
                raise SourceError(
                    Location(self.path, mark.line + 1, mark.column + 1),
                    f"mappings and lists nested deeper than {MAX_YAML_DEPTH} levels",
                    "flatten the file: mimic's data files nest a few levels only",
                    "E005",
                )
            return super().compose_node(parent, index)  # type: ignore[no-any-return]
        finally:
            self.depth -= 1


def loads_yaml(text: str, path: Path | str = "<string>") -> YamlDoc:
    if len(text) > MAX_YAML_BYTES:
        raise SourceError(
            Location(path),
            f"larger than {MAX_YAML_BYTES:,} characters: not a data file mimic reads",
            "give the YAML file a person edits",
            "E005",
        )
    loader: _BoundedLoader | None = None
    try:
        loader = _BoundedLoader(text)  # its reader refuses control characters already here
        loader.path = path
        root = loader.get_single_node()
    except yaml.reader.ReaderError as exc:
        line = text.count("\n", 0, exc.position) + 1
        col = exc.position - (text.rfind("\n", 0, exc.position) + 1) + 1
        raise SourceError(
            Location(path, line, col),
            f"invalid YAML: character {exc.character!r} is not allowed",
            "remove the control character (or save the file as UTF-8 text)",
            "E003",
        ) from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        loc = Location(path, mark.line + 1, mark.column + 1) if mark else Location(path)
        problem = exc.problem or exc.context or "malformed YAML"
        raise SourceError(
            loc, f"invalid YAML: {problem}", "check indentation, colons and quotes", "E003"
        ) from None
    except yaml.YAMLError as exc:
        raise SourceError(Location(path), f"invalid YAML: {exc}", None, "E003") from None
    finally:
        if loader is not None:
            loader.dispose()
    doc = YamlDoc(None, path)
    if root is None:
        return doc
    doc.data = _Converter(doc).convert(root, ())
    return doc


class _Converter:
    """Nodes → plain values with their places; aliases expand, within bounds, and never into a cycle."""

    def __init__(self, doc: YamlDoc) -> None:
        self.doc = doc
        self.values = 0
        self.open: set[int] = set()  # ids of the collections being converted: an alias to one is a cycle

    def where(self, node: yaml.Node) -> Location:
        return Location(self.doc.path, node.start_mark.line + 1, node.start_mark.column + 1)

    def convert(self, node: yaml.Node, keys: tuple[Key, ...]) -> Any:
        doc = self.doc
        self.values += 1
        if self.values > MAX_YAML_VALUES:
            raise SourceError(
                self.where(node),
                f"more than {MAX_YAML_VALUES:,} values once its aliases are expanded",
                "use fewer aliases (*name): each one copies the whole value it names",
                "E005",
            )
        if len(keys) > MAX_YAML_DEPTH:  # aliases can nest what the composer saw shallow
            raise SourceError(
                self.where(node),
                f"mappings and lists nested deeper than {MAX_YAML_DEPTH} levels (aliases expanded)",
                "flatten the file: mimic's data files nest a few levels only",
                "E005",
            )
        doc.marks[keys] = self.where(node)
        if isinstance(node, (yaml.MappingNode, yaml.SequenceNode)):
            if id(node) in self.open:
                raise SourceError(
                    self.where(node),
                    "an alias names a value that contains itself",
                    "an alias (*name) may only name a value that is complete where it is used",
                    "E005",
                )
            self.open.add(id(node))
            try:
                return self._collection(node, keys)
            finally:
                self.open.discard(id(node))
        return _scalar(node, doc)

    def _collection(self, node: yaml.Node, keys: tuple[Key, ...]) -> Any:
        doc = self.doc
        if isinstance(node, yaml.MappingNode):
            out: dict[Any, Any] = {}
            for key_node, value_node in node.value:
                key = _scalar(key_node, doc)
                if key in out:
                    raise SourceError(
                        self.where(key_node),
                        f"duplicate key {key!r}",
                        "each key may appear once in a mapping",
                        "E004",
                    )
                doc.key_marks[(*keys, key)] = self.where(key_node)
                out[key] = self.convert(value_node, (*keys, key))
            return out
        return [self.convert(child, (*keys, i)) for i, child in enumerate(node.value)]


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


def new_file_mode() -> int:
    """The mode a new file gets from the user's umask (mkstemp's own 0600 would ignore it)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return 0o666 & ~mask


@contextmanager
def locked(path: Path | str) -> Iterator[None]:
    """Hold an exclusive lock for a read-modify-write of `path` against other mimic processes.

    The lock is `fcntl.flock` on a sibling `.NAME.lock` (the target itself cannot carry it: every
    write renames a new file over it). The lock file stays, empty; removing it would let a waiter
    hold a lock on a file nobody else sees. Where locks are not supported the write goes on unlocked.
    """
    import fcntl

    from kb.messages import input_error

    target = Path(path)
    lock_path = target.with_name(f".{target.name}.lock")
    try:
        fd = os.open(lock_path, os.O_RDWR | os.O_CREAT, 0o666)
    except OSError as exc:
        raise input_error("E407", path=target, reason=exc.strerror or str(exc)) from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX)
        except OSError:
            pass  # a file system without flock: as safe as before, no worse
        yield
    finally:
        os.close(fd)  # closing releases the lock


def atomic_write_text(path: Path | str, text: str, encoding: str = "utf-8") -> None:
    """Replace `path` with `text` so that a reader sees the old file or the new one, never half.

    The text goes to a temporary file in the same folder, is flushed to disk, then renamed over
    the target (rename is atomic on POSIX). The original permissions are kept; a new file gets the
    user's umask. Any failure (no such folder, a directory in the way, a full disk) is an InputError
    E407 and leaves the old file whole. A read-modify-write holds `locked(path)` around both.
    """
    atomic_write_files({Path(path): text}, encoding)


def atomic_write_files(files: dict[Path, str], encoding: str = "utf-8") -> None:
    """Write several files all or none: every one to a temporary file first, then the renames.

    A failure before the renames removes the temporary files and leaves every old file as it was;
    a rename that fails part-way puts back the files already replaced (from hard-link backups).
    """
    from kb.messages import input_error

    targets = [Path(p) for p in files]
    for target in targets:
        if target.is_dir():
            raise input_error("E407", path=target, reason="it is a directory; name a file")
    temps: list[tuple[Path, Path]] = []  # (temporary file, target)
    current = targets[0] if targets else Path(".")
    try:
        for target, text in zip(targets, files.values(), strict=True):
            current = target
            mode = target.stat().st_mode & 0o7777 if target.exists() else new_file_mode()
            fd, name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
            temps.append((Path(name), target))
            with os.fdopen(fd, "w", encoding=encoding, newline="") as handle:
                handle.write(text)
                handle.flush()
                os.fsync(handle.fileno())
            os.chmod(name, mode)
        current = _rename_all(temps)
    except OSError as exc:
        raise input_error("E407", path=current, reason=exc.strerror or str(exc)) from None
    finally:
        for tmp, _ in temps:
            tmp.unlink(missing_ok=True)


def _rename_all(temps: list[tuple[Path, Path]]) -> Path:
    """Rename every temporary file over its target; on a failure put back those already renamed."""
    target = temps[0][1] if temps else Path(".")
    done: list[tuple[Path, Path | None, bool]] = []  # renamed: (target, backup of its old file, it existed)
    backups: list[Path] = []
    try:
        for tmp, target in temps:
            existed, backup = target.exists(), None
            if existed and len(temps) > 1:  # one file alone needs no backup: its rename is the commit
                backup = target.with_name(f".{target.name}.{os.getpid()}.old")
                try:
                    backup.unlink(missing_ok=True)
                    os.link(target, backup)
                    backups.append(backup)
                except OSError:
                    backup = None  # no hard links here: this file cannot be put back, the rest can
            os.replace(tmp, target)
            done.append((target, backup, existed))
    except BaseException as exc:
        for target, backup, existed in reversed(done):
            try:
                if backup is not None:
                    os.replace(backup, target)
                elif not existed:
                    target.unlink(missing_ok=True)
            except OSError:
                pass  # nothing more can be done; the error that stopped the writes is what is reported
        if isinstance(exc, OSError):
            from kb.messages import input_error

            raise input_error("E407", path=target, reason=exc.strerror or str(exc)) from None
        raise
    finally:
        for backup in backups:
            backup.unlink(missing_ok=True)
    return target
