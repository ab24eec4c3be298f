# The object catalog: every class mimic can recognise, reason about and spawn in simulation.
#
# A class:
#   aliases     other names a sentence may use (plurals, spaced forms, synonyms); matched case-insensitively
#   categories  generic nouns it belongs to ("the bottle" means any bottle); see `categories` below
#   graspable   the gripper (OnRobot RG2, 0-110 mm stroke) can pick it up
#   container   things can be placed or poured into / onto it
#   pourable    it holds content that can be poured out (it has a cap that turns)
#   shape       box | open-box | cylinder | sphere | capsule | ellipsoid | bottle | plate | bowl | zone
#   size        [x, y, z] outer extents in metres; x is the long axis (PCA axis θ points along x)
#   colour      [r, g, b] in 0..1, for rendering and colour-based detection
#   mass        kilograms
# Optional: cap_diameter, cap_height (m) for bottles; wall (m) for open boxes, bowls and cups.
version: 1

categories:
  food: {}
  fruit: {parent: food}
  vegetable: {parent: food}
  pastry: {parent: food}
  container: {}
  box: {parent: container}
  vessel: {parent: container}
  bottle: {}
  toy: {}
  block: {parent: toy}
  utensil: {}
  person: {}
  surface: {}

classes:
  # --- the paper's objects -------------------------------------------------------------
  plate:
    aliases: [plates, dish, dishes]
    categories: [container]
    graspable: false
    container: true
    pourable: false
    shape: plate
    size: [0.20, 0.20, 0.02]
    colour: [0.95, 0.95, 0.95]
    mass: 0.30
  apple:
    aliases: [apples]
    categories: [fruit]
    graspable: true
    container: false
    pourable: false
    shape: sphere
    size: [0.07, 0.07, 0.07]
    colour: [0.80, 0.10, 0.10]
    mass: 0.15
  plastic-box:
    aliases: [plastic box, plastic boxes, plastic-boxes, plastic container, plastic bin, tupperware]
    categories: [box]
    graspable: true
    container: true
    pourable: false
    shape: open-box
    size: [0.22, 0.10, 0.06]
    wall: 0.006
    colour: [0.60, 0.85, 0.95]
    mass: 0.20
  banana:
    aliases: [bananas]
    categories: [fruit]
    graspable: true
    container: false
    pourable: false
    shape: capsule
    size: [0.16, 0.035, 0.035]
    colour: [0.95, 0.85, 0.20]
    mass: 0.12
  carrot:
    aliases: [carrots]
    categories: [vegetable]
    graspable: true
    container: false
    pourable: false
    shape: capsule
    size: [0.15, 0.03, 0.03]
    colour: [0.95, 0.50, 0.10]
    mass: 0.07
  grape:
    aliases: [grapes, bunch of grapes]
    categories: [fruit]
    graspable: true
    container: false
    pourable: false
    shape: ellipsoid
    size: [0.05, 0.04, 0.035]
    colour: [0.45, 0.10, 0.45]
    mass: 0.05
  croissant:
    aliases: [croissants]
    categories: [pastry]
    graspable: true
    container: false
    pourable: false
    shape: ellipsoid
    size: [0.12, 0.06, 0.04]
    colour: [0.85, 0.60, 0.25]
    mass: 0.06
  black-bottle:
    aliases: [black bottle, black bottles, black-bottles, dark bottle]
    categories: [bottle]
    graspable: true
    container: false
    pourable: true
    shape: bottle
    size: [0.06, 0.06, 0.20]
    cap_diameter: 0.035
    cap_height: 0.025
    colour: [0.08, 0.08, 0.08]
    mass: 0.35
  blue-bottle:
    aliases: [blue bottle, blue bottles, blue-bottles]
    categories: [bottle]
    graspable: true
    container: false
    pourable: true
    shape: bottle
    size: [0.06, 0.06, 0.20]
    cap_diameter: 0.035
    cap_height: 0.025
    colour: [0.10, 0.25, 0.85]
    mass: 0.35
  paper-box:
    aliases: [paper box, paper boxes, paper-boxes, cardboard box, carton, cardboard boxes]
    categories: [box]
    graspable: true
    container: true
    pourable: false
    shape: open-box
    size: [0.18, 0.10, 0.08]
    wall: 0.006
    colour: [0.75, 0.60, 0.40]
    mass: 0.15
  ginger:
    aliases: [ginger root, gingers]
    categories: [vegetable]
    graspable: true
    container: false
    pourable: false
    shape: ellipsoid
    size: [0.08, 0.04, 0.03]
    colour: [0.85, 0.75, 0.50]
    mass: 0.05
  carambola:
    aliases: [carambolas, starfruit, star fruit, star fruits]
    categories: [fruit]
    graspable: true
    container: false
    pourable: false
    shape: ellipsoid
    size: [0.10, 0.05, 0.05]
    colour: [0.90, 0.85, 0.20]
    mass: 0.09
  cake:
    aliases: [cakes, cupcake, muffin, slice of cake]
    categories: [pastry]
    graspable: true
    container: false
    pourable: false
    shape: cylinder
    size: [0.06, 0.06, 0.05]
    colour: [0.95, 0.80, 0.80]
    mass: 0.08
  toy-train:
    aliases: [toy train, toy trains, toy-trains, train, toy locomotive]
    categories: [toy]
    graspable: true
    container: false
    pourable: false
    shape: box
    size: [0.10, 0.04, 0.05]
    colour: [0.20, 0.60, 0.20]
    mass: 0.10
  corn:
    aliases: [corns, corn cob, corncob, ear of corn, maize]
    categories: [vegetable]
    graspable: true
    container: false
    pourable: false
    shape: capsule
    size: [0.15, 0.04, 0.04]
    colour: [0.98, 0.85, 0.30]
    mass: 0.12
  pear:
    aliases: [pears]
    categories: [fruit]
    graspable: true
    container: false
    pourable: false
    shape: ellipsoid
    size: [0.07, 0.065, 0.09]
    colour: [0.70, 0.85, 0.25]
    mass: 0.15
  bowl:
    aliases: [bowls]
    categories: [vessel]
    graspable: false
    container: true
    pourable: false
    shape: bowl
    size: [0.16, 0.16, 0.06]
    wall: 0.006
    colour: [0.95, 0.95, 0.90]
    mass: 0.30
  cup:
    aliases: [cups, mug, mugs]
    categories: [vessel]
    graspable: true
    container: true
    pourable: false
    shape: bowl
    size: [0.08, 0.08, 0.09]
    wall: 0.005
    colour: [0.90, 0.30, 0.30]
    mass: 0.15
  human-hand:
    aliases: [hand, hands, human hand, person, human, me, you, someone, somebody, user, operator]
    categories: [person]
    graspable: false
    container: true
    pourable: false
    shape: zone
    size: [0.20, 0.15, 0.01]
    colour: [0.90, 0.70, 0.60]
    mass: 0.0
  # --- more of a tabletop --------------------------------------------------------------
  mango:
    aliases: [mangos, mangoes]
    categories: [fruit]
    graspable: true
    container: false
    pourable: false
    shape: ellipsoid
    size: [0.10, 0.07, 0.06]
    colour: [0.95, 0.65, 0.15]
    mass: 0.20
  orange:
    aliases: [oranges, tangerine, mandarin]
    categories: [fruit]
    graspable: true
    container: false
    pourable: false
    shape: sphere
    size: [0.07, 0.07, 0.07]
    colour: [1.00, 0.55, 0.05]
    mass: 0.15
  lemon:
    aliases: [lemons, lime, limes]
    categories: [fruit]
    graspable: true
    container: false
    pourable: false
    shape: ellipsoid
    size: [0.07, 0.05, 0.05]
    colour: [0.98, 0.95, 0.30]
    mass: 0.10
  tomato:
    aliases: [tomatoes]
    categories: [vegetable]
    graspable: true
    container: false
    pourable: false
    shape: sphere
    size: [0.06, 0.06, 0.06]
    colour: [0.90, 0.15, 0.10]
    mass: 0.10
  potato:
    aliases: [potatoes]
    categories: [vegetable]
    graspable: true
    container: false
    pourable: false
    shape: ellipsoid
    size: [0.09, 0.06, 0.05]
    colour: [0.70, 0.55, 0.35]
    mass: 0.17
  cucumber:
    aliases: [cucumbers]
    categories: [vegetable]
    graspable: true
    container: false
    pourable: false
    shape: capsule
    size: [0.17, 0.04, 0.04]
    colour: [0.20, 0.50, 0.15]
    mass: 0.20
  bread:
    aliases: [bread roll, roll, bun, buns, loaf]
    categories: [pastry]
    graspable: true
    container: false
    pourable: false
    shape: ellipsoid
    size: [0.11, 0.07, 0.05]
    colour: [0.80, 0.55, 0.30]
    mass: 0.08
  can:
    aliases: [cans, tin, tin can, soda can]
    categories: [vessel]
    graspable: true
    container: false
    pourable: false
    shape: cylinder
    size: [0.066, 0.066, 0.12]
    colour: [0.80, 0.80, 0.85]
    mass: 0.35
  sponge:
    aliases: [sponges]
    categories: [utensil]
    graspable: true
    container: false
    pourable: false
    shape: box
    size: [0.10, 0.06, 0.03]
    colour: [0.95, 0.90, 0.20]
    mass: 0.02
  spoon:
    aliases: [spoons, teaspoon]
    categories: [utensil]
    graspable: true
    container: false
    pourable: false
    shape: box
    size: [0.15, 0.03, 0.015]
    colour: [0.75, 0.75, 0.78]
    mass: 0.04
  red-block:
    aliases: [red block, red blocks, red-blocks, red cube, red brick]
    categories: [block]
    graspable: true
    container: false
    pourable: false
    shape: box
    size: [0.05, 0.05, 0.05]
    colour: [0.85, 0.10, 0.10]
    mass: 0.08
  green-block:
    aliases: [green block, green blocks, green-blocks, green cube, green brick]
    categories: [block]
    graspable: true
    container: false
    pourable: false
    shape: box
    size: [0.05, 0.05, 0.05]
    colour: [0.10, 0.70, 0.20]
    mass: 0.08
  basket:
    aliases: [baskets]
    categories: [container]
    graspable: false
    container: true
    pourable: false
    shape: open-box
    size: [0.26, 0.18, 0.10]
    wall: 0.008
    colour: [0.60, 0.40, 0.20]
    mass: 0.40
  tray:
    aliases: [trays]
    categories: [container]
    graspable: false
    container: true
    pourable: false
    shape: open-box
    size: [0.28, 0.20, 0.03]
    wall: 0.006
    colour: [0.30, 0.30, 0.35]
    mass: 0.40
  table:
    aliases: [tables, tabletop, table top, desk, counter, workbench, surface]
    categories: [surface]
    graspable: false
    container: true
    pourable: false
    shape: zone
    size: [0.80, 0.80, 0.0]
    colour: [0.55, 0.40, 0.30]
    mass: 0.0
