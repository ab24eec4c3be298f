# The paper's complex task 2: open a bottle, pour it into the box, put it down, deliver the box.
name: complex-2
description: Open the bottle, pour it into the box, then hand the box to the person.
demonstration:
  objects: [black-bottle, paper-box, human-hand]
  # What the video shows, step by step (the source of truth; the primitives follow from it).
  steps: [idle, move, rotate black-bottle, move, pick black-bottle, move, tilt black-bottle paper-box,
         move, place black-bottle table, move, pick paper-box, move, place paper-box human-hand]
workspace:
  objects: [blue-bottle, paper-box, human-hand]
expected:
  - rotate blue-bottle
  - pick blue-bottle
  - tilt blue-bottle paper-box
  - place blue-bottle table
  - pick paper-box
  - place paper-box human-hand
success:
  - {predicate: cap-off, object: blue-bottle, min_distance: 0.03}
  - {predicate: poured, object: blue-bottle, container: paper-box, min_fraction: 0.75}
  - {predicate: standing, object: blue-bottle}
  - {predicate: resting-on, object: paper-box, support: human-hand}
