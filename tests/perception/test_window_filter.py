"""The window filter (Algorithm 1), the run-length collapse and the Viterbi smoothing: edges and ties."""

from __future__ import annotations

import pytest

from perception.window_filter import FILTERS, Segment, grammar, run_length, viterbi, window_filter


def seq(text: str) -> list[str]:
    """'iimmpp' → ['idle', 'idle', 'move', ...]: one letter a frame."""
    names = {"i": "idle", "m": "move", "p": "pick", "l": "place", "u": "push", "t": "tilt", "r": "rotate"}
    return [names[c] for c in text]


def keys(text: str) -> list[str]:
    return seq(text)


def test_algorithm_1_drops_short_blips_and_keeps_long_segments() -> None:
    labels = seq("iiiiii" + "mmmmmpmmmm" + "ppppppp" + "mmmmlmmm" + "lllllll" + "iiiii")
    assert window_filter(labels, 4).key_primitives == keys("impmli")
    assert run_length(labels).key_primitives == keys("impmpmlmli")


def test_algorithm_1_windows_are_w_plus_1_labels_from_i_to_n_minus_w_minus_1() -> None:
    # n = 6, w = 2: windows i = 0..3 are [0..2], [1..3], [2..4], [3..5]: the last window ends on the
    # last frame, so a 2-frame ending wins it and a 1-frame ending never does.
    assert window_filter(seq("iiiimm"), 2).key_primitives == keys("im")
    assert window_filter(seq("iiiiim"), 2).key_primitives == keys("i")
    assert window_filter(seq("miiiii"), 2).key_primitives == keys("i")


def test_ties_keep_the_label_already_last_in_k() -> None:
    # w = 3: window [i, i, m, m] ties; idle is K's last, so no change until m is the majority.
    result = window_filter(seq("iiimmm"), 3)
    assert result.key_primitives == keys("im")
    # a tie at the very first window: the earliest label in the window wins
    assert window_filter(seq("mmii"), 3).key_primitives == keys("m")
    assert window_filter(seq("iimm"), 3).key_primitives == keys("i")


def test_w_1_drops_one_frame_blips_but_keeps_two_frame_runs() -> None:
    assert window_filter(seq("iiimiii"), 1).key_primitives == keys("i")
    assert window_filter(seq("iiimmiii"), 1).key_primitives == keys("imi")


def test_w_0_is_the_run_length_collapse() -> None:
    labels = seq("iimpmmi")
    assert window_filter(labels, 0) == run_length(labels)


def test_a_video_shorter_than_the_window_is_one_window() -> None:
    result = window_filter(seq("immmi"), 9)
    assert result.key_primitives == keys("m")
    assert result.segments == [Segment("move", 0, 5)]
    assert window_filter(seq("immmi"), 5).key_primitives == keys("m")  # n == w: still no full window
    assert window_filter([], 4).key_primitives == [] and window_filter([], 4).segments == []
    assert window_filter(seq("p"), 0).key_primitives == keys("p")


@pytest.mark.parametrize("name", sorted(FILTERS))
@pytest.mark.parametrize("text", ["i", "iiiimmmppmmlliiii", "impmpmlmli" * 3, "mmmmmmmmmmmmi"])
def test_segments_tile_the_frames_and_match_the_key_primitives(name: str, text: str) -> None:
    labels = seq(text)
    result = FILTERS[name](labels, 4, None)
    assert [s.primitive for s in result.segments] == result.key_primitives
    assert result.segments[0].start == 0 and result.segments[-1].end == len(labels)
    for a, b in zip(result.segments, result.segments[1:], strict=False):
        assert a.end == b.start and a.primitive != b.primitive
    assert len(result.frame_labels) == len(labels)


def test_window_segments_map_window_modes_to_their_centre_frames() -> None:
    labels = seq("iiiiiimmmmmm")
    result = window_filter(labels, 4)
    # the window over frames 4..8 ([i, i, m, m, m]) is the first move majority; its centre is frame 6
    assert result.segments == [Segment("idle", 0, 6), Segment("move", 6, 12)]


def test_viterbi_absorbs_runs_shorter_than_the_window_and_trusts_confident_frames() -> None:
    labels = seq("iiiiimmmmmmpmmmmmm")
    assert viterbi(labels, 4).key_primitives == keys("im")
    assert viterbi(labels, 0).key_primitives == keys("impm")  # no switch cost: the raw runs
    assert viterbi(seq("mmmmppmmmm"), 1).key_primitives == keys("mpm")  # 2 changes (1) < 2 frames (2)
    # five 'pick' frames against w = 4 (two changes cost 4): kept when the network is sure of them,
    # absorbed when it was all but undecided
    labels = seq("mmmmmmpppppmmmmmm")
    sure = [{lab: 1.0} for lab in labels]
    doubtful = [{"pick": 0.55, "move": 0.45} if lab == "pick" else {lab: 1.0} for lab in labels]
    assert viterbi(labels, 4, sure).key_primitives == keys("mpm")
    assert viterbi(labels, 4, doubtful).key_primitives == keys("m")


@pytest.mark.parametrize("name", sorted(FILTERS))
def test_a_negative_window_is_refused(name: str) -> None:
    with pytest.raises(ValueError, match="window"):
        FILTERS[name](seq("ii"), -1, None)


def _probs(text: str, second: dict[str, tuple[str, float]]) -> list[dict[str, float]]:
    """Per-frame probabilities: the letter's label at 1 − q, and `second[letter]` at q."""
    out = []
    for label in seq(text):
        alt = second.get(label)
        out.append({label: 1.0 - alt[1], alt[0]: alt[1]} if alt else {label: 1.0})
    return out


def test_grammar_turns_a_second_pick_into_the_place_the_hand_must_do() -> None:
    text = "iiiimmmmmpppppmmmmmpppppmmmm"
    labels = seq(text)
    probs = _probs(text, {"pick": ("place", 0.45)})
    assert viterbi(labels, 2, probs).key_primitives == keys("impmpm")  # a pick while holding
    assert grammar(labels, 2, probs).key_primitives == keys("impmlm")


def test_grammar_has_no_place_or_tilt_without_a_pick_and_no_push_while_holding() -> None:
    text = "iiimmmmmlllllmmmmmuuuuummm"  # place with nothing held, then a push
    probs = _probs(text, {"place": ("pick", 0.4), "push": ("place", 0.1)})
    assert viterbi(seq(text), 2, probs).key_primitives == keys("imlmum")
    # a pick in place of the place would leave the hand full for the push: the place goes instead
    assert grammar(seq(text), 2, probs).key_primitives == keys("imum")


def test_grammar_lets_acting_steps_and_idle_meet_only_through_a_move() -> None:
    text = "iiiiipppppmmmmm"  # idle straight into a pick: the hand must travel first
    probs = _probs(text, {"pick": ("move", 0.3)})
    got = grammar(seq(text), 2, probs).key_primitives
    assert (
        got[0] == "idle"
        and "move" == got[1]
        and all(a == "move" or b == "move" for a, b in zip(got, got[1:], strict=False))
    )


def test_grammar_without_probabilities_keeps_a_valid_sequence_as_it_is() -> None:
    text = "iiimmmmpppmmmmlllmmmuuummmrrrmmmii"
    assert grammar(seq(text), 2).key_primitives == keys("impmlmumrmi")
    assert grammar([], 4).key_primitives == []
