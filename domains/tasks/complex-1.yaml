# The paper's complex task 1: three items into the paper box, then the box to the person.
# The workspace has three other items and a plastic box; the plan repeats the pattern for each item.
# The three fit the box's floor (20.8 x 8.8 cm inside) side by side below its 6 cm rim: 7 + 5 + 5 cm
# in a row and the gaps between. Longer ones do not (the apple, toy train and corn once chosen here
# need 32 cm), and a third item on a pile stands above the rim, which is not inside.
name: complex-1
description: Put every item into the box, then hand the box to the person.
demonstration:
  objects: [carambola, croissant, cake, paper-box, human-hand]
  # What the video shows, step by step (the source of truth; the primitives follow from it).
  steps: [idle, move, pick carambola, move, place carambola paper-box, move, pick croissant, move,
         place croissant paper-box, move, pick cake, move, place cake paper-box, move, pick paper-box,
         move, place paper-box human-hand]
workspace:
  objects: [plastic-box, orange, grape, green-block, human-hand]
# The three items may come in any order; each exactly once, before the box is delivered.
expected:
  - pick orange
  - place orange plastic-box
  - pick grape
  - place grape plastic-box
  - pick green-block
  - place green-block plastic-box
  - pick plastic-box
  - place plastic-box human-hand
success:
  - {predicate: inside, object: orange, container: plastic-box}
  - {predicate: inside, object: grape, container: plastic-box}
  - {predicate: inside, object: green-block, container: plastic-box}
  - {predicate: resting-on, object: plastic-box, support: human-hand}
