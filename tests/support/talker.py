"""A talker for tests: publishes ``type`` messages built from the YAML in ``values`` at ``rate``.

    python tests/support/talker.py --ros-args -p topic:=chatter -p rate:=10.0 \
        -p type:=std_msgs/msg/String -p "values:={data: 'hello \\$n'}" -p count:=0

``$n`` in ``values`` becomes the message counter; QoS from ``reliability`` (reliable or
best_effort), ``durability`` (volatile or transient_local) and ``depth``; ``count`` > 0 stops
publishing after that many messages.
"""

from __future__ import annotations

import sys
from pathlib import Path

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "ros_ws" / "src" / "playmates_ros"))
from playmates.tools.interfaces import get_message, message_from_yaml  # noqa: E402
from playmates_ros.spin import run  # noqa: E402


class Talker(Node):
    def __init__(self) -> None:
        super().__init__("talker")
        p = self.declare_parameter
        self.topic = p("topic", "chatter").value
        self.type_name = p("type", "std_msgs/msg/String").value
        default = "{data: 'Hello World: $n'}" if self.type_name == "std_msgs/msg/String" else ""
        self.values = p("values", default).value
        self.count = p("count", 0).value
        qos = QoSProfile(
            depth=p("depth", 10).value,
            reliability=ReliabilityPolicy.BEST_EFFORT if p("reliability", "reliable").value == "best_effort"
            else ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.TRANSIENT_LOCAL if p("durability", "volatile").value == "transient_local"
            else DurabilityPolicy.VOLATILE)
        self.pub = self.create_publisher(get_message(self.type_name), self.topic, qos)
        self.n = 0
        self.timer = self.create_timer(1.0 / p("rate", 10.0).value, self.tick)

    def tick(self) -> None:
        if self.count and self.n >= self.count:
            self.timer.cancel()
            self.get_logger().info(f"published {self.n} messages")
            return
        self.n += 1
        self.pub.publish(message_from_yaml(self.type_name, self.values.replace("$n", str(self.n))))
        if self.n == 1:
            self.get_logger().info(f"publishing {self.type_name} on {self.pub.topic_name}")


if __name__ == "__main__":
    raise SystemExit(run(Talker))
