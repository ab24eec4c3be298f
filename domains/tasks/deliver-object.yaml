# The paper's task 5: the person handed over a ginger; the robot hands the grape to the person.
name: deliver-object
description: Give an object to the person.
demonstration:
  objects: [ginger, human-hand]
  # What the video shows, step by step (the source of truth; the primitives follow from it).
  steps: [idle, move, pick ginger, move, place ginger human-hand]
workspace:
  objects: [grape, human-hand]
expected:
  - pick grape
  - place grape human-hand
success:
  - {predicate: resting-on, object: grape, support: human-hand}
