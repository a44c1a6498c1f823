"""The robot's frames (playmates.frames): the TF chain agrees with the camera model the
perception and the renderer use, CameraInfo projects as the model does, and tf2_msgs is the
standard wire type."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from rosbags.typesys import Stores, get_typestore

from playmates.frames import FRAMES, RobotFrames, Transform, camera_info, frame_id
from playmates.perception.camera import load_camera

CAMERA = load_camera()


def matrix(t: Transform) -> np.ndarray:
    """The 4x4 homogeneous matrix of a transform (child -> parent)."""
    x, y, z, w = t.rotation
    rot = np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])
    out = np.eye(4)
    out[:3, :3], out[:3, 3] = rot, t.translation
    return out


def chain(transforms: list[Transform], root: str, leaf: str) -> np.ndarray:
    """Compose parent -> child transforms from ``root`` down to ``leaf``."""
    by_child = {t.child: t for t in transforms}
    out, frame = np.eye(4), leaf
    while frame != root:
        t = by_child[frame]  # KeyError: the tree is broken
        out = matrix(t) @ out
        frame = t.parent
    return out


@pytest.mark.parametrize("tilt, torso", [(0.0, 0.0), (0.45, 0.0), (-0.3, 0.6), (1.0, -1.2)])
def test_the_tf_chain_puts_the_camera_where_the_perception_model_does(tilt, torso):
    frames = RobotFrames("jimmy", CAMERA)
    tree = frames.static() + frames.joints({"neck_tilt": tilt, "torso_yaw": torso})
    base_to_optical = chain(tree, "jimmy/base_link", "jimmy/camera_optical_frame")
    yaw = np.array([[math.cos(torso), -math.sin(torso), 0], [math.sin(torso), math.cos(torso), 0], [0, 0, 1]])
    # The renderer turns the whole head with the torso about the base's z axis (playmates_sim.camera).
    assert np.allclose(base_to_optical[:3, 3], yaw @ CAMERA.camera_position(tilt))
    assert np.allclose(base_to_optical[:3, :3], yaw @ CAMERA.optical_to_base(tilt))
    # A point on the floor projects to the same pixel through TF as through the camera model.
    point = np.array([0.3, 0.05, 0.0, 1.0])
    in_optical = np.linalg.inv(base_to_optical) @ point
    if tilt > 0.2 and torso == 0.0:
        assert np.allclose(CAMERA.project(in_optical[:3]), CAMERA.project(CAMERA.base_to_optical(point[None, :3], tilt)))


def test_frame_names_follow_rep_105_and_are_per_robot():
    frames = RobotFrames("jenny", CAMERA)
    tree = [frames.odometry(1.0, -0.5, 0.3), *frames.joints({}), *frames.static()]
    names = {t.parent for t in tree} | {t.child for t in tree}
    assert names == {f"jenny/{f}" for f in FRAMES}
    assert frame_id("", "base_link") == "base_link"
    home = frames.home(1.6, 0.0, math.pi)
    assert (home.parent, home.child) == ("map", "jenny/odom")
    in_map = chain([home, *tree], "map", "jenny/base_link")
    assert np.allclose(in_map[:3, 3], [1.6 - 1.0, 0.5, 0.0])  # facing -x from x=1.6: 1 m ahead is x=0.6
    odom = chain(tree, "jenny/odom", "jenny/base_link")
    assert np.allclose(odom[:3, 3], [1.0, -0.5, 0.0]) and math.isclose(math.atan2(odom[1, 0], odom[0, 0]), 0.3)
    # A missing neck joint is at the model's default tilt, as the blob detector assumes.
    default = chain(frames.joints({}), "jenny/base_link", "jenny/neck_link")
    assert math.isclose(math.asin(-default[2, 0]), CAMERA.neck_default)


@pytest.mark.parametrize("size", [(640, 480), (320, 240)])
def test_camera_info_projects_as_the_camera_model(size):
    cal = camera_info(CAMERA, *size)
    model = CAMERA.scaled(*size)
    assert (cal.width, cal.height, cal.distortion_model) == (*size, "plumb_bob")
    assert len(cal.d) == 5 and len(cal.k) == 9 and len(cal.r) == 9 and len(cal.p) == 12
    p = np.array(cal.p).reshape(3, 4)
    point = np.array([0.02, -0.03, 0.5])
    u, v, w = p @ np.append(point, 1.0)
    assert np.allclose([u / w, v / w], model.project(point)[0])


def test_tf2_msgs_is_the_standard_type():
    """Built from msg_fallback/ (or ROS 2's own): its RIHS01 hash is Jazzy's tf2_msgs/msg/TFMessage."""
    import tf2_msgs.msg

    share = Path(tf2_msgs.msg.__file__).resolve()
    jsons = [p / "share" / "tf2_msgs" / "msg" / "TFMessage.json" for p in (Path(sys.prefix), *share.parents)]
    found = next(p for p in jsons if p.is_file())
    ours = json.loads(found.read_text())["type_hashes"][0]["hash_string"]
    assert ours == get_typestore(Stores.ROS2_JAZZY).hash_rihs01("tf2_msgs/msg/TFMessage")


def test_the_foxglove_layout_shows_what_a_session_bag_holds():
    from playmates.session import RECORD_GLOBAL_TOPICS, RECORD_TOPICS

    layout = json.loads((Path(__file__).resolve().parents[2] / "docs" / "foxglove" / "playmates.layout.json").read_text())
    recorded = set(RECORD_GLOBAL_TOPICS) | {f"/{r}/{t}" for r in ("jimmy", "jenny") for t in RECORD_TOPICS}
    panels = layout["configById"]
    three_d = panels["3D!playmates"]
    assert three_d["followTf"] == "map"
    assert set(three_d["topics"]) <= recorded
    shown = {p["topicPath"] for k, p in panels.items() if k.startswith("RawMessages")}
    shown |= {path["value"].split(".")[0] for k, p in panels.items() if k.startswith("Plot") for path in p["paths"]}
    assert shown <= recorded

    def leaves(node):
        return [node] if isinstance(node, str) else leaves(node["first"]) + leaves(node["second"])

    assert sorted(leaves(layout["layout"])) == sorted(panels)
