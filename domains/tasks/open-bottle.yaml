# The paper's task 3: the person unscrewed the black bottle's cap; the robot opens the blue bottle.
name: open-bottle
description: Unscrew the cap of a bottle.
demonstration:
  objects: [black-bottle, plastic-box]
  # What the video shows, step by step (the source of truth; the primitives follow from it).
  steps: [idle, move, rotate black-bottle]
workspace:
  objects: [paper-box, blue-bottle]
expected:
  - rotate blue-bottle
success:
  - {predicate: cap-off, object: blue-bottle, min_distance: 0.03}
