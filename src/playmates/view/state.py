"""What the view shows, kept from plain values, and what changed since a page last heard.

The ROS side (:mod:`playmates.view.node`) turns each message into plain values and calls one
``on_*`` method; the web side asks :meth:`ViewState.changes` for everything a page has not seen
yet, as one JSON-ready dict. Nothing here imports ROS, so tests feed it by hand.

Two kinds of sections per robot:

- *latest* sections (``image``, ``blobs``, ``saliencies``, ``model``, ``predictions``,
  ``decision``): only the newest value matters; each carries a revision, and a page gets the
  value again only when the revision moved;
- *logs* (``timeline``, ``interactions``, ``levels``, ``sound_events``, ``choices``):
  append-only, bounded; a page gets the items appended since its last count.

A page's :class:`Cursor` remembers both. Camera frames are kept raw and JPEG-encoded only when
a page is sent one (once per frame, however many pages), so a view nobody looks at costs little.
"""

from __future__ import annotations

import base64
import math
import threading
import time
from collections import deque
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from playmates.switching import split_label
from playmates.view import ViewError

__all__ = ["LATEST", "LOGS", "Cursor", "ViewState", "action_text", "level_dbfs"]

#: Sections of which only the newest value is shown.
LATEST = ("image", "blobs", "saliencies", "model", "predictions", "decision")
#: Append-only sections and how many items each keeps per robot.
LOGS: dict[str, int] = {"timeline": 5000, "interactions": 5000, "levels": 1200,
                        "sound_events": 500, "choices": 2000}
#: The level of digital silence (and of an empty chunk), dBFS.
SILENCE_DBFS = -120.0


def _num(value: Any) -> float | None:
    """A float for JSON: NaN and infinities (which JSON cannot carry) become None."""
    value = float(value)
    return value if math.isfinite(value) else None


def action_text(action_type: str, parameters: Mapping[str, str]) -> str:
    """``poke speed=fast distance=close`` (distance last, as the learner's action strings)."""
    params = sorted(parameters.items(), key=lambda kv: (kv[0] == "distance", kv[0]))
    return " ".join([action_type, *(f"{k}={v}" for k, v in params)])


def level_dbfs(samples: np.ndarray) -> float:
    """RMS level of signed 16-bit samples in dB relative to full scale."""
    if samples.size == 0:
        return SILENCE_DBFS
    rms = float(np.sqrt(np.mean(np.square(samples.astype(np.float64)))))
    return max(SILENCE_DBFS, 20.0 * math.log10(rms / 32768.0)) if rms > 0 else SILENCE_DBFS


@dataclass
class Cursor:
    """What one page has been sent: revisions of latest sections, item counts of logs."""

    revisions: dict[str, int] = field(default_factory=dict)
    counts: dict[str, int] = field(default_factory=dict)
    started: bool = False


@dataclass
class _Log:
    items: deque
    total: int = 0     # items ever appended (the deque keeps the last maxlen)

    def append(self, item: dict[str, Any]) -> None:
        self.items.append(item)
        self.total += 1

    def since(self, count: int) -> list[dict[str, Any]]:
        first = self.total - len(self.items)
        return list(self.items)[max(0, count - first):]


@dataclass
class _Frame:
    revision: int
    image: np.ndarray          # BGR, as OpenCV wants it
    stamp: float
    jpeg: str | None = None    # base64, made when first sent


class ViewState:
    """Everything the page shows of ``robots``, fed from any thread."""

    def __init__(self, robots: Sequence[str], *, image_rate: float = 5.0, level_bin: float = 0.1,
                 jpeg_quality: int = 80, clock: Callable[[], float] = time.monotonic,
                 wall: Callable[[], float] = time.time) -> None:
        if not robots:
            raise ViewError("give at least one robot to show (--robots jimmy jenny)")
        if len(set(robots)) != len(robots):
            raise ViewError(f"robot names repeat: {' '.join(robots)}")
        if image_rate <= 0 or level_bin <= 0:
            raise ViewError(f"image rate and level bin must be positive, got {image_rate}, {level_bin}")
        self.robots = tuple(robots)
        self.image_period = 1.0 / image_rate
        self.level_bin = level_bin
        self.jpeg_quality = int(jpeg_quality)
        self.clock, self.wall = clock, wall
        self.listeners: list[Callable[[], None]] = []
        self._lock = threading.Lock()
        self._revision = 0
        self._latest: dict[str, tuple[int, Any]] = {}
        self._logs = {f"{r}/{name}": _Log(deque(maxlen=size)) for r in self.robots for name, size in LOGS.items()}
        self._frames: dict[str, _Frame] = {}
        self._frame_kept: dict[str, float] = {}
        self._open_bin: dict[str, tuple[int, float]] = {}
        self._sequences: dict[str, set[int]] = {r: set() for r in self.robots}
        self._last_choice: dict[str, tuple] = {}
        self._last_saliencies: dict[str, dict[str, float]] = {}
        self.turn: tuple[int, dict[str, Any]] | None = None
        self.latest_stamp = 0.0
        self.received = 0          # messages handed in
        self.frames_encoded = 0

    # ---- inputs (any thread) -------------------------------------------------------------
    def _robot(self, robot: str) -> str:
        if robot not in self._sequences:
            raise ViewError(f"robot {robot!r} is not shown; the view shows {', '.join(self.robots)}")
        return robot

    def _changed(self) -> None:
        for listener in list(self.listeners):
            listener()

    def _set(self, key: str, value: Any) -> None:
        self._revision += 1
        self._latest[key] = (self._revision, value)

    def _stamp(self, stamp: float) -> None:
        self.latest_stamp = max(self.latest_stamp, stamp)

    def on_image(self, robot: str, image: np.ndarray, stamp: float) -> bool:
        """A camera frame (H x W x 3 BGR or H x W mono); kept at most ``image_rate`` per second."""
        self._robot(robot)
        now = self.clock()
        with self._lock:
            self.received += 1
            if now - self._frame_kept.get(robot, -math.inf) < self.image_period:
                return False
            self._frame_kept[robot] = now
            self._revision += 1
            self._frames[robot] = _Frame(self._revision, image, stamp)
            self._stamp(stamp)
        self._changed()
        return True

    def on_blobs(self, robot: str, stamp: float, blobs: Iterable[Mapping[str, Any]]) -> None:
        """The blobs of one frame: colour, size_class, bbox_x/y/width/height, centroid, area, bearing, distance."""
        self._robot(robot)
        items = [{"colour": b["colour"], "size_class": b.get("size_class", ""),
                  "x": int(b["bbox_x"]), "y": int(b["bbox_y"]), "w": int(b["bbox_width"]), "h": int(b["bbox_height"]),
                  "cx": _num(b.get("centroid_x", math.nan)), "cy": _num(b.get("centroid_y", math.nan)),
                  "area": int(b.get("area", 0)), "bearing": _num(b.get("bearing", math.nan)),
                  "distance": _num(b.get("distance", math.nan))} for b in blobs]
        with self._lock:
            self.received += 1
            previous = self._latest.get(f"{robot}/blobs")
            if previous is not None and not items and not previous[1]["blobs"]:
                return  # still nothing in sight: no news for the page
            self._set(f"{robot}/blobs", {"t": stamp, "blobs": items})
            self._stamp(stamp)
        self._changed()

    def on_audio(self, robot: str, stamp: float, samples: np.ndarray) -> None:
        """A microphone chunk: its level goes into bins of ``level_bin`` seconds (the loudest chunk)."""
        self._robot(robot)
        level = level_dbfs(samples)
        closed = None
        with self._lock:
            self.received += 1
            index = math.floor(stamp / self.level_bin)
            open_bin = self._open_bin.get(robot)
            if open_bin is not None and open_bin[0] == index:
                self._open_bin[robot] = (index, max(open_bin[1], level))
                return
            if open_bin is not None:
                closed = {"t": round(open_bin[0] * self.level_bin, 6), "level": round(open_bin[1], 2)}
                self._logs[f"{robot}/levels"].append(closed)
            self._open_bin[robot] = (index, level)
            self._stamp(stamp)
        if closed is not None:
            self._changed()

    def on_sound_event(self, robot: str, stamp: float, duration: float, pitch: float, level: float,
                       snr: float) -> None:
        self._robot(robot)
        with self._lock:
            self.received += 1
            self._logs[f"{robot}/sound_events"].append(
                {"t": stamp, "duration": _num(duration), "pitch": _num(pitch), "level": _num(level), "snr": _num(snr)})
            self._stamp(stamp)
        self._changed()

    def on_state(self, robot: str, stamp: float, state: Mapping[str, Any]) -> None:
        """A BehaviourState: role, state, previous_state, interaction, budget, target_*, failure, detail."""
        self._robot(robot)
        item = {"t": stamp, **{k: state.get(k, "") for k in (
            "role", "state", "previous_state", "target_object", "target_action", "failure", "detail")},
            "interaction": int(state.get("interaction", 0)), "budget": int(state.get("budget", 0))}
        with self._lock:
            self.received += 1
            log = self._logs[f"{robot}/timeline"]
            if log.items and {**log.items[-1], "t": stamp} == item:
                return  # the same transition again (a late joiner's replay of the latched history)
            log.append(item)
            self._stamp(stamp)
        self._changed()

    def on_saliencies(self, robot: str, stamp: float, strategy: str, interaction: int, update_source: str,
                      objects: Iterable[tuple[str, str, float]], actions: Iterable[tuple[str, str, float]]) -> None:
        """The learner's attention after an update (the paper's Fig. 2) and the strategy now choosing."""
        self._robot(robot)
        switcher, chosen = split_label(strategy)
        objects = [(a, v, _num(s)) for a, v, s in objects]
        actions = [(a, v, _num(s)) for a, v, s in actions]
        now = {f"{a}={v}": s for a, v, s in (*objects, *actions)}
        with self._lock:
            self.received += 1
            previous = self._last_saliencies.get(robot, {})
            self._last_saliencies[robot] = now
            self._set(f"{robot}/saliencies", {
                "t": stamp, "strategy": strategy, "switcher": switcher, "chosen": chosen,
                "interaction": int(interaction), "update_source": update_source,
                "objects": objects, "actions": actions, "previous": previous})
            choice = (int(interaction), update_source, strategy)
            if self._last_choice.get(robot) != choice:
                self._last_choice[robot] = choice
                self._logs[f"{robot}/choices"].append(
                    {"t": stamp, "interaction": int(interaction), "update_source": update_source,
                     "switcher": switcher, "chosen": chosen})
            self._stamp(stamp)
        self._changed()

    def on_interaction(self, robot: str, record: Mapping[str, Any]) -> bool:
        """An Interaction record (the plain form of playmates_ros.records); each sequence once."""
        self._robot(robot)
        sequence = int(record["sequence"])
        switcher, chosen = split_label(record.get("strategy", ""))
        stamp = float(record.get("stamp", 0.0))
        item = {"t": stamp, "rx": self.wall(), "robot": record.get("robot", robot), "sequence": sequence,
                "object_id": record["object_id"],
                "action": action_text(record["action_type"], record.get("parameters", {})),
                "context": dict(record.get("context", {})), "sound": bool(record["sound"]),
                "sound_level": _num(record["sound_level"]) if record.get("sound_level") is not None else None,
                "strategy": record.get("strategy", ""), "switcher": switcher, "chosen": chosen,
                "demonstration": record.get("demonstration", "")}
        with self._lock:
            self.received += 1
            if sequence in self._sequences[robot]:
                return False
            self._sequences[robot].add(sequence)
            self._logs[f"{robot}/interactions"].append(item)
            self._stamp(stamp)
        self._changed()
        return True

    def on_model(self, robot: str, stamp: float, model: Mapping[str, Any]) -> None:
        """A ModelState: version, trained, examples, positives, test_cases, recall, accuracy, ..."""
        self._robot(robot)
        value = {"t": stamp, **{k: (_num(v) if isinstance(v, float) else v) for k, v in model.items()}}
        with self._lock:
            self.received += 1
            self._set(f"{robot}/model", value)
        self._changed()

    def on_predictions(self, robot: str, stamp: float, version: int,
                       predictions: Iterable[tuple[str, str, bool, float]]) -> None:
        """The model's (object_id, action, sound, confidence) for every pair of the layout."""
        self._robot(robot)
        cells = [(o, a, bool(s), _num(c)) for o, a, s, c in predictions]
        value = {"t": stamp, "version": int(version),
                 "objects": list(dict.fromkeys(o for o, *_ in cells)),
                 "actions": list(dict.fromkeys(a for _, a, *_ in cells)), "cells": cells}
        with self._lock:
            self.received += 1
            self._set(f"{robot}/predictions", value)
        self._changed()

    def on_decision(self, robot: str, stamp: float, version: int, valid: bool, object_id: str,
                    action_type: str, parameters: Mapping[str, str], confidence: float) -> None:
        """The answer to "make a sound" (Sect. 7.1.2)."""
        self._robot(robot)
        value = {"t": stamp, "version": int(version), "valid": bool(valid), "object_id": object_id,
                 "action": action_text(action_type, parameters) if valid else "", "confidence": _num(confidence)}
        with self._lock:
            self.received += 1
            self._set(f"{robot}/decision", value)
        self._changed()

    def on_turn(self, stamp: float, robot: str, next_robot: str, turn: int) -> None:
        with self._lock:
            self.received += 1
            self._revision += 1
            self.turn = (self._revision, {"t": stamp, "robot": robot, "next_robot": next_robot, "turn": int(turn)})
        self._changed()

    # ---- outputs -------------------------------------------------------------------------
    def _jpeg(self, frame: _Frame) -> str:
        if frame.jpeg is None:
            import cv2  # here: a view that is never looked at needs no OpenCV

            ok, data = cv2.imencode(".jpg", frame.image, [cv2.IMWRITE_JPEG_QUALITY, self.jpeg_quality])
            if not ok:
                raise ViewError(f"OpenCV could not encode a {frame.image.shape} frame as JPEG")
            frame.jpeg = base64.b64encode(data.tobytes()).decode("ascii")
            self.frames_encoded += 1
        return frame.jpeg

    def changes(self, cursor: Cursor) -> dict[str, Any] | None:
        """What the page of ``cursor`` has not seen (everything on its first call); None if nothing.

        Advances ``cursor``. Log items come in order; a page that fell further behind than a
        log keeps gets the items still kept.
        """
        with self._lock:
            robots: dict[str, dict[str, Any]] = {}
            for robot in self.robots:
                out: dict[str, Any] = {}
                frame = self._frames.get(robot)
                key = f"{robot}/image"
                if frame is not None and cursor.revisions.get(key, 0) < frame.revision:
                    height, width = frame.image.shape[:2]
                    out["image"] = {"t": frame.stamp, "width": width, "height": height, "jpeg": self._jpeg(frame)}
                    cursor.revisions[key] = frame.revision
                for name in LATEST[1:]:
                    key = f"{robot}/{name}"
                    revision, value = self._latest.get(key, (0, None))
                    if revision > cursor.revisions.get(key, 0):
                        out[name] = value
                        cursor.revisions[key] = revision
                for name in LOGS:
                    key = f"{robot}/{name}"
                    log = self._logs[key]
                    if log.total > cursor.counts.get(key, 0):
                        out[name] = log.since(cursor.counts.get(key, 0))
                        cursor.counts[key] = log.total
                if out:
                    robots[robot] = out
            result: dict[str, Any] = {}
            if robots:
                result["robots"] = robots
            if self.turn is not None and self.turn[0] > cursor.revisions.get("turn", 0):
                result["turn"] = self.turn[1]
                cursor.revisions["turn"] = self.turn[0]
            if not cursor.started:
                cursor.started = True
                result["hello"] = {"robots": list(self.robots)}
            if not result:
                return None
            result["sim_time"] = self.latest_stamp
            result["sent"] = self.wall()
            return result
