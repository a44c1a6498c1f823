"""A demo talker: publishes std_msgs/String 'hello N' on ``chatter`` at 20 Hz."""

from rclpy.node import Node

from playmates.tools.interfaces import get_message
from playmates_ros.spin import run

String = get_message("std_msgs/msg/String")


class Talker(Node):
    def __init__(self) -> None:
        super().__init__("talker")
        self.count = 0
        self.pub = self.create_publisher(String, "chatter", 10)
        self.create_timer(0.05, self.tick)

    def tick(self) -> None:
        self.count += 1
        self.pub.publish(String(data=f"hello {self.count}"))
        if self.count % 10 == 1:
            self.get_logger().info(f"published hello {self.count}")


if __name__ == "__main__":
    raise SystemExit(run(Talker))
