"""Small rclpy-style demo nodes (like demo_nodes_py) for trying and testing the runtime.

    python -m playmates.runtime.demo talker   --ros-args -p topic:=chatter -p rate:=10.0
    python -m playmates.runtime.demo listener --ros-args -p topic:=chatter
    python -m playmates.runtime.demo params   --ros-args --params-file p.yaml
    python -m playmates.runtime.demo clock    --ros-args -p use_sim_time:=true

talker publishes ``type`` messages built from the YAML in ``values`` (``$n`` becomes the
counter; std_msgs/String defaults to "Hello World: $n"); listener prints ``I heard: <json>`` per
message on stdout; params prints its parameters as one JSON line; clock prints ``tick <ns>``
from a timer on the node clock. QoS comes from the parameters reliability, durability, depth.
"""

from __future__ import annotations

import json
import sys
from typing import Any

from playmates import runtime as rclpy
from playmates.runtime.convert import message_from_yaml, message_to_ordereddict
from playmates.runtime.errors import DdsRuntimeError
from playmates.runtime.executors import ExternalShutdownException
from playmates.runtime.messages import get_message
from playmates.runtime.node import Node
from playmates.runtime.parameter import Parameter, ParameterDescriptor
from playmates.runtime.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy


def _qos(node: Node) -> QoSProfile:
    rel = node.declare_parameter("reliability", "reliable").value
    dur = node.declare_parameter("durability", "volatile").value
    depth = node.declare_parameter("depth", 10).value
    return QoSProfile(
        depth=depth,
        reliability=ReliabilityPolicy.BEST_EFFORT if rel == "best_effort" else ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if dur == "transient_local" else DurabilityPolicy.VOLATILE,
    )


class Talker(Node):
    def __init__(self) -> None:
        super().__init__("talker")
        self.topic = self.declare_parameter("topic", "chatter").value
        self.type_name = self.declare_parameter("type", "std_msgs/msg/String").value
        default = "{data: 'Hello World: $n'}" if self.type_name == "std_msgs/msg/String" else ""
        self.values = self.declare_parameter("values", default).value
        self.count = self.declare_parameter("count", 0).value
        rate = self.declare_parameter("rate", 10.0).value
        self.pub = self.create_publisher(get_message(self.type_name), self.topic, _qos(self))
        self.n = 0
        self.timer = self.create_timer(1.0 / rate, self.tick)

    def tick(self) -> None:
        if self.count and self.n >= self.count:
            self.timer.cancel()
            self.get_logger().info(f"published {self.n} messages")
            return
        self.n += 1
        msg = message_from_yaml(self.type_name, self.values.replace("$n", str(self.n)))
        self.pub.publish(msg)
        self.get_logger().info(f"Publishing #{self.n} on {self.pub.topic_name}")


class Listener(Node):
    def __init__(self) -> None:
        super().__init__("listener")
        topic = self.declare_parameter("topic", "chatter").value
        type_name = self.declare_parameter("type", "std_msgs/msg/String").value
        raw = self.declare_parameter("raw", False).value
        self.sub = self.create_subscription(get_message(type_name), topic, self.heard, _qos(self), raw=raw)
        self.get_logger().info(f"listening on {self.sub.topic_name}")

    def heard(self, msg: Any) -> None:
        if isinstance(msg, (bytes, bytearray, memoryview)):
            print(f"I heard {len(msg)} bytes: {bytes(msg[:8]).hex()}", flush=True)
        else:
            print("I heard: " + json.dumps(message_to_ordereddict(msg), default=str), flush=True)


class ParamsProbe(Node):
    def __init__(self) -> None:
        super().__init__("params_probe")
        self.declare_parameter("name", "jimmy")
        self.declare_parameter("rate", 1.0)
        self.declare_parameter("count", 3)
        self.declare_parameter("enabled", False)
        self.declare_parameter("gains", [1.0, 2.0])
        self.declare_parameter("colours", ["green"])
        self.declare_parameter("limits.max_speed", 2.0)
        self.declare_parameter("frozen", 7, ParameterDescriptor(read_only=True))
        self.declare_parameter("anything", None, ParameterDescriptor(dynamic_typing=True))
        params = {
            p.name: p.value for p in self.get_parameters(sorted(self._parameters)) if p.type_ != Parameter.Type.NOT_SET
        }
        print(json.dumps({"fqn": self.get_fully_qualified_name(), "params": params}), flush=True)


class ClockProbe(Node):
    def __init__(self) -> None:
        super().__init__("clock_probe")
        period = self.declare_parameter("period", 0.1).value
        self.create_timer(period, self.tick)

    def tick(self) -> None:
        print(f"tick {self.get_clock().now().nanoseconds}", flush=True)


NODES = {"talker": Talker, "listener": Listener, "params": ParamsProbe, "clock": ClockProbe}


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if not argv or argv[0] not in NODES:
        print(__doc__, file=sys.stderr)
        return 2
    node = None
    try:
        rclpy.init(args=argv)
        node = NODES[argv[0]]()
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except DdsRuntimeError as exc:
        print(f"[FATAL] {argv[0]}: {exc}", file=sys.stderr, flush=True)
        return 1
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
