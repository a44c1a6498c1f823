"""A demo listener: prints every std_msgs/String it hears on ``chatter``."""

from rclpy.node import Node

from playmates.tools.interfaces import get_message
from playmates_ros.spin import run

String = get_message("std_msgs/msg/String")


class Listener(Node):
    def __init__(self) -> None:
        super().__init__("listener")
        self.create_subscription(String, "chatter", self.heard, 10)
        print(f"listening as {self.get_namespace().rstrip('/')}/{self.get_name()}", flush=True)

    def heard(self, msg) -> None:
        print(f"heard: {msg.data}", flush=True)


if __name__ == "__main__":
    raise SystemExit(run(Listener))
