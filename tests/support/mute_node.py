"""A node whose executor is stuck: it is in the DDS graph with its parameter services, and never spins.

    python tests/support/mute_node.py NAMESPACE

What a node looks like to a client when a callback of its executor never returns.
"""

from __future__ import annotations

import signal
import sys

import rclpy
from rclpy.node import Node


def main() -> int:
    rclpy.init(signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    node = Node("mute", namespace=sys.argv[1])
    node.declare_parameter("rate", 4.0)
    print("mute and in the graph", flush=True)
    signal.sigwait({signal.SIGINT, signal.SIGTERM})
    node.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == "__main__":
    signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
    sys.exit(main())
