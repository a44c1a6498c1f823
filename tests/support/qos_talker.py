"""A node process publishing std_msgs/String sequence numbers on topics with different QoS.

    python tests/support/qos_talker.py --ros-args ...

Topics: /qos/reliable (RELIABLE, VOLATILE, depth 10, 50 Hz, forever), /qos/best_effort
(BEST_EFFORT, VOLATILE, depth 5, 50 Hz, forever), /qos/latched (RELIABLE, TRANSIENT_LOCAL,
depth 5: 8 messages at start, then nothing; prints "latched done"). Message data is the number.
"""

from __future__ import annotations

import sys

from playmates import runtime as rclpy
from playmates.runtime.executors import ExternalShutdownException
from playmates.runtime.messages import get_message
from playmates.runtime.node import Node
from playmates.runtime.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

String = get_message("std_msgs/msg/String")


class QosTalker(Node):
    def __init__(self) -> None:
        super().__init__("qos_talker")
        self.reliable = self.create_publisher(String, "/qos/reliable", QoSProfile(depth=10))
        self.best_effort = self.create_publisher(
            String, "/qos/best_effort", QoSProfile(depth=5, reliability=ReliabilityPolicy.BEST_EFFORT)
        )
        latched = self.create_publisher(
            String, "/qos/latched", QoSProfile(depth=5, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        )
        for i in range(1, 9):
            latched.publish(String(data=str(i)))
        print("latched done", flush=True)
        self.n = 0
        self.create_timer(0.02, self.tick)

    def tick(self) -> None:
        self.n += 1
        self.reliable.publish(String(data=str(self.n)))
        self.best_effort.publish(String(data=str(self.n)))


def main() -> int:
    rclpy.init(args=sys.argv)
    node = QosTalker()
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
