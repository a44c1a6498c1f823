"""The blob detector in rooms it was not made in (issue 16): a seeded corpus rendered through hw/camera.yaml.

Wooden and patterned tables, brown books flat and standing, cardboard, hands, toys of other
colours, a pole in front of an object, same-colour objects close together; light levels 0.5 to
1.3 of the calibration light, white balance 10 % warm or cool, vignetting, blur and JPEG, neck
tilts 0.2 to 0.95 rad (playmates_sim.corpus). Scored by playmates.perception.evaluate. The
bigger corpus behind docs/perception.md is ``playmates perception evaluate``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from playmates.perception import evaluate as ev
from playmates.perception.blobs import BlobDetector
from playmates.perception.camera import load_camera
from playmates.perception.templates import load_templates
from playmates_sim import corpus
from playmates_sim.render import CameraPose, Lighting, Renderer, SceneObject, Surface

CAMERA = load_camera()
SHIPPED = load_templates()


@pytest.fixture(scope="module")
def frames():
    # 6 tables x 4 light levels; neck tilt and white balance drawn per frame.
    return list(corpus.scene_corpus(CAMERA, seed=16, per_cell=1))


@pytest.fixture(scope="module")
def calibrated():
    cal = corpus.calibration_frames(CAMERA, seed=1016)
    templates, results = ev.calibrate_from_frames(cal, SHIPPED, corpus.marked_samples)
    return templates, results


def tally(templates, frames):
    return ev.blob_table(ev.score_blobs(BlobDetector(templates, CAMERA), frames), "table")["all"]


def test_the_corpus_has_what_the_issue_asks_for(frames):
    conditions = [f.conditions for f in frames]
    assert {c["table"] for c in conditions} == set(corpus.TABLES)
    assert {c["light"] for c in conditions} == set(corpus.LIGHT_LEVELS)
    assert len({c["tilt"] for c in conditions}) >= 3 and len({c["white_balance"] for c in conditions}) >= 2
    names = {s.name for f in frames for s in f.surfaces}
    assert {"brown book", "oak", "walnut", "cherry"} <= names
    assert sum(len(f.render.truth) for f in frames) >= 80


def test_shipped_templates_take_no_table_book_or_hand(frames):
    total = tally(SHIPPED, frames)
    assert ev.background_false_positives(total) == 0, total.false_on
    assert total.precision >= 0.95 and total.recall >= 0.95, total.row()
    assert total.size_accuracy >= 0.95


def test_one_calibration_holds_across_tables_and_light(frames, calibrated):
    templates, results = calibrated
    assert all(not r.refused and r.false_blobs == 0 for r in results)
    scored = ev.score_blobs(BlobDetector(templates, CAMERA), frames)
    for by in ("table", "light"):
        for name, t in ev.blob_table(scored, by).items():
            # A cell holds 4-6 frames here: one miss costs ~5 %; the big corpus has the 0.95 figures.
            assert t.precision >= 0.9 and t.recall >= 0.9, (name, t.row(), dict(t.false_on))
    total = ev.blob_table(scored, "table")["all"]
    assert total.precision >= 0.95 and total.recall >= 0.95 and total.size_accuracy >= 0.95, total.row()
    assert ev.background_false_positives(total) == 0, total.false_on


def test_calibration_keeps_the_value_floor_low(calibrated):
    # Value does not lock to the calibration frames' exposure (they are all at light 1.0).
    templates, _ = calibrated
    assert all(t.value_min <= 25 for t in templates.colours.values())


def test_the_orange_of_before_lights_up_wood_and_says_so():
    old = SHIPPED.replace_colour(SHIPPED.colours["orange"].with_values(hue_min=6, hue_max=20, saturation_min=110,
                                                                        saturation_core=0))
    frame = corpus.scene_frame(Renderer(CAMERA), np.random.default_rng(3), "oak", 1.0, 0.7, "warm")
    detector = BlobDetector(old, CAMERA)
    detector.detect(frame.image, frame.tilt)
    seen = detector.coverage["orange"]
    assert seen.fraction > 0.3 and seen.coarse  # a mask that big is labelled on the coarse grid
    new = BlobDetector(SHIPPED, CAMERA)
    new.detect(frame.image, frame.tilt)
    assert new.coverage["orange"].fraction < 0.02


@pytest.mark.parametrize("gap_px", [6, 20])
@pytest.mark.parametrize("direction", [0.0, 0.8, 1.57], ids=["behind", "diagonal", "beside"])
def test_two_toys_of_one_colour_with_background_between_stay_two(direction, gap_px):
    # Near the camera (the toys 100-200 px across), one behind, diagonal from or beside the other.
    renderer = Renderer(CAMERA)
    tilt = 0.7
    a = SceneObject(0.32, -0.07 * math.sin(direction), "pink", 0.06, "a", "large")

    def draw(step: float):
        b = SceneObject(a.x + step * math.cos(direction), a.y + step * math.sin(direction), "pink", 0.06, "b", "large")
        return renderer.render([a, b], CameraPose(0, 0, 0, tilt), Lighting(0.6, 0.2), noise=3.0,
                               rng=np.random.default_rng(1))

    # Move the second toy out until gap_px of floor shows between the two images (bisection).
    near, far = 0.121, 0.5
    for _ in range(11):
        mid = 0.5 * (near + far)
        near, far = (near, mid) if _gap(draw(mid).labels) >= gap_px else (mid, far)
    frame = draw(far)
    assert all(t.visible_fraction > 0.9 for t in frame.truth)
    assert gap_px <= _gap(frame.labels) < gap_px + 3
    blobs = [bl for bl in BlobDetector(SHIPPED, CAMERA).detect(frame.image, tilt) if bl.colour == "pink"]
    assert len(blobs) == 2, blobs
    assert sorted(b.size_class for b in blobs) == ["large", "large"]


def _gap(labels: np.ndarray) -> float:
    import cv2

    dist = cv2.distanceTransform((labels != 0).astype(np.uint8), cv2.DIST_L2, 5)
    return float(dist[labels == 1].min()) if (labels == 1).any() else math.inf


@pytest.mark.parametrize("light", [0.35, 0.5])
def test_one_toy_in_dim_light_stays_one_blob(light):
    # The shaded half of a sphere, near and large in the image, in light far below the
    # calibration's: once it fell apart into many blobs (issue 16).
    renderer = Renderer(CAMERA)
    for colour in ("pink", "blue", "green", "orange"):
        obj = SceneObject(0.30, 0.05, colour, 0.06, "near", "large")
        frame = renderer.render([obj], CameraPose(0, 0, 0, 0.95), Lighting(light, 0.3, math.pi), noise=4.0,
                                rng=np.random.default_rng(2))
        blobs = [b for b in BlobDetector(SHIPPED, CAMERA).detect(frame.image, 0.95) if b.colour == colour]
        assert len(blobs) == 1, (colour, light, blobs)
        assert blobs[0].size_class == "large"
        assert abs(blobs[0].distance - frame.truth[0].distance) < 0.03


def test_a_toy_on_a_brown_book_is_found_and_the_book_is_not(frames):
    renderer = Renderer(CAMERA)
    book = Surface(0.62, 0.0, 0.24, 0.17, corpus.Texture("plain", corpus.CLUTTER["red-brown book"]), name="book")
    table = Surface(0.9, 0.0, 2.2, 2.4, corpus.TABLES["cherry"], name="cherry")
    ball = SceneObject(0.62, 0.0, "orange", 0.03, "small-orange", "small")
    for light, tint in ((0.6, (0.9, 1.0, 1.1)), (1.0, (1.0, 1.0, 1.0)), (1.3, (1.1, 1.0, 0.91))):
        frame = renderer.render([ball], CameraPose(0, 0, 0, 0.7), Lighting(light, 0.2, tint=tint), noise=3.0,
                                rng=np.random.default_rng(5), surfaces=[table, book])
        blobs = BlobDetector(SHIPPED, CAMERA).detect(frame.image, 0.7)
        assert [(b.colour, b.size_class) for b in blobs] == [("orange", "small")], (light, blobs)
        x, y, w, h = blobs[0].bbox
        assert max(w, h) < 1.3 * 2 * math.sqrt(frame.truth[0].silhouette_pixels / math.pi)
