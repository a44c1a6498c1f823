"""A plain rclpy node, written as any ROS 2 user would: it imports no playmates code.

Run by tests/graph/test_two_robots.py in a separate Python environment that holds only the
ROS 2 wheels from PyPI and playmates_msgs (built from msg_defs/): it collects Jimmy's
interaction records and lists his learner's parameters through the standard parameter
services, then prints one JSON line.

    python plain_rclpy_client.py <records wanted> <seconds>
"""

import json
import sys
import time

import rclpy
from playmates_msgs.msg import Interaction
from rclpy.node import Node
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy


def main() -> int:
    wanted, seconds = int(sys.argv[1]), float(sys.argv[2])
    rclpy.init()
    node = Node("plain_client")
    seen = {}
    latched = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    node.create_subscription(Interaction, "/jimmy/interactions",
                             lambda m: seen.setdefault(m.sequence, [m.object_id, m.action_type, bool(m.sound)]),
                             latched)
    client = AsyncParameterClient(node, "/jimmy/learner")
    names = None
    print("ready", flush=True)
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline and (len(seen) < wanted or names is None):
        rclpy.spin_once(node, timeout_sec=0.1)
        if names is None and client.services_are_ready():
            future = client.list_parameters()
            rclpy.spin_until_future_complete(node, future, timeout_sec=10.0)
            if future.done() and future.result() is not None:
                names = sorted(future.result().result.names)
    print(json.dumps({"rclpy": rclpy.__file__, "interactions": {str(k): v for k, v in sorted(seen.items())},
                      "learner_parameters": names}), flush=True)
    node.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
