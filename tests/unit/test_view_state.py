"""The view's state: what a page is sent first, then only what changed (no ROS, no browser)."""

from __future__ import annotations

import base64
import json
import math

import cv2
import numpy as np
import pytest

from playmates.view import ViewError
from playmates.view.state import Cursor, ViewState, level_dbfs


class Clock:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


def record(robot: str, sequence: int, *, sound: bool = False, strategy: str = "switch-sides:blind-imitation",
           stamp: float = 10.0) -> dict:
    return {"robot": robot, "sequence": sequence, "object_id": "small-green", "action_type": "poke",
            "parameters": {"distance": "close", "speed": "fast"}, "context": {"colour": "green", "size": "small"},
            "sound": sound, "sound_level": -12.5 if sound else None, "strategy": strategy, "demonstration": "",
            "stamp": stamp}


def test_a_page_gets_everything_first_then_only_what_changed():
    state = ViewState(["jimmy", "jenny"], wall=lambda: 100.0)
    state.on_interaction("jimmy", record("jimmy", 1))
    state.on_state("jenny", 5.0, {"role": "partner", "state": "observe", "interaction": 0, "budget": 8})
    cursor = Cursor()
    first = state.changes(cursor)
    assert first["hello"] == {"robots": ["jimmy", "jenny"]}
    assert [r["sequence"] for r in first["robots"]["jimmy"]["interactions"]] == [1]
    assert first["robots"]["jenny"]["timeline"][0]["state"] == "observe"
    assert state.changes(cursor) is None, "nothing new: nothing to send"
    state.on_interaction("jimmy", record("jimmy", 2, sound=True, stamp=20.0))
    second = state.changes(cursor)
    assert list(second["robots"]) == ["jimmy"]
    item, = second["robots"]["jimmy"]["interactions"]
    assert (item["sequence"], item["sound"], item["switcher"], item["chosen"]) == (2, True, "switch-sides", "blind-imitation")
    assert item["action"] == "poke speed=fast distance=close" and item["rx"] == 100.0
    # A second page, opened now, is sent the whole log.
    assert [r["sequence"] for r in state.changes(Cursor())["robots"]["jimmy"]["interactions"]] == [1, 2]


def test_a_record_heard_twice_is_shown_once():
    state = ViewState(["jimmy"])
    assert state.on_interaction("jimmy", record("jimmy", 1))
    assert not state.on_interaction("jimmy", record("jimmy", 1))  # the relay's resend, a late joiner's history
    assert len(state.changes(Cursor())["robots"]["jimmy"]["interactions"]) == 1


def test_saliencies_carry_the_previous_update_and_the_switchers_choice():
    state = ViewState(["jimmy"])
    state.on_saliencies("jimmy", 1.0, "switch-sides:blind-imitation", 0, "self",
                        [("colour", "green", 0.4), ("colour", "pink", 0.6)], [("action_type", "poke", 0.5)])
    cursor = Cursor()
    state.changes(cursor)
    state.on_saliencies("jimmy", 2.0, "switch-sides:stimulus-enhancement", 1, "partner",
                        [("colour", "green", 0.6), ("colour", "pink", 0.5)], [("action_type", "poke", float("nan"))])
    update = state.changes(cursor)["robots"]["jimmy"]
    sal = update["saliencies"]
    assert (sal["switcher"], sal["chosen"], sal["update_source"]) == ("switch-sides", "stimulus-enhancement", "partner")
    assert sal["previous"] == {"colour=green": 0.4, "colour=pink": 0.6, "action_type=poke": 0.5}
    assert sal["actions"] == [("action_type", "poke", None)], "NaN is no JSON: it goes as null"
    assert [c["chosen"] for c in update["choices"]] == ["stimulus-enhancement"]
    json.dumps(update, allow_nan=False)
    state.on_saliencies("jimmy", 2.0, "switch-sides:stimulus-enhancement", 1, "partner", [], [])
    assert "choices" not in state.changes(cursor)["robots"]["jimmy"], "the same choice again is not a new one"


def test_a_fixed_strategy_has_no_switcher():
    state = ViewState(["jimmy"])
    state.on_saliencies("jimmy", 1.0, "blind-mimicking", 0, "self", [], [])
    sal = state.changes(Cursor())["robots"]["jimmy"]["saliencies"]
    assert (sal["switcher"], sal["chosen"]) == (None, "blind-mimicking")


def test_camera_frames_are_thinned_to_the_image_rate_and_encoded_once_for_all_pages():
    clock = Clock()
    state = ViewState(["jimmy"], image_rate=5.0, clock=clock)
    image = np.zeros((240, 320, 3), np.uint8)
    cv2.rectangle(image, (100, 80), (140, 120), (0, 255, 0), -1)
    assert state.on_image("jimmy", image, 1.0)
    clock.t = 0.1
    assert not state.on_image("jimmy", image, 1.1), "5 frames a second: this one is too soon"
    clock.t = 0.25
    assert state.on_image("jimmy", image, 1.25)
    pages = [Cursor(), Cursor(), Cursor()]
    frames = [state.changes(c)["robots"]["jimmy"]["image"] for c in pages]
    assert state.frames_encoded == 1
    decoded = cv2.imdecode(np.frombuffer(base64.b64decode(frames[0]["jpeg"]), np.uint8), cv2.IMREAD_COLOR)
    assert decoded.shape == (240, 320, 3) and decoded[100, 120, 1] > 200 and decoded[10, 10, 1] < 30
    assert (frames[0]["width"], frames[0]["height"], frames[0]["t"]) == (320, 240, 1.25)
    assert state.changes(pages[0]) is None, "the same frame is not sent twice"


def test_nobody_looking_means_no_encoding():
    state = ViewState(["jimmy"])
    for k in range(3):
        state.on_image("jimmy", np.zeros((8, 8, 3), np.uint8), float(k))
    assert state.frames_encoded == 0


def test_blobs_are_sent_only_when_the_scene_changes():
    state = ViewState(["jimmy"])
    cursor = Cursor()
    blob = {"colour": "green", "size_class": "small", "bbox_x": 10, "bbox_y": 20, "bbox_width": 30,
            "bbox_height": 25, "centroid_x": 25.0, "centroid_y": 32.0, "area": 600, "bearing": 0.1,
            "distance": float("nan")}
    state.on_blobs("jimmy", 1.0, [])
    state.changes(cursor)
    state.on_blobs("jimmy", 1.2, [])
    assert state.changes(cursor) is None, "empty again: no news"
    state.on_blobs("jimmy", 1.4, [blob])
    (shown,) = state.changes(cursor)["robots"]["jimmy"]["blobs"]["blobs"]
    assert (shown["x"], shown["y"], shown["w"], shown["h"], shown["distance"]) == (10, 20, 30, 25, None)


def test_audio_levels_are_binned_and_sound_events_kept():
    state = ViewState(["jimmy"], level_bin=0.1)
    quiet = np.full(512, 32, np.int16)
    loud = (np.sin(np.linspace(0, 200, 512)) * 16000).astype(np.int16)
    for k, samples in enumerate([quiet, loud, quiet, quiet]):
        state.on_audio("jimmy", 1.0 + k * 0.032, samples)   # chunks of one bin (1.0-1.1)
    state.on_audio("jimmy", 1.13, quiet)                      # the next bin closes the first
    state.on_sound_event("jimmy", 1.05, 0.3, 2500.0, -9.0, 25.0)
    update = state.changes(Cursor())["robots"]["jimmy"]
    (level,) = update["levels"]
    assert level["t"] == pytest.approx(1.0) and level["level"] == pytest.approx(level_dbfs(loud), abs=0.01)
    assert level_dbfs(loud) > -10 > -40 > level_dbfs(quiet)
    assert update["sound_events"] == [{"t": 1.05, "duration": pytest.approx(0.3), "pitch": 2500.0,
                                       "level": -9.0, "snr": 25.0}]
    assert level_dbfs(np.zeros(0, np.int16)) == level_dbfs(np.zeros(4, np.int16)) == -120.0


def test_timeline_skips_a_replayed_transition_and_logs_are_bounded():
    state = ViewState(["jimmy"])
    st = {"role": "learner", "state": "approach", "previous_state": "observe", "interaction": 0, "budget": 8}
    state.on_state("jimmy", 1.0, st)
    state.on_state("jimmy", 1.0, st)
    state.on_state("jimmy", 2.0, {**st, "state": "act", "previous_state": "approach"})
    assert [s["state"] for s in state.changes(Cursor())["robots"]["jimmy"]["timeline"]] == ["approach", "act"]
    cursor = Cursor()
    state.changes(cursor)
    for k in range(1300):
        state.on_audio("jimmy", 10.05 + k * 0.1, np.full(64, 100, np.int16))
    levels = state.changes(cursor)["robots"]["jimmy"]["levels"]
    assert len(levels) == 1200, "a page that fell behind gets what is still kept"
    assert levels[-1]["t"] == pytest.approx(10.0 + 1298 * 0.1)


def test_model_predictions_and_decision_go_as_json():
    state = ViewState(["jimmy"])
    state.on_model("jimmy", 3.0, {"version": 2, "trained": True, "examples": 8, "recall": math.nan})
    state.on_predictions("jimmy", 3.0, 2, [("small-green", "poke speed=fast distance=close", True, 0.9),
                                           ("large-pink", "poke speed=fast distance=close", False, 0.1),
                                           ("small-green", "grasp width=small distance=far", False, math.nan)])
    state.on_decision("jimmy", 3.0, 2, True, "small-green", "poke", {"speed": "fast", "distance": "close"}, 0.9)
    update = state.changes(Cursor())
    json.dumps(update, allow_nan=False)
    jimmy = update["robots"]["jimmy"]
    assert jimmy["model"]["recall"] is None
    assert jimmy["predictions"]["objects"] == ["small-green", "large-pink"]
    assert jimmy["predictions"]["actions"] == ["poke speed=fast distance=close", "grasp width=small distance=far"]
    assert jimmy["decision"]["action"] == "poke speed=fast distance=close"


def test_listeners_hear_of_every_change():
    state = ViewState(["jimmy"])
    heard = []
    state.listeners.append(lambda: heard.append(1))
    state.on_interaction("jimmy", record("jimmy", 1))
    state.on_turn(1.0, "jimmy", "jenny", 1)
    assert len(heard) == 2


def test_bad_robots_are_refused_by_name():
    with pytest.raises(ViewError, match="at least one robot"):
        ViewState([])
    with pytest.raises(ViewError, match="repeat"):
        ViewState(["jimmy", "jimmy"])
    state = ViewState(["jimmy"])
    with pytest.raises(ViewError, match="'jenny' is not shown"):
        state.on_interaction("jenny", record("jenny", 1))
