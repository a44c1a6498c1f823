"""rosbag2 bags (MCAP storage) without ROS 2: record, play, info, reindex.

Bags are written with rosbags' MCAP writer and read with rosbags' reader (a salvage path streams
damaged files with the ``mcap`` package). Recording and playing go through rclpy's
raw (serialized) subscriptions and publishers. See docs/bags.md.
"""

from playmates.bag.errors import BagError
from playmates.bag.reader import BagInfo, BagReader, TopicRecord

__all__ = ["BagError", "BagInfo", "BagReader", "TopicRecord"]
