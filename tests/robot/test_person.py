"""The demonstrating person: labels follow DESIGN.md's boundaries, and what the hand moves is physics.

Each demonstration renders at a few frames per second (physics still runs at 240 Hz), so a test
costs a few seconds; one module-level run per script is shared by the tests that read it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from robot.demonstration import (
    DemonstrationError,
    DemoResult,
    DemoStep,
    ScriptError,
    check_script,
    collapse,
    expected_primitives,
    run_demonstration,
)
from robot.objects import ObjectSpec
from robot.person_scene import VIDEO_HEIGHT, VIDEO_WIDTH
from tests.robot.cell_specs import BANANA, BOX, CROISSANT, HAND, PAPER_BOX

BLACK_BOTTLE = ObjectSpec(
    "black-bottle",
    "bottle",
    (0.06, 0.06, 0.20),
    (0.08, 0.08, 0.08),
    0.35,
    {"cap_diameter": 0.035, "cap_height": 0.025},
)
CAKE = ObjectSpec("cake", "cylinder", (0.06, 0.06, 0.05), (0.95, 0.75, 0.8), 0.1)
CUP = ObjectSpec("cup", "bowl", (0.08, 0.08, 0.09), (0.9, 0.9, 0.85), 0.1, {"wall": 0.005})
FPS = 6


def steps(*texts: str) -> list[DemoStep]:
    return [DemoStep(t.split()[0], tuple(t.split()[1:])) for t in texts]


def frames_of(result: DemoResult, label: str) -> list[int]:
    return [k for k, lab in enumerate(result.labels) if lab == label]


@pytest.fixture(scope="module")
def pick_place() -> DemoResult:
    script = steps("idle", "move", "pick banana", "move", "place banana plastic-box", "move", "idle")
    return run_demonstration([BANANA, BOX], script, seed=3, fps=FPS)


@pytest.fixture(scope="module")
def push() -> DemoResult:
    return run_demonstration([CUP, BANANA], steps("idle", "move", "push cup table"), seed=1, fps=FPS)


@pytest.fixture(scope="module")
def rotate() -> DemoResult:
    script = steps("idle", "move", "rotate black-bottle", "move", "idle")
    return run_demonstration([BLACK_BOTTLE], script, seed=2, fps=FPS)


def test_video_shape_and_one_label_per_frame(pick_place: DemoResult) -> None:
    assert len(pick_place.frames) == len(pick_place.labels) == len(pick_place.records) > 20
    assert pick_place.frames[0].shape == (VIDEO_HEIGHT, VIDEO_WIDTH, 3)
    assert pick_place.frames[0].dtype == np.uint8
    assert pick_place.key_primitives == ["idle", "move", "pick", "move", "place", "move", "idle"]


def test_idle_exactly_while_no_pixel_of_the_person_shows(pick_place: DemoResult) -> None:
    records = pick_place.records
    assert pick_place.labels[0] == "idle" and records[0].person_pixels == 0
    for label, record in zip(pick_place.labels, records, strict=True):
        assert (label == "idle") == (record.person_pixels == 0)
    assert pick_place.labels[-1] == "idle" and records[-1].person_pixels == 0


def test_pick_starts_at_the_object_and_ends_once_it_is_3cm_clear(pick_place: DemoResult) -> None:
    picks = frames_of(pick_place, "pick")
    assert picks == list(range(picks[0], picks[-1] + 1))  # one unbroken span
    first, last = pick_place.records[picks[0]], pick_place.records[picks[-1]]
    assert first.gap is not None and first.gap <= 0.02  # the hand within 2 cm as it closes
    z0 = first.positions["banana"][2]
    assert last.positions["banana"][2] - z0 < 0.03  # still within 3 cm on the last pick frame
    after = pick_place.records[picks[-1] + 1]
    assert after.positions["banana"][2] - z0 >= 0.03  # ... and clear on the next, a move
    assert pick_place.labels[picks[-1] + 1] == "move"
    before = pick_place.records[picks[0] - 1]
    assert abs(before.positions["banana"][2] - z0) < 0.002  # nothing lifted before the pick


def test_place_sets_the_object_into_the_container(pick_place: DemoResult) -> None:
    places = frames_of(pick_place, "place")
    assert places == list(range(places[0], places[-1] + 1))
    end = pick_place.records[-1].positions
    box = next(p for p in pick_place.scene if p.cls == "plastic-box")
    local = np.array(end["banana"][:2]) - np.array(end["plastic-box"][:2])
    c, s = math.cos(box.theta), math.sin(box.theta)
    along, across = local @ [c, s], local @ [-s, c]
    assert abs(along) < BOX.size[0] / 2 and abs(across) < BOX.size[1] / 2
    assert end["banana"][2] < 0.03  # resting on the box's floor, not held in the air


def test_items_put_into_one_box_lie_side_by_side_on_its_floor() -> None:
    # A person filling a box starts at one end: dropped in its middle, the second item would
    # land on the first (and a third roll out over the rim).
    script = steps(
        "idle", "move", "pick croissant", "move", "place croissant plastic-box",
        "move", "pick cake", "move", "place cake plastic-box", "move", "idle",
    )  # fmt: skip
    result = run_demonstration([BOX, CROISSANT, CAKE], script, seed=6, fps=FPS)
    end = result.records[-1].positions
    for item in ("croissant", "cake"):
        assert end[item][2] < 0.04, item  # on the floor, not on the other
    apart = np.hypot(end["cake"][0] - end["croissant"][0], end["cake"][1] - end["croissant"][1])
    assert apart > 0.08  # end to end along the box (their half lengths: 6 and 3 cm)


def test_a_place_whose_object_does_not_stay_in_the_container_fails_the_video() -> None:
    # A banana twice as long as the cup is wide stands out of it, leaning on the table: the video
    # would show a script other than its own, so it is refused (the data set's videos skip this).
    script = steps("idle", "move", "pick banana", "move", "place banana cup", "move", "idle")
    with pytest.raises(DemonstrationError, match=r"place banana cup.*banana is"):
        run_demonstration([CUP, BANANA], script, seed=1, fps=FPS)
    result = run_demonstration([CUP, BANANA], script, seed=1, fps=FPS, check_places=False)
    assert result.key_primitives == expected_primitives(script)


def test_a_push_moves_the_object_by_contact(push: DemoResult) -> None:
    assert push.key_primitives == ["idle", "move", "push"]
    pushes = frames_of(push, "push")
    start = np.array(push.records[0].positions["cup"][:2])
    before = np.array(push.records[pushes[0] - 1].positions["cup"][:2])
    end = np.array(push.records[-1].positions["cup"][:2])
    assert np.linalg.norm(before - start) < 0.005  # the cup stood still until the hand came
    assert np.linalg.norm(end - start) > 0.07  # ... then it slid
    assert push.records[pushes[0]].push_contact and push.records[pushes[-1]].push_contact
    assert push.records[-1].positions["banana"] == pytest.approx(
        push.records[0].positions["banana"], abs=0.003
    )


def test_a_rotate_turns_the_cap_on_its_joint(rotate: DemoResult) -> None:
    assert rotate.key_primitives == ["idle", "move", "rotate", "move", "idle"]
    rotates = frames_of(rotate, "rotate")
    angles = [r.cap_angles["black-bottle"] for r in rotate.records]
    assert abs(angles[rotates[0] - 1]) < 0.01  # untouched before the rotate
    assert angles[-1] >= math.radians(180)  # unscrewed (anticlockwise seen from above)
    body = [r.positions["black-bottle"] for r in rotate.records]
    assert np.linalg.norm(np.subtract(body[-1], body[0])) < 0.01  # the bottle itself stays put


def test_a_rotate_takes_the_cap_off_and_sets_it_down_apart(rotate: DemoResult) -> None:
    rotates = frames_of(rotate, "rotate")
    assert "black-bottle" not in rotate.records[rotates[0]].caps_off  # on the neck while it turns
    cap = rotate.records[-1].caps_off["black-bottle"]
    bottle = rotate.records[-1].positions["black-bottle"]
    assert cap[2] < 0.03  # on the table, not in the fingers (the bottle stands 20 cm tall)
    assert np.hypot(cap[0] - bottle[0], cap[1] - bottle[1]) > 0.06


@pytest.mark.slow
def test_a_tilt_pours_the_content_out_and_is_labelled_by_its_angle() -> None:
    script = steps(
        "idle",
        "move",
        "pick black-bottle",
        "move",
        "tilt black-bottle paper-box",
        "move",
        "place black-bottle table",
    )
    result = run_demonstration([PAPER_BOX, BLACK_BOTTLE], script, seed=4, fps=FPS)
    assert result.key_primitives == expected_primitives(script)
    for label, record in zip(result.labels, result.records, strict=True):
        if label == "tilt":
            assert record.tilt_deg > 15
        elif label in ("move", "pick", "place"):
            assert record.tilt_deg <= 15
    tilts = frames_of(result, "tilt")
    assert result.records[tilts[0] - 1].content_out["black-bottle"] == 0
    assert result.records[-1].content_out["black-bottle"] >= 4  # of 6


@pytest.mark.slow
def test_unscrew_then_pour_takes_the_cap_away() -> None:
    script = steps(
        "idle",
        "move",
        "rotate black-bottle",
        "move",
        "pick black-bottle",
        "move",
        "tilt black-bottle cup",
        "move",
        "place black-bottle table",
        "move",
        "idle",
    )
    result = run_demonstration([CUP, BLACK_BOTTLE], script, seed=5, fps=FPS)
    assert result.key_primitives == expected_primitives(script)
    assert result.records[-1].content_out["black-bottle"] >= 4


def test_the_same_seed_renders_the_same_video() -> None:
    script = steps("move", "push banana table")
    a = run_demonstration([BANANA], script, seed=11, fps=3)
    b = run_demonstration([BANANA], script, seed=11, fps=3)
    assert a.labels == b.labels
    assert all(np.array_equal(x, y) for x, y in zip(a.frames, b.frames, strict=True))
    c = run_demonstration([BANANA], script, seed=12, fps=3)
    assert c.scene != a.scene or c.lighting != a.lighting
    assert a.labels[0] == "move"  # no opening idle: the hand is in view from the first frame


def test_hand_looks_and_cameras_vary_with_the_seed() -> None:
    from robot.person import HandLook
    from robot.person_scene import CAMERAS, jittered_camera

    rng = np.random.default_rng(0)
    looks = {HandLook.draw(rng) for _ in range(20)}
    assert len({look.skin for look in looks}) == 20 and len({look.long_sleeve for look in looks}) == 2
    eyes = {jittered_camera("side", rng).eye for _ in range(5)}
    assert len(eyes) == 5
    assert all(np.linalg.norm(np.subtract(e, CAMERAS["side"].eye)) < 0.12 for e in eyes)


@pytest.mark.parametrize(
    ("script", "index", "words"),
    [
        (["idle", "move", "place banana plastic-box"], 2, "holds nothing"),
        (["idle", "pick banana"], 1, "must follow a `move`"),
        (["idle", "move", "pick banana", "move", "pick plastic-box"], 4, "already holds"),
        (["idle", "move", "rotate banana"], 2, "not a bottle"),
        (["idle", "move", "pick human-hand"], 2, "mark on the table"),
        (["idle", "move", "pick apple"], 2, "not on the table"),
        (["idle", "move", "wave banana"], 2, "unknown primitive"),
        (["idle", "move", "pick banana", "idle"], 3, "must leave"),
        (
            [
                "idle",
                "move",
                "rotate black-bottle",
                "move",
                "pick black-bottle",
                "move",
                "tilt black-bottle table",
            ],
            6,
            "not onto the table",
        ),
    ],
)
def test_scripts_the_hand_cannot_act_out_name_the_step(script: list[str], index: int, words: str) -> None:
    with pytest.raises(ScriptError) as err:
        check_script(steps(*script), [BANANA, BOX, HAND, BLACK_BOTTLE])
    assert err.value.index == index
    assert words in err.value.message


def test_an_empty_script_is_refused_and_repeats_collapse() -> None:
    with pytest.raises(ScriptError):
        check_script([], [BANANA])
    assert collapse(["idle", "idle", "move", "pick", "pick"]) == ["idle", "move", "pick"]
    assert expected_primitives(steps("idle", "move", "move", "pick banana")) == ["idle", "move", "pick"]


def _bounds(client: int, body: int) -> np.ndarray:
    import pybullet as p

    p.performCollisionDetection(physicsClientId=client)  # brings the bounds up to the poses set
    links = [-1, *range(p.getNumJoints(body, physicsClientId=client))]
    boxes = np.array([p.getAABB(body, k, physicsClientId=client) for k in links])
    return np.concatenate([boxes[:, 0].min(axis=0), boxes[:, 1].max(axis=0)])


def test_a_frozen_hand_is_one_body_with_its_shapes_where_they_were() -> None:
    # The receiving hand holds still: frozen, it must keep the curled fingers' geometry, not drop it.
    import pybullet as p

    from robot.person import HandLook, build_hand

    client = p.connect(p.DIRECT)
    try:
        hand = build_hand(client, HandLook(size=1.05), at=(0.3, -0.4, 0.2))
        # Unturned: a compound body's bounds are its own frame's box turned into the world's.
        hand.drive(np.array([0.3, -0.4, 0.2]), np.array([0.0, 0.0, 0.0, 1.0]))
        hand.close(0.4, snap=True)
        jointed = _bounds(client, hand.body)
        seen = len(p.getVisualShapeData(hand.body, physicsClientId=client))
        before = p.getNumBodies(physicsClientId=client)
        hand.freeze()
        assert p.getNumJoints(hand.body, physicsClientId=client) == 0
        assert p.getNumBodies(physicsClientId=client) == before  # the jointed body is gone
        assert np.abs(_bounds(client, hand.body) - jointed).max() < 0.002
        hand.close(1.0)  # does nothing once frozen
        assert len(p.getVisualShapeData(hand.body, physicsClientId=client)) == seen
    finally:
        p.disconnect(client)
