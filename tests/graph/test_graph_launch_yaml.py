"""A standard ROS 2 launch YAML file of the two-robot graph (ros_ws/src/playmates_ros/launch/
sim.launch.yaml, the file `ros2 launch playmates_ros sim.launch.yaml` runs on the robots) starts
the whole graph with `playmates launch`, and Ctrl-C stops all of it."""

from __future__ import annotations

import re

import pytest

from support.processes import TopicListener, start_playmates, wait_for_node

pytestmark = pytest.mark.graph


def test_playmates_launch_starts_the_two_robot_launch_yaml(tmp_path):
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    # Depth 100, as tf2_ros's static listener: two latched messages (one per robot) arriving at
    # once would leave only the later in a depth-1 reader's history.
    latched = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    with start_playmates("launch", "sim.launch.yaml", "--local", f"sim_dir:={tmp_path / 'sim'}",
                         f"state_dir:={tmp_path / 'state'}", "budget:=1", name="launch") as launch:
        for label in ("jimmy/behaviour", "jenny/learner", "jimmy/dynamixel", "jenny/dynamixel"):
            launch.wait_for_line(rf"\[INFO\] \[{re.escape(label)}\]: process started with pid", timeout=120)
        for node in ("/jimmy/behaviour", "/jenny/behaviour", "/jimmy/learner", "/jenny/partner_relay",
                     "/jimmy/blob_detector", "/jenny/sound_detector"):
            wait_for_node(node, timeout=120)
        with TopicListener("/tf_static", "tf2_msgs/msg/TFMessage", latched) as tf_static:
            launch.wait_for_line(r"\[jenny/dynamixel\].*started: jenny", timeout=120)
            launch.wait_for_line(r"\[jimmy/dynamixel\].*started: jimmy", timeout=120)
            tf_static.wait_for(2, timeout=60)  # one latched message from each robot's dynamixel node
        started = launch.count_lines(r"process started with pid")
        assert started >= 13, launch.output
        assert launch.stop(timeout=60) == 0
    children = {t.child_frame_id for m in tf_static.messages for t in m.transforms}
    assert {"jimmy/camera_optical_frame", "jenny/camera_optical_frame"} <= children
    assert "Traceback" not in launch.output
