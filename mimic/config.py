"""Where mimic finds its data when the user names none.

The domain folder (objects.yaml, lexicon.yaml, corpus/, tasks/, manipulation.pddl) is, in order:
`$MIMIC_DOMAINS`, `./domains` when the current folder has one, else the bundled `domains/` beside
the installed packages. So `mimic kb query ...` works from any folder, and a user's own copy of
`domains/` wins when they work inside it.
"""

from __future__ import annotations

import os
from pathlib import Path

BUNDLED_DOMAINS = Path(__file__).resolve().parent.parent / "domains"


def default_domains() -> Path:
    env = os.environ.get("MIMIC_DOMAINS")
    if env:
        return Path(env)
    local = Path("domains")
    if (local / "objects.yaml").is_file():
        return local
    return BUNDLED_DOMAINS
