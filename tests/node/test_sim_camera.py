"""The virtual cameras through the real blob_detector node, from each home pose and neck angle.

The neck moves through its servo: the test drives the virtual servos with the real driver over
the pty (as the dynamixel node would). The blob detector gets the camera's downward tilt on a
joint_states topic of its own, because hw/<robot>.yaml (neck_tilt + = looks up) and
hw/camera.yaml (+ = looks down) disagree on the sign today; playmates_sim.camera converts
explicitly, see docs/sim.md.
"""

from __future__ import annotations

import time

import pytest
from support.processes import TopicListener, TopicPublisher, start_node, start_playmates, wait_until

from playmates.dynamixel.driver import DONE, RobotDriver
from playmates.dynamixel.robot import load_robot
from playmates.runtime.qos import qos_profile_sensor_data
from playmates_sim.camera import NECK_TILT_DOWN_SIGN

NECKS = (-0.15, -0.3, -0.45)
PLAYGROUND = ["large-green", "large-pink", "small-green", "small-pink"]


def move_neck(driver: RobotDriver, angle: float, request_id: int) -> None:
    driver.request(request_id, "neck", angle=angle)
    end = time.monotonic() + 10
    while time.monotonic() < end:
        driver.tick(time.monotonic())
        if any(e.id == request_id and e.state == DONE for e in driver.pop_events()):
            return
        time.sleep(0.01)
    raise AssertionError(f"neck did not reach {angle}")


@pytest.mark.parametrize("robot", ["jimmy", "jenny"])
def test_blob_detector_sees_every_object_from_home_at_each_neck_angle(tmp_path, robot):
    with start_playmates("sim", "--robots", robot, "--rtf", "1", "--no-audio", "--link-dir", str(tmp_path)) as sim, \
         start_node("blob_detector", "-r", f"__ns:=/{robot}", "-r", f"joint_states:=/test/{robot}/tilt") as det:
        sim.wait_for_line(f"{robot}: servo port", timeout=20)
        driver = RobotDriver.open(load_robot(robot), port=str(tmp_path / robot / "ttyDXL"))
        try:
            assert driver.start() == []
            with TopicListener(f"/{robot}/blobs", "playmates_msgs/msg/BlobArray", qos_profile_sensor_data) as blobs, \
                 TopicPublisher(f"/test/{robot}/tilt", "sensor_msgs/msg/JointState", qos_profile_sensor_data) as tilt:
                blobs.wait_for_publishers(1)
                tilt.wait_for_subscribers(1)
                for i, neck in enumerate(NECKS):
                    move_neck(driver, neck, i + 1)
                    down = NECK_TILT_DOWN_SIGN * driver.joint_angle("neck_tilt")
                    assert down == pytest.approx(-neck, abs=0.02)
                    msg = tilt.type(name=["neck_tilt"], position=[down])
                    settled = time.monotonic() + 0.3  # frames rendered before the neck arrived are older

                    def current():
                        tilt.publish(msg)
                        blobs.spin_for(0.1)
                        fresh = [m for m, t in zip(blobs.messages, blobs.stamps)
                                 if t > settled and abs(m.neck_angle - down) < 1e-3]
                        return fresh[-1] if fresh else None

                    frame = wait_until(current, timeout=10, what=f"blobs at neck {neck}")
                    seen = sorted(f"{b.size_class}-{b.colour}" for b in frame.blobs)
                    assert seen == PLAYGROUND, f"{robot} at neck {neck}: {seen}"
        finally:
            driver.close()
    assert det.returncode is not None
