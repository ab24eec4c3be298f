"""The planner: key primitives + detected objects + the knowledge base → a valid, explained plan.

Front door: `planner.plan.make_plan`; see planner/README.md. Imports only `kb` of ours, and neither
torch nor pybullet; the `pddl` package loads when a domain is parsed.
"""
