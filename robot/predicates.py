"""What each success predicate takes: its object parameters and its numbers, with their ranges.

Pure data, no pybullet: task files are checked against it when they load (`mimic plan` never
imports pybullet), and `robot.success` evaluates the same names.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Number:
    """A numeric parameter: its default and the closed range it must lie in (with its unit)."""

    default: float
    low: float
    high: float
    unit: str


@dataclass(frozen=True)
class Signature:
    objects: tuple[str, ...]  # required parameters naming scene objects
    optional_objects: tuple[str, ...] = ()
    numbers: dict[str, Number] = field(default_factory=dict)

    @property
    def keys(self) -> tuple[str, ...]:
        return (*self.objects, *self.optional_objects, *self.numbers)


SIGNATURES: dict[str, Signature] = {
    "inside": Signature(("object", "container")),
    "resting-on": Signature(("object", "support")),
    "pushed": Signature(("object",), ("target",), {"min_distance": Number(0.08, 0.0, 2.0, "m")}),
    # The bar: a pour means three quarters of the content landed.
    "poured": Signature(("object", "container"), (), {"min_fraction": Number(0.75, 0.0, 1.0, "share")}),
    "cap-turned": Signature(("object",), (), {"min_degrees": Number(180.0, 0.0, 3600.0, "deg")}),
    "cap-off": Signature(("object",), (), {"min_distance": Number(0.03, 0.0, 2.0, "m")}),
    "standing": Signature(("object",), (), {"max_tilt": Number(5.0, 0.0, 90.0, "deg")}),
}
