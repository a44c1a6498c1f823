"""dynamixel: the robot's servos on one protocol-1.0 bus (playmates.dynamixel.RobotDriver).

Subscribes arm/action (playmates_msgs/ArmAction) and cmd_vel (geometry_msgs/Twist); publishes
joint_states (sensor_msgs/JointState, rad), arm/status (playmates_msgs/ArmStatus), odom
(nav_msgs/Odometry, dead reckoning from the wheels' present speeds), /diagnostics
(diagnostic_msgs/DiagnosticArray, one status per servo) and the robot's frames
(playmates.frames): /tf (odom -> base_link, base_link -> torso_link -> neck_link from the
odometry and the joint angles, every control cycle) and /tf_static (neck_link -> camera_link ->
camera_optical_frame from hw/camera.yaml and map -> odom from the robot's home pose in
``playground`` (hw/playground.yaml), once, latched), with frame ids prefixed by the robot
(``jimmy/odom``). Parameters: ``robot`` (hw/<robot>.yaml or a path), ``port`` (overrides the
yaml's bus.port: a /dev/ttyUSB* device or the simulated pty), ``latency_ms`` (0: the yaml's, at
least 15 on a pty), ``rate`` (control cycles per second), ``diagnostics_rate``, ``odom_frame``
and ``base_frame`` (default ``<robot>/odom``, ``<robot>/base_link``), ``frame_prefix`` (default
``<robot>/``), ``camera_file`` (default hw/camera.yaml), ``publish_tf``. All servo work happens
in the control timer.
"""

from __future__ import annotations

import math
import os
import sys
import time
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from playmates_msgs.msg import ArmAction, ArmStatus
from rclpy.node import Node
from sensor_msgs.msg import JointState
from tf2_msgs.msg import TFMessage

from playmates.behaviour import BehaviourError
from playmates.behaviour.places import load_playground
from playmates.dynamixel import DynamixelError, RobotDriver, load_robot
from playmates.frames import RobotFrames
from playmates.perception.camera import load_camera
from playmates_ros.qos import EVENTS, SENSOR, TF, TF_STATIC
from playmates_ros.spin import run
from playmates_ros.tf import tf_message


class DynamixelNode(Node):
    """arm/action + cmd_vel -> servos -> joint_states, arm/status, odom, /diagnostics."""

    def __init__(self) -> None:
        super().__init__("dynamixel")
        robot_name = self.declare_parameter("robot", "jimmy").value
        port = self.declare_parameter("port", "").value
        latency_ms = float(self.declare_parameter("latency_ms", 0.0).value)
        rate = float(self.declare_parameter("rate", 20.0).value)
        diag_rate = float(self.declare_parameter("diagnostics_rate", 1.0).value)
        prefix_param = self.declare_parameter("frame_prefix", "").value
        camera_file = self.declare_parameter("camera_file", "").value
        playground = self.declare_parameter("playground", "playground").value
        self.publish_tf = bool(self.declare_parameter("publish_tf", True).value)
        odom_frame = self.declare_parameter("odom_frame", "").value
        base_frame = self.declare_parameter("base_frame", "").value
        if not 0 < rate <= 200 or not 0 < diag_rate <= rate:
            raise DynamixelError(f"rate {rate} must be in (0, 200] Hz and diagnostics_rate {diag_rate} in (0, rate]")
        port_wait = float(self.declare_parameter("port_wait", 0.0).value)
        self.robot = load_robot(robot_name)
        prefix = prefix_param or f"{self.robot.name}/"
        self.odom_frame = odom_frame or f"{prefix}odom"
        self.base_frame = base_frame or f"{prefix}base_link"
        torso = str(self.robot.actions.get("torso", {}).get("joint", "torso_yaw"))
        self.frames = RobotFrames(prefix.rstrip("/"), load_camera(camera_file or None), torso)
        if port and port_wait > 0 and not os.path.exists(port):
            # A USB adapter still enumerating, or the simulated hardware not up yet: wait for the
            # device rather than die and be respawned.
            self.get_logger().info(f"waiting up to {port_wait:g} s for {port} to appear")
            deadline = time.monotonic() + port_wait
            while not os.path.exists(port) and time.monotonic() < deadline:
                time.sleep(0.1)
        self.driver = RobotDriver.open(self.robot, port or None, latency_ms if latency_ms > 0 else None)
        self.driver.clock = self.now_s  # odometry intervals end when wheel speeds are written
        missing = self.driver.start()
        where = self.driver.bus.port.port_name
        if missing:
            self.get_logger().error(f"servos not answering on {where}: {', '.join(missing)}; running without them")
        self.status_pub = self.create_publisher(ArmStatus, "arm/status", EVENTS)
        self.joints_pub = self.create_publisher(JointState, "joint_states", SENSOR)
        self.odom_pub = self.create_publisher(Odometry, "odom", SENSOR)
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.tf_pub = self.create_publisher(TFMessage, "/tf", TF) if self.publish_tf else None
        if self.publish_tf:
            self.tf_static_pub = self.create_publisher(TFMessage, "/tf_static", TF_STATIC)
            fixed = self.frames.static()
            try:
                home = load_playground(playground).home(self.robot.name)
                fixed.append(self.frames.home(home.x, home.y, home.yaw))
            except BehaviourError as exc:
                self.get_logger().warning(f"no map -> {self.odom_frame} transform: {exc}")
            self.tf_static_pub.publish(tf_message(fixed, self.get_clock().now().to_msg()))
        self.create_subscription(ArmAction, "arm/action", self.on_action, EVENTS)
        self.create_subscription(Twist, "cmd_vel", self.on_cmd_vel, EVENTS)
        self.create_timer(1.0 / rate, self.on_tick)
        self.create_timer(1.0 / diag_rate, self.on_diagnostics)
        self.get_logger().info(
            f"started: {self.robot.name} on {where} at {self.robot.bus['baudrate']} bps, "
            f"{len(self.robot.ids) - len(missing)} of {len(self.robot.ids)} servos answering, {rate:g} Hz, "
            f"reply timeout {2 * self.driver.bus.port.latency_ms + 2:.0f} ms"
        )

    def now_s(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def on_action(self, msg: Any) -> None:
        self.get_logger().info(f"arm action {msg.id}: {msg.primitive} {msg.parameter} {msg.angle:.3f}")
        self.driver.request(int(msg.id), str(msg.primitive), str(msg.parameter), float(msg.angle))

    def on_cmd_vel(self, msg: Any) -> None:
        self.driver.set_twist(msg.linear.x, msg.angular.z, self.now_s())

    def on_tick(self) -> None:
        now = self.get_clock().now()
        self.driver.tick(now.nanoseconds * 1e-9)
        stamp = now.to_msg()
        for event in self.driver.pop_events():
            msg = ArmStatus()
            msg.header.stamp = stamp
            msg.id = event.id
            msg.primitive = event.primitive
            msg.parameter = event.parameter
            msg.state = event.state
            msg.reason = event.reason
            self.status_pub.publish(msg)
            if event.reason:
                self.get_logger().warning(f"arm action {event.id} {event.primitive} {event.parameter} failed: {event.reason}")
        names, positions, velocities, efforts = self.driver.joint_state()
        if names:
            js = JointState()
            js.header.stamp = stamp
            js.name = names
            js.position = positions
            js.velocity = velocities
            js.effort = efforts
            self.joints_pub.publish(js)
        odo = self.driver.odometry
        od = Odometry()
        od.header.stamp = stamp
        od.header.frame_id = self.odom_frame
        od.child_frame_id = self.base_frame
        od.pose.pose.position.x = odo.x
        od.pose.pose.position.y = odo.y
        od.pose.pose.orientation.z = math.sin(odo.yaw / 2.0)
        od.pose.pose.orientation.w = math.cos(odo.yaw / 2.0)
        od.twist.twist.linear.x = odo.linear
        od.twist.twist.angular.z = odo.angular
        self.odom_pub.publish(od)
        if self.tf_pub is not None:
            odom = self.frames.odometry(odo.x, odo.y, odo.yaw)
            odom = type(odom)(self.odom_frame, self.base_frame, odom.translation, odom.rotation)
            self.tf_pub.publish(tf_message([odom, *self.frames.joints(dict(zip(names, positions)))], stamp))

    def on_diagnostics(self) -> None:
        array = DiagnosticArray()
        array.header.stamp = self.get_clock().now().to_msg()
        statuses = []
        for d in self.driver.diagnostics():
            status = DiagnosticStatus()
            status.level = bytes([d.level])
            status.name = d.name
            status.message = d.message
            status.hardware_id = d.hardware_id
            status.values = [KeyValue(key=k, value=v) for k, v in d.values.items()]
            statuses.append(status)
        array.status = statuses
        self.diag_pub.publish(array)

    def destroy_node(self) -> None:
        try:
            self.driver.close()  # wheels stop before the port closes
        except DynamixelError as exc:
            self.get_logger().warning(f"closing the bus: {exc}")
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    try:
        return run(DynamixelNode, args)
    except DynamixelError as exc:
        print(f"dynamixel: error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
