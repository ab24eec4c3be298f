# The paper's task 4: the person poured from the black bottle into the paper box; the robot pours the blue bottle.
name: pour-water
description: Pick up a bottle, pour its content into a container, put the bottle down.
demonstration:
  objects: [paper-box, banana, black-bottle]
  primitives: [idle, move, pick, move, tilt, move, place]
workspace:
  objects: [paper-box, blue-bottle]
expected:
  - pick blue-bottle
  - tilt blue-bottle paper-box
  - place blue-bottle table
success:
  - {predicate: poured, object: blue-bottle, container: paper-box, min_fraction: 0.5}
