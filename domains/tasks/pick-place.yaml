# The paper's task 1: the person put an apple on a plate; the robot puts the banana into the plastic box.
name: pick-place
description: Pick an object up and put it into a container.
demonstration:
  objects: [plate, apple]
  # What the video shows, step by step (the source of truth; the primitives follow from it).
  steps: [idle, move, pick apple, move, place apple plate]
workspace:
  objects: [plastic-box, banana]
# What a person expects the plan to be (tests compare against it; `mimic sim run` falls back on it).
expected:
  - pick banana
  - place banana plastic-box
# Read from the physics state after execution.
success:
  - {predicate: inside, object: banana, container: plastic-box}
