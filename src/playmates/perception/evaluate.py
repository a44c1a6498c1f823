"""Scoring the detectors against ground truth: blob precision, recall and size class; sound detection.

``score_frame`` matches the blobs of one frame to the objects a renderer says are there (same
colour, boxes overlapping by IoU >= 0.5, each object at most once) and says what each false
positive lies on (a table, a book, a hand, another object). ``BlobTally`` adds frames up and
``blob_table`` breaks them down by a condition (table, light, white balance, neck tilt).
``score_sound`` does the same for sound events against the rattles of a clip. Frames and clips
are duck-typed (render truth and labels; audio and rattle spans), so this module needs neither
the simulator nor ROS; playmates_sim.corpus makes them and ``playmates perception evaluate``
prints the tables.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from playmates.perception.blobs import Blob

#: An object counts as expected when this much of it is visible (fraction and pixels at 640 px width).
MIN_VISIBLE_FRACTION = 0.5
MIN_VISIBLE_PIXELS = 60


def _iou(a: tuple[int, int, int, int], b: tuple[int, int, int, int]) -> float:
    ax0, ay0, aw, ah = a
    bx0, by0, bw, bh = b
    ix = max(0, min(ax0 + aw, bx0 + bw) - max(ax0, bx0))
    iy = max(0, min(ay0 + ah, by0 + bh) - max(ay0, by0))
    inter = ix * iy
    union = aw * ah + bw * bh - inter
    return inter / union if union else 0.0


@dataclass
class FrameScore:
    """One frame: true and false positives, misses, size classes right, and where the false positives lie."""

    tp: int = 0
    fp: int = 0
    fn: int = 0
    size_right: int = 0
    distance_errors: list[float] = field(default_factory=list)
    false_on: Counter = field(default_factory=Counter)
    missed: list[str] = field(default_factory=list)


def score_frame(blobs: Sequence[Blob], truth: Sequence[Any], labels: np.ndarray, colours: Iterable[str],
                name_of: Callable[[int], str], width: int | None = None) -> FrameScore:
    """Match ``blobs`` to the visible objects of a template colour in ``truth`` (render ground truth)."""
    colours = set(colours)
    scale = ((width or labels.shape[1]) / 640.0) ** 2
    boxes: dict[int, tuple[int, int, int, int]] = {}
    for i, t in enumerate(truth):
        if t.colour in colours and t.visible_pixels:
            ys, xs = np.nonzero(labels == i)
            if len(xs):
                boxes[i] = (int(xs.min()), int(ys.min()), int(xs.max() - xs.min() + 1), int(ys.max() - ys.min() + 1))
    expected = {i for i in boxes
                if truth[i].visible_fraction >= MIN_VISIBLE_FRACTION and truth[i].visible_pixels >= MIN_VISIBLE_PIXELS * scale}
    pairs = sorted(((_iou(b.bbox, boxes[i]), k, i) for k, b in enumerate(blobs) for i in boxes
                    if truth[i].colour == b.colour), reverse=True)
    used_blobs: set[int] = set()
    used_truth: set[int] = set()
    score = FrameScore()
    for iou, k, i in pairs:
        if iou < 0.5 or k in used_blobs or i in used_truth:
            continue
        used_blobs.add(k)
        used_truth.add(i)
        if i in expected:
            score.tp += 1
            blob, t = blobs[k], truth[i]
            score.size_right += int(blob.size_class == t.size_class)
            if math.isfinite(blob.distance):
                score.distance_errors.append(abs(blob.distance - t.distance))
    for i in expected - used_truth:
        score.fn += 1
        score.missed.append(truth[i].id or truth[i].colour)
    height, width_px = labels.shape
    for k, blob in enumerate(blobs):
        if k in used_blobs:
            continue
        x = min(max(int(round(blob.centroid_x)), 0), width_px - 1)
        y = min(max(int(round(blob.centroid_y)), 0), height - 1)
        label = int(labels[y, x])
        if label < 0:
            bx, by, bw, bh = blob.bbox
            window = labels[max(by, 0):by + bh, max(bx, 0):bx + bw]
            values, counts = np.unique(window, return_counts=True)
            label = int(values[np.argmax(counts)]) if len(values) else label
        if label >= 0 and truth[label].colour == blob.colour and label in boxes and label not in expected:
            continue  # a piece of an object mostly hidden or out of view: neither right nor wrong
        if label >= 0 and truth[label].colour in colours:
            what = "piece or merge of an object" if truth[label].colour == blob.colour else "another colour's object"
        else:
            what = name_of(label)
        score.fp += 1
        score.false_on[f"{blob.colour} on {what}"] += 1
    return score


@dataclass
class BlobTally:
    """Sums of frame scores."""

    frames: int = 0
    tp: int = 0
    fp: int = 0
    fn: int = 0
    size_right: int = 0
    distance_errors: list[float] = field(default_factory=list)
    false_on: Counter = field(default_factory=Counter)

    def add(self, s: FrameScore) -> None:
        self.frames += 1
        self.tp += s.tp
        self.fp += s.fp
        self.fn += s.fn
        self.size_right += s.size_right
        self.distance_errors += s.distance_errors
        self.false_on.update(s.false_on)

    @property
    def precision(self) -> float:
        return self.tp / (self.tp + self.fp) if self.tp + self.fp else math.nan

    @property
    def recall(self) -> float:
        return self.tp / (self.tp + self.fn) if self.tp + self.fn else math.nan

    @property
    def size_accuracy(self) -> float:
        return self.size_right / self.tp if self.tp else math.nan

    def row(self) -> dict[str, float]:
        d = np.asarray(self.distance_errors)
        return {"frames": self.frames, "objects": self.tp + self.fn, "tp": self.tp, "fp": self.fp, "fn": self.fn,
                "precision": self.precision, "recall": self.recall, "size_class": self.size_accuracy,
                "distance_p90_mm": float(np.percentile(d, 90) * 1e3) if len(d) else math.nan}


def blob_table(scored: Iterable[tuple[dict[str, Any], FrameScore]], by: str) -> dict[str, BlobTally]:
    """Tallies per value of condition ``by`` (plus "all")."""
    out: dict[str, BlobTally] = {"all": BlobTally()}
    for conditions, s in scored:
        out["all"].add(s)
        out.setdefault(f"{by}={conditions[by]}", BlobTally()).add(s)
    return out


def format_blob_rows(rows: dict[str, BlobTally]) -> str:
    """A fixed-width table of tallies."""
    lines = [f"{'':22} {'frames':>6} {'objects':>7} {'TP':>5} {'FP':>4} {'FN':>4} {'precision':>9} {'recall':>7} "
             f"{'size':>6} {'dist p90':>9}"]
    for name, t in rows.items():
        r = t.row()
        lines.append(f"{name:22} {r['frames']:6d} {r['objects']:7d} {r['tp']:5d} {r['fp']:4d} {r['fn']:4d} "
                     f"{r['precision']:9.3f} {r['recall']:7.3f} {r['size_class']:6.3f} {r['distance_p90_mm']:6.0f} mm")
    return "\n".join(lines)


# -- sound ---------------------------------------------------------------------------------------

@dataclass
class SoundTally:
    """Rattles heard, and false alarms over the seconds of audio scored."""

    rattles: int = 0
    detected: int = 0
    false_alarms: int = 0
    seconds: float = 0.0

    def add(self, detected_onsets: Sequence[float], rattles: Sequence[tuple[float, float]], seconds: float,
            tolerance: float = 0.15) -> None:
        used: set[int] = set()
        for onset, length in rattles:
            for k, t in enumerate(detected_onsets):
                if k not in used and onset - tolerance <= t <= onset + length + tolerance:
                    used.add(k)
                    self.detected += 1
                    break
        self.rattles += len(rattles)
        self.false_alarms += len(detected_onsets) - len(used)
        self.seconds += seconds

    @property
    def rate(self) -> float:
        return self.detected / self.rattles if self.rattles else math.nan

    @property
    def false_per_10_minutes(self) -> float:
        return self.false_alarms / (self.seconds / 600.0) if self.seconds else math.nan


# -- the corpus run ``playmates perception evaluate`` does ---------------------------------------

#: What counts as the room's background in the false-positive breakdown (not another toy).
BACKGROUND_WORDS = ("floor", "oak", "walnut", "cherry", "check", "print", "book", "cardboard", "skin", "room",
                    "occluder")


def background_false_positives(tally: BlobTally) -> int:
    """False positives on a table, a book, cardboard, a hand, the room or a standing board."""
    return sum(n for what, n in tally.false_on.items() if any(w in what.split(" on ", 1)[1] for w in BACKGROUND_WORDS))


def calibrate_from_frames(frames: Sequence[Any], templates: Any, marked: Callable[[Sequence[Any], str], list],
                          colours: Sequence[str] | None = None) -> tuple[Any, list[Any]]:
    """One calibration of every template colour from ``frames`` (``marked(frames, colour)`` gives the
    samples); returns the new templates and the Calibration of each colour."""
    from playmates.perception.calibration import calibrate

    results = []
    for name in colours or list(templates.colours):
        result = calibrate(name, marked(frames, name), templates.colours[name], templates=templates)
        templates = templates.replace_colour(result.template)
        if result.white_balance is not None:
            from dataclasses import replace

            templates = replace(templates, white_balance=result.white_balance)
        results.append(result)
    return templates, results


def score_blobs(detector: Any, frames: Iterable[Any], progress: Any = None) -> list[tuple[dict[str, Any], FrameScore]]:
    """Run ``detector`` over corpus frames and score each (conditions, score)."""
    out = []
    for frame in frames:
        blobs = detector.detect(frame.image, frame.tilt)
        out.append((frame.conditions, score_frame(blobs, frame.render.truth, frame.render.labels,
                                                  detector.templates.colours, frame.surface_name)))
        if progress is not None:
            progress.update(1)
    return out


def score_sound(settings: Any, clips: Iterable[Any], progress: Any = None) -> dict[str, SoundTally]:
    """Run the sound detector over corpus clips; tallies per clip kind (rattles also per SNR)."""
    from playmates.perception.sound import SoundDetector

    tallies: dict[str, SoundTally] = {}
    for clip in clips:
        detector = SoundDetector(settings)
        pcm = np.clip(np.round(np.asarray(clip.audio) * 32767.0), -32768, 32767).astype(np.int16)
        events = []
        for i in range(0, len(pcm), settings.block_size):
            events += detector.feed(pcm[i:i + settings.block_size])
        events += detector.flush()
        if clip.rattles and "clipped" not in clip.kind:
            key = f"{clip.kind} {clip.snr_db:+.0f} dB"
        else:
            key = clip.kind
        tallies.setdefault(key, SoundTally()).add([e.onset for e in events], clip.rattles, clip.duration)
        if progress is not None:
            progress.update(1)
    return tallies


__all__ = ["BACKGROUND_WORDS", "BlobTally", "FrameScore", "SoundTally", "background_false_positives", "blob_table",
           "calibrate_from_frames", "format_blob_rows", "score_blobs", "score_frame", "score_sound",
           "MIN_VISIBLE_FRACTION", "MIN_VISIBLE_PIXELS"]
