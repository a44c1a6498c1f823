"""The virtual cameras through the real blob_detector node, from each home pose and neck angle.

Processes: the bridge, the robot's dynamixel node on its servo pty, and its blob_detector,
wired as on the robot (the detector takes the neck angle from the dynamixel node's
joint_states). The test moves the neck with ArmAction and reads the blobs.
"""

from __future__ import annotations

import time

import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data

from support.processes import TopicListener, TopicPublisher, start_node, start_playmates, wait_until

NECKS = (0.15, 0.3, 0.45)
PLAYGROUND = ["large-green", "large-pink", "small-green", "small-pink"]
RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
DONE = 2


@pytest.mark.parametrize("robot", ["jimmy", "jenny"])
def test_blob_detector_sees_every_object_from_home_at_each_neck_angle(tmp_path, robot):
    link = tmp_path / robot / "ttyDXL"
    with start_playmates("sim", "--robots", robot, "--rtf", "1", "--no-audio", "--link-dir", str(tmp_path)) as sim:
        sim.wait_for_line(f"{robot}: servo port", timeout=45)
        with start_node("dynamixel", "-r", f"__ns:=/{robot}", "-p", f"robot:={robot}", "-p", f"port:={link}",
                        "-p", "use_sim_time:=true"), \
             start_node("blob_detector", "-r", f"__ns:=/{robot}", "-p", "use_sim_time:=true"), \
             TopicListener(f"/{robot}/blobs", "playmates_msgs/msg/BlobArray", qos_profile_sensor_data) as blobs, \
             TopicListener(f"/{robot}/arm/status", "playmates_msgs/msg/ArmStatus", RELIABLE) as status, \
             TopicPublisher(f"/{robot}/arm/action", "playmates_msgs/msg/ArmAction", RELIABLE) as action:
            blobs.wait_for_publishers(1, timeout=30)
            action.wait_for_subscribers(1, timeout=30)
            for i, neck in enumerate(NECKS, start=1):
                action.publish(action.type(id=i, primitive="neck", angle=neck))

                def arrived(i=i):
                    status.spin_for(0.05)
                    return any(s.id == i and s.state == DONE for s in status.messages)

                wait_until(arrived, timeout=20, what=f"neck at {neck}")
                since = time.monotonic()

                def frame(since=since, neck=neck):
                    blobs.spin_for(0.1)
                    fresh = [m for m, t in zip(blobs.messages, blobs.stamps)
                             if t > since and abs(m.neck_angle - neck) < 0.03]
                    return fresh[-1] if len(fresh) >= 2 else None  # the second: drawn after the neck arrived

                seen = sorted(f"{b.size_class}-{b.colour}"
                              for b in wait_until(frame, timeout=15, what=f"blobs at neck {neck}").blobs)
                assert seen == PLAYGROUND, f"{robot} at neck {neck}: {seen}"
