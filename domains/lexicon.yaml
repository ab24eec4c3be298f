# The lexicon: which English verbs name which of mimic's primitives, and the small words the
# fact extractor needs to read a sentence (prepositions, parts of objects, pronouns).
#
# verbs: primitive -> list of verbs. An entry is a base form ("grab") or a phrasal verb, base form
#   plus particle ("pick up", "put down", "tip over"). A phrasal entry wins over its base verb:
#   "move" is place, "move away" is push. Inflected forms (grabbed, picks, poured) are found through
#   the base form. A verb may appear under one primitive only. The verbs of idle and move name no
#   object ("wait a moment"); a move's target is where the hand goes ("go to the bowl").
# with_destination: verbs that mean another primitive when the sentence names a destination
#   ("take the cup" is pick, "take the cup to the person" is place).
# without_object: verbs that mean idle or move when the sentence names no object to act on
#   ("move the apple to the plate" is place, "move over to the plate" is move).
# source_object: primitives whose verb may name the content instead of the vessel; then the object
#   is the vessel after a source preposition ("pour the water from the blue bottle into the box").
version: 1

verbs:
  idle:
    - wait
    - pause
    - stay
    - stand by
    - hold still
    - idle
  move:
    - go
    - travel
    - head
    - come
  pick:
    - pick
    - pick up
    - pick out
    - grab
    - grasp
    - grip
    - take
    - take up
    - take out
    - take off
    - lift
    - lift up
    - lift out
    - raise
    - hold
    - hold up
    - seize
    - snatch
    - clutch
    - collect
    - gather
    - fetch
    - get
    - retrieve
    - pluck
    - scoop up
    - remove
  place:
    - place
    - put
    - put down
    - put back
    - put away
    - put in
    - set
    - set down
    - lay
    - lay down
    - drop
    - drop off
    - deposit
    - store
    - stow
    - insert
    - load
    - stack
    - position
    - rest
    - return
    - move
    - carry
    - bring
    - transfer
    - relocate
    - hand
    - hand over
    - give
    - pass
    - deliver
    - offer
    - serve
  push:
    - push
    - push away
    - push aside
    - push over
    - shove
    - shove away
    - slide
    - slide away
    - slide over
    - nudge
    - sweep
    - drag
    - roll
    - poke
    - move away
    - move aside
  tilt:
    - tilt
    - tip
    - tip over
    - tip out
    - pour
    - pour out
    - empty
    - empty out
    - decant
    - incline
    - dump
    - dump out
    - spill
  rotate:
    - rotate
    - turn
    - twist
    - twist off
    - twist open
    - unscrew
    - screw
    - screw on
    - screw off
    - open
    - close
    - uncap
    - unfasten
    - loosen
    - tighten
    - spin

with_destination:
  take: place
  get: place
  lift: place
  fetch: place

without_object:
  move: move
  move away: move
  move aside: move

source_object: [tilt]

# Prepositions that name where the object goes (the target of place, push, tilt, move).
destination_prepositions:
  [into, onto, in, "on", to, inside, over, toward, towards, on top of, in front of, next to, beside,
   near, under, behind, across, along, against, inside of, into the middle of, at, above, over to]
# Prepositions that name where the object comes from (its source; the vessel of pour).
source_prepositions: [from, "off", out of, off of]

# Nouns that stand for the object they belong to: "the cap of the black bottle" is black-bottle,
# "the bottle cap" and "the bottle's cap" are bottle.
part_nouns: [cap, lid, top, cork, stopper, screw cap, handle, neck, side, edge, corner, contents, content,
  left, right, middle, centre, center, front, back, bottom, rim]

# Nouns of quantity: "a piece of cake" is cake, "a handful of grapes" is grape.
# Also the words of a share: "half of the grapes", "all of the apples", "some of the bananas".
quantity_nouns: [piece, pieces, slice, slices, bunch, bunches, handful, handfuls, bit, bits, pair, couple,
  half, all, some, most, rest, remainder, each, both, few, several, any, lot, lots, two, three]

# Nouns for the demonstrator's own hand: "move your arm over the cup" moves, it acts on no object.
effector_nouns: [arm, hand, gripper, fingers, yourself]

# Pronouns that stand for the last object of the sentence.
pronouns: [it, them, this, that, these, those, one, its, their]
