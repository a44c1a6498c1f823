"""Colour templates, the camera model and calibration: files in, clear errors out, templates that work."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from playmates.perception import PerceptionError
from playmates.perception.blobs import BlobDetector
from playmates.perception.calibration import Sample, calibrate, load_sample, parse_region
from playmates.perception.camera import camera_from_mapping, load_camera
from playmates.perception.templates import load_templates, save_templates, templates_from_mapping
from playmates_sim.render import CameraPose, Lighting, Renderer, SceneObject

CAMERA = load_camera()
TEMPLATES = load_templates()


def test_hw_files_hold_the_papers_colours_and_sizes():
    assert list(TEMPLATES.colours) == ["pink", "blue", "green", "orange"]
    assert TEMPLATES.sizes == {"small": 0.06, "large": 0.12}
    assert (CAMERA.width, CAMERA.height) == (640, 480)


@pytest.mark.parametrize("entry, message", [
    ({"hue": [10, 20], "saturation": [80, 255], "value": [20, 255]}, "lacks area"),
    ({"hue": [10, 200], "saturation": [80, 255], "value": [20, 255], "area": [1, 9]}, "hue_max=200 is outside 0..179"),
    ({"hue": [10, 20], "saturation": [200, 80], "value": [20, 255], "area": [1, 9]}, "saturation_min=200 is above"),
    ({"hue": [10, 20], "saturation": [80, 255], "value": [20, 255], "area": [1, 9], "tint": 3}, "unknown field"),
    ({"hue": "red", "saturation": [80, 255], "value": [20, 255], "area": [1, 9]}, "hue must be a pair"),
])
def test_bad_templates_name_colour_and_field(entry, message):
    with pytest.raises(PerceptionError, match=message) as info:
        templates_from_mapping({"colours": {"teal": entry}}, "colours.yaml")
    assert "colours.yaml" in str(info.value) and "'teal'" in str(info.value)


def test_corrupted_colours_file(tmp_path):
    bad = tmp_path / "colours.yaml"
    bad.write_text("colours: {pink: [1, 2\n")
    with pytest.raises(PerceptionError, match="not valid YAML"):
        load_templates(bad)
    with pytest.raises(PerceptionError, match="not found"):
        load_templates(tmp_path / "missing.yaml")


def test_wrapping_hue_range_takes_red():
    t = templates_from_mapping({"colours": {"red": {"hue": [172, 6], "saturation": [80, 255], "value": [20, 255],
                                                    "area": [10, 1000]}}}).colours["red"]
    hsv = np.array([[[175, 200, 200], [3, 200, 200], [90, 200, 200]]], np.uint8)
    assert t.matches(hsv).tolist() == [[True, True, False]]


def test_bad_camera_file_names_the_field():
    with pytest.raises(PerceptionError, match="missing section 'mounting'"):
        camera_from_mapping({"camera": {}}, "camera.yaml")
    with pytest.raises(PerceptionError, match=r"camera.intrinsics.fx must be a finite number"):
        camera_from_mapping({"camera": {"resolution": {"width": 640, "height": 480},
                                        "intrinsics": {"fx": "wide", "fy": 1, "cx": 1, "cy": 1}},
                             "mounting": {"neck_axis": {"x": 0, "z": 0.3}, "camera_offset": {"forward": 0, "up": 0},
                                          "base_front": 0.08}}, "camera.yaml")


def test_camera_model_round_trip_and_scaling():
    tilt = 0.5
    point = np.array([[0.6, 0.1, 0.03]])
    pixel = CAMERA.project(CAMERA.base_to_optical(point, tilt))[0]
    est = CAMERA.locate_sphere(pixel[0], pixel[1], 0.0, tilt, diameter=0.06)
    assert est.x == pytest.approx(0.6, abs=1e-6) and est.y == pytest.approx(0.1, abs=1e-6)
    assert est.distance == pytest.approx(0.6 - CAMERA.base_front, abs=1e-6)
    assert est.bearing == pytest.approx(math.atan2(0.1, 0.6 - CAMERA.camera_position(tilt)[0]), abs=1e-6)
    half = CAMERA.scaled(320, 240)
    p2 = half.project(half.base_to_optical(point, tilt))[0]
    assert p2 == pytest.approx((pixel + 0.5) / 2 - 0.5, abs=1e-6)
    # At or above the horizon nothing is on the floor.
    assert CAMERA.locate_sphere(320, 0, 5, tilt=-0.3) is None


def test_calibration_recovers_a_colour_under_other_light(tmp_path):
    # The room is darker and yellower than the one hw/colours.yaml was made in: a teal-ish
    # green that the shipped template misses is learnt from one marked photo.
    renderer = Renderer(CAMERA)
    odd = (150, 160, 40)  # BGR: teal, hue ~ 87 (outside green's 42..82)
    scene = [SceneObject(0.7, 0.1, odd, 0.06), SceneObject(0.7, -0.15, odd, 0.03)]
    pose = CameraPose(0, 0, 0, 0.45)
    frame = renderer.render(scene, pose, Lighting(0.7, 0.3), noise=3.0, rng=np.random.default_rng(0))
    assert not [b for b in BlobDetector(TEMPLATES, CAMERA).detect(frame.image, 0.45) if b.colour == "green"]
    path = tmp_path / "room.png"
    cv2.imwrite(str(path), frame.image)
    samples = []
    for t in frame.truth:
        r = math.sqrt(t.visible_pixels / math.pi)
        samples.append(load_sample(f"{path}:{t.visible_centroid[0]:.0f},{t.visible_centroid[1]:.0f},{0.8 * r:.0f}"))
    mask = samples[0].mask | samples[1].mask
    result = calibrate("green", [Sample(samples[0].image, mask, "room")], TEMPLATES.colours["green"])
    # Coverage counts the marked pixels in copies of the frame under other light too (issue 16):
    # in the darkest copy the shaded side of the small sphere is too dark to have a hue.
    assert result.coverage > 0.93 and result.false_positive < 0.005
    assert result.found == result.objects == 18 and result.false_blobs == 0 and not result.refused
    new = TEMPLATES.replace_colour(result.template)
    out = tmp_path / "colours.yaml"
    out.write_text("# my room, December\n# second line\ncolours: {}\n")
    save_templates(new, out)
    assert out.read_text().startswith("# my room, December\n# second line\n")
    reloaded = load_templates(out)
    assert reloaded.colours["green"] == result.template and reloaded.colours["pink"] == TEMPLATES.colours["pink"]
    # The recalibrated detector finds both objects in a fresh frame of that room.
    again = renderer.render(scene, pose, Lighting(0.75, 0.25), noise=3.0, rng=np.random.default_rng(9))
    found = [b for b in BlobDetector(reloaded, CAMERA).detect(again.image, 0.45) if b.colour == "green"]
    assert sorted(b.size_class for b in found) == ["large", "small"]


def test_calibration_refuses_grey_and_bad_regions(tmp_path):
    grey = np.full((100, 100, 3), 128, np.uint8)
    with pytest.raises(PerceptionError, match="nearly grey"):
        calibrate("pink", [Sample(grey, parse_region("50,50,20", grey.shape))])
    with pytest.raises(PerceptionError, match="outside the 100x100 image"):
        parse_region("500,500,5", grey.shape)
    with pytest.raises(PerceptionError, match="expected cx,cy,r"):
        parse_region("a,b", grey.shape)
    with pytest.raises(PerceptionError, match="missing or not an image"):
        load_sample(f"{tmp_path / 'nothing.png'}:1,1,1")


# -- issue 16: negatives, light the robot meets later, frame sources -----------------------------

from playmates.perception.calibration import (  # noqa: E402
    Background,
    CalibrationRefused,
    describe,
    marks_from_detector,
    read_frames,
)
from playmates.perception.settings import WhiteBalance, white_balance_gains  # noqa: E402
from playmates_sim import corpus  # noqa: E402
from playmates_sim.render import Surface  # noqa: E402


def _wood_room(seed: int, light: float = 1.0, tint=(1.0, 1.0, 1.0), balls=True):
    table = Surface(0.9, 0.0, 2.2, 2.4, corpus.TABLES["cherry"], name="cherry")
    book = Surface(0.5, -0.2, 0.24, 0.17, corpus.Texture("plain", corpus.CLUTTER["brown book"]), yaw=0.3, name="book")
    objects = [SceneObject(0.7, 0.1, "orange", 0.06, "large-orange", "large"),
               SceneObject(0.6, -0.05, "orange", 0.03, "small-orange", "small")] if balls else []
    return Renderer(CAMERA).render(objects, CameraPose(0, 0, 0, 0.45), Lighting(light, 0.2, tint=tint), noise=3.0,
                                   rng=np.random.default_rng(seed), surfaces=[table, book])


def test_calibration_tightens_a_template_that_takes_the_table_and_says_by_how_much():
    frame = _wood_room(1)
    mask = frame.labels >= 0
    empty = _wood_room(2, balls=False)
    result = calibrate("orange", [Sample(frame.image, mask, "room")], TEMPLATES.colours["orange"],
                       [Background(empty.image, "empty table")], templates=TEMPLATES)
    # From the marked pixels alone the box takes much of the cherry table and the book ...
    assert result.first_false_positive > 0.05
    assert result.tightened and any("saturation_min" in step for step in result.steps)
    # ... tightened, it takes almost none and still every marked ball, under the other light too.
    assert result.false_positive < 0.002 and result.false_blobs == 0 and not result.refused
    assert result.found == result.objects > 0
    text = "\n".join(describe(result))
    assert "took" in text and "of the background; tightened" in text and "empty table" in text
    # The tightened template finds the balls in the room at other light and a warm white balance,
    # and nothing on the table or the book.
    detector = BlobDetector(TEMPLATES.replace_colour(result.template), CAMERA)
    for light, tint in ((0.6, (1.0, 1.0, 1.0)), (1.3, (0.9, 1.0, 1.1))):
        seen = _wood_room(3, light, tint)
        blobs = [b for b in detector.detect(seen.image, 0.45) if b.colour == "orange"]
        assert sorted(b.size_class for b in blobs) == ["large", "small"], (light, tint, blobs)


def test_calibration_refuses_when_the_background_is_the_objects_colour():
    frame = _wood_room(4)
    mask = frame.labels == 0  # only one of the two orange balls marked
    with pytest.raises(CalibrationRefused) as info:
        result = calibrate("orange", [Sample(frame.image, mask, "room")], TEMPLATES.colours["orange"],
                           templates=TEMPLATES, min_coverage=0.97)
        if result.refused:
            raise CalibrationRefused(result.refused, result)
    assert "orange: the template still gives" in str(info.value) and info.value.calibration.false_blobs > 0


def test_frames_come_from_files_a_directory_a_video_a_callable_and_a_bag(tmp_path):
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    frames = [Renderer(CAMERA).render([], CameraPose(0, 0, 0, 0.45), Lighting(0.5 + 0.1 * k)).image for k in range(3)]
    for k, f in enumerate(frames):
        cv2.imwrite(str(tmp_path / f"f{k}.png"), f)
    assert len(read_frames(tmp_path)) == 3 and np.array_equal(read_frames(tmp_path / "f1.png")[0], frames[1])
    feed = iter(frames)
    assert len(read_frames(lambda: next(feed, None))) == 3
    assert len(read_frames(frames, every=2)) == 2
    video = tmp_path / "v.avi"
    out = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"MJPG"), 5, (640, 480))
    for f in frames:
        out.write(f)
    out.release()
    assert len(read_frames(video, limit=2)) == 2
    store = get_typestore(Stores.ROS2_JAZZY)
    Image = store.types["sensor_msgs/msg/Image"]
    Header = store.types["std_msgs/msg/Header"]
    Time = store.types["builtin_interfaces/msg/Time"]
    bag = tmp_path / "bag"
    with Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conn = writer.add_connection("/jimmy/camera/image_raw", Image.__msgtype__, typestore=store)
        for k, f in enumerate(frames):
            msg = Image(Header(Time(k, 0), "camera"), 480, 640, "bgr8", 0, 640 * 3, f.reshape(-1))
            writer.write(conn, k * 10**9, store.serialize_cdr(msg, Image.__msgtype__))
    got = read_frames(bag)
    assert len(got) == 3 and np.array_equal(got[2], frames[2])
    with pytest.raises(PerceptionError, match="no sensor_msgs/Image topic /nope"):
        read_frames(bag, topic="/nope")
    with pytest.raises(PerceptionError, match="no such file"):
        read_frames(tmp_path / "missing")


def test_recalibration_from_what_the_current_templates_find():
    # New light in the same room: the robot marks its objects by what it still recognises.
    room = [_wood_room(10 + k, light=0.7, tint=(0.92, 1.0, 1.08)) for k in range(2)]
    detector = BlobDetector(TEMPLATES, CAMERA)
    samples = marks_from_detector([r.image for r in room], detector, "orange", neck_tilt=0.45)
    assert len(samples) == 2 and all(s.mask.any() for s in samples)
    for s, r in zip(samples, room, strict=True):
        assert np.all(r.labels[s.mask] >= 0)  # every marked pixel is on a ball
    result = calibrate("orange", samples, TEMPLATES.colours["orange"], templates=TEMPLATES)
    assert not result.refused and result.false_blobs == 0


def test_grey_world_white_balance_restores_the_calibration_room():
    wb = WhiteBalance("grey_world", reference=(120.0, 130.0, 145.0))
    room = np.full((60, 80, 3), (120, 130, 145), np.uint8)
    warm = np.clip(room.astype(float) * (0.8, 1.0, 1.25), 0, 255).astype(np.uint8)
    gains = white_balance_gains(warm, wb)
    restored = warm[0, 0] * np.asarray(gains)
    # The room's balance is back (its brightness is the warm frame's: the mean is kept).
    assert restored / restored.mean() == pytest.approx(np.array([120, 130, 145]) / 131.667, rel=0.01)
    assert restored.mean() == pytest.approx(warm[0, 0].mean(), rel=0.01)
    # Brightness is left alone: only the balance of the channels changes.
    assert white_balance_gains(room // 2 + 1, wb) == pytest.approx((1.0, 1.0, 1.0), abs=0.03)
    assert white_balance_gains(warm, WhiteBalance()) == (1.0, 1.0, 1.0)
    with pytest.raises(PerceptionError, match="mode 'auto'"):
        WhiteBalance("auto")


def test_colours_file_sections_round_trip_and_bad_ones_are_named(tmp_path):
    data = TEMPLATES.to_yaml()
    data["white_balance"] = {"mode": "patch", "region": [0.4, 0.8, 0.2, 0.2], "reference": [100, 110, 120]}
    data["colours"]["orange"]["saturation_core"] = 201
    again = templates_from_mapping(data, "colours.yaml")
    assert again.white_balance.mode == "patch" and again.colours["orange"].saturation_core == 201
    assert again.detector == TEMPLATES.detector
    for section, value, message in (("detector", {"scale": 3}, "scale must be 1, 2 or 4"),
                                    ("detector", {"opening": "yes"}, "detector.opening must be true or false"),
                                    ("detector", {"merge": 1}, "unknown detector setting"),
                                    ("white_balance", {"mode": "grey_world", "region": [0, 0]}, "region must be 4"),
                                    ("lighting", {}, "unknown key")):
        bad = {**TEMPLATES.to_yaml(), section: value}
        with pytest.raises(PerceptionError, match=message):
            templates_from_mapping(bad, "colours.yaml")
