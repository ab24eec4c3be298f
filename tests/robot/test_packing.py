"""Free spots on a container's floor: pure geometry, no physics."""

from __future__ import annotations

from robot.skills.packing import GAP, Item, Rect, box_grasp_zone, free_spot, spot_in_box

BOX = (0.104, 0.044)  # the plastic box's inner floor, half extents (m)


def test_the_first_item_goes_to_one_end_of_the_box() -> None:
    spot = free_spot(*BOX, [], Item(0.08, 0.0175, "y"))
    assert spot is not None
    x, y = spot
    assert x - 0.08 <= -BOX[0] + GAP + 0.005  # against the -x end wall


def test_the_next_item_keeps_clear_of_what_lies_there() -> None:
    apple = Rect(-0.06, 0.0, 0.035, 0.035)
    grape = Item(0.025, 0.02, "y")
    spot = free_spot(*BOX, [apple], grape)
    assert spot is not None
    body, fingers = grape.parts(*spot)
    assert not body.overlaps(apple, GAP) and not fingers.overlaps(apple, GAP)


def test_the_fingers_need_room_beside_the_item_unless_it_is_let_fall() -> None:
    # A 5 cm block across most of the box's width: its fingers (closing across) hit the walls.
    block = Item(0.025, 0.025, "y")
    assert free_spot(*BOX, [], block) is None
    assert free_spot(*BOX, [], Item(0.025, 0.025, "")) is not None


def test_a_full_floor_has_no_spot() -> None:
    full = [Rect(0.0, 0.0, BOX[0], BOX[1])]
    assert free_spot(*BOX, full, Item(0.01, 0.01, "")) is None


def test_items_keep_off_the_walls_where_the_box_is_grasped_but_fingers_may_pass() -> None:
    zone = box_grasp_zone(*BOX)
    # A banana across the middle of the box: its body stays clear of the grasp, its fingers need not.
    banana = Item(0.08, 0.0175, "y")
    spot = free_spot(*BOX, [], banana, zone)
    assert spot is not None
    body, _ = banana.parts(*spot)
    assert not any(body.overlaps(z) for z in zone)
    # A block against a long wall, as it was put before: now never at the wall's middle.
    block = Item(0.02, 0.02, "")
    for taken in (
        [],
        [Rect(-0.07, 0.0, 0.03, BOX[1])],
        [Rect(-0.07, 0.0, 0.03, BOX[1]), Rect(0.07, 0.0, 0.03, BOX[1])],
    ):
        spot = free_spot(*BOX, taken, block, zone)
        assert spot is not None
        body, _ = block.parts(*spot)
        assert not any(body.overlaps(z) for z in zone)
        against_a_wall = abs(spot[1]) + 0.02 > BOX[1] - GAP - 0.005
        assert not against_a_wall or abs(spot[0]) >= 0.02  # clear of the walls, or off the middle


def test_three_items_fill_the_narrow_box_in_a_row_when_the_fingers_would_waste_its_length() -> None:
    # complex-1: a 7 cm orange (fingers along the box), a 5 cm block and a 5 x 4 cm grape (fingers
    # across). Set down with the fingers beside each, the orange alone takes 11 cm of the 20.8.
    zone = box_grasp_zone(*BOX)
    taken: list[Rect] = []
    falls = []
    for item in (Item(0.035, 0.035, "x"), Item(0.025, 0.025, "y"), Item(0.025, 0.02, "y")):
        spot = spot_in_box(*BOX, taken, item, zone)
        assert spot is not None, f"no room for the item after {taken}"
        taken.append(Rect(spot.x, spot.y, item.hx, item.hy))
        falls.append(spot.let_fall)
    assert falls[0]  # the orange is let fall at the end wall rather than held 2 cm further in
    assert taken[0].x - taken[0].hx <= -BOX[0] + GAP + 0.005
    assert free_spot(*BOX, [], Item(0.035, 0.035, "x"))[0] > taken[0].x + 0.015


def test_the_fingers_go_down_beside_an_item_when_they_cost_no_length() -> None:
    spot = spot_in_box(*BOX, [], Item(0.08, 0.0175, "y"))  # a banana along the box
    assert spot is not None and not spot.let_fall


def test_an_item_with_no_room_beside_it_goes_down_the_middle_off_both_walls() -> None:
    # The 7 cm orange in the 8.8 cm wide box: set 4 mm from a wall, it rolls against the wall
    # when the box is lifted and jams there.
    spot = spot_in_box(*BOX, [], Item(0.035, 0.035, "x"), box_grasp_zone(*BOX))
    assert spot is not None and abs(spot.y) < 1e-9
    # The demonstrating person's hand goes down the wall beside it: it keeps to the -y wall.
    at_wall = free_spot(*BOX, [], Item(0.035, 0.035, ""), centre_alone=False)
    assert at_wall is not None and at_wall[1] - 0.035 <= -BOX[1] + GAP + 0.005
    # Two 3 cm blocks fit side by side across the box: the first keeps to the -y wall, as before.
    first = free_spot(*BOX, [], Item(0.015, 0.015, ""))
    assert first is not None and first[1] - 0.015 <= -BOX[1] + GAP + 0.005
    second = free_spot(*BOX, [Rect(*first, 0.015, 0.015)], Item(0.015, 0.015, ""))
    assert second is not None and second[0] == first[0] and second[1] > first[1]
