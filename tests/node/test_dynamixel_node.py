"""The dynamixel node as a real process over DDS, on virtual AX-12As behind a real pty."""

from __future__ import annotations

import math

import pytest
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data

from playmates.tools.interfaces import get_message
from playmates_sim.servos import VirtualBus
from support.processes import TopicListener, TopicPublisher, start_node, wait_until

RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
TF_STATIC = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
ArmAction = get_message("playmates_msgs/msg/ArmAction")
Twist = get_message("geometry_msgs/msg/Twist")


@pytest.fixture()
def servos():
    bus = VirtualBus.for_robot("jimmy", emulate_timing=True)
    bus.start_clock(rate=100.0)
    yield bus
    bus.close()


def test_node_drives_arm_and_wheels_and_reports_joints_odometry_and_diagnostics(servos):
    with start_node("dynamixel", "-p", "robot:=jimmy", "-p", f"port:={servos.path}", "-p", "rate:=25.0",
                    "-r", "__ns:=/jimmy") as node, \
         TopicListener("/jimmy/joint_states", "sensor_msgs/msg/JointState", qos_profile_sensor_data) as joints, \
         TopicListener("/jimmy/arm/status", "playmates_msgs/msg/ArmStatus", RELIABLE) as status, \
         TopicListener("/jimmy/odom", "nav_msgs/msg/Odometry", qos_profile_sensor_data) as odom, \
         TopicListener("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray", 10) as diagnostics, \
         TopicPublisher("/jimmy/arm/action", "playmates_msgs/msg/ArmAction", RELIABLE) as actions, \
         TopicPublisher("/jimmy/cmd_vel", "geometry_msgs/msg/Twist", RELIABLE) as cmd_vel:
        node.wait_for_line("10 of 10 servos answering", timeout=20)
        (js,) = joints.wait_for(1, timeout=10)[-1:]
        assert "neck_tilt" in js.name and "left_wheel" in js.name and len(js.position) == 10
        assert js.position[list(js.name).index("neck_tilt")] == pytest.approx(0.3, abs=0.01)  # home pose

        actions.wait_for_subscribers(1)
        status.wait_for_publishers(1)  # the status is volatile: the first one must find this listener
        actions.publish(ArmAction(id=41, primitive="poke", parameter="fast"))
        peak = 0.0

        def poke_done():
            nonlocal peak
            peak = max(peak, abs(servos.joint_velocities()["right_shoulder_pitch"]))
            status.spin_for(0.02)
            return any(m.id == 41 and m.state == 2 for m in status.messages)

        wait_until(poke_done, timeout=20, what="the poke's DONE status")
        states = [m.state for m in status.messages if m.id == 41]
        assert states == [1, 2]
        assert peak == pytest.approx(6.0, rel=0.05)

        cmd_vel.wait_for_subscribers(1)
        twist = Twist()
        twist.linear.x = 0.08
        for _ in range(20):
            cmd_vel.publish(twist)
            cmd_vel.spin_for(0.05)
        assert servos.wheel_speeds()["left_wheel"] == pytest.approx(0.08 / 0.033, rel=0.05)
        wait_until(lambda: servos.wheel_speeds()["left_wheel"] == 0.0, timeout=5, what="the cmd_vel timeout")
        odom.spin_for(0.3)
        assert odom.messages[-1].pose.pose.position.x > 0.04  # ~1 s at 0.08 m/s, dead reckoning
        last = odom.messages[-1]
        assert (last.header.frame_id, last.child_frame_id) == ("jimmy/odom", "jimmy/base_link")

        # The frames (REP 105, per robot): odom -> base_link as the odometry says, the neck at its
        # joint angle on /tf; the camera on the neck, latched on /tf_static for a late joiner.
        with TopicListener("/tf", "tf2_msgs/msg/TFMessage", QoSProfile(depth=100)) as tf, \
             TopicListener("/tf_static", "tf2_msgs/msg/TFMessage", TF_STATIC) as tf_static:
            (static,) = tf_static.wait_for(1, timeout=10)
            tf.wait_for(3, timeout=10)
            odom.spin_for(0.2)
            joints.spin_for(0.2)
        links = {(t.header.frame_id, t.child_frame_id): t for t in static.transforms}
        assert set(links) == {("jimmy/neck_link", "jimmy/camera_link"), ("jimmy/camera_link", "jimmy/camera_optical_frame"),
                              ("map", "jimmy/odom")}  # the home pose of hw/playground.yaml: the origin for Jimmy
        assert links["jimmy/neck_link", "jimmy/camera_link"].transform.translation.x == pytest.approx(0.035)
        dynamic = {(t.header.frame_id, t.child_frame_id): t for t in tf.messages[-1].transforms}
        assert set(dynamic) == {("jimmy/odom", "jimmy/base_link"), ("jimmy/base_link", "jimmy/torso_link"),
                                ("jimmy/torso_link", "jimmy/neck_link")}
        assert dynamic["jimmy/odom", "jimmy/base_link"].transform.translation.x == pytest.approx(
            odom.messages[-1].pose.pose.position.x, abs=0.01)
        neck = dynamic["jimmy/torso_link", "jimmy/neck_link"].transform
        tilt = joints.messages[-1].position[list(joints.messages[-1].name).index("neck_tilt")]
        assert 2 * math.asin(neck.rotation.y) == pytest.approx(tilt, abs=0.02)
        assert (neck.translation.x, neck.translation.z) == pytest.approx((0.02, 0.30))

        servos.unplug(5)  # left_elbow goes quiet; the rest keeps working
        actions.publish(ArmAction(id=42, primitive="neck", angle=0.2))

        def reported():
            diagnostics.spin_for(0.1)
            status.spin_for(0.01)
            if not diagnostics.messages:
                return False
            by_name = {s.name: s for s in diagnostics.messages[-1].status}
            elbow = by_name["jimmy/dynamixel/left_elbow"]
            return elbow.level == b"\x02" and "not answering" in elbow.message and any(
                m.id == 42 and m.state == 2 for m in status.messages)

        wait_until(reported, timeout=20, what="left_elbow reported missing and the neck action done")
        last = {s.name: s for s in diagnostics.messages[-1].status}
        assert len(last) == 10
        neck = {kv.key: kv.value for kv in last["jimmy/dynamixel/neck_tilt"].values}
        assert neck["temperature_c"] == "30" and neck["voltage_v"] == "12.0" and "timeouts" in neck
        assert servos.joint_positions()["neck_tilt"] == pytest.approx(0.2, abs=0.02)

        servos.block(2)  # the poking shoulder hits something: overload alarm
        actions.publish(ArmAction(id=43, primitive="poke", parameter="slow"))

        def failed():
            status.spin_for(0.05)
            return [m.reason for m in status.messages if m.id == 43 and m.state == 3]

        (reason,) = wait_until(failed, timeout=20, what="the blocked poke's FAILED status")
        assert reason == "overload alarm on right_shoulder_pitch (id 2)"
        assert not servos.servo(2).torque_enabled
        servos.block(2, False)
        wait_until(lambda: servos.servo(2).torque_enabled, timeout=10, what="torque back on (recovery: reenable)")
        node.wait_for_line("torque re-enabled after overload alarm", timeout=5)


def test_node_without_its_device_names_the_devices_present():
    with start_node("dynamixel", "-p", "port:=/dev/ttyUSB_gone", "-r", "__ns:=/jimmy") as node:
        code = node.wait_exit(timeout=20)
    assert code == 1
    assert "serial device /dev/ttyUSB_gone does not exist; serial devices present" in node.output
