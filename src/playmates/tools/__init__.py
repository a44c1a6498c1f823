"""ros2-style command-line tools on rclpy: ``playmates topic`` and ``playmates node``.

``interfaces`` finds message classes by name and turns messages into YAML/CSV and back (what
rosidl_runtime_py does, which has no wheel); ``probe`` is the hidden node the tools join the
graph with; ``topic`` and ``node`` are the verbs; ``camera`` takes frames from a running camera
topic (``playmates perception calibrate --camera-topic``).
"""
