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
    assert result.coverage > 0.97 and result.false_positive < 0.005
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
