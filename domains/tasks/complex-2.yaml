# The paper's complex task 2: open a bottle, pour it into the box, put it down, deliver the box.
name: complex-2
description: Open the bottle, pour it into the box, then hand the box to the person.
demonstration:
  objects: [black-bottle, paper-box, human-hand]
  primitives: [idle, move, rotate, move, pick, move, tilt, move, place, move, pick, move, place]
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
  - {predicate: cap-turned, object: blue-bottle, min_degrees: 180}
  - {predicate: poured, object: blue-bottle, container: paper-box, min_fraction: 0.5}
  - {predicate: inside, object: paper-box, container: human-hand}
