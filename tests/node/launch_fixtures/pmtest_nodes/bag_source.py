"""Publishes a known pattern for the bag tests, once the recorder has subscribed.

/src/state   std_msgs/String, reliable + transient local, depth 1: one latched message before
             the recorder exists (recorded only if the recorder asks for transient local)
/src/chatter std_msgs/String, reliable, depth 10: messages at irregular, known times
/src/blobs   playmates_msgs/BlobArray (a custom type), sensor data (best effort, depth 5)
Prints "done" when the pattern has been sent.
"""

import sys
import time

import rclpy
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data

from playmates.tools.interfaces import get_message

String = get_message("std_msgs/msg/String")
BlobArray = get_message("playmates_msgs/msg/BlobArray")
Blob = get_message("playmates_msgs/msg/Blob")
#: Offsets (s) of the chatter messages: irregular, so that timing is checked, not just rate.
SCHEDULE = [0.0, 0.05, 0.15, 0.2, 0.4, 0.45, 0.5, 0.8, 0.85, 1.2]


def main() -> int:
    rclpy.init(args=sys.argv)
    node = Node("bag_source")
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    state = node.create_publisher(String, "/src/state", latched)
    chatter = node.create_publisher(String, "/src/chatter", 10)
    blobs = node.create_publisher(BlobArray, "/src/blobs", qos_profile_sensor_data)
    state.publish(String(data="state: observing"))
    print("ready", flush=True)
    deadline = time.monotonic() + 20
    while chatter.get_subscription_count() == 0 or blobs.get_subscription_count() == 0:
        if time.monotonic() > deadline:
            print("no recorder subscribed", flush=True)
            return 1
        time.sleep(0.02)
    time.sleep(0.5)  # the recorder's reader must also have matched us (discovery is two-sided)
    t0 = time.monotonic()
    for i, offset in enumerate(SCHEDULE):
        while time.monotonic() < t0 + offset:
            time.sleep(0.001)
        chatter.publish(String(data=f"chatter {i} " + "x" * i))
        blob = Blob(colour="green" if i % 2 else "pink", size_class="small", centroid_x=10.0 * i, area=100 + i, distance=0.17)
        blobs.publish(BlobArray(neck_angle=0.1 * i, blobs=[blob] * (i % 3)))
    print("done", flush=True)
    time.sleep(0.5)
    node.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
