"""Subscribes raw to one topic and prints ``<monotonic ns> <hex bytes>`` per message.

Usage: python -m pmtest_nodes.bag_sink TOPIC TYPE [reliable|best_effort] [transient_local]
"""

import sys
import time

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from playmates.tools.interfaces import get_message
from playmates_ros.spin import run


class Sink(Node):
    def __init__(self) -> None:
        super().__init__("bag_sink")
        topic, typename = sys.argv[1], sys.argv[2]
        reliability = ReliabilityPolicy.BEST_EFFORT if "best_effort" in sys.argv[3:] else ReliabilityPolicy.RELIABLE
        durability = DurabilityPolicy.TRANSIENT_LOCAL if "transient_local" in sys.argv[3:] else DurabilityPolicy.VOLATILE
        qos = QoSProfile(depth=100, reliability=reliability, durability=durability)
        self.create_subscription(get_message(typename), topic, self.got, qos, raw=True)
        print("listening", flush=True)

    def got(self, data) -> None:
        print(f"{time.monotonic_ns()} {bytes(data).hex()}", flush=True)


if __name__ == "__main__":
    raise SystemExit(run(Sink, args=sys.argv[:1]))
