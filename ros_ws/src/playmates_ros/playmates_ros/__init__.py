"""ROS 2 nodes of playmates: thin wrappers around the core library ``playmates``."""
