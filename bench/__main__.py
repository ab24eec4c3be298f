"""`python -m bench [AREA...]`: run every benchmark module (or the named ones) in turn.

A benchmark is any `bench/<area>.py` with a `main(argv: list[str]) -> int | None`. Each prints its
own table with the baseline measured in the same run; see bench/README.md for the figures.
"""

from __future__ import annotations

import importlib
import pkgutil
import sys
from pathlib import Path


def areas() -> list[str]:
    here = Path(__file__).parent
    return sorted(m.name for m in pkgutil.iter_modules([str(here)]) if not m.name.startswith("_"))


def main(argv: list[str]) -> int:
    wanted = [a for a in argv if not a.startswith("-")] or areas()
    extra = [a for a in argv if a.startswith("-")]
    unknown = sorted(set(wanted) - set(areas()))
    if unknown:
        print(f"error: no benchmark named {', '.join(unknown)}; have: {', '.join(areas())}", file=sys.stderr)
        return 2
    status = 0
    for area in wanted:
        module = importlib.import_module(f"bench.{area}")
        print(f"\n=== bench/{area}.py ===", flush=True)
        status = max(status, int(module.main(extra) or 0))
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
