# The paper's task 4: the person poured from the black bottle into the paper box; the robot pours the blue bottle.
name: pour-water
description: Pick up a bottle, pour its content into a container, put the bottle down.
demonstration:
  objects: [paper-box, banana, black-bottle]
  # What the video shows, step by step (the source of truth; the primitives follow from it).
  steps: [idle, move, pick black-bottle, move, tilt black-bottle paper-box, move, place black-bottle table]
workspace:
  objects: [paper-box, blue-bottle]
expected:
  - pick blue-bottle
  - tilt blue-bottle paper-box
  - place blue-bottle table
success:
  - {predicate: poured, object: blue-bottle, container: paper-box, min_fraction: 0.75}
  - {predicate: standing, object: blue-bottle}
