"""What a repair may change in a recognised sequence, and what each change costs.

Shared by the exact repair search (planner.ground) and the local repair (planner.repair), so that
neither imports the other for them.
"""

from __future__ import annotations

MAX_EDITS = 3  # edits a repair may make before the sequence is refused
INSERTABLE = ("pick", "place")  # what a repair may insert: a missed grasp or release
# Cost of dropping a demonstrated primitive, as if it had P = 0.001: at equal edits, inserting a
# plausible missing step beats losing one the person showed.
DROP_COST = 6.9
INSERTED = 0  # the primitive index of a key entry that repair inserted (real indices start at 1)
