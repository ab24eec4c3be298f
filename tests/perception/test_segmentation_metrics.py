"""Segmentation scores against cases computed by hand with MS-TCN's definitions."""

from __future__ import annotations

from pathlib import Path

import pytest

from perception.segmentation_metrics import (
    confusion,
    edit_score,
    f_counts,
    levenshtein,
    plot_confusion,
    score,
    segments_of,
)


def s(text: str) -> list[str]:
    return list(text)


def test_segments_end_at_n_minus_1_as_ms_tcn_does() -> None:
    assert segments_of(s("AAAABBBBCC")) == (["A", "B", "C"], [0, 4, 8], [4, 8, 9])
    assert segments_of([]) == ([], [], [])


def test_levenshtein() -> None:
    assert levenshtein(s("ABC"), s("ABC")) == 0
    assert levenshtein(s("AC"), s("ABC")) == 1
    assert levenshtein(s("ABABC"), s("ABC")) == 2
    assert levenshtein([], s("AB")) == 2


def test_shifted_boundaries_cost_accuracy_but_not_edit_or_f1() -> None:
    result = score([(s("AAABBBBBCC"), s("AAAABBBBCC"))])
    assert result.accuracy == pytest.approx(90.0)
    assert result.edit == pytest.approx(100.0)
    assert result.f1 == {"F1@10": 100.0, "F1@25": 100.0, "F1@50": 100.0}


def test_a_missed_segment() -> None:
    predicted, truth = s("AAAAAAAACC"), s("AAAABBBBCC")
    assert edit_score(predicted, truth) == pytest.approx(100 * 2 / 3)
    # A: IoU 4/8 = 0.5 counts at 50 (>=); C hits; B is never found
    assert f_counts(predicted, truth, 0.5) == (2, 0, 1)
    assert score([(predicted, truth)]).f1["F1@50"] == pytest.approx(80.0)


def test_spurious_segments_are_false_positives_and_a_truth_segment_is_hit_once() -> None:
    predicted, truth = s("AABAABBBCC"), s("AAAABBBBCC")
    # A[0,2) hits A (IoU .5); B[2,3) overlaps no B; A[3,5) would hit A again (IoU .2): fp
    assert f_counts(predicted, truth, 0.1) == (3, 2, 0)
    result = score([(predicted, truth)])
    assert result.accuracy == pytest.approx(80.0)
    assert result.edit == pytest.approx(60.0)
    assert result.f1["F1@10"] == pytest.approx(75.0)


def test_thresholds_separate_f1_at_10_25_50() -> None:
    predicted, truth = s("AAA" + "B" * 17), s("A" * 10 + "B" * 10)
    result = score([(predicted, truth)])  # A: IoU 0.3; B: IoU 9/16
    assert result.f1 == {"F1@10": 100.0, "F1@25": 100.0, "F1@50": pytest.approx(50.0)}


def test_counts_pool_over_videos_and_edit_averages() -> None:
    result = score([(s("AAABBBBBCC"), s("AAAABBBBCC")), (s("AABAABBBCC"), s("AAAABBBBCC"))])
    assert result.videos == 2 and result.frames == 20
    assert result.accuracy == pytest.approx(85.0)
    assert result.edit == pytest.approx(80.0)
    assert result.f1["F1@25"] == pytest.approx(100 * 2 * 0.75 / 1.75)  # tp 6, fp 2, fn 0


def test_unequal_lengths_are_refused() -> None:
    with pytest.raises(ValueError, match="labels"):
        score([(s("AAB"), s("AA"))])


def test_confusion_matrix_and_its_picture(tmp_path: Path) -> None:
    matrix = confusion([(s("AABB"), s("ABBB")), (s("C"), s("C"))], ["A", "B", "C"])
    assert matrix == [[1, 0, 0], [1, 2, 0], [0, 0, 1]]
    out = tmp_path / "confusion.png"
    plot_confusion(matrix, ["A", "B", "C"], out, title="test")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 2000
