# The paper's complex task 1: three items into the paper box, then the box to the person.
# The workspace has three other items and a plastic box; the plan repeats the pattern for each item.
name: complex-1
description: Put every item into the box, then hand the box to the person.
demonstration:
  objects: [carambola, croissant, cake, paper-box, human-hand]
  # What the video shows, step by step (the source of truth; the primitives follow from it).
  steps: [idle, move, pick carambola, move, place carambola paper-box, move, pick croissant, move,
         place croissant paper-box, move, pick cake, move, place cake paper-box, move, pick paper-box,
         move, place paper-box human-hand]
workspace:
  objects: [plastic-box, apple, toy-train, corn, human-hand]
# The three items may come in any order; each exactly once, before the box is delivered.
expected:
  - pick apple
  - place apple plastic-box
  - pick toy-train
  - place toy-train plastic-box
  - pick corn
  - place corn plastic-box
  - pick plastic-box
  - place plastic-box human-hand
success:
  - {predicate: inside, object: apple, container: plastic-box}
  - {predicate: inside, object: toy-train, container: plastic-box}
  - {predicate: inside, object: corn, container: plastic-box}
  - {predicate: resting-on, object: plastic-box, support: human-hand}
