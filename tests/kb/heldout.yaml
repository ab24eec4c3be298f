# Held-out sentences for fact extraction: written for this test, not taken from domains/corpus/.
# Each entry: the sentence and exactly the facts it must yield, in order. Omitted keys mean:
# target null, preposition null, attributes []. `facts: []` means the sentence must yield none.
# Conventions: verb = the lexicon entry (phrasal when the particle is there); target = destination
# (place/push/tilt) only; where a thing comes from (pick: from / off / out of) is its source (until
# issue 10 it was a pick's target: those entries were rewritten, nothing else); rotate has no target;
# attributes = the object's adjectives that are not part of its class name.
version: 1
sentences:
  # --- bare imperatives, which the small model often misparses ---------------------------------
  - text: Grab banana.
    facts: [{primitive: pick, verb: grab, object: banana}]
  - text: Grab apple
    facts: [{primitive: pick, verb: grab, object: apple}]
  - text: Grasp pear.
    facts: [{primitive: pick, verb: grasp, object: pear}]
  - text: Unscrew the cap of the black bottle.
    facts: [{primitive: rotate, verb: unscrew, object: black-bottle}]
  - text: Unscrew blue bottle.
    facts: [{primitive: rotate, verb: unscrew, object: blue-bottle}]
  - text: Place toy train in plastic box.
    facts: [{primitive: place, verb: place, object: toy-train, target: plastic-box, preposition: in}]
  - text: Tip the blue bottle over the paper box.
    facts: [{primitive: tilt, verb: tip, object: blue-bottle, target: paper-box, preposition: over}]
  - text: Shove croissant.
    facts: [{primitive: push, verb: shove, object: croissant}]
  - text: Twist the lid of the blue bottle.
    facts: [{primitive: rotate, verb: twist, object: blue-bottle}]
  - text: Lift carrot.
    facts: [{primitive: pick, verb: lift, object: carrot}]
  - text: Seize the cake.
    facts: [{primitive: pick, verb: seize, object: cake}]
  - text: Nudge the apple.
    facts: [{primitive: push, verb: nudge, object: apple}]
  - text: Drop grapes into bowl.
    facts: [{primitive: place, verb: drop, object: grape, target: bowl, preposition: into}]
  - text: Pour blue bottle into cup.
    facts: [{primitive: tilt, verb: pour, object: blue-bottle, target: cup, preposition: into}]
  - text: Rotate black bottle.
    facts: [{primitive: rotate, verb: rotate, object: black-bottle}]
  - text: Deliver corn to me.
    facts: [{primitive: place, verb: deliver, object: corn, target: human-hand, preposition: to}]
  - text: Unscrew the black bottle's cap.
    facts: [{primitive: rotate, verb: unscrew, object: black-bottle}]
  - text: Grab the ginger root.
    facts: [{primitive: pick, verb: grab, object: ginger}]
  - text: Slide carambola to the left.
    facts: [{primitive: push, verb: slide, object: carambola}]
  - text: Empty the black bottle into the bowl.
    facts: [{primitive: tilt, verb: empty, object: black-bottle, target: bowl, preposition: into}]
  # --- plain imperatives ----------------------------------------------------------------------
  - text: Pick up the apple.
    facts: [{primitive: pick, verb: pick up, object: apple}]
  - text: Pick the banana up.
    facts: [{primitive: pick, verb: pick up, object: banana}]
  - text: Take the croissant.
    facts: [{primitive: pick, verb: take, object: croissant}]
  - text: Get the orange.
    facts: [{primitive: pick, verb: get, object: orange}]
  - text: Fetch a lemon.
    facts: [{primitive: pick, verb: fetch, object: lemon}]
  - text: Hold the cup.
    facts: [{primitive: pick, verb: hold, object: cup}]
  - text: Snatch the cupcake.
    facts: [{primitive: pick, verb: snatch, object: cake}]
  - text: Collect the potatoes.
    facts: [{primitive: pick, verb: collect, object: potato}]
  - text: Retrieve the sponge from the tray.
    facts: [{primitive: pick, verb: retrieve, object: sponge, source: tray, preposition: from}]
  - text: Lift the tomato off the plate.
    facts: [{primitive: pick, verb: lift, object: tomato, source: plate, preposition: "off"}]
  - text: Take the carrot out of the basket.
    facts: [{primitive: pick, verb: take, object: carrot, source: basket, preposition: out of}]
  - text: Pick up the spoon from the table.
    facts: [{primitive: pick, verb: pick up, object: spoon, source: table, preposition: from}]
  - text: Put the apple on the plate.
    facts: [{primitive: place, verb: put, object: apple, target: plate, preposition: "on"}]
  - text: Put the pear into the bowl.
    facts: [{primitive: place, verb: put, object: pear, target: bowl, preposition: into}]
  - text: Place the banana in the plastic box.
    facts: [{primitive: place, verb: place, object: banana, target: plastic-box, preposition: in}]
  - text: Set the mug on the tray.
    facts: [{primitive: place, verb: set, object: cup, target: tray, preposition: "on"}]
  - text: Lay the cucumber on the table.
    facts: [{primitive: place, verb: lay, object: cucumber, target: table, preposition: "on"}]
  - text: Put down the cake.
    facts: [{primitive: place, verb: put down, object: cake}]
  - text: Put the bread down on the tray.
    facts: [{primitive: place, verb: put down, object: bread, target: tray, preposition: "on"}]
  - text: Set down the blue bottle next to the bowl.
    facts: [{primitive: place, verb: set down, object: blue-bottle, target: bowl, preposition: next to}]
  - text: Insert the spoon into the cup.
    facts: [{primitive: place, verb: insert, object: spoon, target: cup, preposition: into}]
  - text: Store the grapes in the basket.
    facts: [{primitive: place, verb: store, object: grape, target: basket, preposition: in}]
  - text: Stack the red block on the green block.
    facts: [{primitive: place, verb: stack, object: red-block, target: green-block, preposition: "on"}]
  - text: Move the apple to the plate.
    facts: [{primitive: place, verb: move, object: apple, target: plate, preposition: to}]
  - text: Carry the bowl to the table.
    facts: [{primitive: place, verb: carry, object: bowl, target: table, preposition: to}]
  - text: Bring the paper box to the person.
    facts: [{primitive: place, verb: bring, object: paper-box, target: human-hand, preposition: to}]
  - text: Transfer the lemon into the cup.
    facts: [{primitive: place, verb: transfer, object: lemon, target: cup, preposition: into}]
  - text: Return the toy train to the tray.
    facts: [{primitive: place, verb: return, object: toy-train, target: tray, preposition: to}]
  - text: Put the corn on top of the plate.
    facts: [{primitive: place, verb: put, object: corn, target: plate, preposition: on top of}]
  - text: Place the cup in front of the bowl.
    facts: [{primitive: place, verb: place, object: cup, target: bowl, preposition: in front of}]
  - text: Drop the sponge onto the tray.
    facts: [{primitive: place, verb: drop, object: sponge, target: tray, preposition: onto}]
  # --- give / hand / deliver ------------------------------------------------------------------
  - text: Give the grape to the person.
    facts: [{primitive: place, verb: give, object: grape, target: human-hand, preposition: to}]
  - text: Hand me the grapes.
    facts: [{primitive: place, verb: hand, object: grape, target: human-hand}]
  - text: Give me the cake.
    facts: [{primitive: place, verb: give, object: cake, target: human-hand}]
  - text: Hand the banana to the user.
    facts: [{primitive: place, verb: hand, object: banana, target: human-hand, preposition: to}]
  - text: Pass the lemon to me.
    facts: [{primitive: place, verb: pass, object: lemon, target: human-hand, preposition: to}]
  - text: Deliver the plastic box to the operator.
    facts: [{primitive: place, verb: deliver, object: plastic-box, target: human-hand, preposition: to}]
  - text: Hand over the croissant.
    facts: [{primitive: place, verb: hand over, object: croissant}]
  - text: Hand the apple over to the human.
    facts: [{primitive: place, verb: hand over, object: apple, target: human-hand, preposition: to}]
  - text: Offer the orange to the person.
    facts: [{primitive: place, verb: offer, object: orange, target: human-hand, preposition: to}]
  - text: Take the cup to the person.
    facts: [{primitive: place, verb: take, object: cup, target: human-hand, preposition: to}]
  - text: Put the pear in my hand.
    facts: [{primitive: place, verb: put, object: pear, target: human-hand, preposition: in}]
  - text: Give the person the paper box.
    facts: [{primitive: place, verb: give, object: paper-box, target: human-hand}]
  # --- push -----------------------------------------------------------------------------------
  - text: Push the croissant across the table.
    facts: [{primitive: push, verb: push, object: croissant, target: table, preposition: across}]
  - text: Push the carrot away.
    facts: [{primitive: push, verb: push away, object: carrot}]
  - text: Shove the paper box aside.
    facts: [{primitive: push, verb: shove, object: paper-box}]
  - text: Slide the plate towards the bowl.
    facts: [{primitive: push, verb: slide, object: plate, target: bowl, preposition: towards}]
  - text: Push the toy train to the edge of the table.
    facts: [{primitive: push, verb: push, object: toy-train, target: table, preposition: to}]
  - text: Drag the tray along the table.
    facts: [{primitive: push, verb: drag, object: tray, target: table, preposition: along}]
  - text: Roll the orange across the tabletop.
    facts: [{primitive: push, verb: roll, object: orange, target: table, preposition: across}]
  - text: Sweep the grapes into the basket.
    facts: [{primitive: push, verb: sweep, object: grape, target: basket, preposition: into}]
  - text: Push the green block against the red block.
    facts: [{primitive: push, verb: push, object: green-block, target: red-block, preposition: against}]
  - text: Move the potato away.
    facts: [{primitive: push, verb: move away, object: potato}]
  # --- tilt / pour ----------------------------------------------------------------------------
  - text: Pour the blue bottle into the paper box.
    facts: [{primitive: tilt, verb: pour, object: blue-bottle, target: paper-box, preposition: into}]
  - text: Pour the water from the black bottle into the bowl.
    facts: [{primitive: tilt, verb: pour, object: black-bottle, target: bowl, preposition: into}]
  - text: Pour water from the blue bottle into the cup.
    facts: [{primitive: tilt, verb: pour, object: blue-bottle, target: cup, preposition: into}]
  - text: Tilt the cup over the plate.
    facts: [{primitive: tilt, verb: tilt, object: cup, target: plate, preposition: over}]
  - text: Tip the can into the bowl.
    facts: [{primitive: tilt, verb: tip, object: can, target: bowl, preposition: into}]
  - text: Tip over the black bottle.
    facts: [{primitive: tilt, verb: tip over, object: black-bottle}]
  - text: Empty the cup into the basket.
    facts: [{primitive: tilt, verb: empty, object: cup, target: basket, preposition: into}]
  - text: Pour the contents of the blue bottle into the plastic box.
    facts: [{primitive: tilt, verb: pour, object: blue-bottle, target: plastic-box, preposition: into}]
  - text: Decant the black bottle into the cup.
    facts: [{primitive: tilt, verb: decant, object: black-bottle, target: cup, preposition: into}]
  - text: Pour out the blue bottle.
    facts: [{primitive: tilt, verb: pour out, object: blue-bottle}]
  - text: Tilt the bottle.
    facts: [{primitive: tilt, verb: tilt, object: bottle}]
  # --- rotate ---------------------------------------------------------------------------------
  - text: Open the blue bottle.
    facts: [{primitive: rotate, verb: open, object: blue-bottle}]
  - text: Twist the cap off the black bottle.
    facts: [{primitive: rotate, verb: twist, object: black-bottle}]
  - text: Twist off the cap of the blue bottle.
    facts: [{primitive: rotate, verb: twist off, object: blue-bottle}]
  - text: Turn the cap of the bottle.
    facts: [{primitive: rotate, verb: turn, object: bottle}]
  - text: Rotate the bottle cap.
    facts: [{primitive: rotate, verb: rotate, object: bottle}]
  - text: Screw the lid back onto the black bottle.
    facts: [{primitive: rotate, verb: screw, object: black-bottle}]
  - text: Loosen the cap on the blue bottle.
    facts: [{primitive: rotate, verb: loosen, object: blue-bottle}]
  - text: Close the black bottle.
    facts: [{primitive: rotate, verb: close, object: black-bottle}]
  - text: Spin the toy train.
    facts: [{primitive: rotate, verb: spin, object: toy-train}]
  - text: Rotate the plate.
    facts: [{primitive: rotate, verb: rotate, object: plate}]
  # --- two clauses, pronouns ------------------------------------------------------------------
  - text: Pick up the pear and put it in the bowl.
    facts:
      - {primitive: pick, verb: pick up, object: pear}
      - {primitive: place, verb: put, object: pear, target: bowl, preposition: in}
  - text: Grab the banana and drop it into the plastic box.
    facts:
      - {primitive: pick, verb: grab, object: banana}
      - {primitive: place, verb: drop, object: banana, target: plastic-box, preposition: into}
  - text: Take the apple from the bowl and place it on the plate.
    facts:
      - {primitive: pick, verb: take, object: apple, source: bowl, preposition: from}
      - {primitive: place, verb: place, object: apple, target: plate, preposition: "on"}
  - text: Lift the blue bottle, pour it into the paper box, then put it down.
    facts:
      - {primitive: pick, verb: lift, object: blue-bottle}
      - {primitive: tilt, verb: pour, object: blue-bottle, target: paper-box, preposition: into}
      - {primitive: place, verb: put down, object: blue-bottle}
  - text: Pick up the grapes and give them to me.
    facts:
      - {primitive: pick, verb: pick up, object: grape}
      - {primitive: place, verb: give, object: grape, target: human-hand, preposition: to}
  - text: After grabbing the corn, place it in the basket.
    facts:
      - {primitive: pick, verb: grab, object: corn}
      - {primitive: place, verb: place, object: corn, target: basket, preposition: in}
  - text: First unscrew the blue bottle, then pour it into the cup.
    facts:
      - {primitive: rotate, verb: unscrew, object: blue-bottle}
      - {primitive: tilt, verb: pour, object: blue-bottle, target: cup, preposition: into}
  - text: Pick up and place the banana in the box.
    facts:
      - {primitive: pick, verb: pick up, object: banana}
      - {primitive: place, verb: place, object: banana, target: box, preposition: in}
  - text: Grab the cake; then set it on the plate.
    facts:
      - {primitive: pick, verb: grab, object: cake}
      - {primitive: place, verb: set, object: cake, target: plate, preposition: "on"}
  - text: Pick the carrot up. Put it in the bowl.
    facts:
      - {primitive: pick, verb: pick up, object: carrot}
      - {primitive: place, verb: put, object: carrot, target: bowl, preposition: in}
  - text: Take the paper box and hand it to the person.
    facts:
      - {primitive: pick, verb: take, object: paper-box}
      - {primitive: place, verb: hand, object: paper-box, target: human-hand, preposition: to}
  # --- plurals, adjectives, compounds, lists --------------------------------------------------
  - text: Put the apples and the pears into the basket.
    facts:
      - {primitive: place, verb: put, object: apple, target: basket, preposition: into}
      - {primitive: place, verb: put, object: pear, target: basket, preposition: into}
  - text: Pick up the white plate.
    facts: [{primitive: pick, verb: pick up, object: plate, attributes: [white]}]
  - text: Grab the small plastic box.
    facts: [{primitive: pick, verb: grab, object: plastic-box, attributes: [small]}]
  - text: Take the big red apple.
    facts: [{primitive: pick, verb: take, object: apple, attributes: [big, red]}]
  - text: Put the ripe banana on the plate.
    facts: [{primitive: place, verb: put, object: banana, target: plate, preposition: "on", attributes: [ripe]}]
  - text: Place the yellow bananas into the paper box.
    facts: [{primitive: place, verb: place, object: banana, target: paper-box, preposition: into, attributes: [yellow]}]
  - text: Pick up the fresh croissants.
    facts: [{primitive: pick, verb: pick up, object: croissant, attributes: [fresh]}]
  - text: Lift the heavy cardboard box.
    facts: [{primitive: pick, verb: lift, object: paper-box, attributes: [heavy]}]
  - text: Grab the star fruit.
    facts: [{primitive: pick, verb: grab, object: carambola}]
  - text: Take a slice of cake.
    facts: [{primitive: pick, verb: take, object: cake}]
  - text: Pick up a bunch of grapes.
    facts: [{primitive: pick, verb: pick up, object: grape}]
  - text: Take a piece of bread from the basket.
    facts: [{primitive: pick, verb: take, object: bread, source: basket, preposition: from}]
  - text: Put the blue-bottle in the paper-box.
    facts: [{primitive: place, verb: put, object: blue-bottle, target: paper-box, preposition: in}]
  - text: Grab the toy-train.
    facts: [{primitive: pick, verb: grab, object: toy-train}]
  - text: Put the fruit in the bowl.
    facts: [{primitive: place, verb: put, object: fruit, target: bowl, preposition: in}]
  - text: Pick up the bottle.
    facts: [{primitive: pick, verb: pick up, object: bottle}]
  - text: Put the vegetables into the container.
    facts: [{primitive: place, verb: put, object: vegetable, target: container, preposition: into}]
  - text: Grab the ear of corn.
    facts: [{primitive: pick, verb: grab, object: corn}]
  - text: Put the tangerine in the basket.
    facts: [{primitive: place, verb: put, object: orange, target: basket, preposition: in}]
  - text: Place the green cube on the red cube.
    facts: [{primitive: place, verb: place, object: green-block, target: red-block, preposition: "on"}]
  # --- passives and descriptions --------------------------------------------------------------
  - text: The banana was placed into the plastic box.
    facts: [{primitive: place, verb: place, object: banana, target: plastic-box, preposition: into}]
  - text: The grape is handed to the person.
    facts: [{primitive: place, verb: hand, object: grape, target: human-hand, preposition: to}]
  - text: The apple was picked up by the robot.
    facts: [{primitive: pick, verb: pick up, object: apple}]
  - text: The blue bottle is tilted over the paper box.
    facts: [{primitive: tilt, verb: tilt, object: blue-bottle, target: paper-box, preposition: over}]
  - text: The cap of the black bottle was unscrewed.
    facts: [{primitive: rotate, verb: unscrew, object: black-bottle}]
  - text: The croissant gets pushed across the table.
    facts: [{primitive: push, verb: push, object: croissant, target: table, preposition: across}]
  - text: She picks up the lemon.
    facts: [{primitive: pick, verb: pick up, object: lemon}]
  - text: The person grabbed the carrot.
    facts: [{primitive: pick, verb: grab, object: carrot}]
  - text: He poured the blue bottle into the cup.
    facts: [{primitive: tilt, verb: pour, object: blue-bottle, target: cup, preposition: into}]
  - text: The woman put the grapes on the plate.
    facts: [{primitive: place, verb: put, object: grape, target: plate, preposition: "on"}]
  - text: Someone pushed the toy train away.
    facts: [{primitive: push, verb: push away, object: toy-train}]
  - text: The man is opening the blue bottle.
    facts: [{primitive: rotate, verb: open, object: blue-bottle}]
  - text: I usually put the bread in the basket.
    facts: [{primitive: place, verb: put, object: bread, target: basket, preposition: in}]
  - text: People often drop apples into bowls.
    facts: [{primitive: place, verb: drop, object: apple, target: bowl, preposition: into}]
  # --- politeness, questions, adverbs, punctuation and case -------------------------------------
  - text: Please pick up the banana.
    facts: [{primitive: pick, verb: pick up, object: banana}]
  - text: Could you put the cup on the tray?
    facts: [{primitive: place, verb: put, object: cup, target: tray, preposition: "on"}]
  - text: Can you hand me the apple, please?
    facts: [{primitive: place, verb: hand, object: apple, target: human-hand}]
  - text: Would you mind pouring the black bottle into the bowl?
    facts: [{primitive: tilt, verb: pour, object: black-bottle, target: bowl, preposition: into}]
  - text: Now carefully grab the pear!
    facts: [{primitive: pick, verb: grab, object: pear}]
  - text: GRAB THE BANANA.
    facts: [{primitive: pick, verb: grab, object: banana}]
  - text: put the apple in the bowl
    facts: [{primitive: place, verb: put, object: apple, target: bowl, preposition: in}]
  - text: "  Slowly, tilt the blue bottle over the paper box...  "
    facts: [{primitive: tilt, verb: tilt, object: blue-bottle, target: paper-box, preposition: over}]
  - text: I want you to put the carrot in the basket.
    facts: [{primitive: place, verb: put, object: carrot, target: basket, preposition: in}]
  - text: Gently place the cake on the plate.
    facts: [{primitive: place, verb: place, object: cake, target: plate, preposition: "on"}]
  - text: Please give the cupcake to the person.
    facts: [{primitive: place, verb: give, object: cake, target: human-hand, preposition: to}]
  - text: You should push the sponge aside.
    facts: [{primitive: push, verb: push aside, object: sponge}]
  - text: Next, rotate the cap of the blue bottle.
    facts: [{primitive: rotate, verb: rotate, object: blue-bottle}]
  # --- no fact --------------------------------------------------------------------------------
  - text: The banana is yellow.
    facts: []
  - text: The sky is blue today.
    facts: []
  - text: ""
    facts: []
  - text: asdf qwer zxcv
    facts: []
  - text: Le chat mange la souris.
    facts: []
  - text: Der Apfel liegt auf dem Teller.
    facts: []
  - text: "!!! ??? ..."
    facts: []
  - text: Don't put the apple in the bowl.
    facts: []
  - text: Never tilt the paper box.
    facts: []
  - text: Pick up the knife.
    facts: []
  - text: Eat the apple.
    facts: []
  - text: I like bananas and grapes.
    facts: []
  - text: The bowl is on the table.
    facts: []
  - text: 12345 67890
    facts: []
  - text: Wash the cup.
    facts: []
  # --- batch 2: written after the extractor was tuned on the sentences above; scored as is ----
  - text: Scoop up the grapes from the plate.
    facts: [{primitive: pick, verb: scoop up, object: grape, source: plate, preposition: from}]
  - text: Kindly pass me the lemon.
    facts: [{primitive: place, verb: pass, object: lemon, target: human-hand}]
  - text: Grip the handle of the cup.
    facts: [{primitive: pick, verb: grip, object: cup}]
  - text: Slide the tray over to the basket.
    facts: [{primitive: push, verb: slide over, object: tray, target: basket, preposition: to}]
  - text: Tip out the cup over the bowl.
    facts: [{primitive: tilt, verb: tip out, object: cup, target: bowl, preposition: over}]
  - text: Twist open the blue bottle.
    facts: [{primitive: rotate, verb: twist open, object: blue-bottle}]
  - text: Pick corn.
    facts: [{primitive: pick, verb: pick, object: corn}]
  - text: Set the carambola beside the plate.
    facts: [{primitive: place, verb: set, object: carambola, target: plate, preposition: beside}]
  - text: Put the potatoes back in the basket.
    facts: [{primitive: place, verb: put back, object: potato, target: basket, preposition: in}]
  - text: The toy train was pushed along the table.
    facts: [{primitive: push, verb: push, object: toy-train, target: table, preposition: along}]
  - text: The orange is being picked up.
    facts: [{primitive: pick, verb: pick up, object: orange}]
  - text: Grab the black bottle and unscrew its cap.
    facts:
      - {primitive: pick, verb: grab, object: black-bottle}
      - {primitive: rotate, verb: unscrew, object: black-bottle}
  - text: Take the pear out of the bowl and hand it to me.
    facts:
      - {primitive: pick, verb: take, object: pear, source: bowl, preposition: out of}
      - {primitive: place, verb: hand, object: pear, target: human-hand, preposition: to}
  - text: Pour the blue bottle into the bowl and then set it on the table.
    facts:
      - {primitive: tilt, verb: pour, object: blue-bottle, target: bowl, preposition: into}
      - {primitive: place, verb: set, object: blue-bottle, target: table, preposition: "on"}
  - text: Lift the lid off the plastic box.
    facts: [{primitive: pick, verb: lift, source: plastic-box, preposition: "off"}]
  - text: Push the bowl toward me.
    facts: [{primitive: push, verb: push, object: bowl, target: human-hand, preposition: toward}]
  - text: Grab the tiny green cube.
    facts: [{primitive: pick, verb: grab, object: green-block, attributes: [tiny]}]
  - text: Put both bananas on the tray.
    facts: [{primitive: place, verb: put, object: banana, target: tray, preposition: "on"}]
  - text: Hand the person a croissant.
    facts: [{primitive: place, verb: hand, object: croissant, target: human-hand}]
  - text: Please, empty the cup into the plastic box.
    facts: [{primitive: tilt, verb: empty, object: cup, target: plastic-box, preposition: into}]
  - text: Carry the basket to the table.
    facts: [{primitive: place, verb: carry, object: basket, target: table, preposition: to}]
  - text: Nudge the red block towards the green block.
    facts: [{primitive: push, verb: nudge, object: red-block, target: green-block, preposition: towards}]
  - text: Unscrew the lid.
    facts: []
  - text: Rotate the blue bottle's cap.
    facts: [{primitive: rotate, verb: rotate, object: blue-bottle}]
  - text: Grasp the mug by its handle.
    facts: [{primitive: pick, verb: grasp, object: cup}]
  - text: Place the lemons and the oranges in the bowl.
    facts:
      - {primitive: place, verb: place, object: lemon, target: bowl, preposition: in}
      - {primitive: place, verb: place, object: orange, target: bowl, preposition: in}
  - text: Deliver the tomato.
    facts: [{primitive: place, verb: deliver, object: tomato}]
  - text: Move the cup next to the plate.
    facts: [{primitive: place, verb: move, object: cup, target: plate, preposition: next to}]
  - text: She tipped the black bottle over the cup.
    facts: [{primitive: tilt, verb: tip, object: black-bottle, target: cup, preposition: over}]
  - text: We loaded the apples into the basket.
    facts: [{primitive: place, verb: load, object: apple, target: basket, preposition: into}]
  - text: Push away the paper box.
    facts: [{primitive: push, verb: push away, object: paper-box}]
  - text: Fetch the sponge and put it on the tray.
    facts:
      - {primitive: pick, verb: fetch, object: sponge}
      - {primitive: place, verb: put, object: sponge, target: tray, preposition: "on"}
  - text: Pick up the cucumber, please.
    facts: [{primitive: pick, verb: pick up, object: cucumber}]
  - text: Could you pour the black bottle into the paper box?
    facts: [{primitive: tilt, verb: pour, object: black-bottle, target: paper-box, preposition: into}]
  - text: Put the spoon into the mug.
    facts: [{primitive: place, verb: put, object: spoon, target: cup, preposition: into}]
  - text: Grab the muffin off the tray.
    facts: [{primitive: pick, verb: grab, object: cake, source: tray, preposition: "off"}]
  - text: Shove the can to the side of the table.
    facts: [{primitive: push, verb: shove, object: can, target: table, preposition: to}]
  - text: The bread roll goes into the basket.
    facts: []
  - text: Drop the corn cob on the plate.
    facts: [{primitive: place, verb: drop, object: corn, target: plate, preposition: "on"}]
  - text: Stow the spoon in the basket.
    facts: [{primitive: place, verb: stow, object: spoon, target: basket, preposition: in}]
  - text: Unscrew the black bottle and pour it into the cup.
    facts:
      - {primitive: rotate, verb: unscrew, object: black-bottle}
      - {primitive: tilt, verb: pour, object: black-bottle, target: cup, preposition: into}
  - text: Spin the plate around.
    facts: [{primitive: rotate, verb: spin, object: plate}]
  - text: Remove the apple from the basket.
    facts: [{primitive: pick, verb: remove, object: apple, source: basket, preposition: from}]
  - text: Gather the grapes.
    facts: [{primitive: pick, verb: gather, object: grape}]
  - text: Give the bowl to me, please.
    facts: [{primitive: place, verb: give, object: bowl, target: human-hand, preposition: to}]
  - text: Lay down the cucumber.
    facts: [{primitive: place, verb: lay down, object: cucumber}]
  - text: Tilt the can.
    facts: [{primitive: tilt, verb: tilt, object: can}]
  - text: Put the ginger into the cup.
    facts: [{primitive: place, verb: put, object: ginger, target: cup, preposition: into}]
  - text: The cake was given to the person.
    facts: [{primitive: place, verb: give, object: cake, target: human-hand, preposition: to}]
  - text: Don't grab the plate.
    facts: []
  # --- batch 3: written last, scored once as is; kept to guard what it measured ------------------
  - text: Go ahead and grab the lemon.
    facts: [{primitive: pick, verb: grab, object: lemon}]
  - text: Lift up the cake.
    facts: [{primitive: pick, verb: lift up, object: cake}]
  - text: Pluck a grape from the bunch.
    facts: [{primitive: pick, verb: pluck, object: grape}]
  - text: Put the green block into the basket, please.
    facts: [{primitive: place, verb: put, object: green-block, target: basket, preposition: into}]
  - text: Then place the sponge onto the plate.
    facts: [{primitive: place, verb: place, object: sponge, target: plate, preposition: onto}]
  - text: Set the tray down on the table.
    facts: [{primitive: place, verb: set down, object: tray, target: table, preposition: "on"}]
  - text: Bring me the mango.
    facts: [{primitive: place, verb: bring, object: mango, target: human-hand}]
  - text: Give the toy train to the child's hand.
    facts: [{primitive: place, verb: give, object: toy-train, target: human-hand, preposition: to}]
  - text: Pour some water from the black bottle onto the plate.
    facts: [{primitive: tilt, verb: pour, object: black-bottle, target: plate, preposition: onto}]
  - text: Tilt the blue bottle into the bowl.
    facts: [{primitive: tilt, verb: tilt, object: blue-bottle, target: bowl, preposition: into}]
  - text: Unscrew the bottle.
    facts: [{primitive: rotate, verb: unscrew, object: bottle}]
  - text: Turn the blue bottle's lid.
    facts: [{primitive: rotate, verb: turn, object: blue-bottle}]
  - text: Push the mango towards the bowl.
    facts: [{primitive: push, verb: push, object: mango, target: bowl, preposition: towards}]
  - text: Slide the sponge across the tray.
    facts: [{primitive: push, verb: slide, object: sponge, target: tray, preposition: across}]
  - text: Shove the cucumber to the side.
    facts: [{primitive: push, verb: shove, object: cucumber}]
  - text: The lemon was dropped into the cup.
    facts: [{primitive: place, verb: drop, object: lemon, target: cup, preposition: into}]
  - text: The bowl was pushed across the table by the man.
    facts: [{primitive: push, verb: push, object: bowl, target: table, preposition: across}]
  - text: After that, he picked up the carrot and put it into the basket.
    facts:
      - {primitive: pick, verb: pick up, object: carrot}
      - {primitive: place, verb: put, object: carrot, target: basket, preposition: into}
  - text: Grab the cup, fill the bowl from it, and set it down.
    facts:
      - {primitive: pick, verb: grab, object: cup}
      - {primitive: place, verb: set down, object: cup}
  - text: Pick up a red block and stack it on the green block.
    facts:
      - {primitive: pick, verb: pick up, object: red-block}
      - {primitive: place, verb: stack, object: red-block, target: green-block, preposition: "on"}
  - text: Pick the tomatoes.
    facts: [{primitive: pick, verb: pick, object: tomato}]
  - text: Place three apples in the basket.
    facts: [{primitive: place, verb: place, object: apple, target: basket, preposition: in}]
  - text: Put the dark bottle on the tray.
    facts: [{primitive: place, verb: put, object: black-bottle, target: tray, preposition: "on"}]
  - text: Take the soda can.
    facts: [{primitive: pick, verb: take, object: can}]
  - text: Grab the big cardboard boxes.
    facts: [{primitive: pick, verb: grab, object: paper-box, attributes: [big]}]
  - text: Drop the bun into the basket!
    facts: [{primitive: place, verb: drop, object: bread, target: basket, preposition: into}]
  - text: pour the blue bottle in the cup
    facts: [{primitive: tilt, verb: pour, object: blue-bottle, target: cup, preposition: in}]
  - text: "Instruction: grasp the pear."
    facts: [{primitive: pick, verb: grasp, object: pear}]
  - text: Would you hand the grapes to the operator?
    facts: [{primitive: place, verb: hand, object: grape, target: human-hand, preposition: to}]
  - text: The robot should never push the bowl.
    facts: []
  - text: Look at the apple.
    facts: []
  - text: Cut the bread.
    facts: []
  - text: The blue bottle is full.
    facts: []
  - text: Put it there.
    facts: []
  - text: Move the plate to the left of the bowl.
    facts: [{primitive: place, verb: move, object: plate, target: bowl, preposition: to}]
  - text: Hand me a spoon, then give me the cup.
    facts:
      - {primitive: place, verb: hand, object: spoon, target: human-hand}
      - {primitive: place, verb: give, object: cup, target: human-hand}
  - text: Rotate the can.
    facts: [{primitive: rotate, verb: rotate, object: can}]
  - text: Empty the mug into the sink.
    facts: [{primitive: tilt, verb: empty, object: cup}]
  - text: Retrieve the orange out of the basket.
    facts: [{primitive: pick, verb: retrieve, object: orange, source: basket, preposition: out of}]
  - text: Please deliver the cake onto the plate.
    facts: [{primitive: place, verb: deliver, object: cake, target: plate, preposition: onto}]
  # --- misparses found by the corpus writer (particles, double objects, "can", paths, shares) ----
  - text: Hand over the grapes.
    facts: [{primitive: place, verb: hand over, object: grape}]
  - text: Hand over the sponge, please.
    facts: [{primitive: place, verb: hand over, object: sponge}]
  - text: Hand the person the bunch of grapes.
    facts: [{primitive: place, verb: hand, object: grape, target: human-hand}]
  - text: Hand somebody the grapes.
    facts: [{primitive: place, verb: hand, object: grape, target: human-hand}]
  - text: Hand the operator the slice of cake.
    facts: [{primitive: place, verb: hand, object: cake, target: human-hand}]
  - text: Hand someone the red block.
    facts: [{primitive: place, verb: hand, object: red-block, target: human-hand}]
  - text: Pass the user the mug.
    facts: [{primitive: place, verb: pass, object: cup, target: human-hand}]
  - text: Hand me the croissant.
    facts: [{primitive: place, verb: hand, object: croissant, target: human-hand}]
  - text: Hand me that croissant.
    facts: [{primitive: place, verb: hand, object: croissant, target: human-hand}]
  - text: Give me this lemon.
    facts: [{primitive: place, verb: give, object: lemon, target: human-hand}]
  - text: Offer me those grapes.
    facts: [{primitive: place, verb: offer, object: grape, target: human-hand}]
  - text: Grab the soda can.
    facts: [{primitive: pick, verb: grab, object: can}]
  - text: Grab the tin can
    facts: [{primitive: pick, verb: grab, object: can}]
  - text: Tilt the can over the bowl.
    facts: [{primitive: tilt, verb: tilt, object: can, target: bowl, preposition: over}]
  - text: Tip the can into the cup.
    facts: [{primitive: tilt, verb: tip, object: can, target: cup, preposition: into}]
  - text: Move the blue bottle back to the table.
    facts: [{primitive: place, verb: move, object: blue-bottle, target: table, preposition: to}]
  - text: Put the toy train back into the box.
    facts: [{primitive: place, verb: put back, object: toy-train, target: box, preposition: into}]
  - text: Set the mango back on the plate.
    facts: [{primitive: place, verb: set, object: mango, target: plate, preposition: "on"}]
  - text: Push the toy train across the table.
    facts: [{primitive: push, verb: push, object: toy-train, target: table, preposition: across}]
  - text: Put the toy locomotive into the plastic box.
    facts: [{primitive: place, verb: put, object: toy-train, target: plastic-box, preposition: into}]
  - text: Pick up the toy locomotive and put it in the box.
    facts: [{primitive: pick, verb: pick up, object: toy-train},
            {primitive: place, verb: put, object: toy-train, target: box, preposition: in}]
  - text: Grab the black bottle and unscrew its cap.
    facts: [{primitive: pick, verb: grab, object: black-bottle}, {primitive: rotate, verb: unscrew, object: black-bottle}]
  - text: Take the blue bottle and loosen its lid.
    facts: [{primitive: pick, verb: take, object: blue-bottle}, {primitive: rotate, verb: loosen, object: blue-bottle}]
  - text: Unscrew the bottle.
    facts: [{primitive: rotate, verb: unscrew, object: bottle}]
  - text: Unscrew the heavy black bottle.
    facts: [{primitive: rotate, verb: unscrew, object: black-bottle, attributes: [heavy]}]
  - text: Pick up one of the bananas.
    facts: [{primitive: pick, verb: pick up, object: banana}]
  - text: Pick up half of the grapes.
    facts: [{primitive: pick, verb: pick up, object: grape}]
  - text: Take all of the apples.
    facts: [{primitive: pick, verb: take, object: apple}]
  - text: Grab some of the lemons.
    facts: [{primitive: pick, verb: grab, object: lemon}]
  - text: Put both of the pears in the bowl.
    facts: [{primitive: place, verb: put, object: pear, target: bowl, preposition: in}]
  - text: Lay down the carrot.
    facts: [{primitive: place, verb: lay down, object: carrot}]
  - text: Lay down the croissant on the tray.
    facts: [{primitive: place, verb: lay down, object: croissant, target: tray, preposition: "on"}]
  - text: Hand the plastic box across the table to the person.
    facts: [{primitive: place, verb: hand, object: plastic-box, target: human-hand, preposition: to}]
  - text: Pass the sponge along the table to me.
    facts: [{primitive: place, verb: pass, object: sponge, target: human-hand, preposition: to}]
  - text: The toy train was pushed across the table to the plastic box.
    facts: [{primitive: push, verb: push, object: toy-train, target: plastic-box, preposition: to}]
  - text: The carambola was taken off the plate.
    facts: [{primitive: pick, verb: take, object: carambola, source: plate, preposition: "off"}]
  - text: The lemon was taken off the tray by the woman.
    facts: [{primitive: pick, verb: take, object: lemon, source: tray, preposition: "off"}]
  - text: The pear was lifted off the tray.
    facts: [{primitive: pick, verb: lift, object: pear, source: tray, preposition: "off"}]
  - text: The mango was taken off the tray.
    facts: [{primitive: pick, verb: take, object: mango, source: tray, preposition: "off"}]
  - text: Hand me the soda can.
    facts: [{primitive: place, verb: hand, object: can, target: human-hand}]
