# The paper's task 2: the person pushed a carrot away; the robot pushes the croissant away across the table.
name: push-away
description: Push an object away along the table.
demonstration:
  objects: [carrot]
  # What the video shows, step by step (the source of truth; the primitives follow from it).
  steps: [idle, move, push carrot table]
workspace:
  objects: [grape, croissant]
expected:
  - push croissant table
success:
  - {predicate: pushed, object: croissant, min_distance: 0.08}
