"""The blob detector on rendered frames whose ground truth is known (playmates_sim.render)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from playmates.perception.blobs import BlobDetector, DetectorSettings, draw_blobs
from playmates.perception.camera import load_camera
from playmates.perception.templates import load_templates
from playmates_sim.render import CameraPose, Lighting, Occluder, Renderer, SceneObject

CAMERA = load_camera()
TEMPLATES = load_templates()
SMALL, LARGE = TEMPLATES.sizes["small"] / 2, TEMPLATES.sizes["large"] / 2

#: The physical playground as Jimmy sees it from home (hw/playground.yaml).
PLAYGROUND = [
    SceneObject(0.80, 0.36, "green", SMALL, "small-green", "small"),
    SceneObject(0.80, 0.12, "pink", LARGE, "large-pink", "large"),
    SceneObject(0.80, -0.12, "pink", SMALL, "small-pink", "small"),
    SceneObject(0.80, -0.36, "green", LARGE, "large-green", "large"),
]
HOME = CameraPose(0.0, 0.0, 0.0, 0.45)


def match(blobs, truth):
    """Pair each visible ground-truth object with the nearest blob of its colour."""
    pairs = []
    for t in truth:
        same = [b for b in blobs if b.colour == t.colour]
        assert same, f"{t.id}: no {t.colour} blob found among {[(b.colour, b.bbox) for b in blobs]}"
        best = min(same, key=lambda b: math.hypot(b.centroid_x - t.visible_centroid[0],
                                                  b.centroid_y - t.visible_centroid[1]))
        pairs.append((t, best))
    return pairs


def check(blobs, truth, centroid_px=3.0, distance_tol=0.10):
    pairs = match(blobs, truth)
    assert len({id(b) for _t, b in pairs}) == len(pairs), "two objects were reported as one blob"
    for t, b in pairs:
        err = math.hypot(b.centroid_x - t.visible_centroid[0], b.centroid_y - t.visible_centroid[1])
        assert err <= centroid_px, f"{t.id}: centroid off by {err:.1f} px"
        assert b.size_class == t.size_class, f"{t.id}: size {b.size_class!r} (diameter {b.diameter:.3f} m)"
        assert abs(b.distance - t.distance) <= distance_tol * t.distance + 0.01, \
            f"{t.id}: distance {b.distance:.3f} m, truly {t.distance:.3f} m"
        assert abs(b.bearing - t.bearing) <= math.radians(2.0), f"{t.id}: bearing {b.bearing:.3f}, truly {t.bearing:.3f}"
    return pairs


@pytest.fixture(scope="module")
def renderer():
    return Renderer(CAMERA)


@pytest.fixture(scope="module")
def detector():
    return BlobDetector(TEMPLATES, CAMERA)


@pytest.mark.parametrize("level, gradient", [(0.45, 0.0), (1.0, 0.0), (1.3, 0.0), (0.8, 0.6)],
                         ids=["dim", "normal", "bright", "uneven"])
@pytest.mark.parametrize("noise", [0.0, 6.0], ids=["clean", "noisy"])
def test_playground_under_light_and_noise(renderer, detector, level, gradient, noise):
    rng = np.random.default_rng(7)
    frame = renderer.render(PLAYGROUND, HOME, Lighting(level, gradient), noise=noise, rng=rng)
    blobs = detector.detect(frame.image, HOME.neck_tilt)
    # Two objects of each colour, each its own blob, nothing else.
    assert sorted(b.colour for b in blobs) == ["green", "green", "pink", "pink"]
    check(blobs, frame.truth)


def test_distractor_colours_are_not_taken_for_objects(renderer, detector):
    distractors = [SceneObject(0.55, 0.25, "red", LARGE), SceneObject(0.55, -0.25, "yellow", LARGE),
                   SceneObject(0.50, 0.0, "purple", SMALL), SceneObject(0.65, 0.05, "white", SMALL)]
    frame = renderer.render(PLAYGROUND + distractors, HOME, Lighting(1.0, 0.3), noise=4.0,
                            rng=np.random.default_rng(3))
    blobs = detector.detect(frame.image, HOME.neck_tilt)
    assert sorted(b.colour for b in blobs) == ["green", "green", "pink", "pink"]
    check(blobs, frame.truth[:4])


def test_all_four_paper_colours_at_approach_distances(renderer, detector):
    # The approach: the robot stands so the object is close, middle or far (docs/architecture.md)
    # and looks down more the closer it is.
    for distance, tilt in ((0.10, 0.95), (0.17, 0.80), (0.24, 0.70)):
        x = CAMERA.base_front + distance
        objects = [SceneObject(x, 0.0, "blue", LARGE, "large-blue", "large"),
                   SceneObject(x + 0.06, 0.14, "orange", SMALL, "small-orange", "small")]
        frame = renderer.render(objects, CameraPose(0, 0, 0, tilt), Lighting(0.9, 0.3), noise=3.0,
                                rng=np.random.default_rng(11))
        blobs = detector.detect(frame.image, tilt)
        assert sorted(b.colour for b in blobs) == ["blue", "orange"]
        check(blobs, frame.truth, distance_tol=0.06)


def test_partly_occluded_object_keeps_its_size_and_distance(renderer, detector):
    # A pole (e.g. the partner's arm) in front of the large green sphere cuts it in two.
    pole = Occluder(0.65, -0.295, 0.02, 0.4)
    frame = renderer.render(PLAYGROUND, HOME, Lighting(1.0), noise=3.0, occluders=[pole],
                            rng=np.random.default_rng(5))
    hidden = frame.truth[3]
    assert 0.6 < hidden.visible_fraction < 0.95, "the pole should hide part of large-green"
    blobs = detector.detect(frame.image, HOME.neck_tilt)
    greens = [b for b in blobs if b.colour == "green"]
    assert len(greens) == 2, "the two fragments of large-green must be merged into one blob"
    large = max(greens, key=lambda b: b.area)
    assert large.fragments == 2
    check(blobs, frame.truth, centroid_px=4.0)


def test_two_objects_of_one_colour_side_by_side_stay_apart(renderer, detector):
    objects = [SceneObject(0.60, 0.05, "pink", SMALL, "a", "small"),
               SceneObject(0.60, -0.03, "pink", SMALL, "b", "small")]
    frame = renderer.render(objects, HOME, Lighting(1.0), noise=3.0, rng=np.random.default_rng(2))
    blobs = detector.detect(frame.image, HOME.neck_tilt)
    assert [b.colour for b in blobs] == ["pink", "pink"]
    check(blobs, frame.truth)


def test_without_neck_angle_only_image_measurements(renderer, detector):
    frame = renderer.render(PLAYGROUND, HOME)
    blobs = detector.detect(frame.image)
    assert len(blobs) == 4
    assert all(b.size_class == "" and math.isnan(b.distance) for b in blobs)


def test_half_resolution_camera(detector):
    small_cam = CAMERA.scaled(320, 240)
    frame = Renderer(small_cam).render(PLAYGROUND, HOME, Lighting(1.0, 0.3), noise=3.0,
                                       rng=np.random.default_rng(1))
    blobs = BlobDetector(TEMPLATES, CAMERA, DetectorSettings(scale=1)).detect(frame.image, HOME.neck_tilt)
    assert sorted(b.colour for b in blobs) == ["green", "green", "pink", "pink"]
    check(blobs, frame.truth, centroid_px=2.0)


def test_dark_frame_gives_no_blobs(renderer, detector):
    frame = renderer.render(PLAYGROUND, HOME, Lighting(0.05), noise=4.0, rng=np.random.default_rng(0))
    assert detector.detect(frame.image, HOME.neck_tilt) == []


def test_bad_image_is_refused(detector):
    from playmates.perception import PerceptionError

    with pytest.raises(PerceptionError, match="BGR8"):
        detector.detect(np.zeros((480, 640), np.uint8))


def test_run_time_template_change_takes_effect(renderer):
    detector = BlobDetector(TEMPLATES, CAMERA)
    frame = renderer.render(PLAYGROUND, HOME)
    assert sum(b.colour == "pink" for b in detector.detect(frame.image, 0.45)) == 2
    # Narrow pink's hue range so it no longer contains the rendered pink.
    detector.set_template(TEMPLATES.colours["pink"].with_values(hue_min=150, hue_max=155))
    assert sum(b.colour == "pink" for b in detector.detect(frame.image, 0.45)) == 0


def test_debug_image_marks_every_blob(renderer, detector):
    frame = renderer.render(PLAYGROUND, HOME)
    blobs = detector.detect(frame.image, HOME.neck_tilt)
    debug = draw_blobs(frame.image, blobs, TEMPLATES)
    assert debug.shape == frame.image.shape
    for b in blobs:
        x, y, w, h = b.bbox
        # The outline is drawn in the colour's display colour on the box's top edge.
        edge = debug[y, x + w // 2]
        assert tuple(int(c) for c in edge) == TEMPLATES.colours[b.colour].display


@pytest.mark.parametrize("y", [0.40, 0.44], ids=["88%-in-view", "53%-in-view"])
def test_object_cut_by_the_image_border(renderer, detector, y):
    frame = renderer.render([SceneObject(0.80, y, "green", LARGE, "large-green", "large")], HOME,
                            Lighting(1.0), noise=3.0, rng=np.random.default_rng(4))
    assert frame.truth[0].visible_fraction < 0.9
    (blob,) = detector.detect(frame.image, HOME.neck_tilt)
    assert blob.bbox[0] == 0
    check([blob], frame.truth)
