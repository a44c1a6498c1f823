"""Recall, accuracy, precision and correct decisions (Sects. 3.6, 7.1)."""

import numpy as np
import pytest

from playmates.metrics import accuracy, correct_decision, evaluate, precision, recall

TRUTH = np.array([1, 1, 0, 0, 0, 1, 0, 0], bool)
PRED = np.array([1, 0, 1, 0, 0, 1, 0, 0], bool)


def test_recall_accuracy_precision_by_hand():
    assert recall(PRED, TRUTH) == pytest.approx(2 / 3)
    assert accuracy(PRED, TRUTH) == pytest.approx(6 / 8)
    assert precision(PRED, TRUTH) == pytest.approx(2 / 3)


def test_degenerate_cases_are_zero_not_nan():
    none = np.zeros(8, bool)
    assert recall(none, TRUTH) == 0.0
    assert precision(none, TRUTH) == 0.0
    assert accuracy(none, TRUTH) == pytest.approx(5 / 8)


def test_batched_rows_are_independent():
    batch = np.stack([PRED, TRUTH, ~TRUTH])
    assert np.allclose(recall(batch, TRUTH), [2 / 3, 1.0, 0.0])
    assert np.allclose(accuracy(batch, TRUTH), [0.75, 1.0, 0.0])


def test_correct_decision_picks_the_most_confident_pair():
    scores = np.array([0.2, 0.1, 0.9, -1, -1, 0.3, -1, -1])
    assert correct_decision(scores, TRUTH, 0.0) == 0.0  # index 2 is silent
    scores[1] = 1.5
    assert correct_decision(scores, TRUTH, 0.0) == 1.0


def test_correct_decision_with_ties_is_the_chance_of_a_random_pick():
    scores = np.array([1.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0])  # 4 tied, 2 of them sound
    assert correct_decision(scores, TRUTH, 0.0) == pytest.approx(0.5)


def test_no_predicted_sound_means_no_correct_decision():
    scores = np.array([-0.1, -0.2, -0.3, -1, -1, -0.5, -1, -1])
    assert correct_decision(scores, TRUTH, 0.0) == 0.0
    assert correct_decision(np.full(8, 0.4), TRUTH, 0.5) == 0.0


def test_evaluate_bundles_the_four():
    res = evaluate(np.where(PRED, 1.0, -1.0), TRUTH, 0.0)
    assert set(res) == {"recall", "accuracy", "precision", "correct_decision"}
    assert res["correct_decision"] == pytest.approx(2 / 3)
