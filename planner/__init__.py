"""The planner: key primitives + detected objects + the knowledge base → a valid, explained plan."""
