"""Performance measures of a learned model against the true outcomes (Sect. 3.6, 7.1).

The test set is every object-action pair of the domain (576 in the simulation study), with
its noise-free outcome. All functions take predictions / confidences and the truth as arrays
whose last axis runs over the pairs, so a batch of repetitions is evaluated at once.
"""

from __future__ import annotations

import numpy as np

__all__ = ["recall", "accuracy", "precision", "correct_decision", "evaluate"]


def _counts(predicted: np.ndarray, truth: np.ndarray) -> tuple[np.ndarray, ...]:
    predicted = np.asarray(predicted, bool)
    truth = np.broadcast_to(np.asarray(truth, bool), predicted.shape)
    tp = (predicted & truth).sum(axis=-1)
    fp = (predicted & ~truth).sum(axis=-1)
    fn = (~predicted & truth).sum(axis=-1)
    tn = (~predicted & ~truth).sum(axis=-1)
    return tp, fp, fn, tn


def recall(predicted: np.ndarray, truth: np.ndarray) -> np.ndarray:
    """TP / (TP + FN): of the pairs that make a sound, the fraction predicted to (0 if none)."""
    tp, _, fn, _ = _counts(predicted, truth)
    return np.where(tp + fn > 0, tp / np.maximum(tp + fn, 1), 0.0)


def accuracy(predicted: np.ndarray, truth: np.ndarray) -> np.ndarray:
    """Fraction of all pairs predicted correctly."""
    tp, fp, fn, tn = _counts(predicted, truth)
    return (tp + tn) / (tp + fp + fn + tn)


def precision(predicted: np.ndarray, truth: np.ndarray) -> np.ndarray:
    """TP / (TP + FP): of the pairs predicted to sound, the fraction that do (0 if none)."""
    tp, fp, _, _ = _counts(predicted, truth)
    return np.where(tp + fp > 0, tp / np.maximum(tp + fp, 1), 0.0)


def correct_decision(scores: np.ndarray, truth: np.ndarray, threshold: float) -> np.ndarray:
    """Sect. 7.1.2: asked to "make a sound", the robot picks the pair of highest confidence.

    Returns the probability that the pick makes a sound: 0 when no pair is predicted to sound
    (the model knows no way to make one), else the fraction of sound-making pairs among the
    pairs tied at the highest confidence (the robot picks one of them at random).
    """
    scores = np.asarray(scores, float)
    truth = np.broadcast_to(np.asarray(truth, bool), scores.shape)
    best = scores.max(axis=-1, keepdims=True)
    tied = scores == best
    hits = (tied & truth).sum(axis=-1) / tied.sum(axis=-1)
    return np.where(best[..., 0] > threshold, hits, 0.0)


def evaluate(scores: np.ndarray, truth: np.ndarray, threshold: float) -> dict[str, np.ndarray]:
    """Recall, accuracy, precision and correct decision of confidences ``scores``."""
    predicted = np.asarray(scores) > threshold
    return {
        "recall": recall(predicted, truth),
        "accuracy": accuracy(predicted, truth),
        "precision": precision(predicted, truth),
        "correct_decision": correct_decision(scores, truth, threshold),
    }
