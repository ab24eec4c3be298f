"""The object catalog (domains/objects.yaml): classes, their aliases, categories and physical specs.

`load_catalog(path)` validates the whole file and names `file:line:col` of the first bad value.
`Catalog.resolve(phrase)` maps what a sentence or a user says ("Plastic Boxes", "the person") to a
class; `resolve_name` also accepts category nouns ("bottle", "fruits").
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NoReturn

from kb.messages import source_error
from kb.yamlio import YamlDoc, load_yaml, loads_yaml

SHAPES = ("box", "open-box", "cylinder", "sphere", "capsule", "ellipsoid", "bottle", "plate", "bowl", "zone")
REQUIRED = ("categories", "graspable", "container", "pourable", "shape", "size", "colour", "mass")
OPTIONAL_NUMBERS = ("cap_diameter", "cap_height", "wall")
MAX_SIZE = 2.0  # m: no object on a 1.3 m table is bigger (the person's zone is 0.8 m)
MAX_MASS = 100.0  # kg: far beyond what the UR5 lifts, so a typo (1500 for 0.15) is caught
_NAME = re.compile(r"^[a-z][a-z0-9]*(-[a-z0-9]+)*$")


@dataclass(frozen=True)
class ObjectClass:
    name: str
    aliases: tuple[str, ...]
    categories: tuple[str, ...]  # the direct ones; Catalog.ancestors adds their parents
    graspable: bool
    container: bool
    pourable: bool
    shape: str
    size: tuple[float, float, float]  # metres, x is the long axis
    colour: tuple[float, float, float]  # rgb in 0..1
    mass: float  # kg
    extra: dict[str, float] = field(default_factory=dict, hash=False, compare=False)


def normalize(phrase: str) -> str:
    """Lower case, '-'/'_' as spaces, one space between words: the form names are matched in."""
    return " ".join(re.sub(r"[-_]", " ", phrase.lower()).split())


def singulars(word: str) -> list[str]:
    """Candidate singular forms of an English plural noun phrase (its last word)."""
    head, _, last = word.rpartition(" ")
    prefix = head + " " if head else ""
    out = []
    if last.endswith("ies") and len(last) > 4:
        out.append(last[:-3] + "y")
    if last.endswith("oes") or last.endswith("ches") or last.endswith("shes") or last.endswith("xes"):
        out.append(last[:-2])
    if last.endswith("s") and not last.endswith("ss"):
        out.append(last[:-1])
    return [prefix + s for s in out]


@dataclass
class Catalog:
    classes: dict[str, ObjectClass]
    parents: dict[str, str | None]  # category -> parent category
    path: Path | str = "<catalog>"
    _names: dict[str, str] = field(default_factory=dict, repr=False)  # normalized alias -> class
    _ancestors: dict[str, tuple[str, ...]] = field(default_factory=dict, repr=False)
    _memo: dict[tuple[str, bool], str | None] = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        for cls in self.classes.values():
            self._names.setdefault(normalize(cls.name), cls.name)
            for alias in cls.aliases:
                self._names.setdefault(normalize(alias), cls.name)
        for name in self.classes:
            self._ancestors[name] = self._walk(self.classes[name].categories)
        for cat, parent in self.parents.items():
            self._ancestors[cat] = self._walk((parent,) if parent else ())

    def _walk(self, start: tuple[str, ...]) -> tuple[str, ...]:
        out: list[str] = []
        todo = list(start)
        while todo:
            cat = todo.pop(0)
            if cat not in out:
                out.append(cat)
                parent = self.parents.get(cat)
                if parent:
                    todo.append(parent)
        return tuple(out)

    @property
    def categories(self) -> tuple[str, ...]:
        return tuple(self.parents)

    def resolve(self, phrase: str) -> ObjectClass | None:
        """The class a phrase names (alias, case, '-' or space, plural), or None."""
        name = self._lookup(normalize(phrase), classes_only=True)
        return self.classes[name] if name else None

    def resolve_name(self, phrase: str) -> str | None:
        """A class name, else a category name ("bottles" -> bottle), else None."""
        memo = (phrase, False)
        if memo in self._memo:  # the parser asks for the same few hundred nouns again and again
            return self._memo[memo]
        found = self._lookup(normalize(phrase), classes_only=False)
        if len(self._memo) < 100_000:
            self._memo[memo] = found
        return found

    def _lookup(self, key: str, classes_only: bool) -> str | None:
        memo = (key, classes_only)
        if memo in self._memo:
            return self._memo[memo]
        found = self._search(key, classes_only)
        if len(self._memo) < 100_000:  # bounded: a 100k-sentence corpus must not grow it forever
            self._memo[memo] = found
        return found

    def _search(self, key: str, classes_only: bool) -> str | None:
        for probe in (key, *singulars(key)):
            if probe in self._names:
                return self._names[probe]
            if not classes_only and probe.replace(" ", "-") in self.parents:
                return probe.replace(" ", "-")
        return None

    def is_category(self, name: str) -> bool:
        return name in self.parents and name not in self.classes

    def ancestors(self, name: str) -> tuple[str, ...]:
        """The categories of a class or category, nearest first, parents included."""
        return self._ancestors.get(name, ())

    def members(self, category: str) -> tuple[str, ...]:
        """The classes under a category, at any depth, in catalog order."""
        return tuple(n for n in self.classes if category in self._ancestors[n])


def load_catalog(path: Path | str) -> Catalog:
    return catalog_from_doc(load_yaml(path))


def loads_catalog(text: str, path: Path | str = "<catalog>") -> Catalog:
    return catalog_from_doc(loads_yaml(text, path))


def catalog_from_doc(doc: YamlDoc) -> Catalog:
    data = doc.data
    if isinstance(data, dict) and "classes" in data and not isinstance(data["classes"], dict):
        raise source_error(doc.where("classes"), "E102", what="`classes`", got=type(data["classes"]).__name__)
    if not isinstance(data, dict) or not isinstance(data.get("classes"), dict):
        raise source_error(doc.where(), "E101")
    parents = _categories(doc, data.get("categories") or {})
    classes: dict[str, ObjectClass] = {}
    owner: dict[str, str] = {}
    for name, spec in data["classes"].items():
        cls = _object_class(doc, name, spec, parents)
        for alias in (cls.name, *cls.aliases):
            key = normalize(alias)
            if key in owner and owner[key] != cls.name:
                raise source_error(
                    doc.where("classes", name), "E106", alias=alias, first=owner[key], second=cls.name
                )
            owner[key] = cls.name
        classes[cls.name] = cls
    return Catalog(classes, parents, doc.path)


def _categories(doc: YamlDoc, raw: Any) -> dict[str, str | None]:
    if not isinstance(raw, dict):
        raise source_error(doc.where("categories"), "E102", what="`categories`", got=type(raw).__name__)
    parents: dict[str, str | None] = {}
    for name, spec in raw.items():
        where = doc.where("categories", name)
        if not isinstance(name, str) or not _NAME.match(name):
            raise source_error(doc.where_key("categories", name), "E109", name=name)
        spec = spec or {}
        if not isinstance(spec, dict):
            raise source_error(where, "E102", what=f"category {name!r}", got=type(spec).__name__)
        for key in spec:
            if key != "parent":
                raise source_error(
                    doc.where("categories", name, key), "E108", field=key, name=name, known="parent"
                )
        parents[name] = spec.get("parent")
    for name, parent in parents.items():
        if parent is not None and parent not in parents:
            raise source_error(
                doc.where("categories", name, "parent"),
                "E105",
                category=parent,
                name=name,
                known=", ".join(parents),
            )
        chain, probe = [name], parent
        while probe is not None:
            chain.append(probe)
            if probe == name:
                raise source_error(
                    doc.where("categories", name, "parent"), "E107", name=name, chain=" -> ".join(chain)
                )
            probe = parents.get(probe)
    return parents


def _object_class(doc: YamlDoc, name: Any, spec: Any, parents: dict[str, str | None]) -> ObjectClass:
    where = doc.where_key("classes", name)  # the name's line, not its first field's
    if not isinstance(name, str) or not _NAME.match(name):
        raise source_error(where, "E109", name=name)
    if not isinstance(spec, dict):
        raise source_error(where, "E102", what=f"class {name!r}", got=type(spec).__name__)
    known = ("aliases", *REQUIRED, *OPTIONAL_NUMBERS)
    for key in spec:
        if key not in known:
            raise source_error(
                doc.where("classes", name, key), "E108", field=key, name=name, known=", ".join(known)
            )
    for key in REQUIRED:
        if key not in spec:
            raise source_error(where, "E103", name=name, field=key)

    def bad(key: str, want: str, hint: str) -> NoReturn:
        # A list's first bad element is blamed where it stands, so `.nan` in a size is found at once.
        value = spec[key]
        probe: tuple[Any, ...] = ("classes", name, key)
        if key in ("size", "colour") and isinstance(value, list):
            lo, hi = (0.0, 1.0) if key == "colour" else (0.0, MAX_SIZE)
            wrong = [i for i, v in enumerate(value) if not _number_in(v, lo, hi)]
            probe = (*probe, wrong[0]) if wrong else probe
        raise source_error(
            doc.where(*probe), "E104", field=key, name=name, want=want, got=spec[key], hint=hint
        )

    aliases = spec.get("aliases") or []
    if not isinstance(aliases, list) or not all(isinstance(a, str) and a.strip() for a in aliases):
        bad("aliases", "a list of names", "write `aliases: [plural, other name]`")
    cats = spec["categories"]
    if not isinstance(cats, list) or not all(isinstance(c, str) for c in cats):
        bad("categories", "a list of category names", "write `categories: [fruit]`")
    for i, cat in enumerate(cats):
        if cat not in parents:
            raise source_error(
                doc.where("classes", name, "categories", i),
                "E105",
                category=cat,
                name=name,
                known=", ".join(parents),
            )
    for key in ("graspable", "container", "pourable"):
        if not isinstance(spec[key], bool):
            bad(key, "true or false", f"write `{key}: true` or `{key}: false`")
    if spec["shape"] not in SHAPES:
        bad("shape", "one of " + ", ".join(SHAPES), "pick the nearest shape")
    size = _triple(spec["size"], lo=0.0, hi=MAX_SIZE)
    if size is None or max(size) <= 0:
        bad(
            "size",
            f"three finite lengths in metres [x, y, z], each 0..{MAX_SIZE}, not all zero",
            "write e.g. `size: [0.10, 0.05, 0.05]`",
        )
    colour = _triple(spec["colour"], lo=0.0, hi=1.0)
    if colour is None:
        bad("colour", "three numbers in 0..1 [r, g, b]", "write e.g. `colour: [0.9, 0.1, 0.1]`")
    mass = spec["mass"]
    if not _number_in(mass, 0.0, MAX_MASS):
        bad("mass", f"a finite mass in kg, 0..{MAX_MASS}", "write e.g. `mass: 0.15`")
    extra: dict[str, float] = {}
    for key in OPTIONAL_NUMBERS:
        if key in spec:
            value = spec[key]
            if not _number_in(value, 0.0, MAX_SIZE) or value <= 0:
                bad(
                    key, f"a finite length in metres, > 0 and at most {MAX_SIZE}", f"write e.g. `{key}: 0.03`"
                )
            extra[key] = float(value)
    # Parts must fit the body they belong to, or the simulation builds an impossible shape.
    width = min(size[0], size[1])
    if "cap_diameter" in extra and extra["cap_diameter"] > width:
        bad("cap_diameter", f"at most the body's width {width} m", "make the cap narrower")
    if "cap_height" in extra and extra["cap_height"] >= size[2]:
        bad("cap_height", f"less than the body's height {size[2]} m", "make the cap lower")
    if "wall" in extra and extra["wall"] * 2 >= width:
        bad("wall", f"less than half the body's width {width} m", "make the wall thinner")
    return ObjectClass(
        name=name,
        aliases=tuple(aliases),
        categories=tuple(cats),
        graspable=spec["graspable"],
        container=spec["container"],
        pourable=spec["pourable"],
        shape=spec["shape"],
        size=size,  # type: ignore[arg-type]
        colour=colour,  # type: ignore[arg-type]
        mass=float(mass),
        extra=extra,
    )


def _number_in(v: Any, lo: float, hi: float) -> bool:
    """A real number (not a bool), finite, within [lo, hi]: `.nan` and `.inf` are not lengths."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return False
    return math.isfinite(v) and lo <= v <= hi


def _triple(raw: Any, lo: float, hi: float) -> tuple[float, float, float] | None:
    if not isinstance(raw, list) or len(raw) != 3 or not all(_number_in(v, lo, hi) for v in raw):
        return None
    return (float(raw[0]), float(raw[1]), float(raw[2]))
