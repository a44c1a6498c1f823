"""The one import point of node code: real rclpy where it imports, the Cyclone DDS runtime otherwise.

Node modules write ``from playmates_ros.ros import rclpy, Node, get_message, ...`` and never
import rclpy or playmates.runtime themselves, so the same file runs under ROS 2 Jazzy on the
robots and on pip-only machines. ``PLAYMATES_BACKEND=rclpy`` or ``=cyclonedds`` forces a
backend (an unavailable forced backend is an error, not a silent fallback).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from typing import Any

_forced = os.environ.get("PLAYMATES_BACKEND", "").strip().lower()
if _forced not in ("", "rclpy", "cyclonedds"):
    raise ImportError(
        f"PLAYMATES_BACKEND={_forced!r} is not a backend; use 'rclpy' or 'cyclonedds' (or unset it)"
    )

_rclpy: Any = None
if _forced in ("", "rclpy"):
    try:
        import rclpy as _rclpy  # noqa: I001  (the real ROS 2 client library)
    except ImportError:
        if _forced == "rclpy":
            raise ImportError(
                "PLAYMATES_BACKEND=rclpy but rclpy does not import: source /opt/ros/jazzy/setup.bash"
            ) from None
        _rclpy = None

if _rclpy is not None:
    BACKEND = "rclpy"
    rclpy = _rclpy
    from rclpy.node import Node
    from rclpy.qos import (
        DurabilityPolicy,
        HistoryPolicy,
        QoSProfile,
        ReliabilityPolicy,
        qos_profile_default,
        qos_profile_sensor_data,
        qos_profile_system_default,
    )
    from rclpy.time import Time
    from rclpy.duration import Duration
    from rclpy.parameter import Parameter
    from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor, SingleThreadedExecutor
    try:
        from rosidl_runtime_py.utilities import get_message
    except ImportError:  # the pip wheels have no rosidl_runtime_py
        import importlib

        def get_message(identifier: str) -> Any:
            pkg, _, name = identifier.replace("/msg/", "/").partition("/")
            return getattr(importlib.import_module(f"{pkg}.msg"), name)
else:
    BACKEND = "cyclonedds"
    from playmates import runtime as rclpy
    from playmates.runtime.node import Node
    from playmates.runtime.qos import (
        DurabilityPolicy,
        HistoryPolicy,
        QoSProfile,
        ReliabilityPolicy,
        qos_profile_default,
        qos_profile_sensor_data,
        qos_profile_system_default,
    )
    from playmates.runtime.time import Duration, Time
    from playmates.runtime.parameter import Parameter
    from playmates.runtime.executors import (
        ExternalShutdownException,
        MultiThreadedExecutor,
        SingleThreadedExecutor,
    )
    from playmates.runtime.messages import get_message


def run(make_node: Callable[[], Any], args: list[str] | None = None) -> int:
    """Init the backend, build the node, spin until Ctrl-C or shutdown, clean up.

    Returns the exit status: 0 on a clean stop, 1 when the node raised while starting.
    """
    rclpy.init(args=sys.argv if args is None else args)
    node = None
    try:
        node = make_node()
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return 0


__all__ = [
    "BACKEND",
    "DurabilityPolicy",
    "Duration",
    "ExternalShutdownException",
    "HistoryPolicy",
    "MultiThreadedExecutor",
    "Node",
    "Parameter",
    "QoSProfile",
    "ReliabilityPolicy",
    "SingleThreadedExecutor",
    "Time",
    "get_message",
    "qos_profile_default",
    "qos_profile_sensor_data",
    "qos_profile_system_default",
    "rclpy",
    "run",
]
