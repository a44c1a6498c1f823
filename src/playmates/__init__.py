"""playmates: robots that learn sound-making affordances socially (Cakmak et al.).

The core library. Nothing under this package imports ROS: the nodes in ros_ws/ are thin
wrappers that turn parameters into core objects and topics into core calls.
"""

__version__ = "0.1.0"
