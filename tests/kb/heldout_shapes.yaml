# Held-out sentences of the shapes issue 10 names, written before the extractor learned them and
# scored blind once with the code as it was (commit fae447b): 6/44 = 0.136; after the fixes 44/44.
# Not taken from domains/corpus/ (domains/corpus/idle-move.txt was written after, with other words).
# Same format as heldout.yaml, with `source`: where the object comes from ("out of the box").
# Omitted keys mean null (object, target, source, preposition) or [] (attributes).
# Conventions: idle and move name no object; a move's target is where the hand goes; target is only
# ever a destination (a pick's target is null, its "from the tray" is its source); `preposition`
# is the target's, or the source's when there is no target; a purpose clause ("tip X to pour into
# Y") is one fact of the main verb with both roles; "move X to Y" with an object stays a place.
version: 1
sentences:
  # --- idle: the hand out of view, or still ---------------------------------------------------
  - text: Wait a moment.
    facts: [{primitive: idle, verb: wait}]
  - text: Wait.
    facts: [{primitive: idle, verb: wait}]
  - text: Pause for a second.
    facts: [{primitive: idle, verb: pause}]
  - text: Please wait for a few seconds.
    facts: [{primitive: idle, verb: wait}]
  - text: Pause briefly before you start.
    facts: [{primitive: idle, verb: pause}]
  - text: Wait, then pick up the lemon.
    facts:
      - {primitive: idle, verb: wait}
      - {primitive: pick, verb: pick up, object: lemon}
  - text: Pick up the pear and wait.
    facts:
      - {primitive: pick, verb: pick up, object: pear}
      - {primitive: idle, verb: wait}
  # --- move: the hand travels, no object ------------------------------------------------------
  - text: Move over to the bowl.
    facts: [{primitive: move, verb: move, target: bowl, preposition: over to}]
  - text: Move to the plate.
    facts: [{primitive: move, verb: move, target: plate, preposition: to}]
  - text: Go to the basket.
    facts: [{primitive: move, verb: go, target: basket, preposition: to}]
  - text: Move towards the paper box.
    facts: [{primitive: move, verb: move, target: paper-box, preposition: towards}]
  - text: Go over to the tray.
    facts: [{primitive: move, verb: go, target: tray, preposition: over to}]
  - text: Move your arm above the cup.
    facts: [{primitive: move, verb: move, target: cup, preposition: above}]
  - text: Travel to the blue bottle and grab it.
    facts:
      - {primitive: move, verb: travel, target: blue-bottle, preposition: to}
      - {primitive: pick, verb: grab, object: blue-bottle}
  - text: Move back.
    facts: [{primitive: move, verb: move}]
  # --- move with an object stays a place -------------------------------------------------------
  - text: Move the mango to the tray.
    facts: [{primitive: place, verb: move, object: mango, target: tray, preposition: to}]
  - text: Move the sponge into the basket.
    facts: [{primitive: place, verb: move, object: sponge, target: basket, preposition: into}]
  # --- sources: where a thing comes from ------------------------------------------------------
  - text: Take the cup out of the box.
    facts: [{primitive: pick, verb: take, object: cup, source: box, preposition: out of}]
  - text: Grab the orange from the plate.
    facts: [{primitive: pick, verb: grab, object: orange, source: plate, preposition: from}]
  - text: Lift the cucumber out of the basket.
    facts: [{primitive: pick, verb: lift, object: cucumber, source: basket, preposition: out of}]
  - text: Pick the spoon up off the tray.
    facts: [{primitive: pick, verb: pick up, object: spoon, source: tray, preposition: "off"}]
  - text: Remove the potato from the paper box.
    facts: [{primitive: pick, verb: remove, object: potato, source: paper-box, preposition: from}]
  - text: Fetch the bread from the basket.
    facts: [{primitive: pick, verb: fetch, object: bread, source: basket, preposition: from}]
  - text: Take the grapes off the plate.
    facts: [{primitive: pick, verb: take, object: grape, source: plate, preposition: "off"}]
  - text: Get the carrot out of the bowl.
    facts: [{primitive: pick, verb: get, object: carrot, source: bowl, preposition: out of}]
  - text: Grasp the red block from the table.
    facts: [{primitive: pick, verb: grasp, object: red-block, source: table, preposition: from}]
  - text: Move the tomato from the plate to the bowl.
    facts: [{primitive: place, verb: move, object: tomato, target: bowl, source: plate, preposition: to}]
  - text: Transfer the apple from the tray into the basket.
    facts: [{primitive: place, verb: transfer, object: apple, target: basket, source: tray, preposition: into}]
  - text: Take the lemon out of the bowl and put it on the tray.
    facts:
      - {primitive: pick, verb: take, object: lemon, source: bowl, preposition: out of}
      - {primitive: place, verb: put, object: lemon, target: tray, preposition: "on"}
  - text: Bring the croissant from the tray to me.
    facts: [{primitive: place, verb: bring, object: croissant, target: human-hand, source: tray, preposition: to}]
  - text: Slide the green block from the plate to the edge of the table.
    facts: [{primitive: push, verb: slide, object: green-block, target: table, source: plate, preposition: to}]
  # --- purpose clauses: one act with both roles ------------------------------------------------
  - text: Tip the bottle to pour into the bowl.
    facts: [{primitive: tilt, verb: tip, object: bottle, target: bowl, preposition: into}]
  - text: Tilt the blue bottle to pour the water into the cup.
    facts: [{primitive: tilt, verb: tilt, object: blue-bottle, target: cup, preposition: into}]
  - text: Tip the black bottle to empty it into the paper box.
    facts: [{primitive: tilt, verb: tip, object: black-bottle, target: paper-box, preposition: into}]
  - text: Incline the can to pour into the plastic box.
    facts: [{primitive: tilt, verb: incline, object: can, target: plastic-box, preposition: into}]
  - text: Turn the cap to open the bottle.
    facts: [{primitive: rotate, verb: turn, object: bottle}]
  - text: Twist the lid to open the black bottle.
    facts: [{primitive: rotate, verb: twist, object: black-bottle}]
  - text: Rotate the cap to loosen the blue bottle.
    facts: [{primitive: rotate, verb: rotate, object: blue-bottle}]
  - text: Turn the lid of the blue bottle to unscrew it.
    facts: [{primitive: rotate, verb: turn, object: blue-bottle}]
  # --- a purpose of another primitive stays its own act ----------------------------------------
  - text: Grab the blue bottle to pour it into the bowl.
    facts:
      - {primitive: pick, verb: grab, object: blue-bottle}
      - {primitive: tilt, verb: pour, object: blue-bottle, target: bowl, preposition: into}
  - text: Pick up the black bottle to pour into the cup.
    facts:
      - {primitive: pick, verb: pick up, object: black-bottle}
      - {primitive: tilt, verb: pour, object: black-bottle, target: cup, preposition: into}
  # --- one act is one fact ---------------------------------------------------------------------
  - text: Twist open the blue bottle.
    facts: [{primitive: rotate, verb: twist open, object: blue-bottle}]
  - text: Put the apple in the bowl, in the bowl.
    facts: [{primitive: place, verb: put, object: apple, target: bowl, preposition: in}]
  - text: Pick up the banana, and put it down on the plate.
    facts:
      - {primitive: pick, verb: pick up, object: banana}
      - {primitive: place, verb: put down, object: banana, target: plate, preposition: "on"}
